//! Parsers of the tool's numeric flags. Every range check of a flag's value happens here, so every
//! flag reports a bad value the same way: a usage error (exit status 2) that names the flag, the
//! value and the rule. Negative numbers reach these parsers (the flags allow them) instead of
//! being taken for unknown options.

use clip::operators::named_variants::{parse_variant, NamedVariant};

/// The message of a value outside its range (clap prints the flag and the value before it).
fn out_of_range(_value: &str, rule: &str) -> String {
    rule.to_string()
}

fn parse_f64(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .map_err(|_| out_of_range(s, "not a number"))
}

/// A real number `> 0`, finite.
pub(crate) fn positive(s: &str) -> Result<f64, String> {
    let v = parse_f64(s)?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(out_of_range(s, "must be positive and finite"))
    }
}

/// A real number `>= 0`, finite.
pub(crate) fn non_negative(s: &str) -> Result<f64, String> {
    let v = parse_f64(s)?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(out_of_range(s, "must be non-negative and finite"))
    }
}

/// A whole number `>= min`: a message for a negative number, one too large for 64 bits, and
/// anything else that is not a whole number, each naming the range (never "0, 1, 2, ..." where
/// 0 is refused).
fn parse_whole(s: &str, min: u64) -> Result<u64, String> {
    let t = s.trim();
    let digits = |d: &str| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit());
    let range = if min == 0 {
        "a whole number (0, 1, 2, ...)".to_string()
    } else {
        format!("a whole number, at least {min}")
    };
    if t.strip_prefix('-').is_some_and(digits) {
        return Err(out_of_range(s, &format!("must be {range}, not negative")));
    }
    if digits(t) {
        return t.parse::<u64>().map_err(|_| {
            out_of_range(
                s,
                &format!("is too large (must be {range}, at most {})", u64::MAX),
            )
        });
    }
    Err(out_of_range(s, &format!("must be {range}")))
}

/// A whole number `>= 1`.
pub(crate) fn at_least_one(s: &str) -> Result<usize, String> {
    let v = parse_whole(s, 1)?;
    if v == 0 {
        return Err(out_of_range(s, "must be at least 1"));
    }
    usize::try_from(v).map_err(|_| out_of_range(s, "is too large for this machine"))
}

/// A whole number `>= min` (`what` says why, for example "the demo scene's smallest side").
pub(crate) fn at_least(s: &str, min: usize, what: &str) -> Result<usize, String> {
    let v = parse_whole(s, min as u64)?;
    if v < min as u64 {
        return Err(out_of_range(s, &format!("must be at least {min} ({what})")));
    }
    usize::try_from(v).map_err(|_| out_of_range(s, "is too large for this machine"))
}

/// A seed: any whole number `0 ..= 2^64 - 1`.
pub(crate) fn seed(s: &str) -> Result<u64, String> {
    parse_whole(s, 0)
}

/// A number for messages and summaries: plain for moderate magnitudes, scientific otherwise
/// (`1e308` prints as `1e308`, not as its 309 digits).
pub(crate) fn show(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e6).contains(&a) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `--bins`: `auto`, `all`, or `A..B` (0-based time bins, `B` exclusive, `A < B`).
pub(crate) fn bins(s: &str) -> Result<clip::imaging::lift::BinSelection, String> {
    use clip::imaging::lift::BinSelection;
    match s.trim() {
        "auto" => Ok(BinSelection::Auto),
        "all" => Ok(BinSelection::All),
        t => {
            let (a, b) = t.split_once("..").ok_or_else(|| {
                out_of_range(s, "must be auto, all or A..B (0-based, B exclusive)")
            })?;
            let first =
                usize::try_from(parse_whole(a, 0)?).map_err(|_| out_of_range(s, "is too large"))?;
            let end =
                usize::try_from(parse_whole(b, 0)?).map_err(|_| out_of_range(s, "is too large"))?;
            if first >= end {
                return Err(out_of_range(s, "A..B needs A < B"));
            }
            Ok(BinSelection::Range { first, end })
        }
    }
}

/// The parser of a flag whose values are a library enum's variants ([`NamedVariant`]): it
/// accepts the names `FromStr` accepts and lists them, with their descriptions, in `--help` and
/// in the error of a bad value, as clap's own `ValueEnum` would. The library defines each name
/// once; the tool keeps no mirror enum.
#[derive(Debug, Clone, Copy)]
pub(crate) struct VariantParser<T>(std::marker::PhantomData<T>);

/// [`VariantParser`] for `T`: `#[arg(value_parser = variant::<T>())]`.
pub(crate) fn variant<T>() -> VariantParser<T> {
    VariantParser(std::marker::PhantomData)
}

impl<T: NamedVariant + Send + Sync + Clone> clap::builder::TypedValueParser for VariantParser<T> {
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<T, clap::Error> {
        let text = value.to_string_lossy();
        parse_variant::<T>(&text).map_err(|e| {
            let mut err = clap::Error::new(clap::error::ErrorKind::InvalidValue).with_cmd(cmd);
            use clap::error::{ContextKind, ContextValue};
            if let Some(arg) = arg {
                err.insert(
                    ContextKind::InvalidArg,
                    ContextValue::String(arg.to_string()),
                );
            }
            err.insert(
                ContextKind::InvalidValue,
                ContextValue::String(text.into_owned()),
            );
            err.insert(
                ContextKind::ValidValue,
                ContextValue::Strings(e.accepted.iter().map(|s| s.to_string()).collect()),
            );
            err
        })
    }

    fn possible_values(
        &self,
    ) -> Option<Box<dyn Iterator<Item = clap::builder::PossibleValue> + '_>> {
        Some(Box::new(T::variants().iter().map(|v| {
            clap::builder::PossibleValue::new(v.variant_name()).help(v.variant_description())
        })))
    }
}

/// A wavelet name (`haar`, `db2`, `db4`, `db8`, `sym4`).
pub(crate) fn wavelet(s: &str) -> Result<clip::operators::transforms::Wavelet, String> {
    s.trim()
        .parse()
        .map_err(|_| "expected one of haar, db2, db4, db8, sym4".to_string())
}

/// `command` with every flag that takes a value, in every subcommand, accepting a value that
/// starts with `-` followed by a digit: so `--n -1` reaches the flag's parser and its range
/// message (a usage error naming the flag, exit status 2), never clap's "unexpected argument".
/// Applied once to the whole tree, so no flag has to remember it.
pub(crate) fn accept_negative_numbers(command: clap::Command) -> clap::Command {
    command
        .mut_args(|arg| {
            if arg.get_action().takes_values() {
                arg.allow_negative_numbers(true)
            } else {
                arg
            }
        })
        .mut_subcommands(accept_negative_numbers)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_rule_names_the_value() {
        assert_eq!(positive("0.5"), Ok(0.5));
        assert!(positive("-1").unwrap_err().contains("positive"));
        assert!(positive("0").is_err());
        assert!(positive("inf").is_err());
        assert!(positive("nan").is_err());
        assert!(positive("x").unwrap_err().contains("not a number"));
        assert_eq!(non_negative("0"), Ok(0.0));
        assert!(non_negative("-1e-9").is_err());
        assert_eq!(at_least_one("3"), Ok(3));
        assert!(at_least_one("0").unwrap_err().contains("at least 1"));
        assert!(at_least_one("-1").unwrap_err().contains("not negative"));
        assert!(at_least_one("1.5").unwrap_err().contains("whole number"));
        assert_eq!(seed("18446744073709551615"), Ok(u64::MAX));
        let huge = at_least("99999999999999999999999", 16, "why").unwrap_err();
        assert!(
            huge.contains("too large") && huge.contains("at least 16"),
            "{huge}"
        );
        assert!(!huge.contains("(0, 1, 2"), "{huge}");
        assert!(seed("99999999999999999999999")
            .unwrap_err()
            .contains("(0, 1, 2, ...)"));
        assert!(at_least("0", 3, "rig")
            .unwrap_err()
            .contains("at least 3 (rig)"));
        assert!(at_least("x", 3, "rig").unwrap_err().contains("at least 3"));
        assert!(seed("-7").unwrap_err().contains("not negative"));
        assert_eq!(show(1e308), "1e308");
        assert_eq!(show(0.25), "0.25");
        assert_eq!(show(2e-7), "2e-7");
        use clip::imaging::lift::BinSelection;
        assert_eq!(bins("auto"), Ok(BinSelection::Auto));
        assert_eq!(bins("all"), Ok(BinSelection::All));
        assert_eq!(
            bins("200..500"),
            Ok(BinSelection::Range {
                first: 200,
                end: 500
            })
        );
        assert!(bins("500..200").unwrap_err().contains("A < B"));
        assert!(bins("-1..5").unwrap_err().contains("not negative"));
        assert!(bins("some").unwrap_err().contains("auto, all"));
    }
}
