//! [`Reconstructor`]: regularised inversion of one forward model `f = F h + noise` by the solver
//! and prior a user picks, plus the fast adjoint approximation to compare against.

use std::sync::Arc;

use clip_operators::algebra::{Identity, Scaled};
use clip_operators::analysis::{step_norm, OpNormParams};
use clip_operators::transforms::{Boundary, Gradient, Wavelet, WaveletTransform};
use clip_operators::{LinearOperator, ParameterError, RealScalar, Shape, SharedOperator};
use clip_priors::{
    ApproximationBand, BoxConstraint, GroupL21, L1Norm, L2Data, LeastSquares, NonNegativeL1, Prox,
    TotalVariation, TvNorm, TvParams, WaveletL1,
};
use clip_solvers::{
    admm, fista, pdhg, AdmmParams, CgParams, CgXUpdate, FistaParams, Monitor, PdhgParams, Restart,
    SolveSummary, SplitTerms,
};

use crate::ImagingError;

/// The iterative method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SolverKind {
    /// FISTA with the prior's prox (TV: [`FISTA_TV_INNER_ITERATIONS`] FGP iterations to a
    /// relative duality gap of [`FISTA_TV_GAP_TOL`]; wavelets: exact shrinkage).
    Fista,
    /// PDHG on `[F / s; K] h` with the data block scaled to the prior operator's norm.
    Pdhg,
    /// ADMM splitting the prior's operator, CG x-update ([`ADMM_INNER_CG_ITERATIONS`]
    /// warm-started inner iterations).
    Admm,
}

clip_operators::named_variants!(SolverKind, "solver", {
    Fista => "fista", "FISTA (with the L1 prior on stacks and cubes)",
    Pdhg => "pdhg", "primal-dual hybrid gradient",
    Admm => "admm", "ADMM with a CG x-update",
});

/// The regulariser `lambda R(h)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PriorKind {
    /// Isotropic total variation `lambda sum_p |grad h|_p` (Neumann boundary).
    Tv,
    /// `lambda ||W h||_1` with an orthogonal db4 wavelet, up to 3 levels, every coefficient
    /// included (PyLops' convention). Leaving the approximation band unpenalised lets
    /// smooth components in the null space of a strongly compressive `F` drift without bound.
    Wavelet,
    /// Isotropic TV with `h >= 0` (a third PDHG/ADMM term, the indicator of the non-negative
    /// orthant): the prior of a time bin's image, dark but for the surfaces at its range. PDHG
    /// and ADMM only (FISTA's TV prox has no constraint).
    TvNonNegative,
    /// `lambda ||h||_1` with `h >= 0` (LIFT's prior: sparse, non-negative images).
    NonNegativeL1,
}

clip_operators::named_variants!(PriorKind, "prior", {
    Tv => "tv", "total variation",
    Wavelet => "wavelet", "L1 of db4 wavelet coefficients (images only)",
    TvNonNegative => "tv-nonneg", "total variation with non-negativity",
    NonNegativeL1 => "l1-nonneg", "L1 with non-negativity",
});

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

/// The wavelet of [`PriorKind::Wavelet`].
pub const WAVELET: Wavelet = Wavelet::Db4;

/// Most levels of the wavelet prior.
pub const MAX_WAVELET_LEVELS: usize = 3;

/// Smallest side of the coarsest wavelet band.
const MIN_COARSE_SIDE: usize = 4;

/// Inner FGP iterations of the TV prox inside FISTA.
pub const FISTA_TV_INNER_ITERATIONS: usize = 20;

/// Relative duality gap at which the TV prox inside FISTA stops early.
pub const FISTA_TV_GAP_TOL: f64 = 1e-4;

/// PDHG's step ratio `sqrt(tau / sigma)` on the stacked `[F / s; K]` (PDHG derives
/// `tau = 0.99 r / ||K||`, `sigma = 0.99 / (r ||K||)` from it).
const PDHG_STEP_RATIO: f64 = 0.5;

/// ADMM's penalty as a fraction of `||F||^2 / ||K||^2` (balances the data and prior blocks of the
/// x-update system).
const ADMM_PENALTY_SCALE: f64 = 0.1;

/// Inner CG iterations of ADMM's x-update (warm-started; the outer loop corrects).
pub const ADMM_INNER_CG_ITERATIONS: usize = 10;

/// Relative residual at which ADMM's inner CG stops early.
const ADMM_INNER_CG_TOL: f64 = 1e-6;

/// Tolerance of the power iteration that estimates `||F||` (inflated by
/// [`NORM_ESTIMATE_INFLATION`](clip_operators::analysis::NORM_ESTIMATE_INFLATION) before it sets
/// steps).
const OPNORM_TOL: f64 = 1e-4;

/// Levels of the wavelet prior: up to [`MAX_WAVELET_LEVELS`], as many as the image sizes allow.
fn wavelet_levels(image: [usize; 2]) -> usize {
    (0..=MAX_WAVELET_LEVELS)
        .rev()
        .find(|&l| {
            image
                .iter()
                .all(|&d| d % (1 << l) == 0 && d >> l >= MIN_COARSE_SIDE)
        })
        .unwrap_or(0)
}

/// Whether `solver` can minimise with `prior` on one image (`layered = false`) or on a stack or
/// cube (`layered = true`, the ToF and layered models), in the command line's names: a stack or
/// cube takes `pdhg` or `admm` with `tv`, `tv-nonneg` or `l1-nonneg`, or `fista` with
/// `l1-nonneg` (FISTA would need TV's prox on the whole stack, which is not provided); `fista`
/// never takes `tv-nonneg` (its TV prox has no constraint). Front ends check a job with it
/// before reading any file.
///
/// # Errors
/// The pair (`"fista + tv"`) and the rule it breaks.
pub fn check_method(
    solver: SolverKind,
    prior: PriorKind,
    layered: bool,
) -> Result<(), ParameterError> {
    let elementwise = prior == PriorKind::NonNegativeL1;
    let pair = format!("{solver} + {prior}");
    if layered && (prior == PriorKind::Wavelet || (solver == SolverKind::Fista && !elementwise)) {
        return Err(ParameterError::new(
            "solver and prior",
            pair,
            format!(
                "a stack or cube takes {} or {} with {}, {} or {}, or {} with {}",
                SolverKind::Pdhg,
                SolverKind::Admm,
                PriorKind::Tv,
                PriorKind::TvNonNegative,
                PriorKind::NonNegativeL1,
                SolverKind::Fista,
                PriorKind::NonNegativeL1
            ),
        ));
    }
    if solver == SolverKind::Fista && prior == PriorKind::TvNonNegative {
        return Err(ParameterError::new(
            "solver and prior",
            pair,
            format!(
                "{} takes {} or {} (FISTA's TV prox has no constraint)",
                PriorKind::TvNonNegative,
                SolverKind::Pdhg,
                SolverKind::Admm
            ),
        ));
    }
    Ok(())
}

/// Solves `min_h 1/2 ||F h - f||^2 + lambda R(h)` for a forward model `F` over a `[rows, cols]`
/// image, a `[layers, rows, cols]` stack of layers, or a `[rows, cols, bins]` transient cube
/// (time innermost, [`Reconstructor::for_cube`]) (real `f32` or `f64`), or returns the adjoint
/// approximation. On a stack or a cube, TV acts within each image (the gradient over its two
/// image axes); stacks and cubes take PDHG and ADMM with any prior but the wavelet, and FISTA
/// with the elementwise [`PriorKind::NonNegativeL1`].
#[derive(Debug, Clone)]
pub struct Reconstructor<T: RealScalar> {
    op: SharedOperator<T>,
    shape: Shape,
    image: [usize; 2],
    /// The axes of `shape` that are the image's rows and columns.
    image_axes: [usize; 2],
    norm: f64,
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
        let image_axes = [d.len() - 2, d.len() - 1];
        Self::with_image_axes(op, shape, image_axes, norm)
    }

    /// The forward model `op` over a `[rows, cols, bins]` cube, time innermost (the layout of
    /// [`PerTimeBin`](clip_operators::embodiments::PerTimeBin)); TV acts within each bin's image.
    ///
    /// # Errors
    /// As [`new`](Self::new), for a shape that is not of rank 3.
    pub fn for_cube(
        op: SharedOperator<T>,
        shape: [usize; 3],
        norm: Option<f64>,
    ) -> Result<Self, ImagingError> {
        Self::with_image_axes(op, Shape::new(shape), [0, 1], norm)
    }

    fn with_image_axes(
        op: SharedOperator<T>,
        shape: Shape,
        image_axes: [usize; 2],
        norm: Option<f64>,
    ) -> Result<Self, ImagingError> {
        if shape.is_empty() {
            return Err(ImagingError::invalid("shape", &shape, "must not be empty"));
        }
        let d = shape.dims();
        let image = [d[image_axes[0]], d[image_axes[1]]];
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
                let params = OpNormParams {
                    tol: OPNORM_TOL,
                    ..Default::default()
                };
                step_norm(op.as_ref(), &params)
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
            image_axes,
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
        check_method(params.solver, params.prior, layered)?;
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
        let (summary, dual) = match params.solver {
            SolverKind::Fista => (self.solve_fista(f, params, &mut x, monitor)?, None),
            SolverKind::Pdhg => {
                let (summary, y) = self.solve_pdhg(f, params, &mut x, dual, monitor)?;
                (summary, Some(y))
            }
            SolverKind::Admm => (self.solve_admm(f, params, &mut x, monitor)?, None),
        };
        Ok(Reconstruction {
            image: x,
            dual,
            summary,
        })
    }

    /// The prior as the prox of FISTA: the TV prox by FGP, or the wavelet L1 (every coefficient).
    fn fista_prior(&self, params: &ReconstructionParams) -> Result<Box<dyn Prox<T>>, ImagingError> {
        Ok(match params.prior {
            PriorKind::Tv => Box::new(
                TotalVariation::new(self.image, params.weight, TvNorm::Isotropic)?.with_params(
                    TvParams::duality_gap(FISTA_TV_GAP_TOL, FISTA_TV_INNER_ITERATIONS),
                ),
            ),
            PriorKind::Wavelet => Box::new(WaveletL1::new(
                self.image,
                WAVELET,
                wavelet_levels(self.image),
                params.weight,
                ApproximationBand::Penalised,
            )?),
            PriorKind::NonNegativeL1 => Box::new(NonNegativeL1::new(params.weight)?),
            PriorKind::TvNonNegative => {
                return Err(ImagingError::invalid(
                    "prior",
                    "TvNonNegative",
                    "has no FISTA prox",
                ))
            }
        })
    }

    /// FISTA on `1/2 ||F h - f||^2 + lambda R(h)` with step `1 / ||F||^2`.
    fn solve_fista(
        &self,
        f: &[T],
        params: &ReconstructionParams,
        x: &mut [T],
        monitor: &mut Monitor<'_, T>,
    ) -> Result<SolveSummary, ImagingError> {
        let data =
            LeastSquares::new(self.op.as_ref(), f)?.with_operator_norm_sq(self.norm * self.norm)?;
        let prior = self.fista_prior(params)?;
        let p = FistaParams {
            step: None,
            backtracking: false,
            restart: Restart::Gradient,
            tol: params.tol,
            max_iter: params.max_iter,
        };
        Ok(fista(&data, prior.as_ref(), x, &p, monitor)?.summary)
    }

    /// The prior as `sum_i g_i(K_i h)` for PDHG and ADMM: each analysis operator `K_i` (the
    /// gradient within each layer, the wavelet transform, the identity), its norm, and `g_i`
    /// (group L2,1, L1, the non-negative indicator or L1).
    fn analysis_prior(
        &self,
        params: &ReconstructionParams,
    ) -> Result<Vec<AnalysisTerm<T>>, ImagingError> {
        let gradient = || -> Result<AnalysisTerm<T>, ImagingError> {
            let grad =
                Gradient::with_axes(self.shape.clone(), &self.image_axes, Boundary::Neumann)?;
            Ok(AnalysisTerm::new(
                Arc::new(grad),
                Box::new(GroupL21::new(params.weight, 2)?),
            ))
        };
        Ok(match params.prior {
            PriorKind::Tv => vec![gradient()?],
            PriorKind::TvNonNegative => vec![
                gradient()?,
                AnalysisTerm::elementwise(
                    self.shape.clone(),
                    Box::new(BoxConstraint::non_negative()),
                ),
            ],
            PriorKind::Wavelet => {
                let levels = wavelet_levels(self.image);
                vec![AnalysisTerm::new(
                    Arc::new(WaveletTransform::new(self.image, WAVELET, levels)?),
                    Box::new(L1Norm::new(params.weight)?),
                )]
            }
            PriorKind::NonNegativeL1 => vec![AnalysisTerm::elementwise(
                self.shape.clone(),
                Box::new(NonNegativeL1::new(params.weight)?),
            )],
        })
    }

    /// PDHG on `[F / s; K_1; ..] h` with `s = ||F|| / ||K_1||` (the data block of the first
    /// term's norm), the data term `s^2 / 2 ||z - f / s||^2`, steps of ratio
    /// [`PDHG_STEP_RATIO`] on `||[F / s; K_i ..]|| <= sqrt(||K_1||^2 + sum_i ||K_i||^2)` over the
    /// split terms; `dual` warm-starts the stacked dual when its length fits. A term on the
    /// identity (non-negativity, the non-negative L1) is not split: it is PDHG's primal prox,
    /// `x = prox_{tau g}(x - tau K^T y)`, so every iterate satisfies it exactly (as a split term
    /// it would hold only at convergence: after 40 iterations a ToF cube was 28 % negative).
    fn solve_pdhg(
        &self,
        f: &[T],
        params: &ReconstructionParams,
        x: &mut [T],
        dual: Option<Vec<T>>,
        monitor: &mut Monitor<'_, T>,
    ) -> Result<(SolveSummary, Vec<T>), ImagingError> {
        let prior = self.analysis_prior(params)?;
        let sc = self.norm / prior[0].norm;
        let data_op: SharedOperator<T> =
            Arc::new(Scaled::new(T::from_f64_lossy(1.0 / sc), self.op.clone()));
        let y_sc: Vec<T> = f
            .iter()
            .map(|&v| T::from_f64_lossy(v.to_f64_lossy() / sc))
            .collect();
        let l2 = L2Data::new(y_sc, sc * sc)?;
        let (elementwise, split): (Vec<&AnalysisTerm<T>>, Vec<&AnalysisTerm<T>>) =
            prior.iter().partition(|t| t.elementwise);
        // At most one elementwise term is built (see `analysis_prior`); any further one would be
        // split like the rest.
        let (primal, split_too) = match elementwise.split_first() {
            Some((first, rest)) => (Some(first.g.as_ref()), rest.to_vec()),
            None => (None, Vec::new()),
        };
        let mut terms: Vec<(&dyn Prox<T>, SharedOperator<T>)> = vec![(&l2, data_op)];
        terms.extend(
            split
                .iter()
                .chain(&split_too)
                .map(|t| (t.g.as_ref(), t.op.clone())),
        );
        let terms = SplitTerms::new(terms)?;
        let k_norm = (prior[0].norm.powi(2)
            + split
                .iter()
                .chain(&split_too)
                .map(|t| t.norm.powi(2))
                .sum::<f64>())
        .sqrt();
        let p = PdhgParams {
            operator_norm: Some(k_norm),
            ratio: PDHG_STEP_RATIO,
            theta: 1.0,
            tol: params.tol,
            max_iter: params.max_iter,
            ..Default::default()
        };
        let mut y = match dual {
            Some(d) if d.len() == terms.range_len() => d,
            _ => vec![T::zero(); terms.range_len()],
        };
        let info = pdhg(primal, &terms, x, Some(&mut y), &p, monitor)?;
        Ok((info.summary, y))
    }

    /// ADMM splitting `z = K h`, penalty `rho = `[`ADMM_PENALTY_SCALE`]` ||F||^2 / ||K||^2`, CG
    /// x-update.
    fn solve_admm(
        &self,
        f: &[T],
        params: &ReconstructionParams,
        x: &mut [T],
        monitor: &mut Monitor<'_, T>,
    ) -> Result<SolveSummary, ImagingError> {
        let prior = self.analysis_prior(params)?;
        let terms = SplitTerms::new(prior.iter().map(|t| (t.g.as_ref(), t.op.clone())).collect())?;
        let k_norm_sq: f64 = prior.iter().map(|t| t.norm.powi(2)).sum();
        let rho = ADMM_PENALTY_SCALE * self.norm * self.norm / k_norm_sq;
        let mut x_update = CgXUpdate::new(CgParams {
            tol: ADMM_INNER_CG_TOL,
            max_iter: ADMM_INNER_CG_ITERATIONS,
        });
        let p = AdmmParams {
            rho,
            tol: params.tol,
            max_iter: params.max_iter,
        };
        let info = admm(
            Some((self.op.as_ref(), f, 1.0)),
            &terms,
            &mut x_update,
            x,
            None,
            &p,
            monitor,
        )?;
        Ok(info.summary)
    }
}

/// One term `g(K h)` of a prior: the analysis operator, its norm and the function; `elementwise`
/// when `K` is the identity (PDHG then applies `g` as its primal prox).
struct AnalysisTerm<T: RealScalar> {
    op: SharedOperator<T>,
    norm: f64,
    g: Box<dyn Prox<T>>,
    elementwise: bool,
}

impl<T: RealScalar> AnalysisTerm<T> {
    /// `g(K h)` with `||K||` from [`step_norm`]: the operator's own bound (the gradient's
    /// `sqrt 8`, 1 for the identity and the orthogonal wavelets).
    fn new(op: SharedOperator<T>, g: Box<dyn Prox<T>>) -> Self {
        let norm = step_norm(op.as_ref(), &OpNormParams::default());
        AnalysisTerm {
            op,
            norm,
            g,
            elementwise: false,
        }
    }

    /// `g(h)`, on the identity.
    fn elementwise(shape: Shape, g: Box<dyn Prox<T>>) -> Self {
        AnalysisTerm {
            op: Arc::new(Identity::new(shape)),
            norm: 1.0,
            g,
            elementwise: true,
        }
    }
}
