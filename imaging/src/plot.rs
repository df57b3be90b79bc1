//! A small raster plotter for speed-versus-accuracy figures: scatter panels with a logarithmic
//! time axis, a marked Pareto front and a legend, written as an RGB PNG (no plotting dependency).

use std::path::Path;

use crate::io::{write_atomically, IoError};

/// An RGB colour.
pub type Rgb = [u8; 3];

/// 3 x 5 glyphs, rows top to bottom, 3 bits per row (bit 2 = left column).
fn glyph(c: char) -> [u8; 5] {
    match c.to_ascii_uppercase() {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 7, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 1, 1],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'A' => [2, 5, 7, 5, 5],
        'B' => [6, 5, 6, 5, 6],
        'C' => [3, 4, 4, 4, 3],
        'D' => [6, 5, 5, 5, 6],
        'E' => [7, 4, 6, 4, 7],
        'F' => [7, 4, 6, 4, 4],
        'G' => [3, 4, 5, 5, 3],
        'H' => [5, 5, 7, 5, 5],
        'I' => [7, 2, 2, 2, 7],
        'J' => [1, 1, 1, 5, 2],
        'K' => [5, 5, 6, 5, 5],
        'L' => [4, 4, 4, 4, 7],
        'M' => [5, 7, 7, 5, 5],
        'N' => [6, 5, 5, 5, 5],
        'O' => [2, 5, 5, 5, 2],
        'P' => [6, 5, 6, 4, 4],
        'Q' => [2, 5, 5, 6, 3],
        'R' => [6, 5, 6, 5, 5],
        'S' => [3, 4, 2, 1, 6],
        'T' => [7, 2, 2, 2, 2],
        'U' => [5, 5, 5, 5, 7],
        'V' => [5, 5, 5, 5, 2],
        'W' => [5, 5, 7, 7, 5],
        'X' => [5, 5, 2, 5, 5],
        'Y' => [5, 5, 2, 2, 2],
        'Z' => [7, 1, 2, 4, 7],
        '.' => [0, 0, 0, 0, 2],
        '-' => [0, 0, 7, 0, 0],
        '+' => [0, 2, 7, 2, 0],
        '(' => [1, 2, 2, 2, 1],
        ')' => [4, 2, 2, 2, 4],
        '/' => [1, 1, 2, 4, 4],
        ':' => [0, 2, 0, 2, 0],
        '%' => [5, 1, 2, 4, 5],
        '=' => [0, 7, 0, 7, 0],
        '_' => [0, 0, 0, 0, 7],
        _ => [0; 5],
    }
}

/// A white RGB canvas with lines, markers and 3 x 5 text.
#[derive(Debug, Clone)]
pub struct Canvas {
    width: usize,
    height: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    /// A white `width x height` canvas.
    pub fn new(width: usize, height: usize) -> Self {
        Canvas {
            width,
            height,
            rgb: vec![255; width * height * 3],
        }
    }

    /// Sets one pixel (ignored outside the canvas).
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = (y as usize * self.width + x as usize) * 3;
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// A straight line (Bresenham), `thick` pixels wide.
    pub fn line(&mut self, (x0, y0): (i64, i64), (x1, y1): (i64, i64), c: Rgb, thick: i64) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
        let (mut x, mut y, mut err) = (x0, y0, dx + dy);
        loop {
            for ox in 0..thick {
                for oy in 0..thick {
                    self.set(x + ox - thick / 2, y + oy - thick / 2, c);
                }
            }
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// A marker of half-size `r` at `(x, y)`: a disc or a square, filled or as an outline.
    pub fn marker(&mut self, (x, y): (i64, i64), r: i64, c: Rgb, square: bool, filled: bool) {
        for oy in -r..=r {
            for ox in -r..=r {
                let inside = square || ox * ox + oy * oy <= r * r;
                let edge = if square {
                    ox.abs() == r || oy.abs() == r
                } else {
                    ox * ox + oy * oy > (r - 1) * (r - 1)
                };
                if inside && (filled || edge) {
                    self.set(x + ox, y + oy, c);
                }
            }
        }
    }

    /// Text at `(x, y)` (top left), glyphs scaled by `scale`.
    pub fn text(&mut self, (x, y): (i64, i64), s: &str, c: Rgb, scale: i64) {
        for (k, ch) in s.chars().enumerate() {
            let g = glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for col in 0..3 {
                    if bits >> (2 - col) & 1 == 1 {
                        for oy in 0..scale {
                            for ox in 0..scale {
                                self.set(
                                    x + (k as i64 * 4 + col) * scale + ox,
                                    y + row as i64 * scale + oy,
                                    c,
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    /// Width of `s` in pixels at `scale`.
    pub fn text_width(s: &str, scale: i64) -> i64 {
        s.chars().count() as i64 * 4 * scale
    }

    /// Writes the canvas as an 8-bit RGB PNG (atomically).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn write_png(&self, path: &Path) -> Result<(), IoError> {
        let (w, h) = (self.width as u32, self.height as u32);
        write_atomically(path, |out| {
            let mut encoder = png::Encoder::new(out, w, h);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
            writer
                .write_image_data(&self.rgb)
                .map_err(std::io::Error::other)?;
            writer.finish().map_err(std::io::Error::other)
        })
    }

    /// The RGB bytes, row-major.
    pub fn pixels(&self) -> &[u8] {
        &self.rgb
    }
}

/// One point of a [`ScatterPanel`].
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Seconds (drawn on a log axis; must be positive).
    pub seconds: f64,
    /// Quality, dB.
    pub value: f64,
    /// Fill colour (one per method).
    pub colour: Rgb,
    /// Square (true) or disc marker.
    pub square: bool,
    /// Filled (true) or outline marker.
    pub filled: bool,
    /// On the Pareto front (joined by the front line).
    pub pareto: bool,
}

/// One panel: a title and its points.
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterPanel {
    /// Drawn above the panel.
    pub title: String,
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

/// Draws the panels side by side (log time axis, dB axis, Pareto front as a black line) with a
/// legend of `(label, colour)` entries and marker notes at the bottom.
pub fn scatter_figure(panels: &[ScatterPanel], legend: &[(String, Rgb)], notes: &str) -> Canvas {
    let (pw, ph, margin, top, bottom) = (520i64, 380i64, 70i64, 40i64, 110i64);
    let width = (panels.len().max(1) as i64) * (pw + margin) + margin / 2;
    let height = top + ph + bottom;
    let mut cv = Canvas::new(width as usize, height as usize);
    let black = [0, 0, 0];
    let grey = [200, 200, 200];
    for (k, panel) in panels.iter().enumerate() {
        let x0 = margin + k as i64 * (pw + margin);
        let y0 = top;
        let pts: Vec<&Point> = panel
            .points
            .iter()
            .filter(|p| p.seconds > 0.0 && p.value.is_finite())
            .collect();
        let (mut tmin, mut tmax) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut vmin, mut vmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &pts {
            tmin = tmin.min(p.seconds.log10());
            tmax = tmax.max(p.seconds.log10());
            vmin = vmin.min(p.value);
            vmax = vmax.max(p.value);
        }
        if !tmin.is_finite() {
            (tmin, tmax, vmin, vmax) = (-3.0, 0.0, 0.0, 1.0);
        }
        let (tlo, thi) = (tmin.floor(), tmax.ceil().max(tmin.floor() + 1.0));
        let (vlo, vhi) = ((vmin - 1.0).floor(), (vmax + 1.0).ceil());
        let px = |t: f64| x0 + ((t.log10() - tlo) / (thi - tlo) * pw as f64).round() as i64;
        let py = |v: f64| y0 + ph - ((v - vlo) / (vhi - vlo) * ph as f64).round() as i64;
        // Grid and ticks.
        let mut e = tlo;
        while e <= thi + 1e-9 {
            let x = px(10f64.powf(e));
            cv.line((x, y0), (x, y0 + ph), grey, 1);
            let label = if e >= 0.0 {
                format!("{}", 10f64.powf(e))
            } else {
                format!("{:.*}", (-e) as usize, 10f64.powf(e))
            };
            cv.text(
                (x - Canvas::text_width(&label, 2) / 2, y0 + ph + 8),
                &label,
                black,
                2,
            );
            e += 1.0;
        }
        let step = ((vhi - vlo) / 6.0).ceil().max(1.0);
        let mut v = vlo;
        while v <= vhi + 1e-9 {
            let y = py(v);
            cv.line((x0, y), (x0 + pw, y), grey, 1);
            let label = format!("{v:.0}");
            cv.text(
                (x0 - Canvas::text_width(&label, 2) - 6, y - 5),
                &label,
                black,
                2,
            );
            v += step;
        }
        cv.line((x0, y0), (x0, y0 + ph), black, 2);
        cv.line((x0, y0 + ph), (x0 + pw, y0 + ph), black, 2);
        cv.text((x0, y0 - 26), &panel.title, black, 3);
        cv.text((x0 + pw / 2 - 60, y0 + ph + 26), "TIME S (LOG)", black, 2);
        cv.text((x0 - 62, y0 - 12), "PSNR DB", black, 2);
        // Pareto front.
        let mut front: Vec<&&Point> = pts.iter().filter(|p| p.pareto).collect();
        front.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
        for w in front.windows(2) {
            cv.line(
                (px(w[0].seconds), py(w[0].value)),
                (px(w[1].seconds), py(w[1].value)),
                black,
                2,
            );
        }
        for p in &pts {
            cv.marker(
                (px(p.seconds), py(p.value)),
                5,
                p.colour,
                p.square,
                p.filled,
            );
            if p.pareto {
                cv.marker((px(p.seconds), py(p.value)), 8, black, false, false);
            }
        }
    }
    let mut x = margin;
    let y = top + ph + 56;
    for (label, colour) in legend {
        cv.marker((x + 6, y + 5), 6, *colour, true, true);
        cv.text((x + 18, y), label, black, 2);
        x += 18 + Canvas::text_width(label, 2) + 24;
    }
    cv.text((margin, y + 26), notes, black, 2);
    cv
}
