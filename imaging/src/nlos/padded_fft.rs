//! The 3-D FFT behind LCT and f-k migration, written for their zero padding: a `[M, N, N]`
//! cube is transformed as if zero-padded to `[2M, 2N, 2N]`, filtered in the frequency domain
//! line by line along time, and transformed back, keeping only the `[M, N, N]` corner.
//!
//! The work array is `[M, 2N, 2N]` (half the padded size): the padding along time is never
//! stored, because every time line is gathered into a `2M` buffer (the upper half zero),
//! transformed forward, filtered, transformed back, and only its first `M` samples are written
//! back. Transforms whose input is known to be zero are skipped (the `x` pass only runs on the
//! rows `y < N` that hold data, forward and back).

use std::ops::Range;

use clip_operators::transforms::{FftPlan, FftPlanner};
use clip_operators::RealScalar;
use num_complex::Complex;
use rayon::prelude::*;

/// Time lines gathered per task of the time pass (consecutive `x` columns of one `y` row).
const COLUMN_BLOCK: usize = 16;

/// A raw pointer that tasks share to write disjoint elements of one slice.
#[derive(Clone, Copy)]
struct DisjointWrites<T>(*mut T);

// SAFETY: the pointer is only dereferenced by `time_pass`, whose tasks write disjoint index sets
// of one live `&mut [T]` (see the proof there); sending or sharing the pointer between the rayon
// workers of that call is then sound for `T: Send`.
unsafe impl<T: Send> Send for DisjointWrites<T> {}
// SAFETY: as above.
unsafe impl<T: Send> Sync for DisjointWrites<T> {}

impl<T> DisjointWrites<T> {
    /// The pointer (a method, so closures capture the whole `Send + Sync` wrapper).
    fn get(&self) -> *mut T {
        self.0
    }
}

/// Plans for the padded transforms of an `[m, n, n]` cube.
pub(crate) struct PaddedFft3<T: RealScalar> {
    m: usize,
    n: usize,
    time_forward: FftPlan<T>,
    time_inverse: FftPlan<T>,
    space_forward: FftPlan<T>,
    space_inverse: FftPlan<T>,
}

impl<T: RealScalar> PaddedFft3<T> {
    /// Plans for a cube of `m` time bins and `n x n` wall points (padded `2m`, `2n`, `2n`).
    pub(crate) fn new(m: usize, n: usize) -> Self {
        let mut planner = FftPlanner::new();
        PaddedFft3 {
            m,
            n,
            time_forward: planner.forward(2 * m),
            time_inverse: planner.inverse(2 * m),
            space_forward: planner.forward(2 * n),
            space_inverse: planner.inverse(2 * n),
        }
    }

    /// The work array's length, `m * 2n * 2n`.
    pub(crate) fn work_len(&self) -> usize {
        self.m * 4 * self.n * self.n
    }

    /// The product of the padded dimensions, `8 m n^2` (the inverse transforms do not divide
    /// by it).
    pub(crate) fn padded_len(&self) -> usize {
        8 * self.m * self.n * self.n
    }

    /// Runs the whole filter on `work` (`[m, 2n, 2n]`, data in the `[m, n, n]` corner, zero
    /// elsewhere): the spatial forward transforms, then for every `(ky, kx)` the time line
    /// forward, `filter(ky, kx, spectrum)` on its `2m` frequencies, and back, then the spatial
    /// inverse transforms. Afterwards the `[m, n, n]` corner holds the filtered cube times
    /// [`padded_len`](Self::padded_len); the rest is garbage.
    pub(crate) fn filter(
        &self,
        work: &mut [Complex<T>],
        filter: impl Fn(usize, usize, &mut [Complex<T>], &mut [Complex<T>]) + Sync,
    ) {
        assert_eq!(work.len(), self.work_len(), "PaddedFft3: work length");
        self.space_pass(work, 0..self.n, false);
        self.time_pass(work, &filter);
        self.space_pass(work, 0..self.n, true);
    }

    /// Both spatial transforms of every time slab: forward `y` after `x` (the `x` pass on rows
    /// `x_rows` only), inverse `x` (rows `x_rows`) after `y`.
    fn space_pass(&self, work: &mut [Complex<T>], x_rows: Range<usize>, inverse: bool) {
        let n2 = 2 * self.n;
        let (fft, scratch_len) = if inverse {
            (&self.space_inverse, self.space_inverse.scratch_len())
        } else {
            (&self.space_forward, self.space_forward.scratch_len())
        };
        work.par_chunks_mut(n2 * n2).for_each_init(
            || {
                (
                    vec![Complex::new(T::zero(), T::zero()); scratch_len.max(1)],
                    vec![Complex::new(T::zero(), T::zero()); n2 * COLUMN_BLOCK],
                )
            },
            |(scratch, columns), slab| {
                let rows = &mut slab[x_rows.start * n2..x_rows.end * n2];
                if !inverse {
                    fft.process_with_scratch(rows, scratch);
                }
                // y: gather blocks of columns, transform, scatter.
                for x0 in (0..n2).step_by(COLUMN_BLOCK) {
                    let w = COLUMN_BLOCK.min(n2 - x0);
                    for b in 0..w {
                        for y in 0..n2 {
                            columns[b * n2 + y] = slab[y * n2 + x0 + b];
                        }
                    }
                    fft.process_with_scratch(&mut columns[..w * n2], scratch);
                    for b in 0..w {
                        for y in 0..n2 {
                            slab[y * n2 + x0 + b] = columns[b * n2 + y];
                        }
                    }
                }
                if inverse {
                    let rows = &mut slab[x_rows.start * n2..x_rows.end * n2];
                    fft.process_with_scratch(rows, scratch);
                }
            },
        );
    }

    /// The time lines: gathered (zero-padded to `2m`), forward, filtered, inverse, the first `m`
    /// samples scattered back.
    fn time_pass(
        &self,
        work: &mut [Complex<T>],
        filter: &(impl Fn(usize, usize, &mut [Complex<T>], &mut [Complex<T>]) + Sync),
    ) {
        let (m, n2) = (self.m, 2 * self.n);
        let slab = n2 * n2;
        let len = work.len();
        let base = DisjointWrites(work.as_mut_ptr());
        let scratch_len = self
            .time_forward
            .scratch_len()
            .max(self.time_inverse.scratch_len())
            .max(1);
        let tasks: Vec<(usize, usize)> = (0..n2)
            .flat_map(|ky| (0..n2).step_by(COLUMN_BLOCK).map(move |x0| (ky, x0)))
            .collect();
        tasks.par_iter().for_each_init(
            || {
                (
                    vec![Complex::new(T::zero(), T::zero()); scratch_len],
                    vec![Complex::new(T::zero(), T::zero()); 2 * m * COLUMN_BLOCK],
                    vec![Complex::new(T::zero(), T::zero()); 2 * m],
                )
            },
            |(scratch, lines, spare), &(ky, x0)| {
                let w = COLUMN_BLOCK.min(n2 - x0);
                let first = ky * n2 + x0;
                // SAFETY: task (ky, x0) reads and writes exactly the elements
                // t * slab + ky * n2 + x0 + b for t < m, b < w, with x0 + w <= n2. Two tasks with
                // different (ky, x0) touch disjoint sets (ky * n2 + x0 + b is different, since
                // the blocks [x0, x0 + w) of one row do not overlap), every index is below
                // (m - 1) * slab + n2 * n2 = m * slab = len, and `work` is exclusively borrowed
                // for the whole parallel loop, so no other reference observes these elements.
                let at = |t: usize, b: usize| {
                    let i = t * slab + first + b;
                    debug_assert!(i < len);
                    unsafe { base.get().add(i) }
                };
                for b in 0..w {
                    let line = &mut lines[b * 2 * m..(b + 1) * 2 * m];
                    for (t, v) in line[..m].iter_mut().enumerate() {
                        // SAFETY: see above.
                        *v = unsafe { *at(t, b) };
                    }
                    line[m..].fill(Complex::new(T::zero(), T::zero()));
                }
                self.time_forward
                    .process_with_scratch(&mut lines[..w * 2 * m], scratch);
                for b in 0..w {
                    filter(ky, x0 + b, &mut lines[b * 2 * m..(b + 1) * 2 * m], spare);
                }
                self.time_inverse
                    .process_with_scratch(&mut lines[..w * 2 * m], scratch);
                for b in 0..w {
                    let line = &lines[b * 2 * m..(b + 1) * 2 * m];
                    for (t, v) in line[..m].iter().enumerate() {
                        // SAFETY: see above.
                        unsafe { *at(t, b) = *v };
                    }
                }
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The padded filter with an identity filter returns the input times the padded length,
    /// and with a delay filter a circular shift of the padded cube, checked against a direct
    /// DFT-free reference.
    #[test]
    fn identity_and_shift_filters() {
        let (m, n) = (6, 3);
        let plan = PaddedFft3::<f64>::new(m, n);
        let mut work = vec![Complex::new(0.0, 0.0); plan.work_len()];
        let n2 = 2 * n;
        let mut cube = vec![0.0; m * n * n];
        for (i, v) in cube.iter_mut().enumerate() {
            *v = ((i * 37 % 11) as f64 - 5.0) / 3.0;
        }
        for t in 0..m {
            for y in 0..n {
                for x in 0..n {
                    work[(t * n2 + y) * n2 + x] = Complex::new(cube[(t * n + y) * n + x], 0.0);
                }
            }
        }
        let mut ident = work.clone();
        plan.filter(&mut ident, |_, _, _, _| {});
        let s = plan.padded_len() as f64;
        for t in 0..m {
            for y in 0..n {
                for x in 0..n {
                    let got = ident[(t * n2 + y) * n2 + x] / s;
                    let want = cube[(t * n + y) * n + x];
                    assert!((got.re - want).abs() < 1e-12 && got.im.abs() < 1e-12);
                }
            }
        }
        // Delay by one bin along time: multiply the spectrum by exp(-2 pi i k / 2m).
        let mut shifted = work.clone();
        plan.filter(&mut shifted, |_, _, line, _| {
            let len = line.len() as f64;
            for (k, v) in line.iter_mut().enumerate() {
                *v *= Complex::from_polar(1.0, -2.0 * std::f64::consts::PI * k as f64 / len);
            }
        });
        for t in 0..m {
            for y in 0..n {
                for x in 0..n {
                    let got = shifted[(t * n2 + y) * n2 + x] / s;
                    let want = if t == 0 {
                        0.0
                    } else {
                        cube[((t - 1) * n + y) * n + x]
                    };
                    assert!((got.re - want).abs() < 1e-12, "t {t} y {y} x {x}");
                }
            }
        }
    }
}
