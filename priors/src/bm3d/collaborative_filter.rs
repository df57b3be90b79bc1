//! One BM3D stage: for every reference block, group the similar blocks, filter the group in the
//! 3-D transform domain, and aggregate the filtered blocks with their weights.

use rayon::prelude::*;

use super::block_matching::{find_similar_blocks, Match, MatchDomain, SearchParams, SliceStack};
use super::block_transform::{haar_forward, haar_inverse, kaiser_window, BlockTransform};

/// The shrinkage of a stage.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Shrinkage {
    /// Zero every coefficient with `|c| <= lambda std_c` (unit noise); aggregation weight
    /// `1 / N_kept`.
    HardThreshold {
        /// Threshold in noise standard deviations.
        lambda: f32,
    },
    /// Empirical Wiener weights `w = p^2 / (p^2 + mu2 std_c^2)` from the pilot's coefficients
    /// `p`, applied to the noisy coefficients; aggregation weight `1 / sum w^2`.
    Wiener {
        /// Noise-variance factor.
        mu2: f32,
    },
}

/// Everything a stage needs.
#[derive(Debug, Clone)]
pub(crate) struct StageConfig {
    /// Reference-block grid step.
    pub step: usize,
    /// Matching parameters (block size included).
    pub search: SearchParams,
    /// The 2-D block transform.
    pub transform: BlockTransform,
    /// Kaiser aggregation window.
    pub window: Vec<f32>,
    /// The shrinkage rule.
    pub shrinkage: Shrinkage,
    /// Match on the block coefficients hard-thresholded at this many noise standard deviations
    /// (Dabov et al.'s prefilter for strong noise) instead of on the samples.
    pub matching_prefilter: Option<f32>,
}

impl StageConfig {
    /// A stage with Kaiser parameter `beta`.
    pub(crate) fn new(
        step: usize,
        search: SearchParams,
        transform: BlockTransform,
        beta: f64,
        shrinkage: Shrinkage,
    ) -> Self {
        let window = kaiser_window(search.block, beta);
        StageConfig {
            step,
            search,
            transform,
            window,
            shrinkage,
            matching_prefilter: None,
        }
    }
}

/// What a stage did.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StageStats {
    /// Reference blocks processed.
    pub reference_blocks: usize,
    /// Sum of the group sizes (after truncation to a power of two).
    pub grouped_blocks: usize,
}

/// Reference rows (or columns) per parallel task.
const REFERENCE_ROWS_PER_TASK: usize = 4;
/// Tasks whose band accumulators are alive at once (bounds memory; merge order is fixed, so the
/// result does not depend on the thread count).
const TASKS_PER_BATCH: usize = 64;

/// Block origins along an axis of `len` samples: `0, step, 2 step, ...`, plus the last origin
/// `len - n` so that every sample is covered.
pub(crate) fn reference_origins(len: usize, n: usize, step: usize) -> Vec<usize> {
    let last = len - n;
    let mut v: Vec<usize> = (0..=last).step_by(step).collect();
    if v.last() != Some(&last) {
        v.push(last);
    }
    v
}

/// The weighted sums of one task: rows `row0..row0 + rows` of slices `slice0..slice0 + slices`.
struct Band {
    slice0: usize,
    row0: usize,
    slices: usize,
    rows: usize,
    numerator: Vec<f32>,
    denominator: Vec<f32>,
}

/// Runs one stage on `noisy` (unit noise), matching on `noisy` (hard thresholding) or on `pilot`
/// (Wiener), and returns the aggregated estimate.
pub(crate) fn run_stage(
    noisy: &SliceStack<'_>,
    pilot: Option<&SliceStack<'_>>,
    config: &StageConfig,
) -> (Vec<f32>, StageStats) {
    let n = config.search.block;
    let row_origins = reference_origins(noisy.rows, n, config.step);
    let col_origins = reference_origins(noisy.cols, n, config.step);
    let tasks: Vec<(usize, &[usize])> = (0..noisy.slices)
        .flat_map(|s| {
            row_origins
                .chunks(REFERENCE_ROWS_PER_TASK)
                .map(move |rows| (s, rows))
        })
        .collect();
    let len = noisy.slices * noisy.rows * noisy.cols;
    let table = config
        .matching_prefilter
        .map(|lambda| prefiltered_coefficients(pilot.unwrap_or(noisy), config, lambda));
    let domain = match &table {
        Some(t) => MatchDomain::Coefficients {
            table: t,
            nn: n * n,
        },
        None => MatchDomain::Samples,
    };
    let mut numerator = vec![0.0f32; len];
    let mut denominator = vec![0.0f32; len];
    let mut stats = StageStats::default();
    for batch in tasks.chunks(TASKS_PER_BATCH) {
        let bands: Vec<(Band, StageStats)> = batch
            .par_iter()
            .map(|&(s, rows)| filter_task(noisy, pilot, domain, config, s, rows, &col_origins))
            .collect();
        for (band, task_stats) in bands {
            stats.reference_blocks += task_stats.reference_blocks;
            stats.grouped_blocks += task_stats.grouped_blocks;
            let band_len = band.rows * noisy.cols;
            for ls in 0..band.slices {
                let dst = noisy.offset(band.slice0 + ls, band.row0, 0);
                let src = ls * band_len;
                add_into(
                    &mut numerator[dst..dst + band_len],
                    &band.numerator[src..src + band_len],
                );
                add_into(
                    &mut denominator[dst..dst + band_len],
                    &band.denominator[src..src + band_len],
                );
            }
        }
    }
    // Every sample lies in at least one reference block, whose own group always contains it
    // with a positive weight, so the denominator is positive.
    let estimate = numerator
        .iter()
        .zip(&denominator)
        .map(|(&a, &b)| if b > 0.0 { a / b } else { 0.0 })
        .collect();
    (estimate, stats)
}

/// `dst += src`, elementwise.
fn add_into(dst: &mut [f32], src: &[f32]) {
    for (d, v) in dst.iter_mut().zip(src) {
        *d += v;
    }
}

/// The 2-D coefficients of every block origin of `stack`, hard-thresholded at `lambda` times
/// each coefficient's noise standard deviation (zero rows for origins where no block fits).
fn prefiltered_coefficients(stack: &SliceStack<'_>, config: &StageConfig, lambda: f32) -> Vec<f32> {
    let n = config.search.block;
    let nn = n * n;
    let std = config.transform.coefficient_std();
    let mut table = vec![0.0f32; stack.slices * stack.rows * stack.cols * nn];
    table
        .par_chunks_mut(stack.cols * nn)
        .enumerate()
        .for_each(|(row_index, row)| {
            let r = row_index % stack.rows;
            if r + n > stack.rows {
                return;
            }
            let mut tmp = vec![0.0f32; nn];
            let origin_row = row_index * stack.cols;
            for c in 0..=stack.cols - n {
                let out = &mut row[c * nn..(c + 1) * nn];
                config
                    .transform
                    .forward(stack.data, origin_row + c, stack.cols, out, &mut tmp);
                for (v, &sd) in out.iter_mut().zip(std) {
                    if v.abs() <= lambda * sd {
                        *v = 0.0;
                    }
                }
            }
        });
    table
}

/// Filters the reference blocks of slice `s` at rows `rows` (all columns) into a band.
fn filter_task(
    noisy: &SliceStack<'_>,
    pilot: Option<&SliceStack<'_>>,
    domain: MatchDomain<'_>,
    config: &StageConfig,
    s: usize,
    rows: &[usize],
    col_origins: &[usize],
) -> (Band, StageStats) {
    let search = &config.search;
    let n = search.block;
    let nn = n * n;
    let reach = search.half_window.max(search.slice_half_window);
    let slice0 = s.saturating_sub(search.slice_radius);
    let slice1 = (s + search.slice_radius + 1).min(noisy.slices);
    let row0 = rows[0].saturating_sub(reach);
    let row1 = (rows[rows.len() - 1] + reach + n).min(noisy.rows);
    let mut band = Band {
        slice0,
        row0,
        slices: slice1 - slice0,
        rows: row1 - row0,
        numerator: vec![0.0; (slice1 - slice0) * (row1 - row0) * noisy.cols],
        denominator: vec![0.0; (slice1 - slice0) * (row1 - row0) * noisy.cols],
    };
    let matching = pilot.unwrap_or(noisy);
    let mut matches: Vec<Match> = Vec::with_capacity(search.max_group);
    let mut group = vec![0.0f32; search.max_group * nn];
    let mut pilot_group = vec![
        0.0f32;
        match config.shrinkage {
            Shrinkage::Wiener { .. } => search.max_group * nn,
            Shrinkage::HardThreshold { .. } => 0,
        }
    ];
    let mut haar_tmp = vec![0.0f32; search.max_group * nn];
    let (mut block, mut tmp) = (vec![0.0f32; nn], vec![0.0f32; nn]);
    let mut stats = StageStats::default();
    let std = config.transform.coefficient_std();
    for &r in rows {
        for &c in col_origins {
            find_similar_blocks(matching, domain, (s, r, c), search, &mut matches);
            // The Haar transform along the group needs a power of two.
            let k = 1usize << (usize::BITS - 1 - matches.len().leading_zeros());
            matches.truncate(k);
            stats.reference_blocks += 1;
            stats.grouped_blocks += k;
            for (j, m) in matches.iter().enumerate() {
                config.transform.forward(
                    noisy.data,
                    m.offset,
                    noisy.cols,
                    &mut group[j * nn..(j + 1) * nn],
                    &mut tmp,
                );
            }
            haar_forward(&mut group, k, nn, &mut haar_tmp);
            let weight = match config.shrinkage {
                Shrinkage::HardThreshold { lambda } => {
                    let mut kept = 0usize;
                    for (j, v) in group[..k * nn].iter_mut().enumerate() {
                        if v.abs() <= lambda * std[j % nn] {
                            *v = 0.0;
                        } else {
                            kept += 1;
                        }
                    }
                    1.0 / kept.max(1) as f32
                }
                Shrinkage::Wiener { mu2 } => {
                    // Without a pilot the noisy blocks guide themselves.
                    let p = matching;
                    for (j, m) in matches.iter().enumerate() {
                        config.transform.forward(
                            p.data,
                            m.offset,
                            p.cols,
                            &mut pilot_group[j * nn..(j + 1) * nn],
                            &mut tmp,
                        );
                    }
                    haar_forward(&mut pilot_group, k, nn, &mut haar_tmp);
                    let mut sum_w2 = 0.0f32;
                    for (j, (v, &p)) in group[..k * nn].iter_mut().zip(&pilot_group).enumerate() {
                        let noise = mu2 * std[j % nn] * std[j % nn];
                        // w = p^2 / (p^2 + noise), written so that p = 0 gives 0 and p^2 = inf
                        // gives 1 (never NaN).
                        let w = 1.0 / (1.0 + noise / (p * p));
                        *v *= w;
                        sum_w2 += w * w;
                    }
                    if sum_w2 > 0.0 {
                        1.0 / sum_w2
                    } else {
                        1.0
                    }
                }
            };
            haar_inverse(&mut group, k, nn, &mut haar_tmp);
            for (j, m) in matches.iter().enumerate() {
                config
                    .transform
                    .inverse(&group[j * nn..(j + 1) * nn], &mut block, &mut tmp);
                let (ms, rem) = (
                    m.offset / (noisy.rows * noisy.cols),
                    m.offset % (noisy.rows * noisy.cols),
                );
                let (mr, mc) = (rem / noisy.cols, rem % noisy.cols);
                let base = ((ms - band.slice0) * band.rows + (mr - band.row0)) * noisy.cols + mc;
                for br in 0..n {
                    let o = base + br * noisy.cols;
                    let w = &config.window[br * n..(br + 1) * n];
                    let v = &block[br * n..(br + 1) * n];
                    for ((num, den), (&wv, &bv)) in band.numerator[o..o + n]
                        .iter_mut()
                        .zip(&mut band.denominator[o..o + n])
                        .zip(w.iter().zip(v))
                    {
                        *num += weight * wv * bv;
                        *den += weight * wv;
                    }
                }
            }
        }
    }
    (band, stats)
}
