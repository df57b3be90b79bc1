//! [`FourierShear`]: band-limited (circular) sub-pixel shift by a phase ramp.

use num_complex::Complex;
use rayon::prelude::*;

use crate::transforms::{Fft, FftNorm};
use crate::{LinearOperator, OperatorError, RealScalar, Scalar, Shape};

/// Circular sub-pixel translation of an `ny x nx` image by `(dy, dx)` pixels through the Fourier
/// shift theorem: `B = F^-1 diag(r) F` with the unitary 2-D DFT `F` and the phase ramp
///
/// ```text
/// r[ky, kx] = p_ny(ky, dy) p_nx(kx, dx),  p_n(k, d) = exp(-2 pi i k' d / n),  k' = k - n [k > n/2]
/// ```
///
/// where, for real `T`, the Nyquist bin of an even length uses `cos(pi d)` so that real images stay
/// real (integer shifts remain exact circular shifts). For complex `T` the Nyquist bin keeps the full
/// phase `exp(-i pi d)`, so `B` is unitary, `B(a) B(b) = B(a + b)` and `B^H = F^-1 diag(conj r) F` is
/// the shift by `-(dy, dx)`. For real `T` the operator is `Re(F^-1 diag(r) F h)` and its exact transpose is
/// `Re(F^-1 diag(conj r) F y)` (for real `h`, `y`: `<Re(M h), y> = Re <h, M^H y>`).
///
/// Unlike [`super::BilinearShear`] it neither blurs nor loses energy (`||B|| = 1`), at the price of
/// periodic wrap-around: pad the image when content must not re-enter from the other side.
pub struct FourierShear<T: Scalar> {
    shape: Shape,
    shift: [f64; 2],
    ramp_y: Vec<Complex<T::Real>>,
    ramp_x: Vec<Complex<T::Real>>,
    fft: Fft<T::Real>,
}

impl<T: Scalar> std::fmt::Debug for FourierShear<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FourierShear")
            .field("shape", &self.shape)
            .field("shift", &self.shift)
            .finish()
    }
}

/// The 1-D phase ramp `p_n(k, d)` for `k = 0..n`; `real_nyquist` gives the Nyquist bin `cos(pi d)`.
fn ramp<R: RealScalar>(n: usize, d: f64, real_nyquist: bool) -> Vec<Complex<R>> {
    (0..n)
        .map(|k| {
            let z = if 2 * k == n && real_nyquist {
                Complex::new((std::f64::consts::PI * d).cos(), 0.0)
            } else {
                let kk = if 2 * k > n {
                    k as f64 - n as f64
                } else {
                    k as f64
                };
                // Reduce the phase k' d / n modulo 1 first so huge shifts keep full precision.
                let turns = (kk * d / n as f64).rem_euclid(1.0);
                Complex::from_polar(1.0, -2.0 * std::f64::consts::PI * turns)
            };
            Complex::new(R::from_f64_lossy(z.re), R::from_f64_lossy(z.im))
        })
        .collect()
}

impl<T: Scalar> FourierShear<T> {
    /// Circular shift of `image = [ny, nx]` by `shift = [dy, dx]` pixels (any finite values).
    pub fn new(image: [usize; 2], shift: [f64; 2]) -> Result<Self, OperatorError> {
        if image[0] == 0 || image[1] == 0 {
            return Err(OperatorError::invalid(
                "image shape",
                format!("{image:?}"),
                "needs at least one pixel",
            ));
        }
        if let Some(s) = shift.iter().find(|s| !s.is_finite()) {
            return Err(OperatorError::invalid("shift", s, "must be finite"));
        }
        Ok(FourierShear {
            shape: Shape::new(image),
            shift,
            ramp_y: ramp(image[0], shift[0], !T::IS_COMPLEX),
            ramp_x: ramp(image[1], shift[1], !T::IS_COMPLEX),
            fft: Fft::all_axes(image, FftNorm::Unitary)?,
        })
    }

    /// The shift `[dy, dx]` in pixels.
    pub fn shift(&self) -> [f64; 2] {
        self.shift
    }

    fn run(&self, out: &mut [T], input: &[T], scratch: &mut [T], adjoint: bool) {
        let n = self.shape.len();
        let nx = self.shape.dims()[1];
        let cs = T::as_complex_mut(scratch);
        let (grid, fft_scratch) = cs.split_at_mut(n);
        grid.par_iter_mut()
            .zip(input.par_iter())
            .with_min_len(1 << 14)
            .for_each(|(g, &v)| *g = v.to_complex());
        self.fft.transform_in_place(grid, fft_scratch, false);
        let scale = T::Real::from_f64_lossy(1.0 / n as f64);
        grid.par_chunks_mut(nx)
            .zip(self.ramp_y.par_iter())
            .for_each(|(row, &ry)| {
                for (g, &rx) in row.iter_mut().zip(&self.ramp_x) {
                    let r = ry * rx;
                    let r = if adjoint { r.conj() } else { r };
                    *g = *g * r * scale;
                }
            });
        self.fft.transform_in_place(grid, fft_scratch, true);
        out.par_iter_mut()
            .zip(grid.par_iter())
            .with_min_len(1 << 14)
            .for_each(|(o, &g)| *o = T::from_complex(g));
    }
}

impl<T: Scalar> LinearOperator<T> for FourierShear<T> {
    fn domain(&self) -> &Shape {
        &self.shape
    }
    fn range(&self) -> &Shape {
        &self.shape
    }
    fn scratch_len(&self) -> usize {
        T::PER_COMPLEX * (self.shape.len() + self.fft.complex_scratch_len())
    }
    fn apply_unchecked(&self, out: &mut [T], x: &[T], scratch: &mut [T]) {
        self.run(out, x, scratch, false);
    }
    fn apply_adjoint_unchecked(&self, out: &mut [T], y: &[T], scratch: &mut [T]) {
        self.run(out, y, scratch, true);
    }
    fn name(&self) -> String {
        format!("FourierShear({:.3}, {:.3})", self.shift[0], self.shift[1])
    }
}
