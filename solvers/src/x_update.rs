//! The pluggable x-update of [`admm`](crate::admm): solve `M x = rhs` with
//! `M = w A^H A + rho sum K_i^H K_i` ([`NormalSystem`]) by CG, by FFT diagonalisation, or by a
//! dense Cholesky factorisation.

use std::sync::Arc;

use clip_operators::analysis::to_dense;
use clip_operators::random::Xoshiro256PlusPlus;
use clip_operators::transforms::Fft;
use clip_operators::{distance_f64, norm_f64, Complex, LinearOperator, RealScalar, Scalar};
use faer::linalg::solvers::Solve;
use faer::traits::ComplexField;
use faer::{Mat, MatMut, Side};
use num_traits::Zero;

use crate::cg::{cg_in, CgParams, CgWorkspace};
use crate::monitor::Monitor;
use crate::normal_system::NormalSystem;
use crate::SolverError;

/// How ADMM solves its x-update system `M x = rhs`.
pub trait XUpdate<T: Scalar>: Send + std::fmt::Debug {
    /// Called once before the iterations (factorise, compute spectra).
    ///
    /// # Errors
    /// When the strategy cannot handle this system (not circulant, not positive definite).
    fn prepare(&mut self, system: &NormalSystem<'_, T>) -> Result<(), SolverError>;

    /// Solves `M x = rhs`; `x` holds the previous x-update on entry (a warm start).
    ///
    /// # Errors
    /// A breakdown or divergence of the inner solve.
    fn solve(
        &mut self,
        system: &NormalSystem<'_, T>,
        x: &mut [T],
        rhs: &[T],
    ) -> Result<(), SolverError>;
}

/// Matrix-free CG on `M`, warm-started from the previous x-update: works for any operators;
/// inexact (a few inner iterations are usually enough, as the outer loop corrects). Its
/// [`CgWorkspace`] is sized once in [`prepare`](XUpdate::prepare), so the outer iterations
/// allocate nothing.
#[derive(Debug, Clone)]
pub struct CgXUpdate<T: Scalar> {
    params: CgParams,
    inner_iterations: usize,
    workspace: Option<CgWorkspace<T>>,
}

impl<T: Scalar> CgXUpdate<T> {
    /// Inner CG with these settings (for example `tol = 1e-4`, `max_iter = 20`).
    pub fn new(params: CgParams) -> Self {
        CgXUpdate {
            params,
            inner_iterations: 0,
            workspace: None,
        }
    }

    /// Total inner CG iterations so far.
    pub fn inner_iterations(&self) -> usize {
        self.inner_iterations
    }
}

impl<T: Scalar> Default for CgXUpdate<T> {
    /// `tol = 1e-6` relative, at most 50 inner iterations.
    fn default() -> Self {
        CgXUpdate::new(CgParams {
            tol: 1e-6,
            max_iter: 50,
        })
    }
}

impl<T: Scalar> XUpdate<T> for CgXUpdate<T> {
    fn prepare(&mut self, system: &NormalSystem<'_, T>) -> Result<(), SolverError> {
        self.workspace = Some(CgWorkspace::for_system(system, None));
        Ok(())
    }
    fn solve(
        &mut self,
        system: &NormalSystem<'_, T>,
        x: &mut [T],
        rhs: &[T],
    ) -> Result<(), SolverError> {
        let workspace = self
            .workspace
            .as_mut()
            .ok_or_else(|| SolverError::invalid("x-update", "CgXUpdate", "not prepared"))?;
        let info = cg_in(
            system,
            rhs,
            x,
            None,
            &self.params,
            &mut Monitor::silent(),
            workspace,
        )?;
        self.inner_iterations += info.summary.iterations;
        Ok(())
    }
}

/// Exact x-update for circulant systems (periodic convolutions, periodic gradients, masks that
/// are the identity): `M = F^H diag(m) F`, so `x = F^-1 (F rhs / m)`. The eigenvalues `m` are the
/// DFT of `M e_0`; [`prepare`](XUpdate::prepare) checks on a random vector that `M` really is
/// diagonalised (relative error below `1e-6`) and that every eigenvalue is positive.
#[derive(Debug)]
pub struct FftXUpdate<R: RealScalar> {
    fft: Option<Arc<Fft<R>>>,
    inverse_eigenvalues: Vec<R>,
    buffer: Vec<Complex<R>>,
    scratch: Vec<Complex<R>>,
}

impl<R: RealScalar> Default for FftXUpdate<R> {
    fn default() -> Self {
        FftXUpdate::new()
    }
}

impl<R: RealScalar> FftXUpdate<R> {
    /// An FFT x-update; the transform is planned in `prepare` from the system's shape.
    pub fn new() -> Self {
        FftXUpdate {
            fft: None,
            inverse_eigenvalues: Vec::new(),
            buffer: Vec::new(),
            scratch: Vec::new(),
        }
    }

    fn diagonal_solve<T: Scalar<Real = R>>(&mut self, out: &mut [T], rhs: &[T], multiply: bool) {
        let fft = self.fft.as_ref().expect("prepared");
        for (b, &r) in self.buffer.iter_mut().zip(rhs) {
            *b = r.to_complex();
        }
        fft.transform_in_place(&mut self.buffer, &mut self.scratch, false);
        let n = R::from_f64_lossy(1.0 / rhs.len() as f64);
        for (b, &d) in self.buffer.iter_mut().zip(&self.inverse_eigenvalues) {
            let s = if multiply { R::one() / d } else { d };
            *b = *b * (s * n);
        }
        fft.transform_in_place(&mut self.buffer, &mut self.scratch, true);
        for (o, &b) in out.iter_mut().zip(&self.buffer) {
            *o = T::from_complex(b);
        }
    }
}

impl<T: Scalar> XUpdate<T> for FftXUpdate<T::Real> {
    fn prepare(&mut self, system: &NormalSystem<'_, T>) -> Result<(), SolverError> {
        let shape = system.domain().clone();
        let axes: Vec<usize> = (0..shape.ndim()).collect();
        let fft = Fft::new(
            shape.clone(),
            &axes,
            clip_operators::transforms::FftNorm::Unnormalised,
        )?;
        let n = shape.len();
        self.buffer = vec![Complex::new(T::Real::zero(), T::Real::zero()); n];
        self.scratch =
            vec![Complex::new(T::Real::zero(), T::Real::zero()); fft.complex_scratch_len()];
        let mut delta = vec![T::zero(); n];
        delta[0] = T::one();
        let mut col = vec![T::zero(); n];
        let mut scratch = vec![T::zero(); system.scratch_len()];
        system.apply(&mut col, &delta, &mut scratch);
        for (b, &c) in self.buffer.iter_mut().zip(&col) {
            *b = c.to_complex();
        }
        fft.transform_in_place(&mut self.buffer, &mut self.scratch, false);
        let max = self
            .buffer
            .iter()
            .map(|z| z.re.to_f64_lossy())
            .fold(0.0f64, f64::max);
        let mut inv = Vec::with_capacity(n);
        for z in &self.buffer {
            let re = z.re.to_f64_lossy();
            if re.is_nan() || re <= 1e-12 * max {
                return Err(SolverError::invalid(
                    "x-update",
                    "FftXUpdate",
                    format!("eigenvalue {re:e} of the system is not positive (max {max:e}): M is singular"),
                ));
            }
            inv.push(T::Real::from_f64_lossy(1.0 / re));
        }
        self.inverse_eigenvalues = inv;
        self.fft = Some(Arc::new(fft));
        // Check that M is diagonalised: M v == F^-1 (m . F v) on a random v.
        let v: Vec<T> = Xoshiro256PlusPlus::seed_from_u64(0xff7).uniform_vector(n);
        let mut mv = vec![T::zero(); n];
        system.apply(&mut mv, &v, &mut scratch);
        let mut pred = vec![T::zero(); n];
        self.diagonal_solve(&mut pred, &v, true);
        let err = distance_f64(&pred, &mv) / norm_f64(&mv).max(f64::MIN_POSITIVE);
        let tol = if std::mem::size_of::<T::Real>() == 4 {
            1e-4
        } else {
            1e-6
        };
        if err > tol {
            self.fft = None;
            return Err(SolverError::invalid(
                "x-update",
                "FftXUpdate",
                format!("the system is not circulant (relative error {err:.1e}): use CgXUpdate"),
            ));
        }
        Ok(())
    }

    fn solve(
        &mut self,
        _system: &NormalSystem<'_, T>,
        x: &mut [T],
        rhs: &[T],
    ) -> Result<(), SolverError> {
        if self.fft.is_none() {
            return Err(SolverError::invalid(
                "x-update",
                "FftXUpdate",
                "not prepared",
            ));
        }
        self.diagonal_solve(x, rhs, false);
        Ok(())
    }
}

/// Exact x-update by a dense Cholesky factorisation (faer) of the materialised `M`: costs one
/// application of `M` per unknown to build and `O(n^3)` to factorise, then `O(n^2)` per solve.
/// For small problems and for reference solutions.
#[derive(Debug)]
pub struct DenseXUpdate<T: Scalar + ComplexField> {
    factor: Option<faer::linalg::solvers::Llt<T>>,
}

impl<T: Scalar + ComplexField> Default for DenseXUpdate<T> {
    fn default() -> Self {
        DenseXUpdate { factor: None }
    }
}

impl<T: Scalar + ComplexField> DenseXUpdate<T> {
    /// A dense x-update (factorised in `prepare`).
    pub fn new() -> Self {
        Self::default()
    }
}

impl<T: Scalar + ComplexField> XUpdate<T> for DenseXUpdate<T> {
    fn prepare(&mut self, system: &NormalSystem<'_, T>) -> Result<(), SolverError> {
        let m: Mat<T> = to_dense(system);
        let llt = m.llt(Side::Lower).map_err(|e| {
            SolverError::invalid(
                "x-update",
                "DenseXUpdate",
                format!("the system is not positive definite ({e:?})"),
            )
        })?;
        self.factor = Some(llt);
        Ok(())
    }

    fn solve(
        &mut self,
        _system: &NormalSystem<'_, T>,
        x: &mut [T],
        rhs: &[T],
    ) -> Result<(), SolverError> {
        let llt = self
            .factor
            .as_ref()
            .ok_or_else(|| SolverError::invalid("x-update", "DenseXUpdate", "not prepared"))?;
        x.copy_from_slice(rhs);
        let n = x.len();
        llt.solve_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
        Ok(())
    }
}
