//! Names of a library enum's variants, for the enums that a command line, a report or a Python
//! caller spells out. [`named_variants!`](macro@crate::named_variants) gives such an enum `ALL`,
//! `name()`, `description()`, `Display`, `FromStr` and the [`NamedVariant`] trait from one table,
//! so the name a report prints is the one a flag accepts and the one-line description a
//! front end shows.

use std::fmt;

/// An enum whose variants have names: what front ends (flags, reports, bindings) need to list,
/// print and parse them. Implemented by [`named_variants!`](macro@crate::named_variants).
pub trait NamedVariant: Copy + Sized + 'static {
    /// What the enum chooses, for messages ("refocus method").
    const WHAT: &'static str;
    /// Every variant, in the enum's order.
    fn variants() -> &'static [Self];
    /// The variant's name (lower case, words joined by `-`).
    fn variant_name(self) -> &'static str;
    /// One line on what the variant does.
    fn variant_description(self) -> &'static str;
}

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

/// The variant of `T` named `given` (ASCII case ignored, `_` read as `-`, surrounding blanks
/// ignored).
///
/// # Errors
/// [`UnknownName`] listing the accepted names.
pub fn parse_variant<T: NamedVariant>(given: &str) -> Result<T, UnknownName> {
    let wanted = given.trim().replace('_', "-");
    T::variants()
        .iter()
        .copied()
        .find(|v| v.variant_name().eq_ignore_ascii_case(&wanted))
        .ok_or_else(|| UnknownName {
            what: T::WHAT,
            given: given.to_string(),
            accepted: T::variants().iter().map(|v| v.variant_name()).collect(),
        })
}

/// Gives a field-less enum its names from one table:
///
/// ```
/// #[derive(Debug, Clone, Copy, PartialEq, Eq)]
/// pub enum Colour {
///     /// Long wavelengths.
///     Red,
///     /// Short wavelengths.
///     Blue,
/// }
/// clip_operators::named_variants!(Colour, "colour", {
///     Red => "red", "long wavelengths",
///     Blue => "blue", "short wavelengths",
/// });
/// assert_eq!(Colour::ALL, [Colour::Red, Colour::Blue]);
/// assert_eq!("Blue".parse::<Colour>(), Ok(Colour::Blue));
/// assert_eq!(Colour::Red.to_string(), "red");
/// assert!("green".parse::<Colour>().unwrap_err().to_string().contains("red, blue"));
/// ```
///
/// It defines the inherent `ALL` (every variant, in order), `name()` and `description()`, and
/// implements `Display` (the name), `FromStr` (through [`parse_variant`]) and [`NamedVariant`].
#[macro_export]
macro_rules! named_variants {
    ($enum:ty, $what:literal, { $($variant:ident => $name:literal, $description:literal),+ $(,)? }) => {
        impl $enum {
            /// Every variant, in the enum's order.
            pub const ALL: [$enum; [$($name),+].len()] = [$(<$enum>::$variant),+];

            /// The variant's name on command lines and in reports.
            pub fn name(self) -> &'static str {
                match self {
                    $(<$enum>::$variant => $name),+
                }
            }

            /// One line on what the variant does.
            pub fn description(self) -> &'static str {
                match self {
                    $(<$enum>::$variant => $description),+
                }
            }
        }

        impl $crate::named_variants::NamedVariant for $enum {
            const WHAT: &'static str = $what;

            fn variants() -> &'static [Self] {
                &<$enum>::ALL
            }

            fn variant_name(self) -> &'static str {
                self.name()
            }

            fn variant_description(self) -> &'static str {
                self.description()
            }
        }

        impl ::std::fmt::Display for $enum {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl ::std::str::FromStr for $enum {
            type Err = $crate::named_variants::UnknownName;

            fn from_str(s: &str) -> Result<Self, Self::Err> {
                $crate::named_variants::parse_variant(s)
            }
        }
    };
}
