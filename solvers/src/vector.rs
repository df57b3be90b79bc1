//! Small vector kernels of the solvers that the operator crate's reductions
//! ([`clip_operators::norm_f64`], [`clip_operators::axpy`] and friends) do not cover.

// The block split of `reduce_blocks_f64`, which FISTA's fused tail keeps so that its sums are
// bit-identical to the separate reductions.
use clip_operators::{LaneSum, RealScalar, Scalar, VectorSpace, REDUCTION_BLOCKS, SUM_LANES};
use clip_priors::{PriorError, Prox};

use crate::SolverError;

/// `Re(conj(a) b)` in f64.
#[inline]
pub(crate) fn re_conj_mul<T: Scalar>(a: T, b: T) -> f64 {
    a.re().to_f64_lossy() * b.re().to_f64_lossy() + a.im().to_f64_lossy() * b.im().to_f64_lossy()
}

/// `out = x + a (x - y)`, the extrapolation `x_k + a (x_k - x_{k-1})`.
pub(crate) fn extrapolate<T: Scalar>(out: &mut [T], x: &[T], y: &[T], a: f64) {
    let a = T::Real::from_f64_lossy(a);
    clip_operators::for_each_chunk_mut(out, |o, at| {
        for ((o, &u), &v) in o.iter_mut().zip(&x[at..]).zip(&y[at..]) {
            *o = (u - v).scale_add(a, u);
        }
    });
}

/// Elements of one cache-resident sub-block of [`prox_step_extrapolate_with_norms`]: the four
/// vectors it touches fill 64 KiB (f32) or 128 KiB (f64), inside a core's L2.
const FUSED_SUB_BLOCK: usize = 4096;
const _: () = assert!(FUSED_SUB_BLOCK.is_multiple_of(SUM_LANES));

/// `z = x + a (x - x_prev)` on one block (or a piece of one starting at a multiple of
/// [`SUM_LANES`]), adding `|x_i|^2` to `xx` and `|x_i - x_prev_i|^2` to `dd` in the lanes
/// [`clip_operators::norm_sq_f64`] and [`distance_f64`] use.
#[inline]
fn extrapolate_block<T: Scalar>(
    z: &mut [T],
    x: &[T],
    x_prev: &[T],
    a: T::Real,
    xx: &mut LaneSum,
    dd: &mut LaneSum,
) {
    let n = z.len();
    let whole = n - n % SUM_LANES;
    let (z_whole, z_rest) = z.split_at_mut(whole);
    for ((zc, xc), pc) in z_whole
        .chunks_exact_mut(SUM_LANES)
        .zip(x[..whole].chunks_exact(SUM_LANES))
        .zip(x_prev[..whole].chunks_exact(SUM_LANES))
    {
        for lane in 0..SUM_LANES {
            let (xi, pi) = (xc[lane], pc[lane]);
            let d = xi - pi;
            xx.add_at(lane, xi.abs_sqr_f64());
            dd.add_at(lane, d.abs_sqr_f64());
            zc[lane] = d.scale_add(a, xi);
        }
    }
    for (lane, ((zi, &xi), &pi)) in z_rest
        .iter_mut()
        .zip(&x[whole..n])
        .zip(&x_prev[whole..n])
        .enumerate()
    {
        let d = xi - pi;
        xx.add_at(lane, xi.abs_sqr_f64());
        dd.add_at(lane, d.abs_sqr_f64());
        *zi = d.scale_add(a, xi);
    }
}

/// `z = x + a (x - x_prev)` in one pass that also returns `(||x||^2, ||x - x_prev||^2)`, summed
/// as [`clip_operators::norm_sq_f64`] and [`distance_f64`] sum them (the same fixed blocks, so the
/// values are bit-identical to the separate passes): FISTA's tail in one sweep over memory.
pub(crate) fn extrapolate_with_norms<T: Scalar>(
    z: &mut [T],
    x: &[T],
    x_prev: &[T],
    a: f64,
) -> (f64, f64) {
    use rayon::prelude::*;
    let a = T::Real::from_f64_lossy(a);
    let n = z.len();
    let block_sums = |zb: &mut [T], lo: usize| {
        let (mut xx, mut dd) = (LaneSum::default(), LaneSum::default());
        let r = lo..lo + zb.len();
        extrapolate_block(zb, &x[r.clone()], &x_prev[r], a, &mut xx, &mut dd);
        (xx.total(), dd.total())
    };
    if n < clip_operators::PARALLEL_MIN_LEN {
        return block_sums(z, 0);
    }
    let block = n.div_ceil(REDUCTION_BLOCKS);
    let mut partials = [(0.0f64, 0.0f64); REDUCTION_BLOCKS];
    partials
        .par_iter_mut()
        .zip(z.par_chunks_mut(block))
        .enumerate()
        .for_each(|(b, (p, zb))| *p = block_sums(zb, b * block));
    add_pairs(&partials)
}

/// The partial sums added in block order, as [`clip_operators::reduce_blocks_f64`] adds them.
fn add_pairs(partials: &[(f64, f64)]) -> (f64, f64) {
    partials
        .iter()
        .fold((0.0, 0.0), |(a, b), &(c, d)| (a + c, b + d))
}

/// FISTA's whole step after the gradient, for an element-wise prox ([`Prox::is_elementwise`]):
///
/// ```text
/// x = prox_{tau h}(z - tau g),    then    z = x + a (x - x_prev)
/// ```
///
/// returning `(||x||^2, ||x - x_prev||^2)`. The blocks of [`extrapolate_with_norms`] are walked in
/// sub-blocks of [`FUSED_SUB_BLOCK`] elements: the prox writes a sub-block of `x` and the
/// extrapolation reads it back from cache, so memory sees five vector passes (read `z`, `g`,
/// `x_prev`; write `x`, `z`) instead of six, with the same bits as the prox followed by
/// [`extrapolate_with_norms`]. `scratch` (the length of `x`) is the prox's.
///
/// # Errors
/// The prox's.
#[allow(clippy::too_many_arguments)]
pub(crate) fn prox_step_extrapolate_with_norms<T: Scalar>(
    h: &dyn Prox<T>,
    x: &mut [T],
    z: &mut [T],
    g: &[T],
    x_prev: &[T],
    tau: T::Real,
    a: f64,
    scratch: &mut [T],
) -> Result<(f64, f64), PriorError> {
    use rayon::prelude::*;
    let n = x.len();
    debug_assert!(z.len() == n && g.len() == n && x_prev.len() == n && scratch.len() == n);
    let a = T::Real::from_f64_lossy(a);
    // One block `lo..lo + xb.len()`, sub-block by sub-block (each starts at a multiple of
    // `SUM_LANES`, so the lane sums are those of the whole block).
    let sweep = |xb: &mut [T], zb: &mut [T], sb: &mut [T], lo: usize, sums: &mut (f64, f64)| {
        let (mut xx, mut dd) = (LaneSum::default(), LaneSum::default());
        let mut at = 0;
        while at < xb.len() {
            let end = (at + FUSED_SUB_BLOCK).min(xb.len());
            let r = lo + at..lo + end;
            let xs = &mut xb[at..end];
            h.prox_gradient_step(xs, &zb[at..end], &g[r.clone()], tau, &mut sb[at..end])?;
            extrapolate_block(&mut zb[at..end], xs, &x_prev[r], a, &mut xx, &mut dd);
            at = end;
        }
        *sums = (xx.total(), dd.total());
        Ok::<(), PriorError>(())
    };
    if n < clip_operators::PARALLEL_MIN_LEN {
        let mut sums = (0.0, 0.0);
        sweep(x, z, scratch, 0, &mut sums)?;
        return Ok(sums);
    }
    let block = n.div_ceil(REDUCTION_BLOCKS);
    let mut partials = [(0.0f64, 0.0f64); REDUCTION_BLOCKS];
    partials
        .par_iter_mut()
        .zip(x.par_chunks_mut(block))
        .zip(z.par_chunks_mut(block))
        .zip(scratch.par_chunks_mut(block))
        .enumerate()
        .try_for_each(|(b, (((p, xb), zb), sb))| sweep(xb, zb, sb, b * block, p))?;
    Ok(add_pairs(&partials))
}

/// `Err(NonFinite)` naming `context` when `u` holds a NaN or an infinity; on a distributed
/// `space`, every process fails when any part does (`NonFiniteElsewhere` on the others), so no
/// process is left waiting in a collective call.
pub(crate) fn check_finite<T: Scalar>(
    space: &dyn VectorSpace,
    context: &'static str,
    u: &[T],
) -> Result<(), SolverError> {
    let local = u.iter().position(|v| !v.is_finite_value());
    let anywhere = if space.is_distributed() {
        space.sum(f64::from(u8::from(local.is_some()))) > 0.0
    } else {
        local.is_some()
    };
    match (local, anywhere) {
        (Some(index), _) => Err(SolverError::NonFinite { context, index }),
        (None, true) => Err(SolverError::NonFiniteElsewhere { context }),
        (None, false) => Ok(()),
    }
}

/// `||x - x_prev|| / ||x||` over the whole vector (the absolute change when `x` is zero).
pub(crate) fn relative_change<T: Scalar>(
    space: &dyn VectorSpace,
    x: &[T],
    x_prev: &[T],
    x_norm: f64,
) -> f64 {
    let dx = space.distance(x, x_prev);
    if x_norm > 0.0 {
        dx / x_norm
    } else {
        dx
    }
}

/// `g(x)` summed over the processes of `space` (a separable `g` on a scattered vector), or NaN
/// for a function without a value (a plug-and-play denoiser).
pub(crate) fn value_or_nan<T: Scalar, P: Prox<T> + ?Sized>(
    space: &dyn VectorSpace,
    g: &P,
    x: &[T],
) -> Result<f64, SolverError> {
    match g.value(x) {
        Ok(v) => Ok(space.sum(v)),
        Err(PriorError::NoObjective(_)) => Ok(f64::NAN),
        Err(e) => Err(e.into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clip_operators::testing::{random_vector, seeded_rng};
    use clip_operators::{distance_f64, norm_sq_f64, Complex};

    /// The fused tail's sums are the bits of the separate reductions (same blocks, same lanes),
    /// and its extrapolation is `x + a (x - x_prev)` exactly; below and above the parallel
    /// threshold, at lengths that leave a remainder in the last lane group and block.
    fn check<T: Scalar>() {
        for n in [13usize, 4099, 65_536 * 3 + 77] {
            let x: Vec<T> = random_vector(n, &mut seeded_rng(n as u64));
            let p: Vec<T> = random_vector(n, &mut seeded_rng(n as u64 + 1));
            let a = 0.37;
            let mut z = vec![T::zero(); n];
            let (xx, dd) = extrapolate_with_norms(&mut z, &x, &p, a);
            assert_eq!(xx.to_bits(), norm_sq_f64(&x).to_bits(), "n {n}");
            // distance_f64 is the square root of the same sum, correctly rounded.
            assert_eq!(dd.sqrt().to_bits(), distance_f64(&x, &p).to_bits(), "n {n}");
            let mut reference = vec![T::zero(); n];
            extrapolate(&mut reference, &x, &p, a);
            assert!(z == reference, "n {n}");
        }
    }

    #[test]
    fn fused_norms_are_the_bits_of_the_separate_reductions() {
        check::<f32>();
        check::<f64>();
        check::<Complex<f64>>();
    }
}
