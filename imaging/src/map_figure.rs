//! [`map_figure`]: an image of values (a range or depth map, an intensity image) in a colour
//! map with a labelled colour bar, for the PNGs the pipelines write.

use plotters::prelude::*;

use crate::plot::{draw_error, font_ready, Figure, FONT};
use crate::ImagingError;

/// Screen pixels per image pixel, at least.
const MIN_SCALE: u32 = 2;
/// The image's side on screen aims at this many pixels.
const TARGET_SIDE: u32 = 480;
/// Width of the strip holding the colour bar and its labels, pixels.
const BAR_STRIP: u32 = 110;
/// Height of the title strip, pixels.
const TITLE_HEIGHT: u32 = 30;

/// The viridis colour map through five of its stops, linearly interpolated; `t` in `[0, 1]`.
fn viridis(t: f64) -> RGBColor {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = t.clamp(0.0, 1.0) * 4.0;
    let k = (x.floor() as usize).min(3);
    let f = x - k as f64;
    let c = |j: usize| (STOPS[k][j] * (1.0 - f) + STOPS[k + 1][j] * f).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// The row-major `height x width` `values` drawn in viridis from `range = [lo, hi]` (clamped),
/// pixels marked `false` in `valid` (or not finite) in black, with a colour bar labelled at
/// `lo`, the middle and `hi` in `unit`, under `title`.
///
/// # Errors
/// `values` (or `valid`) not `width * height` long, an empty image, or a range that is not
/// finite and increasing.
pub fn map_figure(
    values: &[f64],
    valid: Option<&[bool]>,
    width: usize,
    height: usize,
    range: [f64; 2],
    title: &str,
    unit: &str,
) -> Result<Figure, ImagingError> {
    if width == 0 || height == 0 || values.len() != width * height {
        return Err(ImagingError::invalid(
            "map",
            format!("{} values", values.len()),
            format!("must be a non-empty {height} x {width} image"),
        ));
    }
    if valid.is_some_and(|v| v.len() != values.len()) {
        return Err(ImagingError::invalid(
            "validity mask",
            valid.map_or(0, <[bool]>::len),
            format!("must have {} entries", values.len()),
        ));
    }
    let [lo, hi] = range;
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Err(ImagingError::invalid(
            "colour range",
            format!("{lo}..{hi}"),
            "must be finite and increasing",
        ));
    }
    font_ready()?;
    let scale = (TARGET_SIDE / width.max(height) as u32).max(MIN_SCALE);
    let (w, h) = (width as u32 * scale, height as u32 * scale);
    let (fig_w, fig_h) = (w + BAR_STRIP, h + TITLE_HEIGHT);
    let mut rgb = vec![255u8; (fig_w * fig_h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (fig_w, fig_h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        root.draw(&Text::new(
            title.to_string(),
            (8, 6),
            (FONT, 16).into_font().color(&BLACK),
        ))
        .map_err(draw_error)?;
        for (p, &v) in values.iter().enumerate() {
            let (i, j) = ((p / width) as u32, (p % width) as u32);
            let ok = v.is_finite() && valid.is_none_or(|m| m[p]);
            let colour = if ok {
                viridis((v - lo) / (hi - lo))
            } else {
                BLACK
            };
            let (x0, y0) = ((j * scale) as i32, (TITLE_HEIGHT + i * scale) as i32);
            root.draw(&Rectangle::new(
                [(x0, y0), (x0 + scale as i32, y0 + scale as i32)],
                colour.filled(),
            ))
            .map_err(draw_error)?;
        }
        // The colour bar: 20 pixels wide, top = hi.
        let (bx, top, bottom) = (
            (w + 14) as i32,
            TITLE_HEIGHT as i32,
            (TITLE_HEIGHT + h) as i32,
        );
        for y in top..bottom {
            let t = (bottom - 1 - y) as f64 / (bottom - top - 1).max(1) as f64;
            root.draw(&Rectangle::new(
                [(bx, y), (bx + 20, y + 1)],
                viridis(t).filled(),
            ))
            .map_err(draw_error)?;
        }
        for (t, v) in [(1.0, hi), (0.5, 0.5 * (lo + hi)), (0.0, lo)] {
            let y = bottom - 1 - (t * (bottom - top - 1) as f64) as i32;
            root.draw(&Text::new(
                format!("{} {unit}", tick_label(v)),
                (bx + 26, (y - 7).max(top)),
                (FONT, 13).into_font().color(&BLACK),
            ))
            .map_err(draw_error)?;
        }
        root.present().map_err(draw_error)?;
    }
    Ok(Figure::from_rgb(fig_w, fig_h, rgb))
}

/// A label of 3-4 significant digits.
fn tick_label(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e4 || v.abs() < 1e-2) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_has_its_colours_and_refuses_bad_input() {
        let values: Vec<f64> = (0..16).map(|v| v as f64).collect();
        let mut valid = vec![true; 16];
        valid[5] = false;
        let fig = map_figure(&values, Some(&valid), 4, 4, [0.0, 15.0], "ramp", "m").unwrap();
        let (w, _) = fig.size();
        let px = |x: u32, y: u32| {
            let o = ((y * w + x) * 3) as usize;
            [fig.pixels()[o], fig.pixels()[o + 1], fig.pixels()[o + 2]]
        };
        // Scale 120: pixel 0 (value 0) is viridis' first stop, pixel 15 its last, pixel 5 black.
        let s = 120;
        assert_eq!(px(s / 2, TITLE_HEIGHT + s / 2), [68, 1, 84]);
        assert_eq!(
            px(3 * s + s / 2, TITLE_HEIGHT + 3 * s + s / 2),
            [253, 231, 37]
        );
        assert_eq!(px(s + s / 2, TITLE_HEIGHT + s + s / 2), [0, 0, 0]);
        assert!(map_figure(&values, None, 5, 4, [0.0, 1.0], "", "").is_err());
        assert!(map_figure(&values, None, 4, 4, [1.0, 1.0], "", "").is_err());
        assert!(map_figure(&values, Some(&valid[..3]), 4, 4, [0.0, 1.0], "", "").is_err());
    }
}
