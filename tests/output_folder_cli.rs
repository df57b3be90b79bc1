//! An output folder that cannot be made (a file on its path) fails every command that writes
//! one at once, before any input is read or anything computed, with an error that names the
//! folder the user gave and the file in the way, never the hidden staging folder.

use crate::common::run_clip;

#[test]
fn an_impossible_output_folder_is_refused_first_naming_the_users_path() {
    let dir = std::env::temp_dir().join(format!("clip-out-folder-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, b"not a folder").unwrap();
    let out = file.join("results");
    let out = out.to_str().unwrap();
    // Inputs that do not exist: a check made after reading would report them instead.
    let commands: Vec<Vec<&str>> = vec![
        vec!["demo", "--out", out],
        vec!["lift", "--input", "missing.mat", "--out", out],
        vec!["tof", "simulate", "--out", out],
        vec!["tof", "reconstruct", "--input", "missing.npy", "--out", out],
        vec!["tof", "lightfield", "--out", out],
        vec!["calibrate", "--corners", "missing.json", "--out", out],
        vec!["nlos", "--input", "missing.mat", "--out", out],
        vec!["nlos", "simulate", "--out", out],
        vec!["bench", "tradeoff", "--out", out],
        vec!["bench", "nlos", "--out", out],
    ];
    for args in commands {
        let (code, text) = run_clip(&args);
        assert_eq!(code, 1, "{args:?}: {text}");
        assert!(
            text.contains(out) && text.contains("a-file is a file"),
            "{args:?}: {text}"
        );
        assert!(
            !text.contains("missing"),
            "{args:?} read its input first: {text}"
        );
        assert!(!text.contains("clip-tmp"), "{args:?}: {text}");
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"not a folder");
    std::fs::remove_dir_all(&dir).unwrap();
}
