//! Time of flight: from a transient cube (a histogram of arrival times per pixel) to a range
//! image and a reflectance image, the flash-LiDAR half of ToF-CLIP.
//!
//! A co-located pulsed source and sensor see a surface at range `r` after `t = 2 r / c`; a pixel's
//! transient `h(t)` peaks there (blurred by the pulse and the sensor's temporal response), and
//! its integral is the return's energy (reflectance times the `1/r^2` fall-off; see
//! [`RangeImage::reflectance`]). [`sub_bin_peak`] places the peak between bins;
//! [`range_image`] does it for every pixel of a cube. [`simulate_transient`] renders the
//! transient of a [`FlashScene`] from ray and pulse geometry.

mod flash_scene;
mod peak;
mod pulse;
mod range_image;

pub use flash_scene::{
    simulate_transient, trace_returns, FlashScene, FlashSource, Patch, Return, TransientParams,
    MAX_SUPERSAMPLE,
};
pub use peak::{sub_bin_peak, Peak, PeakInterpolation};
pub use pulse::PulseKernel;
pub use range_image::{range_image, range_image_of_bins, RangeImage, RangeImageParams};
