//! [`Reconstructor`]: regularised inversion of one forward model `f = F h + noise` by the solver
//! and prior a user picks, plus the fast adjoint approximation to compare against.

use std::sync::Arc;

use operators::algebra::{Scaled, VStack};
use operators::analysis::{opnorm, OpNormParams};
use operators::transforms::{Boundary, Gradient, Wavelet, WaveletTransform};
use operators::{LinearOperator, RealScalar, Shape, SharedOperator};
use priors::{
    soft_threshold, GroupL21, L1Norm, PriorError, Prox, TotalVariation, TvNorm, TvParams, TvSolver,
};
use solvers::{
    admm, fista, pdhg, AdmmParams, AdmmTerm, CgParams, CgXUpdate, FistaParams, L2Data,
    LeastSquares, Monitor, PdhgParams, Restart, SeparableSum, SolveSummary,
};

use crate::ImagingError;

/// The iterative method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SolverKind {
    /// FISTA with the prior's prox (TV: 20 inner FGP iterations; wavelets: exact shrinkage).
    Fista,
    /// PDHG on `[F / s; K] h` with the data block scaled to the prior operator's norm.
    Pdhg,
    /// ADMM splitting the prior's operator, CG x-update (10 warm-started inner iterations).
    Admm,
}

/// The regulariser `lambda R(h)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PriorKind {
    /// Isotropic total variation `lambda sum_p |grad h|_p` (Neumann boundary).
    Tv,
    /// `lambda ||W h||_1` with an orthogonal db4 wavelet, up to 3 levels, every coefficient
    /// included (PyLops' convention). Leaving the approximation band unpenalised lets
    /// smooth components in the null space of a strongly compressive `F` drift without bound.
    Wavelet,
}

/// Settings of [`Reconstructor::solve`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReconstructionParams {
    /// The method.
    pub solver: SolverKind,
    /// The prior.
    pub prior: PriorKind,
    /// Its weight `lambda` (data units of `1/2 ||F h - f||^2`).
    pub weight: f64,
    /// Iteration cap.
    pub max_iter: usize,
    /// Relative-change tolerance (0: run all iterations).
    pub tol: f64,
}

impl Default for ReconstructionParams {
    /// PDHG with TV, `lambda = 0.2`, at most 300 iterations, tolerance `2e-4`.
    fn default() -> Self {
        ReconstructionParams {
            solver: SolverKind::Pdhg,
            prior: PriorKind::Tv,
            weight: 0.2,
            max_iter: 300,
            tol: 2e-4,
        }
    }
}

/// A solution and what it took; `dual` is PDHG's dual variable (for warm starts).
#[derive(Debug, Clone)]
pub struct Reconstruction<T> {
    /// The reconstructed image, row-major.
    pub image: Vec<T>,
    /// PDHG's final dual variable (`None` for the other solvers).
    pub dual: Option<Vec<T>>,
    /// Iterations, stop reason, history.
    pub summary: SolveSummary,
}

/// A start for [`Reconstructor::solve`]: an image and, for PDHG, a dual variable.
#[derive(Debug, Clone)]
pub struct WarmStart<T> {
    /// The starting image.
    pub image: Vec<T>,
    /// PDHG's starting dual (ignored by the other solvers; dropped when its length does not fit).
    pub dual: Option<Vec<T>>,
}

impl<T> From<Reconstruction<T>> for WarmStart<T> {
    fn from(r: Reconstruction<T>) -> Self {
        WarmStart {
            image: r.image,
            dual: r.dual,
        }
    }
}

/// Solves `min_h 1/2 ||F h - f||^2 + lambda R(h)` for a forward model `F` over a `[rows, cols]`
/// image or a `[layers, rows, cols]` stack of layers (real `f32` or `f64`), or returns the adjoint
/// approximation. On a stack, TV acts within each layer (the gradient over the last two axes);
/// only PDHG and ADMM take stacks, and the wavelet prior takes single images.
#[derive(Debug, Clone)]
pub struct Reconstructor<T: RealScalar> {
    op: SharedOperator<T>,
    shape: Shape,
    image: [usize; 2],
    norm: f64,
}

/// Levels of the wavelet prior: up to 3, as many as the image sizes allow.
fn wavelet_levels(image: [usize; 2]) -> usize {
    (0..=3)
        .rev()
        .find(|&l| image.iter().all(|&d| d % (1 << l) == 0 && d >> l >= 4))
        .unwrap_or(0)
}

impl<T: RealScalar> Reconstructor<T> {
    /// The forward model `op` over `shape` (`[rows, cols]` or `[layers, rows, cols]`); `norm` is
    /// `||F||` when known (it is estimated by power iteration otherwise, which costs up to 200
    /// applications).
    ///
    /// # Errors
    /// A shape of another rank, a domain of another size, or a zero operator.
    pub fn new(
        op: SharedOperator<T>,
        shape: impl Into<Shape>,
        norm: Option<f64>,
    ) -> Result<Self, ImagingError> {
        let shape = shape.into();
        let d = shape.dims();
        if !(d.len() == 2 || d.len() == 3) || shape.is_empty() {
            return Err(ImagingError::invalid(
                "shape",
                &shape,
                "must be [rows, cols] or [layers, rows, cols]",
            ));
        }
        let image = [d[d.len() - 2], d[d.len() - 1]];
        if op.domain().len() != shape.len() {
            return Err(ImagingError::invalid(
                "forward model",
                op.domain(),
                format!("its domain must hold the {shape} unknowns"),
            ));
        }
        let norm = match norm {
            Some(n) => n,
            None => {
                opnorm(
                    op.as_ref(),
                    &OpNormParams {
                        tol: 1e-4,
                        ..Default::default()
                    },
                )
                .norm
                    * 1.01
            }
        };
        if !(norm.is_finite() && norm > 0.0) {
            return Err(ImagingError::invalid(
                "operator norm",
                norm,
                "the forward model is zero or not finite",
            ));
        }
        Ok(Reconstructor {
            op,
            shape,
            image,
            norm,
        })
    }

    /// `||F||` (estimated or given).
    pub fn operator_norm(&self) -> f64 {
        self.norm
    }

    /// The adjoint approximation `c F^H f` with the scale `c = <F F^H f, f> / ||F F^H f||^2` that
    /// best fits the data (one `F^H` and one `F`: the cheapest reconstruction there is).
    pub fn adjoint_estimate(&self, f: &[T]) -> Vec<T> {
        let back = self.op.apply_adjoint_alloc(f);
        let fwd = self.op.apply_alloc(&back);
        let num: f64 = fwd
            .iter()
            .zip(f)
            .map(|(a, b)| a.to_f64_lossy() * b.to_f64_lossy())
            .sum();
        let den: f64 = fwd.iter().map(|a| a.to_f64_lossy().powi(2)).sum();
        let c = if den > 0.0 { num / den } else { 0.0 };
        back.iter()
            .map(|&v| T::from_f64_lossy(v.to_f64_lossy() * c))
            .collect()
    }

    /// The prior as `g(K h)` for PDHG and ADMM: the analysis operator `K` (the gradient within
    /// each layer, or the wavelet transform), its norm, and `g` (group L2,1 or L1).
    fn analysis_prior(
        &self,
        params: &ReconstructionParams,
    ) -> Result<AnalysisPrior<T>, ImagingError> {
        let (op, norm, g): (SharedOperator<T>, f64, Box<dyn Prox<T>>) = match params.prior {
            PriorKind::Tv => {
                let nd = self.shape.ndim();
                let grad =
                    Gradient::with_axes(self.shape.clone(), &[nd - 2, nd - 1], Boundary::Neumann)?;
                (
                    Arc::new(grad),
                    8f64.sqrt(),
                    Box::new(GroupL21::new(params.weight, 2)?),
                )
            }
            PriorKind::Wavelet => {
                let levels = wavelet_levels(self.image);
                (
                    Arc::new(WaveletTransform::new(self.image, Wavelet::Db4, levels)?),
                    1.0,
                    Box::new(L1Norm::new(params.weight)?),
                )
            }
        };
        Ok(AnalysisPrior { op, norm, g })
    }

    /// Regularised reconstruction from the measurements `f`, from `warm` (zeros when `None`).
    ///
    /// # Errors
    /// Bad parameters, mismatched lengths, non-finite data, or a solver failure.
    pub fn solve(
        &self,
        f: &[T],
        params: &ReconstructionParams,
        warm: Option<WarmStart<T>>,
        monitor: &mut Monitor<'_, T>,
    ) -> Result<Reconstruction<T>, ImagingError> {
        let n = self.shape.len();
        let layered = self.shape.ndim() == 3;
        if layered && (params.solver == SolverKind::Fista || params.prior == PriorKind::Wavelet) {
            return Err(ImagingError::invalid(
                "method",
                format!("{:?} + {:?}", params.solver, params.prior),
                "a layer stack takes TV with PDHG or ADMM",
            ));
        }
        if f.len() != self.op.range().len() {
            return Err(ImagingError::invalid(
                "measurements",
                f.len(),
                format!("the forward model gives {}", self.op.range().len()),
            ));
        }
        if !(params.weight.is_finite() && params.weight > 0.0) {
            return Err(ImagingError::invalid(
                "weight",
                params.weight,
                "must be positive and finite",
            ));
        }
        let (mut x, dual) = match warm {
            Some(w) if w.image.len() == n => (w.image, w.dual),
            Some(w) => {
                return Err(ImagingError::invalid(
                    "warm start",
                    w.image.len(),
                    format!("must have {n} pixels"),
                ))
            }
            None => (vec![T::zero(); n], None),
        };
        match params.solver {
            SolverKind::Fista => {
                let ls = LeastSquares::new(self.op.as_ref(), f)?
                    .with_operator_norm_sq(self.norm * self.norm)?;
                let h: Box<dyn Prox<T>> = match params.prior {
                    PriorKind::Tv => Box::new(
                        TotalVariation::new(self.image, params.weight, TvNorm::Isotropic)?
                            .with_params(TvParams {
                                solver: TvSolver::Fgp { gap_tol: 1e-4 },
                                max_iter: 20,
                            }),
                    ),
                    PriorKind::Wavelet => Box::new(OrthogonalL1 {
                        transform: WaveletTransform::new(
                            self.image,
                            Wavelet::Db4,
                            wavelet_levels(self.image),
                        )?,
                        weight: params.weight,
                    }),
                };
                let p = FistaParams {
                    step: None,
                    backtracking: false,
                    restart: Restart::Gradient,
                    tol: params.tol,
                    max_iter: params.max_iter,
                };
                let info = fista(&ls, h.as_ref(), &mut x, &p, monitor)?;
                Ok(Reconstruction {
                    image: x,
                    dual: None,
                    summary: info.summary,
                })
            }
            SolverKind::Pdhg => {
                let AnalysisPrior {
                    op: k_op,
                    norm: k_norm,
                    g: k_prior,
                } = self.analysis_prior(params)?;
                let sc = self.norm / k_norm;
                let data_op: SharedOperator<T> =
                    Arc::new(Scaled::new(T::from_f64_lossy(1.0 / sc), self.op.clone()));
                let k = VStack::new(vec![data_op, k_op.clone()])?;
                let y_sc: Vec<T> = f
                    .iter()
                    .map(|&v| T::from_f64_lossy(v.to_f64_lossy() / sc))
                    .collect();
                let l2 = L2Data::new(y_sc, sc * sc)?;
                let g = SeparableSum::new(vec![
                    (f.len(), &l2 as &dyn Prox<T>),
                    (k_op.range().len(), k_prior.as_ref()),
                ])?;
                let k_norm_total = 2f64.sqrt() * k_norm;
                let p = PdhgParams {
                    tau: Some(0.99 * 0.5 / k_norm_total),
                    sigma: Some(0.99 * 2.0 / k_norm_total),
                    theta: 1.0,
                    tol: params.tol,
                    max_iter: params.max_iter,
                    ..Default::default()
                };
                let mut y = match dual {
                    Some(d) if d.len() == k.range().len() => d,
                    _ => vec![T::zero(); k.range().len()],
                };
                let info = pdhg(None, &g, &k, &mut x, Some(&mut y), &p, monitor)?;
                Ok(Reconstruction {
                    image: x,
                    dual: Some(y),
                    summary: info.summary,
                })
            }
            SolverKind::Admm => {
                let AnalysisPrior {
                    op: k_op,
                    norm: k_norm,
                    g: k_prior,
                } = self.analysis_prior(params)?;
                let terms = [AdmmTerm {
                    g: k_prior.as_ref(),
                    k: k_op.as_ref(),
                }];
                let rho = 0.1 * self.norm * self.norm / (k_norm * k_norm);
                let mut xu = CgXUpdate::new(CgParams {
                    tol: 1e-6,
                    max_iter: 10,
                });
                let p = AdmmParams {
                    rho,
                    tol: params.tol,
                    max_iter: params.max_iter,
                };
                let info = admm(
                    Some((self.op.as_ref(), f, 1.0)),
                    &terms,
                    &mut xu,
                    &mut x,
                    &p,
                    monitor,
                )?;
                Ok(Reconstruction {
                    image: x,
                    dual: None,
                    summary: info.summary,
                })
            }
        }
    }
}

/// A prior written `g(K h)`: the analysis operator, its norm and the function.
struct AnalysisPrior<T: RealScalar> {
    op: SharedOperator<T>,
    norm: f64,
    g: Box<dyn Prox<T>>,
}

/// `f(h) = lambda ||W h||_1` for an orthogonal `W`: `prox_{tau f}(h) = W^T soft(W h, tau lambda)`.
#[derive(Debug)]
struct OrthogonalL1<T: RealScalar> {
    transform: WaveletTransform<T>,
    weight: f64,
}

impl<T: RealScalar> Prox<T> for OrthogonalL1<T> {
    fn value(&self, x: &[T]) -> f64 {
        let c = self.transform.apply_alloc(x);
        self.weight * c.iter().map(|v| v.to_f64_lossy().abs()).sum::<f64>()
    }
    fn prox(&self, out: &mut [T], x: &[T], tau: T) -> Result<(), PriorError> {
        let t = tau.to_f64_lossy();
        if !(t.is_finite() && t > 0.0) {
            return Err(PriorError::invalid("tau", t, "must be positive and finite"));
        }
        let mut c = self.transform.apply_alloc(x);
        let thr = T::from_f64_lossy(t * self.weight);
        for v in c.iter_mut() {
            *v = soft_threshold(*v, thr);
        }
        let mut scratch = vec![T::zero(); self.transform.scratch_len()];
        self.transform.apply_adjoint(out, &c, &mut scratch);
        Ok(())
    }
}
