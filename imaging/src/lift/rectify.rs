//! Rectification of a raw streak image: `imwarp(image_t, streak_tform, 'OutputView',
//! imref2d(size(image_t)))` with bilinear sampling and zero fill.

use rayon::prelude::*;

use super::StreakTransform;

/// The rectified image `out[r, c] = I(u, v)` for every output pixel, where `(u, v)` is
/// [`StreakTransform::source_location`] of `(x = c + 1, y = r + 1)` and `I` samples the raw
/// `[rows, cols]` image bilinearly at 0-based fractional position `(v - 1, u - 1)`:
///
/// ```text
/// I(r, c) = sum over the 4 pixels (i, j) in {floor(r), floor(r)+1} x {floor(c), floor(c)+1}
///           of (1 - |r - i|) (1 - |c - j|) raw[i, j],   raw[i, j] = 0 outside the image
/// ```
///
/// so the raw image is surrounded by zeros (the fill value 0 of `imwarp`), and a location up to
/// one pixel outside blends linearly towards 0. The output has the raw image's size. Rows run in
/// parallel.
pub fn rectify(raw: &[f64], rows: usize, cols: usize, transform: &StreakTransform) -> Vec<f64> {
    let mut out = vec![0.0; rows * cols];
    out.par_chunks_mut(cols.max(1))
        .enumerate()
        .for_each(|(r, line)| {
            let y = r as f64 + 1.0;
            for (c, o) in line.iter_mut().enumerate() {
                let (u, v) = transform.source_location(c as f64 + 1.0, y);
                *o = sample_bilinear_zero_fill(raw, rows, cols, v - 1.0, u - 1.0);
            }
        });
    out
}

/// Bilinear sample of a row-major `[rows, cols]` image at fractional `(r, c)`, zero outside.
#[inline]
pub fn sample_bilinear_zero_fill(img: &[f64], rows: usize, cols: usize, r: f64, c: f64) -> f64 {
    if !(r > -1.0 && c > -1.0 && r < rows as f64 && c < cols as f64) {
        return 0.0;
    }
    let r0 = r.floor();
    let c0 = c.floor();
    let (fr, fc) = (r - r0, c - c0);
    let (r0, c0) = (r0 as i64, c0 as i64);
    let at = |i: i64, j: i64| -> f64 {
        if i >= 0 && j >= 0 && (i as usize) < rows && (j as usize) < cols {
            img[i as usize * cols + j as usize]
        } else {
            0.0
        }
    };
    (1.0 - fr) * ((1.0 - fc) * at(r0, c0) + fc * at(r0, c0 + 1))
        + fr * ((1.0 - fc) * at(r0 + 1, c0) + fc * at(r0 + 1, c0 + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_sampling_interpolates_and_fades_to_zero_outside() {
        let img = [1.0, 2.0, 3.0, 4.0]; // [[1, 2], [3, 4]]
        assert_eq!(sample_bilinear_zero_fill(&img, 2, 2, 0.0, 0.0), 1.0);
        assert_eq!(sample_bilinear_zero_fill(&img, 2, 2, 0.5, 0.5), 2.5);
        assert_eq!(sample_bilinear_zero_fill(&img, 2, 2, 0.0, -0.5), 0.5);
        assert_eq!(sample_bilinear_zero_fill(&img, 2, 2, 1.0, 1.5), 2.0);
        assert_eq!(sample_bilinear_zero_fill(&img, 2, 2, -1.0, 0.0), 0.0);
        assert_eq!(sample_bilinear_zero_fill(&img, 2, 2, 0.0, 2.0), 0.0);
        assert_eq!(sample_bilinear_zero_fill(&img, 2, 2, f64::NAN, 0.0), 0.0);
    }

    #[test]
    fn identity_transform_returns_the_image() {
        let t = StreakTransform::projective([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
            .unwrap();
        let img: Vec<f64> = (0..12).map(f64::from).collect();
        assert_eq!(rectify(&img, 3, 4, &t), img);
    }
}
