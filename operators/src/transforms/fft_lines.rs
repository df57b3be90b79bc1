//! The kernel behind [`Fft`](super::Fft): one axis's 1-D transforms over a row-major array, with
//! no full transposes.
//!
//! An axis splits the array as `[outer, len, inner]`. When `inner == 1` its lines are contiguous and
//! are transformed where they lie, a group of lines at a time. Otherwise a line is a column of
//! stride `inner`: a task gathers `width` neighbouring columns of one `[len, inner]` block into a
//! small buffer (a `len x width` tile, read `width` contiguous values per row), transforms them
//! there and scatters them back. The tile stays in L1/L2, so each pass reads and writes the array
//! once: the two whole-array transposes the operator used before cost as much as the butterflies.
//!
//! Two extra passes are fused away: the first axis may read its input from another slice (the
//! operator's copy `out <- x`), and the last axis may multiply by a scale as it writes (the
//! unitary `1/sqrt(N)`).
//!
//! Work is split into `slots` runs of units (line groups or column tiles), each with its own
//! scratch. Below [`PARALLEL_MIN_LEN`] values, or on a one-thread pool, the slots run one after the
//! other on the calling thread: no rayon task is spawned.

use std::mem::size_of;

use num_complex::Complex;
use rayon::prelude::*;

use crate::prefetch::prefetch_values;
use crate::RealScalar;

/// Arrays shorter than this (in complex values) are transformed on the calling thread.
pub(crate) const PARALLEL_MIN_LEN: usize = 1 << 15;

/// Bytes a task's tile (or group of contiguous lines) aims at: well inside L2, about L1.
const TILE_BYTES: usize = 256 << 10;

/// Trailing blocks up to this size are transformed along all their axes at once
/// ([`transform_slabs`]): the slab stays in L2 (or close to it) between its axes' passes.
pub(crate) const SLAB_BYTES: usize = 2 << 20;

/// How one axis splits the array: `outer` blocks of `len` lines' samples, `inner` apart.
#[derive(Debug, Clone, Copy)]
pub(crate) struct AxisLines {
    pub outer: usize,
    pub len: usize,
    pub inner: usize,
}

/// Where a pass reads and how it scales.
pub(crate) struct PassIo<'a, R: RealScalar> {
    /// Read the input from here instead of from `data` (same length).
    pub src: Option<&'a [Complex<R>]>,
    /// Multiply every output value by this.
    pub scale: Option<R>,
}

/// Columns gathered per tile for lines of `len` samples.
pub(crate) fn tile_width<R: RealScalar>(len: usize, inner: usize) -> usize {
    let per_line = (len * size_of::<Complex<R>>()).max(1);
    (TILE_BYTES / per_line).clamp(4, 64).min(inner.max(1))
}

/// Distance between gathered lines in the tile: `len`, padded by one cache line when the line's
/// bytes are a multiple of 1 KiB (otherwise the `width` writes of one row land in one L1 set).
pub(crate) fn tile_stride<R: RealScalar>(len: usize) -> usize {
    let bytes = len * size_of::<Complex<R>>();
    if bytes.is_multiple_of(1024) {
        len + 64 / size_of::<Complex<R>>()
    } else {
        len
    }
}

/// Scratch one slot needs for `axis` (tile only; the FFT's own scratch is added by the caller).
pub(crate) fn tile_len<R: RealScalar>(axis: AxisLines) -> usize {
    if axis.inner == 1 || axis.len <= 1 {
        0
    } else {
        tile_width::<R>(axis.len, axis.inner) * tile_stride::<R>(axis.len)
    }
}

/// Whether a pass over `len` values in `slots` runs should run on the calling thread.
pub(crate) fn serial(len: usize, slots: usize) -> bool {
    slots <= 1 || len < PARALLEL_MIN_LEN || rayon::current_num_threads() <= 1
}

/// A pointer that the slots of one pass share to read and write disjoint elements of one slice.
#[derive(Clone, Copy)]
struct SharedArray<T>(*mut T);

// SAFETY: only `strided_pass` dereferences the pointer, and its slots touch disjoint index sets of
// one live `&mut [T]` for the duration of the call (proof there). Sharing the pointer between the
// rayon workers of that call is then sound for `T: Send`.
unsafe impl<T: Send> Send for SharedArray<T> {}
// SAFETY: as above.
unsafe impl<T: Send> Sync for SharedArray<T> {}

impl<T> SharedArray<T> {
    fn get(&self) -> *mut T {
        self.0
    }
}

/// One axis of a [`Slabs`] pass: its lines inside one slab, and its transform.
pub(crate) struct SlabAxis<R: RealScalar> {
    pub lines: AxisLines,
    pub fft: std::sync::Arc<dyn rustfft::Fft<R>>,
}

/// Several trailing axes transformed slab by slab: `data` is a run of slabs of `slab_len` values
/// (the trailing dimensions), and every slab goes through all of `axes` while it is in cache, one
/// slab per task. A 128 x 128 x 512 FFT then reads and writes the array twice (the slabs, then
/// axis 0), not three times.
pub(crate) fn transform_slabs<R: RealScalar>(
    data: &mut [Complex<R>],
    io: PassIo<'_, R>,
    slab_len: usize,
    axes: &[SlabAxis<R>],
    scratch: &mut [Complex<R>],
    slots: usize,
    slot_len: usize,
) {
    let run = |chunk: &mut [Complex<R>], src: Option<&[Complex<R>]>, sc: &mut [Complex<R>]| {
        for (k, slab) in chunk.chunks_mut(slab_len).enumerate() {
            let last = axes.len() - 1;
            for (j, axis) in axes.iter().enumerate() {
                let io = PassIo {
                    src: src
                        .filter(|_| j == 0)
                        .map(|s| &s[k * slab_len..(k + 1) * slab_len]),
                    scale: io.scale.filter(|_| j == last),
                };
                transform_axis(slab, io, axis.lines, &*axis.fft, sc, 1, slot_len);
            }
        }
    };
    in_runs(data, io.src, slab_len, scratch, slots, slot_len, run);
}

/// Calls `run(chunk, src_chunk, slot_scratch)` on the calling thread for the whole of `data`, or
/// in parallel over `slots` runs of whole units of `unit` values (lines or slabs), each with its
/// own `slot_len` values of `scratch` and the matching part of `src`.
fn in_runs<R: RealScalar>(
    data: &mut [Complex<R>],
    src: Option<&[Complex<R>]>,
    unit: usize,
    scratch: &mut [Complex<R>],
    slots: usize,
    slot_len: usize,
    run: impl Fn(&mut [Complex<R>], Option<&[Complex<R>]>, &mut [Complex<R>]) + Sync,
) {
    if serial(data.len(), slots) {
        run(data, src, &mut scratch[..slot_len]);
        return;
    }
    let per_slot = (data.len() / unit).div_ceil(slots.max(1)).max(1) * unit;
    let scratch = &mut scratch[..slots * slot_len];
    match src {
        Some(src) => data
            .par_chunks_mut(per_slot)
            .zip(src.par_chunks(per_slot))
            .zip(scratch.par_chunks_mut(slot_len))
            .for_each(|((chunk, s), sc)| run(chunk, Some(s), sc)),
        None => data
            .par_chunks_mut(per_slot)
            .zip(scratch.par_chunks_mut(slot_len))
            .for_each(|(chunk, sc)| run(chunk, None, sc)),
    }
}

/// Transforms every line of `axis` in `data` with `fft` (length `axis.len`).
///
/// `scratch` holds `slots` runs of `slot_len` values, each at least `fft`'s in-place scratch plus
/// [`tile_len`] of this axis.
pub(crate) fn transform_axis<R: RealScalar>(
    data: &mut [Complex<R>],
    io: PassIo<'_, R>,
    axis: AxisLines,
    fft: &dyn rustfft::Fft<R>,
    scratch: &mut [Complex<R>],
    slots: usize,
    slot_len: usize,
) {
    debug_assert_eq!(data.len(), axis.outer * axis.len * axis.inner);
    debug_assert!(io.src.is_none_or(|s| s.len() == data.len()));
    debug_assert!(scratch.len() >= slots * slot_len);
    if axis.len <= 1 {
        // A length-1 DFT is the identity: only the copy and the scale remain.
        if let Some(src) = io.src {
            data.copy_from_slice(src);
        }
        if let Some(s) = io.scale {
            data.iter_mut().for_each(|v| *v = *v * s);
        }
        return;
    }
    if axis.inner == 1 {
        contiguous_pass(data, io, axis.len, fft, scratch, slots, slot_len);
    } else {
        strided_pass(data, io, axis, fft, scratch, slots, slot_len);
    }
}

/// Lines along the last axis: each slot owns a contiguous run of lines and walks it a group at a
/// time (copy in, transform, scale), so the three steps share the cache.
fn contiguous_pass<R: RealScalar>(
    data: &mut [Complex<R>],
    io: PassIo<'_, R>,
    len: usize,
    fft: &dyn rustfft::Fft<R>,
    scratch: &mut [Complex<R>],
    slots: usize,
    slot_len: usize,
) {
    let group = (TILE_BYTES / (len * size_of::<Complex<R>>()).max(1)).max(1) * len;
    let run = |chunk: &mut [Complex<R>], src: Option<&[Complex<R>]>, sc: &mut [Complex<R>]| {
        for (k, part) in chunk.chunks_mut(group).enumerate() {
            if let Some(src) = src {
                part.copy_from_slice(&src[k * group..k * group + part.len()]);
            }
            fft.process_with_scratch(part, sc);
            if let Some(s) = io.scale {
                part.iter_mut().for_each(|v| *v = *v * s);
            }
        }
    };
    in_runs(data, io.src, len, scratch, slots, slot_len, run);
}

/// Strided lines: tiles of `width` columns of one `[len, inner]` block, gathered, transformed and
/// scattered back. Unit `u` is tile `u % tiles` of block `u / tiles`; slot `k` owns a contiguous
/// run of units.
fn strided_pass<R: RealScalar>(
    data: &mut [Complex<R>],
    io: PassIo<'_, R>,
    axis: AxisLines,
    fft: &dyn rustfft::Fft<R>,
    scratch: &mut [Complex<R>],
    slots: usize,
    slot_len: usize,
) {
    let AxisLines { outer, len, inner } = axis;
    let width = tile_width::<R>(len, inner);
    let stride = tile_stride::<R>(len);
    let tiles = inner.div_ceil(width);
    let units = outer * tiles;
    let fft_scratch = slot_len - width * stride;
    let total = data.len();
    let array = SharedArray(data.as_mut_ptr());
    let src = io.src;
    let scale = io.scale;
    let run = |range: std::ops::Range<usize>, sc: &mut [Complex<R>]| {
        let (fsc, tile) = sc.split_at_mut(fft_scratch);
        for u in range {
            let base = (u / tiles) * len * inner;
            let c0 = (u % tiles) * width;
            let w = width.min(inner - c0);
            let block = Block {
                at: base + c0,
                rows: len,
                cols: w,
                row_stride: inner,
                line_stride: stride,
            };
            debug_assert!(base + (len - 1) * inner + c0 + w <= total);
            // SAFETY: every element `at + r * inner + b` (r < len, b < w) is inside the array
            // (debug-asserted above: `base + c0 + w <= (u / tiles + 1) * len * inner` rows up
            // to the block's end), and belongs to this unit only: units differ in their block or
            // their column range `c0..c0 + w`, so no other slot reads or writes it during this
            // call, and `data` is borrowed mutably for the whole call (`src`, when given, is a
            // distinct shared slice of the same length).
            unsafe {
                match src {
                    Some(s) => gather(tile, s.as_ptr(), block),
                    None => gather(tile, array.get(), block),
                }
            }
            for b in 0..w {
                fft.process_with_scratch(&mut tile[b * stride..b * stride + len], fsc);
            }
            // SAFETY: as for the gather.
            unsafe { scatter(array.get(), tile, block, scale) };
        }
    };
    if serial(total, slots) {
        run(0..units, &mut scratch[..slot_len]);
        return;
    }
    let per_slot = units.div_ceil(slots.max(1)).max(1);
    scratch[..slots * slot_len]
        .par_chunks_mut(slot_len)
        .enumerate()
        .for_each(|(k, sc)| {
            let start = (k * per_slot).min(units);
            run(start..((k + 1) * per_slot).min(units), sc)
        });
}

/// A `rows x cols` block of an array (row `r` starts at `at + r * row_stride`), gathered as `cols`
/// tile lines `line_stride` apart.
#[derive(Clone, Copy)]
struct Block {
    at: usize,
    rows: usize,
    cols: usize,
    row_stride: usize,
    line_stride: usize,
}

/// How many rows ahead the gather and scatter prefetch: rows are `inner` values apart, often a
/// page or more, beyond the hardware prefetchers.
const PREFETCH_ROWS: usize = 8;

/// Side of the register-sized sub-blocks the gather and scatter transpose.
const MICRO: usize = 4;

/// `tile[b * line_stride + r] = from[at + r * row_stride + b]`, in `MICRO x MICRO` sub-blocks
/// (contiguous `MICRO`-value reads and writes that the compiler turns into shuffles).
///
/// # Safety
/// Every `from[at + r * row_stride + b]` (r < rows, b < cols) must be readable and not written by
/// anyone else during the call.
unsafe fn gather<T: Copy>(tile: &mut [T], from: *const T, k: Block) {
    let (r4, c4) = (k.rows - k.rows % MICRO, k.cols - k.cols % MICRO);
    for r0 in (0..r4).step_by(MICRO) {
        for i in r0 + PREFETCH_ROWS..(r0 + PREFETCH_ROWS + MICRO).min(k.rows) {
            prefetch_values(from.wrapping_add(k.at + i * k.row_stride), k.cols);
        }
        for b0 in (0..c4).step_by(MICRO) {
            // SAFETY: in the block (caller's contract); unaligned reads of `MICRO` values.
            let rows: [[T; MICRO]; MICRO] = std::array::from_fn(|i| unsafe {
                from.add(k.at + (r0 + i) * k.row_stride + b0)
                    .cast::<[T; MICRO]>()
                    .read_unaligned()
            });
            // A 4x4 transpose: the index runs over both arrays' axes.
            #[allow(clippy::needless_range_loop)]
            for j in 0..MICRO {
                let line = (b0 + j) * k.line_stride + r0;
                let column: [T; MICRO] = std::array::from_fn(|i| rows[i][j]);
                tile[line..line + MICRO].copy_from_slice(&column);
            }
        }
    }
    for r in 0..k.rows {
        let (b_from, b_to) = if r < r4 { (c4, k.cols) } else { (0, k.cols) };
        for b in b_from..b_to {
            // SAFETY: in the block (caller's contract).
            tile[b * k.line_stride + r] = unsafe { *from.add(k.at + r * k.row_stride + b) };
        }
    }
}

/// `to[at + r * row_stride + b] = scale * tile[b * line_stride + r]`: the inverse of [`gather`].
///
/// # Safety
/// Every `to[at + r * row_stride + b]` (r < rows, b < cols) must be writable and not read or
/// written by anyone else during the call.
unsafe fn scatter<R: RealScalar>(
    to: *mut Complex<R>,
    tile: &[Complex<R>],
    k: Block,
    scale: Option<R>,
) {
    let s = scale.unwrap_or(R::one());
    let (r4, c4) = (k.rows - k.rows % MICRO, k.cols - k.cols % MICRO);
    for r0 in (0..r4).step_by(MICRO) {
        for i in r0 + PREFETCH_ROWS..(r0 + PREFETCH_ROWS + MICRO).min(k.rows) {
            prefetch_values(to.wrapping_add(k.at + i * k.row_stride), k.cols);
        }
        for b0 in (0..c4).step_by(MICRO) {
            let lines: [[Complex<R>; MICRO]; MICRO] = std::array::from_fn(|j| {
                let line = (b0 + j) * k.line_stride + r0;
                std::array::from_fn(|i| tile[line + i])
            });
            #[allow(clippy::needless_range_loop)]
            for i in 0..MICRO {
                let row: [Complex<R>; MICRO] = std::array::from_fn(|j| lines[j][i] * s);
                // SAFETY: in the block (caller's contract); an unaligned write of `MICRO` values.
                unsafe {
                    to.add(k.at + (r0 + i) * k.row_stride + b0)
                        .cast::<[Complex<R>; MICRO]>()
                        .write_unaligned(row)
                };
            }
        }
    }
    for r in 0..k.rows {
        let (b_from, b_to) = if r < r4 { (c4, k.cols) } else { (0, k.cols) };
        for b in b_from..b_to {
            // SAFETY: in the block (caller's contract).
            unsafe { *to.add(k.at + r * k.row_stride + b) = tile[b * k.line_stride + r] * s };
        }
    }
}
