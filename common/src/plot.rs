//! Speed-versus-accuracy figures drawn with `plotters`: scatter panels with a logarithmic time
//! axis, axis labels with units, a marked Pareto front and a legend, rendered into an RGB buffer
//! and written as a PNG. Text uses DejaVu Sans embedded in the binary (the `dejavu` crate), so no
//! system font is needed.

use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

use crate::io::{write_atomically, IoError};
use crate::ImagingError;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// The font family every figure uses, registered once from the embedded DejaVu Sans.
pub(crate) const FONT: &str = "sans-serif";

/// Width and height of one panel, pixels.
const PANEL_SIZE: (u32, u32) = (560, 440);

/// Height of the strip under the panels for the marker notes, pixels.
const NOTES_HEIGHT: u32 = 34;

pub(crate) fn font_ready() -> Result<(), ImagingError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| register_font(FONT, FontStyle::Normal, dejavu::sans::regular()).is_ok());
    if ok {
        Ok(())
    } else {
        Err(ImagingError::invalid(
            "font",
            "DejaVu Sans",
            "the embedded font could not be registered",
        ))
    }
}

/// A rendered figure: RGB bytes, row-major.
#[derive(Debug, Clone)]
pub struct Figure {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Figure {
    /// A figure of `width x height` RGB pixels, row-major.
    pub(crate) fn from_rgb(width: u32, height: u32, rgb: Vec<u8>) -> Self {
        Figure { width, height, rgb }
    }

    /// Writes the figure as an 8-bit RGB PNG (atomically).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_png(&self, path: &Path) -> Result<(), IoError> {
        write_atomically(path, |out| {
            let mut encoder = png::Encoder::new(out, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
            writer
                .write_image_data(&self.rgb)
                .map_err(std::io::Error::other)?;
            writer.finish().map_err(std::io::Error::other)
        })
    }

    /// `figures` side by side, top-aligned, on white.
    ///
    /// # Errors
    /// No figure.
    pub fn side_by_side(figures: &[Figure]) -> Result<Figure, ImagingError> {
        if figures.is_empty() {
            return Err(ImagingError::invalid(
                "figures",
                0,
                "needs at least one figure",
            ));
        }
        let width: u32 = figures.iter().map(|f| f.width).sum();
        let height = figures.iter().map(|f| f.height).max().unwrap_or(0);
        let mut rgb = vec![255u8; (width * height * 3) as usize];
        let mut x0 = 0usize;
        for f in figures {
            let w = f.width as usize;
            for (row, line) in f.rgb.chunks_exact(w * 3).enumerate() {
                let start = (row * width as usize + x0) * 3;
                rgb[start..start + w * 3].copy_from_slice(line);
            }
            x0 += w;
        }
        Ok(Figure::from_rgb(width, height, rgb))
    }

    /// The RGB bytes, row-major.
    pub fn pixels(&self) -> &[u8] {
        &self.rgb
    }

    /// `(width, height)` in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}

/// One point of a [`ScatterPanel`].
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Seconds (drawn on a log axis; must be positive).
    pub seconds: f64,
    /// Quality, in the unit of the panel's y axis.
    pub value: f64,
    /// Fill colour (one per method).
    pub colour: Rgb,
    /// Square (true) or disc marker.
    pub square: bool,
    /// Filled (true) or outline marker.
    pub filled: bool,
    /// On the Pareto front (ringed and joined by the front line).
    pub pareto: bool,
}

/// One panel: a title, axis labels with units, and its points.
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterPanel {
    /// Drawn above the panel.
    pub title: String,
    /// The x axis label (the axis is logarithmic), with its unit, for example `"time per solve (s)"`.
    pub x_label: String,
    /// The y axis label, with its unit, for example `"PSNR (dB)"`.
    pub y_label: String,
    /// The points.
    pub points: Vec<Point>,
}

/// Indices of the Pareto-optimal points of `(seconds, value)` pairs: no other point is both at
/// least as fast and at least as good, and strictly better in one of the two.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            let (ti, vi) = points[i];
            !points
                .iter()
                .enumerate()
                .any(|(j, &(tj, vj))| j != i && tj <= ti && vj >= vi && (tj < ti || vj > vi))
        })
        .collect()
}

fn colour(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

pub(crate) fn draw_error<E: std::fmt::Debug>(e: E) -> ImagingError {
    ImagingError::invalid("figure", "drawing", format!("{e:?}"))
}

/// The axis ranges of a panel: whole decades of seconds; values spanning 5 or more (dB) to whole
/// units with a margin of 1, smaller spans (relative errors) with a margin of a tenth of the span,
/// not below 0 when no value is.
fn ranges(points: &[&Point]) -> ((f64, f64), (f64, f64)) {
    let (mut tmin, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        tmin = tmin.min(p.seconds);
        tmax = tmax.max(p.seconds);
        vmin = vmin.min(p.value);
        vmax = vmax.max(p.value);
    }
    if !tmin.is_finite() {
        return ((1e-3, 1.0), (0.0, 1.0));
    }
    let lo = 10f64.powf(tmin.log10().floor());
    let hi = 10f64.powf(tmax.log10().ceil()).max(lo * 10.0);
    let span = vmax - vmin;
    let values = if span >= 5.0 {
        ((vmin - 1.0).floor(), (vmax + 1.0).ceil())
    } else {
        let pad = 0.1 * span.max(0.1);
        let low = if vmin >= 0.0 {
            (vmin - pad).max(0.0)
        } else {
            vmin - pad
        };
        (low, vmax + pad)
    };
    ((lo, hi), values)
}

fn draw_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    panel: &ScatterPanel,
) -> Result<(), ImagingError> {
    let points: Vec<&Point> = panel
        .points
        .iter()
        .filter(|p| p.seconds > 0.0 && p.value.is_finite())
        .collect();
    let ((tlo, thi), (vlo, vhi)) = ranges(&points);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, (FONT, 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d((tlo..thi).log_scale(), vlo..vhi)
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc(&panel.x_label)
        .y_desc(&panel.y_label)
        .x_label_formatter(&|t| format!("{t:e}"))
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .draw()
        .map_err(draw_error)?;
    let mut front: Vec<&&Point> = points.iter().filter(|p| p.pareto).collect();
    front.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
    if !front.is_empty() {
        chart
            .draw_series(LineSeries::new(
                front.iter().map(|p| (p.seconds, p.value)),
                BLACK.stroke_width(2),
            ))
            .map_err(draw_error)?;
    }
    for p in &points {
        let style = if p.filled {
            colour(p.colour).filled()
        } else {
            colour(p.colour).stroke_width(2)
        };
        let at = (p.seconds, p.value);
        if p.square {
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(at) + Rectangle::new([(-5, -5), (5, 5)], style),
                ))
                .map_err(draw_error)?;
        } else {
            chart
                .draw_series(std::iter::once(Circle::new(at, 5, style)))
                .map_err(draw_error)?;
        }
        if p.pareto {
            chart
                .draw_series(std::iter::once(Circle::new(at, 9, BLACK.stroke_width(1))))
                .map_err(draw_error)?;
        }
    }
    Ok(())
}

/// Width of the legend's strip right of the panels, pixels.
const LEGEND_WIDTH: u32 = 190;

/// The legend in its own strip: the Pareto front's line, then a filled square per method.
fn draw_legend(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    legend: &[(String, Rgb)],
) -> Result<(), ImagingError> {
    let font = (FONT, 13).into_font().color(&BLACK);
    let (x, mut y) = (8, 48);
    area.draw(&PathElement::new(
        vec![(x, y), (x + 16, y)],
        BLACK.stroke_width(2),
    ))
    .map_err(draw_error)?;
    area.draw(&Text::new("Pareto front", (x + 24, y - 7), font.clone()))
        .map_err(draw_error)?;
    for (name, c) in legend {
        y += 20;
        area.draw(&Rectangle::new(
            [(x + 3, y - 5), (x + 13, y + 5)],
            colour(*c).filled(),
        ))
        .map_err(draw_error)?;
        area.draw(&Text::new(name.clone(), (x + 24, y - 7), font.clone()))
            .map_err(draw_error)?;
    }
    Ok(())
}

/// Draws the panels side by side (log time axis, value axis, labels with units, the Pareto front
/// as a black line through ringed points), with one legend of `(label, colour)` method entries
/// in a strip to the right of the panels (outside them, so that it hides no point) and `notes`
/// (what the marker shapes mean) under the panels.
///
/// # Errors
/// A drawing failure (the embedded font could not be registered).
pub fn scatter_figure(
    panels: &[ScatterPanel],
    legend: &[(String, Rgb)],
    notes: &str,
) -> Result<Figure, ImagingError> {
    font_ready()?;
    let panels_width = PANEL_SIZE.0 * panels.len().max(1) as u32;
    let width = panels_width + LEGEND_WIDTH;
    let height = PANEL_SIZE.1 + NOTES_HEIGHT;
    let mut rgb = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let (plots, strip) = root.split_vertically(PANEL_SIZE.1);
        let (plots, key) = plots.split_horizontally(panels_width);
        let areas = plots.split_evenly((1, panels.len().max(1)));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel)?;
        }
        draw_legend(&key, legend)?;
        strip
            .draw(&Text::new(
                notes,
                (12, 8),
                (FONT, 14).into_font().color(&BLACK),
            ))
            .map_err(draw_error)?;
        root.present().map_err(draw_error)?;
    }
    Ok(Figure { width, height, rgb })
}
