//! Block matching: the most similar blocks to a reference block, by squared Euclidean distance,
//! within a search window of the same slice and of its neighbouring slices.

/// A stack of equally sized 2-D slices, slice-major and row-major within a slice.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SliceStack<'a> {
    /// The samples, `data[(s * rows + r) * cols + c]`.
    pub data: &'a [f32],
    /// Number of slices (1 for an image).
    pub slices: usize,
    /// Rows per slice.
    pub rows: usize,
    /// Columns per slice.
    pub cols: usize,
}

impl SliceStack<'_> {
    /// Flat index of sample `(s, r, c)`.
    #[inline]
    pub(crate) fn offset(&self, s: usize, r: usize, c: usize) -> usize {
        (s * self.rows + r) * self.cols + c
    }
}

/// Where and how far to search.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SearchParams {
    /// Block side.
    pub block: usize,
    /// Half side of the search window in the reference's own slice.
    pub half_window: usize,
    /// Slices searched on each side of the reference slice.
    pub slice_radius: usize,
    /// Half side of the search window in the neighbouring slices.
    pub slice_half_window: usize,
    /// Largest accepted distance `||B_ref - B||^2` (summed over the block).
    pub threshold: f32,
    /// Most blocks kept.
    pub max_group: usize,
}

/// One matched block: its distance to the reference and the flat index of its top-left sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Match {
    /// `||B_ref - B||^2`.
    pub distance: f32,
    /// Flat index of the block's top-left sample.
    pub offset: usize,
}

/// What the matching distance is computed on.
#[derive(Debug, Clone, Copy)]
pub(crate) enum MatchDomain<'a> {
    /// The samples of the stack.
    Samples,
    /// Precomputed (prefiltered) block coefficients, `nn` per block origin, indexed by the
    /// origin's flat sample index.
    Coefficients {
        /// `table[origin * nn..(origin + 1) * nn]`.
        table: &'a [f32],
        /// Coefficients per block.
        nn: usize,
    },
}

/// The up to `max_group` blocks closest to the reference block at `(s, r, c)`, nearest first,
/// the reference itself first among the blocks at distance 0 (ties keep scan order).
pub(crate) fn find_similar_blocks(
    stack: &SliceStack<'_>,
    domain: MatchDomain<'_>,
    (s, r, c): (usize, usize, usize),
    params: &SearchParams,
    matches: &mut Vec<Match>,
) {
    let n = params.block;
    let reference = stack.offset(s, r, c);
    matches.clear();
    matches.push(Match {
        distance: 0.0,
        offset: reference,
    });
    let (last_row, last_col) = (stack.rows - n, stack.cols - n);
    let s_lo = s.saturating_sub(params.slice_radius);
    let s_hi = (s + params.slice_radius).min(stack.slices - 1);
    for cs in s_lo..=s_hi {
        let h = if cs == s {
            params.half_window
        } else {
            params.slice_half_window
        };
        let (r_lo, r_hi) = (r.saturating_sub(h), (r + h).min(last_row));
        let (c_lo, c_hi) = (c.saturating_sub(h), (c + h).min(last_col));
        for cr in r_lo..=r_hi {
            for cc in c_lo..=c_hi {
                let candidate = stack.offset(cs, cr, cc);
                if candidate == reference {
                    continue;
                }
                let bound = if matches.len() == params.max_group {
                    matches[matches.len() - 1].distance
                } else {
                    params.threshold
                };
                let d = match domain {
                    MatchDomain::Samples => {
                        block_distance(stack.data, reference, candidate, stack.cols, n, bound)
                    }
                    MatchDomain::Coefficients { table, nn } => coefficient_distance(
                        &table[reference * nn..(reference + 1) * nn],
                        &table[candidate * nn..(candidate + 1) * nn],
                    ),
                };
                if d <= bound {
                    insert_sorted(
                        matches,
                        Match {
                            distance: d,
                            offset: candidate,
                        },
                        params.max_group,
                    );
                }
            }
        }
    }
}

/// Inserts `m` after every match at most as far, dropping the farthest past `max` entries.
/// A candidate tied with the farthest kept one does not displace it.
fn insert_sorted(matches: &mut Vec<Match>, m: Match, max: usize) {
    if matches.len() == max {
        if m.distance >= matches[max - 1].distance {
            return;
        }
        matches.pop();
    }
    let at = matches.partition_point(|x| x.distance <= m.distance);
    matches.insert(at, m);
}

/// `||a - b||^2` of two coefficient vectors, lane-wise so that it vectorises.
#[inline]
fn coefficient_distance(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            let t = x[k] - y[k];
            acc[k] += t * t;
        }
    }
    let tail: f32 = ra.iter().zip(rb).map(|(x, y)| (x - y) * (x - y)).sum();
    acc.iter().sum::<f32>() + tail
}

/// `||B_a - B_b||^2` over `n x n` blocks; returns early (with a partial sum above `bound`)
/// once the sum exceeds `bound`.
#[inline]
pub(crate) fn block_distance(
    data: &[f32],
    a: usize,
    b: usize,
    stride: usize,
    n: usize,
    bound: f32,
) -> f32 {
    if n == 8 {
        return block_distance_8(data, a, b, stride, bound);
    }
    let mut d = 0.0f32;
    for row in 0..n {
        let ra = &data[a + row * stride..a + row * stride + n];
        let rb = &data[b + row * stride..b + row * stride + n];
        d += ra
            .iter()
            .zip(rb)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f32>();
        if d > bound {
            return d;
        }
    }
    d
}

/// [`block_distance`] for 8 x 8 blocks: lane-wise sums (which vectorise), checked against the
/// bound after half the block.
#[inline]
fn block_distance_8(data: &[f32], a: usize, b: usize, stride: usize, bound: f32) -> f32 {
    let add_rows = |acc: &mut [f32; 8], rows: std::ops::Range<usize>| {
        for row in rows {
            let ra: &[f32; 8] = data[a + row * stride..a + row * stride + 8]
                .try_into()
                .expect("an 8-sample row");
            let rb: &[f32; 8] = data[b + row * stride..b + row * stride + 8]
                .try_into()
                .expect("an 8-sample row");
            for k in 0..8 {
                let t = ra[k] - rb[k];
                acc[k] += t * t;
            }
        }
    };
    let mut acc = [0.0f32; 8];
    add_rows(&mut acc, 0..4);
    let half: f32 = acc.iter().sum();
    if half > bound {
        return half;
    }
    add_rows(&mut acc, 4..8);
    acc.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hash(k: usize) -> f32 {
        let mut z = (k as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        z ^= z >> 29;
        z = z.wrapping_mul(0xBF58_476D_1CE4_E5B9);
        ((z >> 40) as f32) / (1u64 << 24) as f32
    }

    #[test]
    fn matching_agrees_with_a_brute_force_sort() {
        let (slices, rows, cols) = (3, 30, 27);
        let data: Vec<f32> = (0..slices * rows * cols).map(hash).collect();
        let stack = SliceStack {
            data: &data,
            slices,
            rows,
            cols,
        };
        for n in [4usize, 8] {
            let params = SearchParams {
                block: n,
                half_window: 6,
                slice_radius: 1,
                slice_half_window: 3,
                threshold: 0.6 * (n * n) as f32 / 6.0,
                max_group: 8,
            };
            let (s, r, c) = (1, 10, 12);
            let mut got = Vec::new();
            find_similar_blocks(&stack, MatchDomain::Samples, (s, r, c), &params, &mut got);
            // Brute force: every candidate, exact distances, stable sort.
            let reference = stack.offset(s, r, c);
            let mut all = vec![(0.0f32, reference)];
            for cs in 0..3usize {
                let h = if cs == s { 6 } else { 3 };
                for cr in r - h..=(r + h).min(rows - n) {
                    for cc in c - h..=(c + h).min(cols - n) {
                        let o = stack.offset(cs, cr, cc);
                        if o == reference {
                            continue;
                        }
                        let d = block_distance(&data, reference, o, cols, n, f32::INFINITY);
                        if d <= params.threshold {
                            all.push((d, o));
                        }
                    }
                }
            }
            all.sort_by(|x, y| x.0.total_cmp(&y.0));
            all.truncate(8);
            assert_eq!(got.len(), all.len(), "block {n}");
            for (g, w) in got.iter().zip(&all) {
                assert_eq!(g.offset, w.1, "block {n}");
                assert!((g.distance - w.0).abs() <= 1e-5 * w.0.max(1.0));
            }
            assert_eq!(got[0].offset, reference);
        }
    }

    #[test]
    fn distance_is_the_sum_of_squared_differences() {
        let data: Vec<f32> = (0..400).map(|k| (k % 17) as f32).collect();
        let direct: f32 = (0..8)
            .flat_map(|r| (0..8).map(move |c| (r, c)))
            .map(|(r, c)| {
                let t = data[r * 20 + c] - data[21 + r * 20 + c];
                t * t
            })
            .sum();
        assert_eq!(block_distance(&data, 0, 21, 20, 8, f32::INFINITY), direct);
        assert!(block_distance(&data, 0, 21, 20, 8, 1.0) > 1.0);
    }
}
