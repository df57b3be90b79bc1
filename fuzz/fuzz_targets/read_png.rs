//! Fuzz target: the PNG reader must return `Ok` or a typed error for any bytes, never panic,
//! abort or allocate without bound.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(a) = clip_common::io::read_png_bytes(data, std::path::Path::new("fuzz.png")) {
        assert_eq!(a.data.len(), a.shape.len(), "data length matches the shape");
        assert!(a.data.iter().all(|v| (0.0..=1.0).contains(v)), "samples in [0, 1]");
    }
});
