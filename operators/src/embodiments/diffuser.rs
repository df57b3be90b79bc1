//! [`Diffuser`]: a lensless camera whose diffuser (random lens) spreads every scene point into a
//! wide, depth-dependent PSF, recorded by a finite 2-D sensor.

use std::sync::Arc;

use crate::algebra::{Compose, Crop, Stack};
use crate::operator::forward_kernels;
use crate::transforms::{ConvMode, Convolution};
use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// Multi-depth diffuser camera: the scene is `nz` depth planes `x_z` of `ny x nx` pixels, plane `z`
/// is blurred by its own PSF `h_z` (zero boundary, the PSF's centre at `k/2`), the planes add up on
/// the sensor plane and the sensor records a `sy x sx` window at `offset`:
///
/// ```text
/// forward  y = C sum_z h_z * x_z           (C: the sensor window, *: 2-D convolution)
/// adjoint  x_z = h_z (star) C^T y          (correlation with h_z of the zero-padded sensor image)
/// ```
///
/// Assembled from the algebra (`Compose(Crop, HStack(Convolution_z))`), so the adjoint is exact by
/// construction and each convolution runs by FFT. Domain `[nz, ny, nx]` (or `[ny, nx]` for one
/// plane), range `[sy, sx]`. PSFs can be measured stacks or [`super::caustic_psf`] simulations.
#[derive(Debug, Clone)]
pub struct Diffuser<T: Scalar> {
    op: SharedOperator<T>,
    planes: usize,
}

impl<T: Scalar> Diffuser<T> {
    /// A diffuser over scenes of `nz = psf_shape[0]` planes of `image` pixels, with the row-major PSF
    /// stack `psfs` (`psf_shape = [nz, ky, kx]`), recording the sensor window of `sensor` pixels at
    /// `offset` inside the image plane.
    pub fn new(
        image: [usize; 2],
        psfs: &[T],
        psf_shape: [usize; 3],
        offset: [usize; 2],
        sensor: [usize; 2],
    ) -> Result<Self, OperatorError> {
        let [nz, ky, kx] = psf_shape;
        if nz == 0 || ky == 0 || kx == 0 {
            return Err(OperatorError::invalid(
                "psf shape",
                format!("{psf_shape:?}"),
                "needs at least one plane and one tap",
            ));
        }
        if psfs.len() != nz * ky * kx {
            return Err(OperatorError::mismatch(
                "Diffuser: PSF data vs PSF shape",
                &Shape::vector(psfs.len()),
                &Shape::new(psf_shape),
            ));
        }
        if let Some(v) = psfs.iter().find(|v| !v.is_finite_value()) {
            return Err(OperatorError::invalid("psf value", v, "must be finite"));
        }
        let planes: Vec<SharedOperator<T>> = psfs
            .chunks(ky * kx)
            .map(|h| {
                Convolution::new(image, h, [ky, kx], ConvMode::Same)
                    .map(|c| Arc::new(c) as SharedOperator<T>)
            })
            .collect::<Result<_, _>>()?;
        let sum: SharedOperator<T> = if nz == 1 {
            planes
                .into_iter()
                .next()
                .ok_or(OperatorError::Empty("Diffuser"))?
        } else {
            Arc::new(Stack::horizontal(planes)?)
        };
        let crop = Crop::new(image, &offset, sensor)?;
        Ok(Diffuser {
            op: Arc::new(Compose::new(Arc::new(crop), sum)?),
            planes: nz,
        })
    }

    /// Number of depth planes.
    pub fn planes(&self) -> usize {
        self.planes
    }
}

impl<T: Scalar> LinearOperator<T> for Diffuser<T> {
    forward_kernels!(shapes s => s.op);
    fn name(&self) -> String {
        format!("Diffuser[{} planes -> {}]", self.planes, self.range())
    }
}
