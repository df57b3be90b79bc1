//! [`CodedAperture`]: a lensless camera whose aperture is a binary mask, so every scene point
//! casts a shadow of the mask onto the sensor.

use std::sync::Arc;

use crate::algebra::{Compose, Crop};
use crate::operator::forward_kernels;
use crate::random::SplitMix64;
use crate::transforms::{ConvMode, Convolution};
use crate::{LinearOperator, OperatorError, Scalar, Shape, SharedOperator};

/// Coded-aperture mask camera: a mask of `my x mx` cells, each open (`m = 1`) or closed (`m = 0`),
/// sits in front of the sensor, so a point of the scene plane casts the mask's shadow and the
/// sensor records the scene convolved with the mask (zero boundary, the mask's centre at
/// `(my/2, mx/2)`), read out in a `sy x sx` window at `offset`:
///
/// ```text
/// forward  f = C (m * h)             (C: the sensor window, *: 2-D convolution)
/// adjoint  h = m (star) C^T f        (correlation with the mask of the zero-padded sensor image)
/// ```
///
/// Assembled from the algebra (`Compose(Crop, Convolution)`), so the adjoint is exact by
/// construction. Domain `[ny, nx]` (the scene plane), range `[sy, sx]`.
#[derive(Debug, Clone)]
pub struct CodedAperture<T: Scalar> {
    op: SharedOperator<T>,
    open_cells: usize,
}

impl<T: Scalar> CodedAperture<T> {
    /// The camera of the row-major `mask` (`mask_shape = [my, mx]`, `true` for an open cell) over
    /// scenes of `image` pixels, with the sensor window of `sensor` pixels at `offset`.
    ///
    /// # Errors
    /// An empty mask, a mask whose length is not `my mx`, no open cell, or a window that does not
    /// fit inside the image.
    pub fn new(
        image: [usize; 2],
        mask: &[bool],
        mask_shape: [usize; 2],
        offset: [usize; 2],
        sensor: [usize; 2],
    ) -> Result<Self, OperatorError> {
        let [my, mx] = mask_shape;
        if my == 0 || mx == 0 || mask.len() != my * mx {
            return Err(OperatorError::mismatch(
                "CodedAperture: mask data vs mask shape",
                &Shape::vector(mask.len()),
                &Shape::new(mask_shape),
            ));
        }
        let open_cells = mask.iter().filter(|&&m| m).count();
        if open_cells == 0 {
            return Err(OperatorError::invalid(
                "mask",
                "all closed",
                "needs at least one open cell",
            ));
        }
        let taps: Vec<T> = mask
            .iter()
            .map(|&m| if m { T::one() } else { T::zero() })
            .collect();
        let shadow = Convolution::new(image, &taps, mask_shape, ConvMode::Same)?;
        let window = Crop::new(image, &offset, sensor)?;
        Ok(CodedAperture {
            op: Arc::new(Compose::new(Arc::new(window), Arc::new(shadow))?),
            open_cells,
        })
    }

    /// A random mask with each cell open with probability one half (splitmix64 from `seed`).
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn random(
        image: [usize; 2],
        mask_shape: [usize; 2],
        seed: u64,
        offset: [usize; 2],
        sensor: [usize; 2],
    ) -> Result<Self, OperatorError> {
        let mut rng = SplitMix64::new(seed);
        let mask: Vec<bool> = (0..mask_shape[0] * mask_shape[1])
            .map(|_| rng.next_u64() >> 63 == 1)
            .collect();
        Self::new(image, &mask, mask_shape, offset, sensor)
    }

    /// Number of open cells of the mask.
    pub fn open_cells(&self) -> usize {
        self.open_cells
    }
}

impl<T: Scalar> LinearOperator<T> for CodedAperture<T> {
    forward_kernels!(shapes s => s.op);
    fn name(&self) -> String {
        format!(
            "CodedAperture[{} open -> {}]",
            self.open_cells,
            self.range()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::check_operator;

    /// A single open cell at the mask's centre is a pinhole: the sensor sees the scene's window.
    #[test]
    fn a_pinhole_mask_images_the_window() {
        let mut mask = vec![false; 9];
        mask[4] = true;
        let cam = CodedAperture::<f64>::new([6, 7], &mask, [3, 3], [1, 2], [4, 3]).unwrap();
        let h: Vec<f64> = (0..42).map(f64::from).collect();
        let f = cam.apply_alloc(&h);
        for r in 0..4 {
            for c in 0..3 {
                // The convolution runs by FFT: equal to rounding.
                assert!((f[r * 3 + c] - h[(r + 1) * 7 + c + 2]).abs() < 1e-12);
            }
        }
        check_operator(&cam);
    }

    #[test]
    fn refuses_a_closed_mask() {
        assert!(CodedAperture::<f64>::new([4, 4], &[false; 4], [2, 2], [0, 0], [4, 4]).is_err());
    }
}
