//! The types of the key table ([`super::keys::KEYS`]): allowed ranges with
//! open or closed ends, what a key allows, its default, and one row
//! ([`Entry`]) with its check and its error message; and the error of a
//! spelling outside a closed set.

use super::keys::KEYS;
use super::Scenario;
use crate::error::Error;
use crate::toml_keys::{unknown_variant, KeyedError};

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

    /// The values both ranges allow.
    pub fn intersect(self, other: Range) -> Range {
        use Bound::{Closed, Open, Unbounded};
        let lo = match (self.lo, other.lo) {
            (Unbounded, b) | (b, Unbounded) => b,
            (Closed(a), Closed(b)) => Closed(a.max(b)),
            (Open(a), Open(b)) => Open(a.max(b)),
            (Open(a), Closed(b)) | (Closed(b), Open(a)) => {
                if b > a {
                    Closed(b)
                } else {
                    Open(a)
                }
            }
        };
        let hi = match (self.hi, other.hi) {
            (Unbounded, b) | (b, Unbounded) => b,
            (Closed(a), Closed(b)) => Closed(a.min(b)),
            (Open(a), Open(b)) => Open(a.min(b)),
            (Open(a), Closed(b)) | (Closed(b), Open(a)) => {
                if b < a {
                    Closed(b)
                } else {
                    Open(a)
                }
            }
        };
        Range { lo, hi }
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
    /// A real number in the range, or the name.
    RealOr(Range, &'static str),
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
            Allowed::RealOr(r, name) => {
                format!("allowed range {} or \"{name}\"; {reason}", r.real())
            }
            Allowed::Relation(text) => format!("allowed {text}; {reason}"),
        }
    }

    /// Checks this row's value, if it applies. The message gives the
    /// range of every row of the key together ([`Entry::combined`]), so
    /// that a value below one row's limit and one above another's report
    /// the same allowed range, with this row's reason.
    pub fn check(&self, scenario: &Scenario) -> crate::Result<()> {
        let Some(v) = (self.value)(scenario) else {
            return Ok(());
        };
        let ok = match self.allowed {
            Allowed::Real(r) | Allowed::Int(r) | Allowed::CountOr(r, _) | Allowed::RealOr(r, _) => {
                r.contains(v)
            }
            Allowed::Any | Allowed::OneOf(_) | Allowed::Relation(_) => true,
        };
        if ok {
            Ok(())
        } else {
            Err(Error::InvalidScenario {
                location: String::new(),
                key: self.key.into(),
                value: v.to_string(),
                reason: self.combined_message(),
            })
        }
    }

    /// [`Entry::message`] with the range of every row of the key together
    /// ([`Entry::combined`]) and this row's reason.
    pub fn combined_message(&self) -> String {
        Entry {
            allowed: self.combined(),
            ..*self
        }
        .message()
    }

    /// What every row of this key allows together: the intersection of
    /// their ranges (a key with two limits for two reasons has two rows,
    /// e.g. `geometry.alpha_deg`: `(0, 179]` and `[10, 179]` give
    /// `[10, 179]`).
    pub fn combined(&self) -> Allowed {
        let same = KEYS.iter().filter(|e| e.key == self.key);
        match self.allowed {
            Allowed::Real(r) => Allowed::Real(same.fold(r, |acc, e| match e.allowed {
                Allowed::Real(o) => acc.intersect(o),
                _ => acc,
            })),
            Allowed::Int(r) => Allowed::Int(same.fold(r, |acc, e| match e.allowed {
                Allowed::Int(o) => acc.intersect(o),
                _ => acc,
            })),
            other => other,
        }
    }
}

/// The first row of `key`.
pub fn entry(key: &str) -> Option<&'static Entry> {
    KEYS.iter().find(|e| e.key == key)
}

/// A serde error of a scenario that is about one key's value, as the error
/// of that key (location left empty): a spelling outside a closed set
/// (`actuation.waveform = "square"`), or a value of the wrong type
/// (`actuation.waves = "abc"`, `actuation.actuators = -1` or `2.5`), with
/// the value, the type expected, the allowed values and why. `None` for
/// any other error (syntax, unknown or missing keys).
pub fn keyed_error(keyed: &KeyedError) -> Option<Error> {
    let e = &keyed.error;
    let key = keyed.key.clone()?;
    // (an element of a list: the list's key)
    let key = match key.find('[') {
        Some(i) => key[..i].to_string(),
        None => key,
    };
    let entry = entry(&key);
    if let Some(value) = unknown_variant(e) {
        let entry = entry?;
        return matches!(
            entry.allowed,
            Allowed::OneOf(_) | Allowed::CountOr(..) | Allowed::RealOr(..)
        )
        .then(|| Error::InvalidScenario {
            location: String::new(),
            key,
            value,
            reason: entry.message(),
        });
    }
    let Some((value, expected)) = wrong_type(e.message().trim()) else {
        // a message of toml's own (`wanted string or table` for a list
        // where a word belongs): the key's value and what it takes
        let entry = entry?;
        return Some(Error::InvalidScenario {
            location: String::new(),
            key,
            value: keyed.value.clone()?,
            reason: entry.message(),
        });
    };
    let reason = match entry {
        // the count's own message says what it takes
        Some(
            entry @ Entry {
                allowed: Allowed::CountOr(..) | Allowed::RealOr(..) | Allowed::OneOf(_),
                ..
            },
        ) => entry.message(),
        Some(entry) => format!("expected {expected}; {}", entry.combined_message()),
        None => format!("expected {expected}"),
    };
    Some(Error::InvalidScenario {
        location: String::new(),
        key,
        // the value as written where it is known (serde's words for it
        // may be only its type: `sequence`, `unit variant`)
        value: keyed.value.clone().unwrap_or(value),
        reason,
    })
}

/// The value and the expected type, in words, of serde's `invalid type:
/// string "abc", expected f64` or `invalid value: integer `-1`, expected
/// ...`.
fn wrong_type(message: &str) -> Option<(String, String)> {
    let rest = message
        .strip_prefix("invalid type: ")
        .or_else(|| message.strip_prefix("invalid value: "))?;
    let (unexpected, expected) = rest.split_once(", expected ")?;
    let value = match unexpected.split_once(' ') {
        // `string "abc"`: the string as written, quoted
        Some(("string", s)) => s.to_string(),
        _ => match (unexpected.find('`'), unexpected.rfind('`')) {
            // integer `-1`, floating point `2.5`, boolean `true`
            (Some(a), Some(b)) if b > a => unexpected[a + 1..b].to_string(),
            // sequence, map
            _ => match unexpected {
                "sequence" => "a list".to_string(),
                "map" => "a table".to_string(),
                other => other.to_string(),
            },
        },
    };
    let expected = match expected {
        "f64" | "f32" => "a number".to_string(),
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number >= 0".to_string(),
        "isize" | "i64" | "i32" | "i16" | "i8" => "a whole number".to_string(),
        "a boolean" => "true or false".to_string(),
        "a sequence" => "a list, e.g. [1, 2]".to_string(),
        other => other.to_string(),
    };
    Some((value, expected))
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

    #[test]
    fn ranges_intersect() {
        let r = Range::above(0.0, 179.0).intersect(Range::closed(10.0, 179.0));
        assert_eq!(r.real(), "[10, 179]");
        let r = Range::closed(0.0, 1.0).intersect(Range::above(0.0, 2.0));
        assert_eq!(r.real(), "(0, 1]");
        assert_eq!(
            Range::at_least(1.0)
                .intersect(Range::closed(0.0, 5.0))
                .int(),
            "1..=5"
        );
    }

    #[test]
    fn serde_type_errors_give_value_and_type() {
        assert_eq!(
            wrong_type("invalid type: string \"abc\", expected f64"),
            Some(("\"abc\"".into(), "a number".into()))
        );
        assert_eq!(
            wrong_type("invalid value: integer `-1`, expected a count"),
            Some(("-1".into(), "a count".into()))
        );
        assert_eq!(
            wrong_type("invalid type: floating point `2.5`, expected usize"),
            Some(("2.5".into(), "a whole number >= 0".into()))
        );
        assert_eq!(wrong_type("missing field `kind`"), None);
    }
}
