//! The types of the key table ([`super::keys::KEYS`]): allowed ranges with
//! open or closed ends, what a key allows, its default, and one row
//! ([`Entry`]) with its check and its error message; and the error of a
//! spelling outside a closed set.

use super::keys::KEYS;
use super::Scenario;
use crate::error::Error;
use crate::toml_keys::{error_key, unknown_variant};

/// One end of a [`Range`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// The end belongs to the range (`[` or `]`).
    Closed(f64),
    /// The end does not belong to the range (`(` or `)`).
    Open(f64),
    /// No limit on this side.
    Unbounded,
}

/// An allowed range of a number, in the key's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: Bound,
    /// Upper end.
    pub hi: Bound,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Range {
            lo: Bound::Closed(lo),
            hi: Bound::Closed(hi),
        }
    }

    /// `(lo, hi]`.
    pub const fn above(lo: f64, hi: f64) -> Self {
        Range {
            lo: Bound::Open(lo),
            hi: Bound::Closed(hi),
        }
    }

    /// `[lo, inf)`.
    pub const fn at_least(lo: f64) -> Self {
        Range {
            lo: Bound::Closed(lo),
            hi: Bound::Unbounded,
        }
    }

    /// Whether `v` is finite and inside the range.
    pub fn contains(&self, v: f64) -> bool {
        let lo = match self.lo {
            Bound::Closed(lo) => v >= lo,
            Bound::Open(lo) => v > lo,
            Bound::Unbounded => true,
        };
        let hi = match self.hi {
            Bound::Closed(hi) => v <= hi,
            Bound::Open(hi) => v < hi,
            Bound::Unbounded => true,
        };
        v.is_finite() && lo && hi
    }

    /// The range of a real number: `(0, 179]`, `[0, inf)`.
    pub fn real(&self) -> String {
        let lo = match self.lo {
            Bound::Closed(lo) => format!("[{lo}"),
            Bound::Open(lo) => format!("({lo}"),
            Bound::Unbounded => "(-inf".to_string(),
        };
        let hi = match self.hi {
            Bound::Closed(hi) => format!("{hi}]"),
            Bound::Open(hi) => format!("{hi})"),
            Bound::Unbounded => "inf)".to_string(),
        };
        format!("{lo}, {hi}")
    }

    /// The range of an integer: `3..=64`, `1..` (open ends are written as
    /// the nearest integer inside).
    pub fn int(&self) -> String {
        let lo = match self.lo {
            Bound::Closed(lo) => format!("{lo}"),
            Bound::Open(lo) => format!("{}", lo.floor() + 1.0),
            Bound::Unbounded => String::new(),
        };
        match self.hi {
            Bound::Closed(hi) => format!("{lo}..={hi}"),
            Bound::Open(hi) => format!("{lo}..={}", hi.ceil() - 1.0),
            Bound::Unbounded => format!("{lo}.."),
        }
    }
}

/// What a key allows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Allowed {
    /// Whatever its type takes (a name, a boolean, a list, an unchecked
    /// number); the reason says what it is.
    Any,
    /// One of these spellings (a [`super::choices`] enum).
    OneOf(&'static [&'static str]),
    /// A real number in the range.
    Real(Range),
    /// An integer in the range.
    Int(Range),
    /// An integer count in the range, or the name.
    CountOr(Range, &'static str),
    /// A range that depends on other keys, checked in code (`validate.rs`);
    /// the text says it.
    Relation(&'static str),
}

/// The default of a key, for the docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DefaultValue {
    /// The key must be given (in its section, for `[pipe]`).
    Required,
    /// The serde default of the field in [`super::sections`], read from a
    /// scenario that gives only the required keys.
    Schema,
    /// Unset by default; the text says what applies then.
    Unset(&'static str),
}

/// One row of [`KEYS`].
#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// Dotted key, e.g. `geometry.alpha_deg`.
    pub key: &'static str,
    /// Unit of the value (`-` for none).
    pub unit: &'static str,
    /// Its default.
    pub default: DefaultValue,
    /// What it allows.
    pub allowed: Allowed,
    /// Why (what the value is and why its range is what it is).
    pub reason: &'static str,
    /// The value this row checks, `None` where the row does not apply (a
    /// key of the other body kind, an unset option, a non-numeric key).
    pub value: fn(&Scenario) -> Option<f64>,
}

impl Entry {
    /// The allowed values and the reason, as error messages give them:
    /// `allowed range (0, 10]; a radius in m`.
    pub fn message(&self) -> String {
        let reason = self.reason;
        match self.allowed {
            Allowed::Any => reason.to_string(),
            Allowed::OneOf(names) => format!("one of {}; {reason}", names.join(", ")),
            Allowed::Real(r) => format!("allowed range {}; {reason}", r.real()),
            Allowed::Int(r) => format!("allowed range {}; {reason}", r.int()),
            Allowed::CountOr(r, name) => {
                format!("allowed range {} or \"{name}\"; {reason}", r.int())
            }
            Allowed::Relation(text) => format!("allowed {text}; {reason}"),
        }
    }

    /// Checks this row's value, if it applies.
    pub fn check(&self, scenario: &Scenario) -> crate::Result<()> {
        let Some(v) = (self.value)(scenario) else {
            return Ok(());
        };
        let ok = match self.allowed {
            Allowed::Real(r) | Allowed::Int(r) | Allowed::CountOr(r, _) => r.contains(v),
            Allowed::Any | Allowed::OneOf(_) | Allowed::Relation(_) => true,
        };
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidScenario {
                location: String::new(),
                key: self.key.into(),
                value: v.to_string(),
                reason: self.message(),
            })
        }
    }
}

/// The first row of `key`.
pub fn entry(key: &str) -> Option<&'static Entry> {
    KEYS.iter().find(|e| e.key == key)
}

/// A serde error of a scenario that is a spelling outside a closed set
/// (`actuation.waveform = "square"`), as the error of that key: its value,
/// the allowed spellings and why (location left empty).
pub fn choice_error(e: &toml::de::Error) -> Option<Error> {
    let key = error_key(e)?;
    let value = unknown_variant(e)?;
    let entry = entry(&key)?;
    matches!(entry.allowed, Allowed::OneOf(_) | Allowed::CountOr(..)).then(|| {
        Error::InvalidScenario {
            location: String::new(),
            key,
            value,
            reason: entry.message(),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_print_their_ends() {
        assert_eq!(Range::above(0.0, 179.0).real(), "(0, 179]");
        assert_eq!(Range::closed(1e-7, 1e-2).real(), "[0.0000001, 0.01]");
        assert_eq!(Range::closed(3.0, 64.0).int(), "3..=64");
        assert_eq!(Range::at_least(1.0).int(), "1..");
        assert!(!Range::at_least(1.0).contains(f64::INFINITY));
        assert!(!Range::closed(0.0, 1.0).contains(f64::NAN));
    }
}
