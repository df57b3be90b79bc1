//! `clip denoise` at the edges of its interface: a 0-d array, negative and out-of-range flag
//! values, the exit statuses (2 usage, 1 runtime failure, 130 interrupted), an unbounded number of
//! cycle spins, and the temporary files of an interrupted or killed run.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use clip::imaging::io::{write_npy, ArrayData, ElementType};

use common::run_clip as clip;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clip-sig-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The bytes `np.save` writes for `np.float64(3)`: a version 1.0 header with `shape: ()`.
fn scalar_npy() -> Vec<u8> {
    let mut header = b"{'descr': '<f8', 'fortran_order': False, 'shape': (), }".to_vec();
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(b' ');
    }
    header.push(b'\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header);
    bytes.extend(3.0f64.to_le_bytes());
    bytes
}

fn image(d: &Path, n: usize) -> PathBuf {
    let path = d.join(format!("in{n}.npy"));
    let data = (0..n * n)
        .map(|k| ((k * 7919) % 101) as f64 / 100.0)
        .collect();
    write_npy(
        &path,
        &ArrayData::new([n, n], data, ElementType::F64).unwrap(),
    )
    .unwrap();
    path
}

fn temporaries(d: &Path) -> Vec<String> {
    std::fs::read_dir(d)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("tmp"))
        .collect()
}

#[test]
fn a_scalar_array_is_refused_for_every_prior() {
    let d = dir("scalar");
    let scalar = d.join("s.npy");
    std::fs::write(&scalar, scalar_npy()).unwrap();
    for prior in ["tv", "wavelet", "bm3d"] {
        let out = d.join("o.npy");
        let (code, text) = clip(&[
            "denoise",
            "--prior",
            prior,
            "--sigma",
            "0.1",
            "--input",
            p(&scalar),
            "--out",
            p(&out),
            "--quiet",
        ]);
        assert_eq!(code, 1, "{prior}: {text}");
        assert!(text.contains("0-d"), "{prior}: {text}");
        assert!(!text.contains("panicked"), "{prior}: {text}");
        assert!(!out.exists());
    }
}

#[test]
fn every_bad_flag_value_is_a_usage_error_that_names_it() {
    let d = dir("flags");
    let input = image(&d, 16);
    let out = d.join("o.npy");
    for (prior, extra, flag) in [
        ("tv", vec!["--iters", "-1"], "--iters"),
        ("tv", vec!["--eps", "-1"], "--eps"),
        ("tv", vec!["--weight", "-1"], "--weight"),
        ("wavelet", vec!["--levels", "0"], "at least 1"),
        ("wavelet", vec!["--cycle-spins", "-3"], "--cycle-spins"),
        ("bm3d", vec!["--data-range", "-1"], "--data-range"),
    ] {
        let mut args = vec![
            "denoise",
            "--prior",
            prior,
            "--sigma",
            "0.1",
            "--input",
            p(&input),
            "--out",
            p(&out),
            "--quiet",
        ];
        args.extend(&extra);
        let (code, text) = clip(&args);
        assert_eq!(code, 2, "{extra:?}: {text}");
        assert!(text.contains(flag), "{extra:?}: {text}");
        assert!(!text.contains("unexpected argument"), "{extra:?}: {text}");
        assert!(!out.exists());
    }
    // --sigma -1 reads the same way, and a huge sigma is printed as a number, not 309 digits.
    let (code, text) = clip(&[
        "denoise",
        "--prior",
        "tv",
        "--sigma",
        "-1",
        "--input",
        p(&input),
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--sigma"), "{text}");
    let (_, text) = clip(&[
        "denoise",
        "--prior",
        "tv",
        "--sigma",
        "1e308",
        "--input",
        p(&input),
        "--out",
        p(&out),
        "--quiet",
    ]);
    assert!(!text.contains("00000000000000000000"), "{text}");
    assert!(!text.contains("panicked"), "{text}");
    // A runtime failure (a missing file) is status 1.
    let (code, text) = clip(&[
        "denoise",
        "--prior",
        "tv",
        "--sigma",
        "0.1",
        "--input",
        "/nonexistent/x.npy",
        "--out",
        p(&out),
    ]);
    assert_eq!(code, 1, "{text}");
}

#[test]
fn cycle_spins_beyond_the_distinct_shifts_are_refused() {
    let d = dir("spins");
    let input = image(&d, 32);
    let out = d.join("o.npy");
    let (code, text) = clip(&[
        "denoise",
        "--prior",
        "wavelet",
        "--sigma",
        "0.1",
        "--levels",
        "2",
        "--method",
        "visu",
        "--boundary",
        "periodic",
        "--cycle-spins",
        "1000",
        "--input",
        p(&input),
        "--out",
        p(&out),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("at most 4"), "{text}");
    assert!(!out.exists());
}

#[test]
fn an_interrupted_run_leaves_no_temporaries_and_the_next_run_removes_a_killed_ones() {
    let d = dir("kill");
    let input = image(&d, 256);
    let out = d.join("o.npy");
    for signal in ["TERM", "INT"] {
        // A long TV run (no early stop), interrupted while it works.
        let mut child = Command::new(env!("CARGO_BIN_EXE_clip"))
            .args([
                "denoise",
                "--prior",
                "tv",
                "--sigma",
                "0.1",
                "--eps",
                "0",
                "--iters",
                "1000000",
                "--input",
                p(&input),
                "--out",
                p(&out),
                "--quiet",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(300));
        let killed = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let start = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "SIG{signal} ignored"
            );
            std::thread::sleep(Duration::from_millis(20));
        };
        assert_eq!(status.code(), Some(130), "SIG{signal}");
        assert!(!out.exists());
        assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
    }
    // SIGKILL cannot be handled: a temporary of a process that no longer runs is removed by the
    // next write into the folder.
    let mut gone = Command::new("true").spawn().unwrap();
    let dead = gone.id();
    gone.wait().unwrap();
    let stale = d.join(format!(".o.npy.clip-tmp-{dead}"));
    std::fs::write(&stale, b"half an array").unwrap();
    let small = image(&d, 16);
    let (code, text) = clip(&[
        "denoise",
        "--prior",
        "tv",
        "--sigma",
        "0.1",
        "--input",
        p(&small),
        "--out",
        p(&out),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{text}");
    assert!(out.exists());
    assert!(!stale.exists(), "the killed run's temporary is still there");
    assert!(temporaries(&d).is_empty(), "{:?}", temporaries(&d));
}
