//! [`TimeAxis`]: the one time axis of every transient in clip (ToF-CLIP's streak camera, flash
//! LiDAR, NLOS scans and LIFT wall cubes), in seconds, with the speed of light that turns its
//! times into path lengths.
//!
//! Bin `b` is centred at `t_b = t0 + b dt` after the pulse left; light travelling `c t_b` metres
//! arrives in it, so its path length is
//!
//! ```text
//! p_b = c t0 + b (c dt)                (metres)
//! r_b = p_b / 2                        (the range of a co-located source and sensor)
//! ```
//!
//! `c` is the exact [`SPEED_OF_LIGHT`] unless the data follow a published code that uses
//! [`ROUNDED_SPEED_OF_LIGHT`] (the LCT, f-k and LIFT releases): the axis carries the value it
//! was built with, so the path lengths agree with the data's own to the bit.

use clip_operators::physics::{ROUNDED_SPEED_OF_LIGHT, SPEED_OF_LIGHT};
use clip_operators::ParameterError;
use serde::{Deserialize, Serialize};

/// The time axis of a transient: `bins` bins of `dt_s` seconds, bin `b` centred at
/// `t0_s + b dt_s` after the pulse left, and the speed of light its path lengths use (see the
/// [module documentation](self)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TimeAxis {
    /// Number of bins.
    pub bins: usize,
    /// Bin width, seconds.
    pub dt_s: f64,
    /// Centre of bin 0, seconds after the pulse left.
    pub t0_s: f64,
    /// The speed of light that turns times into path lengths, m/s: [`SPEED_OF_LIGHT`], or
    /// [`ROUNDED_SPEED_OF_LIGHT`] for data that follow the published codes.
    #[serde(default = "exact_speed_of_light")]
    pub speed_of_light: f64,
}

/// serde's default for files written before the axis carried its speed of light.
fn exact_speed_of_light() -> f64 {
    SPEED_OF_LIGHT
}

impl TimeAxis {
    /// The checked axis of `bins` bins of `dt_s` seconds from `t0_s`, with the exact speed of
    /// light.
    ///
    /// # Errors
    /// No bins (an empty time window), a bin width that is not positive and finite, or a `t0_s`
    /// that is not finite.
    pub fn new(bins: usize, dt_s: f64, t0_s: f64) -> Result<Self, ParameterError> {
        let axis = TimeAxis {
            bins,
            dt_s,
            t0_s,
            speed_of_light: SPEED_OF_LIGHT,
        };
        axis.check()?;
        Ok(axis)
    }

    /// The checked axis whose bins hold paths of `first_path_m + b bin_m` metres, at the speed
    /// of light `speed_of_light` (NLOS data, LIFT's wall cubes: `bin_m` is their `c dt`).
    ///
    /// # Errors
    /// No bins, a bin path that is not positive and finite, a first path that is not finite, or
    /// a speed of light that is not positive and finite.
    pub fn from_path_lengths(
        bins: usize,
        bin_m: f64,
        first_path_m: f64,
        speed_of_light: f64,
    ) -> Result<Self, ParameterError> {
        if !(speed_of_light > 0.0 && speed_of_light.is_finite()) {
            return Err(ParameterError::new(
                "speed of light",
                speed_of_light,
                "must be positive and finite (m/s)",
            ));
        }
        if !(bin_m > 0.0 && bin_m.is_finite()) {
            return Err(ParameterError::new(
                "bin",
                bin_m,
                "must be positive (metres of path)",
            ));
        }
        if !first_path_m.is_finite() {
            return Err(ParameterError::new(
                "first path",
                first_path_m,
                "must be finite",
            ));
        }
        let axis = TimeAxis {
            bins,
            dt_s: bin_m / speed_of_light,
            t0_s: first_path_m / speed_of_light,
            speed_of_light,
        };
        axis.check()?;
        Ok(axis)
    }

    /// The axis whose bins cover the ranges `near_m..far_m` (round trips of a co-located flash)
    /// with `bins` bins, at the exact speed of light; bin 0 is centred half a bin past `near_m`.
    ///
    /// # Errors
    /// Zero bins, or ranges that are not `0 <= near < far` and finite.
    pub fn covering(near_m: f64, far_m: f64, bins: usize) -> Result<Self, ParameterError> {
        if bins == 0 || !(near_m >= 0.0 && far_m > near_m && far_m.is_finite()) {
            return Err(ParameterError::new(
                "range window",
                format!("{near_m}..{far_m} m in {bins} bins"),
                "needs 0 <= near < far, finite, and at least one bin",
            ));
        }
        let dt_s = 2.0 * (far_m - near_m) / SPEED_OF_LIGHT / bins as f64;
        Ok(TimeAxis {
            bins,
            dt_s,
            t0_s: 2.0 * near_m / SPEED_OF_LIGHT + 0.5 * dt_s,
            speed_of_light: SPEED_OF_LIGHT,
        })
    }

    /// The same bins with path lengths at `speed_of_light` (the times are kept).
    pub fn with_speed_of_light(self, speed_of_light: f64) -> Self {
        TimeAxis {
            speed_of_light,
            ..self
        }
    }

    /// The same axis at the published codes' [`ROUNDED_SPEED_OF_LIGHT`].
    pub fn rounded(self) -> Self {
        self.with_speed_of_light(ROUNDED_SPEED_OF_LIGHT)
    }

    /// `Err` unless there is a bin, `dt_s` is positive and finite, `t0_s` is finite and so is
    /// a positive speed of light.
    ///
    /// # Errors
    /// The first of those that fails, naming the field.
    pub fn check(&self) -> Result<(), ParameterError> {
        if self.bins == 0 {
            return Err(ParameterError::new(
                "time bins",
                self.bins,
                "the time window is empty",
            ));
        }
        Self::check_seconds(self.dt_s, self.t0_s)?;
        if !(self.speed_of_light > 0.0 && self.speed_of_light.is_finite()) {
            return Err(ParameterError::new(
                "speed of light",
                self.speed_of_light,
                "must be positive and finite (m/s)",
            ));
        }
        Ok(())
    }

    /// `Err` unless the bin width `dt_s` is positive and finite and bin 0's time `t0_s` is finite
    /// (the seconds of an axis whose bins another array gives, such as a range image's cube).
    ///
    /// # Errors
    /// The first that fails, named `dt_s` or `t0_s`.
    pub fn check_seconds(dt_s: f64, t0_s: f64) -> Result<(), ParameterError> {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return Err(ParameterError::new(
                "dt_s",
                dt_s,
                "must be positive and finite",
            ));
        }
        if !t0_s.is_finite() {
            return Err(ParameterError::new("t0_s", t0_s, "must be finite"));
        }
        Ok(())
    }

    /// The path length per bin, `c dt` metres.
    pub fn bin_m(&self) -> f64 {
        self.speed_of_light * self.dt_s
    }

    /// The path length of bin 0's centre, `c t0` metres.
    pub fn first_path_m(&self) -> f64 {
        self.speed_of_light * self.t0_s
    }

    /// The path length of bin `b`'s centre, `c t0 + b c dt` metres.
    pub fn path_of_bin(&self, b: f64) -> f64 {
        self.first_path_m() + b * self.bin_m()
    }

    /// The round-trip range `c t_b / 2` of bin `b`'s centre, metres (a co-located flash).
    pub fn range_of_bin(&self, b: usize) -> f64 {
        0.5 * self.speed_of_light * (self.t0_s + b as f64 * self.dt_s)
    }

    /// The window of path lengths the bins cover, `[c t0, c t0 + bins c dt)`.
    pub fn path_window(&self) -> std::ops::Range<f64> {
        self.first_path_m()..self.first_path_m() + self.bins as f64 * self.bin_m()
    }

    /// The `bins` bins from bin `first` on (a sub-window of this axis).
    pub fn window(&self, first: usize, bins: usize) -> TimeAxis {
        TimeAxis {
            bins,
            t0_s: self.t0_s + first as f64 * self.dt_s,
            ..*self
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn path_lengths_round_trip_through_seconds() {
        // LIFT's LetterN bin (c dt at 3e8) and a whole-number delay.
        let axis = TimeAxis::from_path_lengths(1016, 0.003_000_6, 12.0 * 0.003_000_6, 3e8).unwrap();
        assert!((axis.bin_m() - 0.003_000_6).abs() <= 1e-18);
        assert!((axis.first_path_m() - 12.0 * 0.003_000_6).abs() <= 1e-16);
        assert!((axis.dt_s - 0.003_000_6 / 3e8).abs() < 1e-27);
        let w = axis.path_window();
        assert!((w.end - w.start - 1016.0 * 0.003_000_6).abs() < 1e-12);
    }

    #[test]
    fn covering_puts_bin_centres_inside_the_range_window() {
        let axis = TimeAxis::covering(0.5, 1.5, 100).unwrap();
        // 100 bins over 1 m of range: 1 cm each, the first centred at 0.505 m.
        assert!((axis.range_of_bin(0) - 0.505).abs() < 1e-12);
        assert!((axis.range_of_bin(99) - 1.495).abs() < 1e-12);
        assert!((axis.path_of_bin(0.0) - 2.0 * 0.505).abs() < 1e-12);
    }

    #[test]
    fn a_sub_window_keeps_the_bins_in_place() {
        let axis = TimeAxis::new(64, 2e-12, 1e-9).unwrap().rounded();
        let w = axis.window(10, 20);
        assert_eq!(w.bins, 20);
        assert!((w.path_of_bin(0.0) - axis.path_of_bin(10.0)).abs() < 1e-15);
        assert_eq!(w.speed_of_light, ROUNDED_SPEED_OF_LIGHT);
    }

    #[test]
    fn bad_axes_are_refused_with_the_field_named() {
        let e = TimeAxis::new(0, 1e-12, 0.0).unwrap_err().to_string();
        assert!(e.contains("empty"), "{e}");
        let e = TimeAxis::new(8, -1e-12, 0.0).unwrap_err().to_string();
        assert!(e.contains("dt_s"), "{e}");
        let e = TimeAxis::new(8, 1e-12, f64::NAN).unwrap_err().to_string();
        assert!(e.contains("t0_s"), "{e}");
        let e = TimeAxis::from_path_lengths(8, 0.0, 0.0, 3e8)
            .unwrap_err()
            .to_string();
        assert!(e.contains("metres of path"), "{e}");
        let e = TimeAxis::from_path_lengths(8, 0.01, 0.0, 0.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("speed of light"), "{e}");
        assert!(TimeAxis::covering(1.0, 0.5, 10).is_err());
        assert!(TimeAxis::covering(0.0, 1.0, 0).is_err());
    }

    #[test]
    fn files_without_a_speed_of_light_read_as_exact() {
        let axis: TimeAxis = serde_json::from_str(r#"{"bins":4,"dt_s":1e-12,"t0_s":0.0}"#).unwrap();
        assert_eq!(axis.speed_of_light, SPEED_OF_LIGHT);
    }
}
