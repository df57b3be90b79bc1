//! Names of a library enum's variants, for the enums that a command line, a report or a Python
//! caller spells out: each such enum has `ALL`, `name()`, `Display` and a `FromStr` through
//! [`parse_variant`], so the name a report prints is the one a flag accepts.

use std::fmt;

/// A name that no variant of an enum has.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    /// What the enum chooses (for example "refocus method").
    pub what: &'static str,
    /// The name given.
    pub given: String,
    /// The names accepted, in the enum's order.
    pub accepted: Vec<&'static str>,
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown {} '{}' (one of: {})",
            self.what,
            self.given,
            self.accepted.join(", ")
        )
    }
}

impl std::error::Error for UnknownName {}

/// The variant of `all` whose `name` is `given` (ASCII case ignored, `_` read as `-`).
///
/// # Errors
/// [`UnknownName`] listing the accepted names.
pub fn parse_variant<T: Copy>(
    what: &'static str,
    given: &str,
    all: &[T],
    name: fn(T) -> &'static str,
) -> Result<T, UnknownName> {
    let wanted = given.trim().replace('_', "-");
    all.iter()
        .copied()
        .find(|&v| name(v).eq_ignore_ascii_case(&wanted))
        .ok_or_else(|| UnknownName {
            what,
            given: given.to_string(),
            accepted: all.iter().map(|&v| name(v)).collect(),
        })
}
