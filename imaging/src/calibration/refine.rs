//! Levenberg-Marquardt refinement of the intrinsics, the radial distortion and every view's pose,
//! minimising the reprojection error
//!
//! ```text
//! F = 1/2 sum_views sum_corners | pi(K, k1, k2, R_v, t_v; X) - u |^2
//! ```
//!
//! with `pi` the projection of [`cameras`](crate::cameras) (OpenCV's model with `k3` and the
//! tangential terms zero). Each iteration linearises the projection with its analytic Jacobian;
//! a rotation is updated on its manifold, `R <- exp([dw]x) R` (so `d(R X)/d dw = -[R X]x` at
//! `dw = 0`), and a translation additively. The step solves
//!
//! ```text
//! (J^T J + mu diag(J^T J)) delta = -J^T r
//! ```
//!
//! (Marquardt's scaling, so that pixels, metres and the dimensionless `k` need no units of their
//! own), with `mu` updated by Nielsen's gain-ratio rule (K. Madsen, H. B. Nielsen, O. Tingleff,
//! *Methods for non-linear least squares problems*, 2004, section 3.2). The dense `J^T J` has
//! `4 + terms + 6 m` rows; it is accumulated corner by corner, never forming `J`.

use nalgebra::{DMatrix, DVector, Matrix2x3, Rotation3, SMatrix, Vector3};

use super::CalibrationView;

/// Intrinsic parameters in the refinement's order: `fx, fy, cx, cy, k1, k2`.
pub(super) type IntrinsicParameters = [f64; 6];

/// A view's board-to-camera pose.
pub(super) type ViewPose = (Rotation3<f64>, Vector3<f64>);

/// What the refinement returns.
pub(super) struct Refined {
    /// `fx, fy, cx, cy, k1, k2`.
    pub intrinsics: IntrinsicParameters,
    /// One pose per view.
    pub poses: Vec<ViewPose>,
    /// `sum |r|^2` of each view at the solution.
    pub view_sum_squares: Vec<f64>,
    /// Accepted and rejected iterations.
    pub iterations: usize,
    /// Whether the relative decrease fell below the tolerance (rather than the iteration cap).
    pub converged: bool,
    /// `J^T J` at the solution, undamped (for the covariance).
    pub normal_matrix: DMatrix<f64>,
}

/// One corner's projection and its Jacobian: the `2 x (4 + terms)` intrinsic block and the
/// `2 x 6` pose block (`dw`, then `dt`). `None` when the corner is behind the camera.
pub(super) struct ProjectionJacobian {
    pub pixel: [f64; 2],
    pub intrinsic: SMatrix<f64, 2, 6>,
    pub pose: SMatrix<f64, 2, 6>,
}

/// Projects board point `(X, Y, 0)` of a view with pose `(r, t)`.
pub(super) fn project_with_jacobian(
    k: &IntrinsicParameters,
    (r, t): &ViewPose,
    board: &nalgebra::Point2<f64>,
) -> Option<ProjectionJacobian> {
    let [fx, fy, _cx, _cy, k1, k2] = *k;
    let q = r * Vector3::new(board.x, board.y, 0.0);
    let p = q + t;
    if p.z.is_nan() || p.z <= 0.0 {
        return None;
    }
    let inv_z = 1.0 / p.z;
    let (x, y) = (p.x * inv_z, p.y * inv_z);
    let r2 = x * x + y * y;
    let s = 1.0 + r2 * (k1 + k2 * r2);
    let pixel = [fx * s * x + k[2], fy * s * y + k[3]];
    let mut intrinsic = SMatrix::<f64, 2, 6>::zeros();
    intrinsic[(0, 0)] = s * x;
    intrinsic[(1, 1)] = s * y;
    intrinsic[(0, 2)] = 1.0;
    intrinsic[(1, 3)] = 1.0;
    intrinsic[(0, 4)] = fx * x * r2;
    intrinsic[(1, 4)] = fy * y * r2;
    intrinsic[(0, 5)] = fx * x * r2 * r2;
    intrinsic[(1, 5)] = fy * y * r2 * r2;
    // d(u, v)/d(x, y), with ds/dr2 = k1 + 2 k2 r2.
    let a = k1 + 2.0 * k2 * r2;
    let d_xy = nalgebra::Matrix2::new(
        fx * (s + 2.0 * a * x * x),
        fx * 2.0 * a * x * y,
        fy * 2.0 * a * x * y,
        fy * (s + 2.0 * a * y * y),
    );
    // d(x, y)/d(p).
    let d_p = Matrix2x3::new(inv_z, 0.0, -x * inv_z, 0.0, inv_z, -y * inv_z);
    let d_uv_p = d_xy * d_p;
    // dp/d(dw) = -[q]x, dp/dt = I.
    let minus_q_cross = nalgebra::Matrix3::new(0.0, q.z, -q.y, -q.z, 0.0, q.x, q.y, -q.x, 0.0);
    let d_w = d_uv_p * minus_q_cross;
    let mut pose = SMatrix::<f64, 2, 6>::zeros();
    pose.fixed_view_mut::<2, 3>(0, 0).copy_from(&d_w);
    pose.fixed_view_mut::<2, 3>(0, 3).copy_from(&d_uv_p);
    Some(ProjectionJacobian {
        pixel,
        intrinsic,
        pose,
    })
}

/// `F` and `sum |r|^2` per view, or `None` when a corner falls behind its camera.
fn cost(
    views: &[CalibrationView],
    k: &IntrinsicParameters,
    poses: &[ViewPose],
) -> Option<(f64, Vec<f64>)> {
    let mut per_view = Vec::with_capacity(views.len());
    for (view, pose) in views.iter().zip(poses) {
        let mut sum = 0.0;
        for (b, i) in view.board().iter().zip(view.image()) {
            let (r, t) = pose;
            let p = r * Vector3::new(b.x, b.y, 0.0) + t;
            if p.z.is_nan() || p.z <= 0.0 {
                return None;
            }
            let (x, y) = (p.x / p.z, p.y / p.z);
            let r2 = x * x + y * y;
            let s = 1.0 + r2 * (k[4] + k[5] * r2);
            let du = k[0] * s * x + k[2] - i.x;
            let dv = k[1] * s * y + k[3] - i.y;
            sum += du * du + dv * dv;
        }
        per_view.push(sum);
    }
    Some((0.5 * per_view.iter().sum::<f64>(), per_view))
}

/// `J^T J` and `J^T r` over all corners, with `free` intrinsic parameters (the first `free` of
/// `fx, fy, cx, cy, k1, k2`), or `None` when a corner falls behind its camera.
fn normal_equations(
    views: &[CalibrationView],
    k: &IntrinsicParameters,
    poses: &[ViewPose],
    free: usize,
) -> Option<(DMatrix<f64>, DVector<f64>)> {
    let n = free + 6 * views.len();
    let mut jtj = DMatrix::<f64>::zeros(n, n);
    let mut jtr = DVector::<f64>::zeros(n);
    for (v, (view, pose)) in views.iter().zip(poses).enumerate() {
        let o = free + 6 * v;
        for (b, i) in view.board().iter().zip(view.image()) {
            let pj = project_with_jacobian(k, pose, b)?;
            let residual = [pj.pixel[0] - i.x, pj.pixel[1] - i.y];
            for (row, r) in residual.into_iter().enumerate() {
                let ji = pj.intrinsic.row(row);
                let jp = pj.pose.row(row);
                for a in 0..free {
                    jtr[a] += ji[a] * r;
                    for c in 0..=a {
                        jtj[(a, c)] += ji[a] * ji[c];
                    }
                    for c in 0..6 {
                        jtj[(o + c, a)] += jp[c] * ji[a];
                    }
                }
                for a in 0..6 {
                    jtr[o + a] += jp[a] * r;
                    for c in 0..=a {
                        jtj[(o + a, o + c)] += jp[a] * jp[c];
                    }
                }
            }
        }
    }
    // Mirror the lower triangle.
    for a in 0..n {
        for c in 0..a {
            jtj[(c, a)] = jtj[(a, c)];
        }
    }
    Some((jtj, jtr))
}

/// The parameters moved by `delta` (`free` intrinsic entries, then 6 per view).
fn step(
    k: &IntrinsicParameters,
    poses: &[ViewPose],
    delta: &DVector<f64>,
    free: usize,
) -> (IntrinsicParameters, Vec<ViewPose>) {
    let mut k = *k;
    for (a, value) in k.iter_mut().enumerate().take(free) {
        *value += delta[a];
    }
    let poses = poses
        .iter()
        .enumerate()
        .map(|(v, (r, t))| {
            let o = free + 6 * v;
            let dw = Vector3::new(delta[o], delta[o + 1], delta[o + 2]);
            let dt = Vector3::new(delta[o + 3], delta[o + 4], delta[o + 5]);
            (Rotation3::from_scaled_axis(dw) * r, t + dt)
        })
        .collect();
    (k, poses)
}

/// Stopping rules of the refinement.
pub(super) struct Stopping {
    /// Iterations (accepted or not) at most.
    pub max_iterations: usize,
    /// Stop when an accepted step lowers `F` by less than this fraction of it.
    pub tolerance: f64,
}

/// Refines from `(k, poses)`, the first `free` intrinsic parameters free (4: pinhole only, 5:
/// with `k1`, 6: with `k1, k2`); the others stay at their values in `k`. Returns `None` when the
/// starting point puts a corner behind its camera.
pub(super) fn refine(
    views: &[CalibrationView],
    k: IntrinsicParameters,
    poses: Vec<ViewPose>,
    free: usize,
    stopping: &Stopping,
) -> Option<Refined> {
    let (mut k, mut poses) = (k, poses);
    let (mut f, mut per_view) = cost(views, &k, &poses)?;
    let (mut jtj, mut jtr) = normal_equations(views, &k, &poses, free)?;
    let n = jtj.nrows();
    let mut mu = 1e-3;
    let mut nu = 2.0;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < stopping.max_iterations {
        iterations += 1;
        if f == 0.0 {
            converged = true;
            break;
        }
        let mut damped = jtj.clone();
        for a in 0..n {
            damped[(a, a)] += mu * jtj[(a, a)].max(1e-12);
        }
        let accepted = damped.cholesky().and_then(|c| {
            let delta = c.solve(&(-&jtr));
            let (k_new, poses_new) = step(&k, &poses, &delta, free);
            let (f_new, per_view_new) = cost(views, &k_new, &poses_new)?;
            // Predicted decrease of the linear model: 1/2 delta^T (mu D delta - J^T r).
            let mut predicted = 0.0;
            for a in 0..n {
                predicted += delta[a] * (mu * jtj[(a, a)].max(1e-12) * delta[a] - jtr[a]);
            }
            let rho = (f - f_new) / (0.5 * predicted);
            (rho > 0.0 && f_new.is_finite()).then_some((rho, f_new, per_view_new, k_new, poses_new))
        });
        match accepted {
            Some((rho, f_new, per_view_new, k_new, poses_new)) => {
                let decrease = f - f_new;
                let equations = normal_equations(views, &k_new, &poses_new, free);
                let Some((jtj_new, jtr_new)) = equations else {
                    mu *= nu;
                    nu *= 2.0;
                    continue;
                };
                (k, poses, f, jtj, jtr) = (k_new, poses_new, f_new, jtj_new, jtr_new);
                per_view = per_view_new;
                mu *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
                nu = 2.0;
                if decrease <= stopping.tolerance * (f + decrease) {
                    converged = true;
                    break;
                }
            }
            None => {
                mu *= nu;
                nu *= 2.0;
                if mu > 1e16 {
                    // No step lowers F: at a minimum to rounding.
                    converged = true;
                    break;
                }
            }
        }
    }
    Some(Refined {
        intrinsics: k,
        poses,
        view_sum_squares: per_view,
        iterations,
        converged,
        normal_matrix: jtj,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    /// The analytic Jacobian against central differences of the projection.
    #[test]
    fn jacobian_matches_finite_differences() {
        let k = [812.0, 795.0, 318.0, 247.0, -0.21, 0.07];
        let pose = (
            Rotation3::from_scaled_axis(Vector3::new(0.3, -0.4, 0.1)),
            Vector3::new(-0.08, 0.05, 0.6),
        );
        let board = Point2::new(0.125, 0.075);
        let pj = project_with_jacobian(&k, &pose, &board).unwrap();
        let h = 1e-6;
        for a in 0..6 {
            let (mut kp, mut km) = (k, k);
            kp[a] += h;
            km[a] -= h;
            let p = project_with_jacobian(&kp, &pose, &board).unwrap().pixel;
            let m = project_with_jacobian(&km, &pose, &board).unwrap().pixel;
            for row in 0..2 {
                let numeric = (p[row] - m[row]) / (2.0 * h);
                let analytic = pj.intrinsic[(row, a)];
                assert!(
                    (numeric - analytic).abs() <= 1e-6 * (1.0 + analytic.abs()),
                    "intrinsic {a}, row {row}: {numeric} vs {analytic}"
                );
            }
        }
        for a in 0..6 {
            let mut d = DVector::<f64>::zeros(6);
            d[a] = h;
            let (_, plus) = step(&k, &[pose], &d, 0);
            d[a] = -h;
            let (_, minus) = step(&k, &[pose], &d, 0);
            let p = project_with_jacobian(&k, &plus[0], &board).unwrap().pixel;
            let m = project_with_jacobian(&k, &minus[0], &board).unwrap().pixel;
            for row in 0..2 {
                let numeric = (p[row] - m[row]) / (2.0 * h);
                let analytic = pj.pose[(row, a)];
                assert!(
                    (numeric - analytic).abs() <= 1e-5 * (1.0 + analytic.abs()),
                    "pose {a}, row {row}: {numeric} vs {analytic}"
                );
            }
        }
        // Behind the camera.
        let behind = (pose.0, Vector3::new(0.0, 0.0, -5.0));
        assert!(project_with_jacobian(&k, &behind, &board).is_none());
    }
}
