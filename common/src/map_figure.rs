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

/// What the columns and rows of a [`map_figure_with_axes`] measure: each axis's label (with its
/// unit) and its values at the first and the last pixel's centre, and the screen aspect of one
/// pixel (its height over its width: `dy / dx` of the voxels, so that the map keeps the true
/// proportions of the volume).
#[derive(Debug, Clone, PartialEq)]
pub struct MapAxes<'a> {
    /// What the columns measure, with the unit (`"x (m)"`).
    pub x_label: &'a str,
    /// The value at the first and at the last column.
    pub x_range: [f64; 2],
    /// What the rows measure, with the unit; row 0 is at the top.
    pub y_label: &'a str,
    /// The value at the first (top) and at the last (bottom) row.
    pub y_range: [f64; 2],
    /// One pixel's height over its width on screen (clamped to `[1e-3, 1e3]`).
    pub pixel_aspect: f64,
}

/// Left margin for the row axis's tick labels and label, pixels.
const LEFT_MARGIN: u32 = 78;
/// Height of the line holding the row axis's label, under the title, pixels.
const AXIS_LABEL_HEIGHT: u32 = 18;
/// Bottom margin for the column axis's tick labels and label, pixels.
const BOTTOM_MARGIN: u32 = 46;

/// The row-major `height x width` `values` drawn in viridis from `range = [lo, hi]` (clamped),
/// pixels marked `false` in `valid` (or not finite) in black, with a colour bar labelled at
/// `lo`, the middle and `hi` in `unit`, under `title`; square pixels, no axes.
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
    map_figure_with_axes(values, valid, width, height, range, title, unit, None)
}

/// [`map_figure`] with physical axes: the columns and rows labelled and ticked at their first,
/// middle and last pixel in the units of `axes`, and pixels drawn `pixel_aspect` times as high
/// as wide. Where the screen has fewer pixels than the map (a long axis shrunk to keep the
/// aspect), each screen pixel shows the largest valid value it covers, so a projection's
/// thin bright structure is not dropped.
///
/// # Errors
/// As [`map_figure`], and an aspect or axis range that is not finite.
#[allow(clippy::too_many_arguments)]
pub fn map_figure_with_axes(
    values: &[f64],
    valid: Option<&[bool]>,
    width: usize,
    height: usize,
    range: [f64; 2],
    title: &str,
    unit: &str,
    axes: Option<&MapAxes<'_>>,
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
    if let Some(a) = axes {
        let finite = a.pixel_aspect.is_finite()
            && a.pixel_aspect > 0.0
            && a.x_range.iter().chain(&a.y_range).all(|v| v.is_finite());
        if !finite {
            return Err(ImagingError::invalid(
                "map axes",
                format!("aspect {}", a.pixel_aspect),
                "aspect must be finite and positive, the axis ranges finite",
            ));
        }
    }
    font_ready()?;
    // Screen pixels per map pixel across (`sx`) and down (`sy`).
    let (sx, sy) = match axes {
        None => {
            let s = (TARGET_SIDE / width.max(height) as u32).max(MIN_SCALE) as f64;
            (s, s)
        }
        Some(a) => {
            let aspect = a.pixel_aspect.clamp(1e-3, 1e3);
            let long = (width as f64).max(height as f64 * aspect);
            let sx = (f64::from(TARGET_SIDE) / long).max(1.0 / aspect.max(1.0));
            (sx, sx * aspect)
        }
    };
    // With axes, the row axis's label takes a line between the title and the map.
    let (left, top, bottom) = if axes.is_some() {
        (LEFT_MARGIN, TITLE_HEIGHT + AXIS_LABEL_HEIGHT, BOTTOM_MARGIN)
    } else {
        (0, TITLE_HEIGHT, 0)
    };
    let w = ((width as f64 * sx).round() as u32).max(1);
    let h = ((height as f64 * sy).round() as u32).max(1);
    let (fig_w, fig_h) = (left + w + BAR_STRIP, top + h + bottom);
    let mut rgb = vec![255u8; (fig_w * fig_h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (fig_w, fig_h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let text = |s: String, at: (i32, i32), size: u32| {
            root.draw(&Text::new(s, at, (FONT, size).into_font().color(&BLACK)))
                .map_err(draw_error)
        };
        text(title.to_string(), (8, 6), 16)?;
        // The colour bar: 20 pixels wide, top = hi.
        let (bx, bar_top, bar_bottom) = ((left + w + 14) as i32, top as i32, (top + h) as i32);
        for y in bar_top..bar_bottom {
            let t = (bar_bottom - 1 - y) as f64 / (bar_bottom - bar_top - 1).max(1) as f64;
            root.draw(&Rectangle::new(
                [(bx, y), (bx + 20, y + 1)],
                viridis(t).filled(),
            ))
            .map_err(draw_error)?;
        }
        for (t, v) in [(1.0, hi), (0.5, 0.5 * (lo + hi)), (0.0, lo)] {
            let y = bar_bottom - 1 - (t * (bar_bottom - bar_top - 1) as f64) as i32;
            text(
                format!("{} {unit}", tick_label(v)),
                (bx + 26, (y - 7).max(bar_top)),
                13,
            )?;
        }
        if let Some(a) = axes {
            let (x0, y0) = (left as i32, top as i32);
            let (x1, y1) = (x0 + w as i32, y0 + h as i32);
            root.draw(&PathElement::new(
                vec![(x0 - 1, y0), (x0 - 1, y1), (x1, y1)],
                BLACK,
            ))
            .map_err(draw_error)?;
            // Ticks at the first, middle and last pixel's centre.
            for t in [0.0, 0.5, 1.0] {
                let x = x0 + ((0.5 + t * (width as f64 - 1.0)) * sx) as i32;
                let v = a.x_range[0] + t * (a.x_range[1] - a.x_range[0]);
                root.draw(&PathElement::new(vec![(x, y1), (x, y1 + 5)], BLACK))
                    .map_err(draw_error)?;
                text(tick_label(v), (x - 16, y1 + 8), 12)?;
                let y = y0 + ((0.5 + t * (height as f64 - 1.0)) * sy) as i32;
                let v = a.y_range[0] + t * (a.y_range[1] - a.y_range[0]);
                root.draw(&PathElement::new(vec![(x0 - 6, y), (x0 - 1, y)], BLACK))
                    .map_err(draw_error)?;
                text(tick_label(v), (4, y - 6), 12)?;
            }
            text(a.x_label.to_string(), (x0, y1 + 26), 13)?;
            // The row axis's label, written across above its ticks.
            text(a.y_label.to_string(), (4, y0 - 15), 12)?;
        }
        root.present().map_err(draw_error)?;
    }
    // The map itself, screen pixel by screen pixel: the largest valid value each one covers.
    let covered = |screen: u32, scale: f64, n: usize| {
        let first = ((f64::from(screen) / scale) as usize).min(n - 1);
        let last = ((f64::from(screen + 1) / scale).ceil() as usize).clamp(first + 1, n);
        first..last
    };
    for y in 0..h {
        let rows = covered(y, sy, height);
        for x in 0..w {
            let cols = covered(x, sx, width);
            let mut best = f64::NEG_INFINITY;
            for i in rows.clone() {
                for j in cols.clone() {
                    let p = i * width + j;
                    let v = values[p];
                    if v.is_finite() && valid.is_none_or(|m| m[p]) {
                        best = best.max(v);
                    }
                }
            }
            let colour = if best.is_finite() {
                viridis((best - lo) / (hi - lo))
            } else {
                BLACK
            };
            let o = (((top + y) * fig_w + left + x) * 3) as usize;
            rgb[o..o + 3].copy_from_slice(&[colour.0, colour.1, colour.2]);
        }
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

    #[test]
    fn axes_keep_the_voxels_aspect_and_a_shrunk_axis_keeps_its_maxima() {
        // 4 columns of voxels 200 times as wide as deep, one bright row among 200: 120 screen
        // rows for 200 map rows.
        let (width, height) = (4, 200);
        let mut values = vec![0.0; width * height];
        for v in &mut values[101 * width..102 * width] {
            *v = 1.0;
        }
        let axes = MapAxes {
            x_label: "x (m)",
            x_range: [0.0, 0.3],
            y_label: "z (m)",
            y_range: [0.0, 1.99],
            pixel_aspect: 0.005,
        };
        let fig = map_figure_with_axes(
            &values,
            None,
            width,
            height,
            [0.0, 1.0],
            "t",
            "",
            Some(&axes),
        )
        .unwrap();
        let (w, h) = fig.size();
        let top = TITLE_HEIGHT + AXIS_LABEL_HEIGHT;
        let (map_w, map_h) = (w - LEFT_MARGIN - BAR_STRIP, h - top - BOTTOM_MARGIN);
        // Screen height over width: the extents' ratio, 200 x 0.005 over 4.
        let ratio = f64::from(map_h) / f64::from(map_w);
        assert!((ratio - 200.0 * 0.005 / 4.0).abs() < 0.01, "{ratio}");
        // The bright row survives the shrink: some screen row in the map is viridis' top.
        let bright = (0..map_h).any(|y| {
            let o = (((top + y) * w + LEFT_MARGIN + map_w / 2) * 3) as usize;
            fig.pixels()[o..o + 3] == [253, 231, 37]
        });
        assert!(bright, "the bright row was dropped");
        let bad = MapAxes {
            pixel_aspect: f64::NAN,
            ..axes.clone()
        };
        assert!(
            map_figure_with_axes(&values, None, width, height, [0.0, 1.0], "", "", Some(&bad))
                .is_err()
        );
    }
}
