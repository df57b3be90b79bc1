//! Flags that do not go together are usage errors: exit status 2, a message that names the
//! flags and the rule, the subcommand's usage line (or, for a value out of range, the flag),
//! and nothing read or written (every input
//! below is a file that does not exist, so a check that ran after reading would report that
//! instead).

use crate::common::run_clip;

#[test]
fn flags_that_do_not_go_together_exit_2_before_any_file_is_read() {
    let out = std::env::temp_dir().join(format!("clip-usage-{}", std::process::id()));
    let out = out.to_str().unwrap();
    let cases: &[(&[&str], &str, &str)] = &[
        (
            &["calibrate", "--views", "1", "--out", out],
            "at least 3",
            "--views",
        ),
        (
            &[
                "denoise",
                "--prior",
                "tv",
                "--input",
                "missing.npy",
                "--out",
                "o.npy",
            ],
            "--prior tv needs --sigma",
            "clip denoise",
        ),
        (
            &[
                "denoise",
                "--prior",
                "bm3d",
                "--input",
                "missing.npy",
                "--out",
                "o.npy",
            ],
            "--prior bm3d needs --sigma",
            "clip denoise",
        ),
        (
            &[
                "denoise",
                "--prior",
                "wavelet",
                "--cycle-spins",
                "4",
                "--input",
                "missing.npy",
                "--out",
                "o.npy",
            ],
            "--cycle-spins above 1 needs --sigma",
            "clip denoise",
        ),
        (
            &[
                "denoise",
                "--prior",
                "wavelet",
                "--wavelet",
                "db3",
                "--sigma",
                "0.1",
                "--input",
                "missing.npy",
                "--out",
                "o.npy",
            ],
            "haar, db2, db4, db8, sym4",
            "--wavelet",
        ),
        (
            &[
                "denoise",
                "--prior",
                "tv",
                "--sigma",
                "0.1",
                "--levels",
                "3",
                "--input",
                "missing.npy",
                "--out",
                "o.npy",
            ],
            "--levels is an option of --prior wavelet; --prior tv would ignore it",
            "clip denoise",
        ),
        (
            &[
                "denoise",
                "--prior",
                "bm3d",
                "--sigma",
                "0.1",
                "--anisotropic",
                "--input",
                "missing.npy",
                "--out",
                "o.npy",
            ],
            "--anisotropic is an option of --prior tv; --prior bm3d would ignore it",
            "clip denoise",
        ),
        (
            &[
                "denoise",
                "--prior",
                "wavelet",
                "--data-range",
                "255",
                "--input",
                "missing.npy",
                "--out",
                "o.npy",
            ],
            "--data-range is an option of --prior bm3d; --prior wavelet would ignore it",
            "clip denoise",
        ),
        (&["nlos", "--out", out], "--input", "clip nlos"),
        (&["nlos", "--input", "missing.mat"], "--out", "clip nlos"),
        (
            &[
                "tof",
                "reconstruct",
                "--solver",
                "fista",
                "--prior",
                "tv",
                "--input",
                "missing",
                "--out",
                out,
            ],
            "--solver fista --prior tv: a stack or cube takes pdhg or admm",
            "clip tof reconstruct",
        ),
        (
            &[
                "tof",
                "reconstruct",
                "--prior",
                "wavelet",
                "--input",
                "missing",
                "--out",
                out,
            ],
            "--solver pdhg --prior wavelet",
            "clip tof reconstruct",
        ),
        (
            &[
                "tof",
                "reconstruct",
                "--solver",
                "fista",
                "--prior",
                "tv-nonneg",
                "--input",
                "missing",
                "--out",
                out,
            ],
            "--solver fista --prior tv-nonneg",
            "clip tof reconstruct",
        ),
        (
            &["demo", "--compare-cold", "--out", out],
            "--refocus per-depth",
            "clip demo",
        ),
    ];
    for (args, needle, usage) in cases {
        let (code, msg) = run_clip(args);
        assert_eq!(code, 2, "{args:?}: {msg}");
        assert!(msg.contains(needle), "{args:?}: no {needle:?} in {msg}");
        assert!(msg.contains(usage), "{args:?}: no {usage:?} in {msg}");
        assert!(!msg.contains("No such file"), "{args:?} read a file: {msg}");
        assert!(!std::path::Path::new(out).exists(), "{args:?} wrote {out}");
    }
    // The method check follows the solver: the adjoint path takes any prior flag.
    let (code, msg) = run_clip(&[
        "tof",
        "reconstruct",
        "--method",
        "adjoint",
        "--prior",
        "wavelet",
        "--input",
        "missing",
        "--out",
        out,
    ]);
    assert_eq!(code, 1, "{msg}");
    assert!(msg.contains("missing"), "{msg}");
}
