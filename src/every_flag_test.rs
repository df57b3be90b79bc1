//! Every numeric flag of every subcommand, fed a negative, a zero, a huge and a non-numeric
//! value: each value is either accepted or refused by a usage error (exit status 2) whose
//! message names the flag; never clap's "unexpected argument" (a negative number taken for an
//! option), never a silent acceptance of infinity, an overflow or a word. The walk reads clap's
//! command tree, so a flag added later is checked without being listed here.

use std::any::TypeId;

use clap::error::ErrorKind;

use super::command_line;

/// Whether `arg` parses to a number (its value parser's output type, `Option` and `Vec` fields
/// included: clap's parser is the element's).
fn numeric(arg: &clap::Arg) -> Option<bool> {
    let id = arg.get_value_parser().type_id();
    let integer = [
        TypeId::of::<usize>(),
        TypeId::of::<u64>(),
        TypeId::of::<u32>(),
        TypeId::of::<u16>(),
        TypeId::of::<u8>(),
        TypeId::of::<i64>(),
        TypeId::of::<i32>(),
    ];
    let float = [TypeId::of::<f64>(), TypeId::of::<f32>()];
    if integer.iter().any(|t| id == *t) {
        Some(true)
    } else if float.iter().any(|t| id == *t) {
        Some(false)
    } else {
        None
    }
}

/// Every command of the tree with the words that reach it (`["clip", "tof", "simulate"]`).
fn commands(
    command: &clap::Command,
    path: Vec<String>,
    out: &mut Vec<(Vec<String>, clap::Command)>,
) {
    out.push((path.clone(), command.clone()));
    for sub in command.get_subcommands() {
        let mut p = path.clone();
        p.push(sub.get_name().to_string());
        commands(sub, p, out);
    }
}

/// The words that satisfy `command`'s required flags other than `skip`.
fn required(command: &clap::Command, skip: &str) -> Vec<String> {
    let mut words = Vec::new();
    for arg in command.get_arguments() {
        if arg.is_required_set() && arg.get_id().as_str() != skip {
            if let Some(long) = arg.get_long() {
                words.push(format!("--{long}"));
                let choice = arg
                    .get_possible_values()
                    .first()
                    .map(|v| v.get_name().to_string());
                words.push(match (numeric(arg), choice) {
                    (Some(_), _) => "1".into(),
                    (None, Some(name)) => name,
                    (None, None) => "x".into(),
                });
            }
        }
    }
    words
}

#[test]
fn every_numeric_flag_refuses_bad_values_with_a_usage_error_naming_it() {
    let mut all = Vec::new();
    commands(&command_line(), vec!["clip".into()], &mut all);
    let mut checked = 0;
    let mut refusals = 0;
    for (path, command) in &all {
        for arg in command.get_arguments() {
            let (Some(integer), Some(long)) = (numeric(arg), arg.get_long()) else {
                continue;
            };
            let flag = format!("--{long}");
            let argv = |value: &str| {
                let mut v = path.clone();
                v.extend(required(command, arg.get_id().as_str()));
                v.push(flag.clone());
                v.push(value.into());
                v
            };
            // The harness itself: a valid value parses (the default, or 1).
            let valid = arg
                .get_default_values()
                .first()
                .map(|d| d.to_string_lossy().into_owned())
                .unwrap_or_else(|| "1".into());
            if let Err(e) = command_line().try_get_matches_from(argv(&valid)) {
                panic!("{}: {flag} {valid} does not parse: {e}", path.join(" "));
            }
            let must_fail: &[&str] = if integer {
                &["abc", "1e400", "99999999999999999999999"]
            } else {
                &["abc", "1e400", "-1e400"]
            };
            let mut zero_refused = false;
            for value in [
                "-1",
                "0",
                "abc",
                "1e400",
                "-1e400",
                "99999999999999999999999",
            ] {
                match command_line().try_get_matches_from(argv(value)) {
                    Ok(_) => assert!(
                        !must_fail.contains(&value),
                        "{} {flag} {value} was accepted",
                        path.join(" ")
                    ),
                    Err(e) => {
                        refusals += 1;
                        let message = e.render().to_string();
                        assert_ne!(
                            e.kind(),
                            ErrorKind::UnknownArgument,
                            "{} {flag} {value}: {message}",
                            path.join(" ")
                        );
                        assert_eq!(e.exit_code(), 2, "{} {flag} {value}", path.join(" "));
                        assert!(
                            message.contains(&flag),
                            "{} {flag} {value}: the message does not name the flag: {message}",
                            path.join(" ")
                        );
                        zero_refused |= value == "0";
                        // A whole number too large for 64 bits says so, and never offers 0 as
                        // a value where 0 is refused.
                        if integer && value == "99999999999999999999999" {
                            assert!(
                                message.contains("too large")
                                    && !(zero_refused && message.contains("(0, 1, 2")),
                                "{} {flag} {value}: {message}",
                                path.join(" ")
                            );
                        }
                        // A whole number's negative gets the range rule, not Rust's parse error.
                        assert!(
                            !(integer && value == "-1") || message.contains("not negative"),
                            "{} {flag} -1: no range message: {message}",
                            path.join(" ")
                        );
                    }
                }
            }
            checked += 1;
        }
    }
    eprintln!("{checked} numeric flags checked, {refusals} bad values refused");
    // The walk must reach the tree: the demo, ToF, NLOS, LIFT, calibration and bench flags.
    assert!(checked >= 40, "only {checked} numeric flags found");
}
