//! `docs/scenario-keys.md`, rendered from the key table ([`KEYS`]) with the
//! serde defaults of the section structs.

use super::keys::KEYS;
use super::ranges::{Allowed, DefaultValue};
use super::Scenario;

/// A scenario that gives exactly the required keys (and opens `[pipe]` and
/// `[volume]`), so that every other key takes its serde default.
const REQUIRED_ONLY: &str = r#"
[geometry]
kind = "braided_cylinder"
alpha_deg = 60.0
[material]
strand_radius = 0.001
linear_density = 0.01
youngs_modulus = 1e9
[actuation]
actuators = 10
waves = 2.0
c_max = 0.1
[pipe]
radius = 1.0
[volume]
"#;

/// The serde defaults of every key that has one, as a TOML table.
fn schema_defaults() -> toml::Table {
    let mut scenario: Scenario = toml::from_str(REQUIRED_ONLY).expect("the required keys parse");
    // `[control]` is optional and every key of it has a default
    scenario.control = Some(super::ControlConfig::default());
    toml::Table::try_from(&scenario).expect("a scenario serializes")
}

fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let (section, leaf) = key.split_once('.').unwrap_or(("", key));
    if section.is_empty() {
        table.get(leaf)
    } else {
        table.get(section)?.get(leaf)
    }
}

/// `docs/scenario-keys.md`: every row of [`KEYS`] as a markdown table (key,
/// unit, default, allowed values, reason).
pub fn render_markdown() -> String {
    let defaults = schema_defaults();
    let mut out = String::from(
        "# Scenario keys\n\n\
         <!-- Generated from the table in src/scenario/keys.rs by `render_markdown` \
         (src/scenario/docs.rs); do not edit. Rewrite with \
         `BRAIDWORM_BLESS=1 cargo test --test scenario`. -->\n\n\
         Every key of a scenario file, by its dotted name (a sweep sets or sweeps \
         it by this name or its last component). A key with two limits for two \
         reasons has two rows. Ranges that depend on other keys are checked in \
         src/scenario/validate.rs. Degrees are only in keys ending `_deg`; \
         everything else is SI.\n\n\
         | key | unit | default | allowed | reason |\n\
         |---|---|---|---|---|\n",
    );
    for e in KEYS {
        let default = match e.default {
            DefaultValue::Required => "required".to_string(),
            DefaultValue::Unset(text) => format!("unset ({text})"),
            DefaultValue::Schema => lookup(&defaults, e.key)
                .map(|v| format!("`{v}`"))
                .unwrap_or_else(|| "?".to_string()),
        };
        let allowed = match e.allowed {
            Allowed::Any => "-".to_string(),
            Allowed::OneOf(names) => names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", "),
            Allowed::Real(r) => format!("`{}`", r.real()),
            Allowed::Int(r) => format!("`{}`", r.int()),
            Allowed::CountOr(r, name) => format!("`{}` or `\"{name}\"`", r.int()),
            Allowed::RealOr(r, name) => format!("`{}` or `\"{name}\"`", r.real()),
            Allowed::Relation(text) => text.to_string(),
        };
        out.push_str(&format!(
            "| `{}` | {} | {default} | {allowed} | {} |\n",
            e.key, e.unit, e.reason
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::ranges::{entry, Entry};
    use crate::scenario::{BodyKind, Direction, HoopModeKind, WaveformKind};

    fn leaves(table: &toml::Table, prefix: &str, out: &mut Vec<String>) {
        for (k, v) in table {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(t) => leaves(t, &key, out),
                _ => out.push(key),
            }
        }
    }

    #[test]
    fn required_rows_are_the_required_keys() {
        let table: toml::Table = toml::from_str(REQUIRED_ONLY).unwrap();
        let mut given = Vec::new();
        leaves(&table, "", &mut given);
        given.sort();
        let mut required: Vec<String> = KEYS
            .iter()
            .filter(|e| e.default == DefaultValue::Required)
            .map(|e| e.key.to_string())
            .collect();
        required.sort();
        required.dedup();
        assert_eq!(given, required);
        // Every schema default is found.
        let defaults = schema_defaults();
        for e in KEYS.iter().filter(|e| e.default == DefaultValue::Schema) {
            assert!(lookup(&defaults, e.key).is_some(), "{}", e.key);
        }
        // And every unset one has none.
        for e in KEYS
            .iter()
            .filter(|e| matches!(e.default, DefaultValue::Unset(_)))
        {
            assert!(lookup(&defaults, e.key).is_none(), "{}", e.key);
        }
    }

    fn spellings<T: serde::Serialize>(all: &[T]) -> Vec<String> {
        all.iter()
            .map(|v| {
                toml::Value::try_from(v)
                    .unwrap()
                    .as_str()
                    .unwrap()
                    .to_string()
            })
            .collect()
    }

    #[test]
    fn closed_sets_list_the_enums_spellings() {
        let expect = [
            (
                "geometry.kind",
                spellings(&[BodyKind::BraidedCylinder, BodyKind::PlanarChain]),
            ),
            (
                "actuation.direction",
                spellings(&[Direction::HeadToTail, Direction::TailToHead]),
            ),
            (
                "actuation.waveform",
                spellings(&[WaveformKind::Cam, WaveformKind::Sine, WaveformKind::Table]),
            ),
            (
                "actuation.hoop_mode",
                spellings(&[HoopModeKind::Pull, HoopModeKind::Push]),
            ),
            (
                "control.controller",
                spellings(&[
                    super::super::ControllerKind::Cam,
                    super::super::ControllerKind::Oscillator,
                    super::super::ControllerKind::Heading,
                    super::super::ControllerKind::ContactTurning,
                ]),
            ),
            (
                "control.oscillator_direction",
                spellings(&[Direction::HeadToTail, Direction::TailToHead]),
            ),
            (
                "control.heading_sensor",
                spellings(&[
                    super::super::HeadingSensor::Body,
                    super::super::HeadingSensor::CycleMean,
                ]),
            ),
        ];
        for (key, names) in expect {
            let Some(Entry {
                allowed: Allowed::OneOf(listed),
                ..
            }) = entry(key)
            else {
                panic!("{key} is a closed set");
            };
            assert_eq!(
                *listed,
                names.iter().map(String::as_str).collect::<Vec<_>>()
            );
        }
        let closed = KEYS
            .iter()
            .filter(|e| matches!(e.allowed, Allowed::OneOf(_)))
            .count();
        // the kinds of a pipe route's sections, by their serde tag
        let Some(Entry {
            allowed: Allowed::OneOf(kinds),
            ..
        }) = entry("pipe.route.kind")
        else {
            panic!("pipe.route.kind is a closed set");
        };
        let sections = [
            crate::scenario::RouteSection::Straight {
                length: 1.0,
                direction: None,
            },
            crate::scenario::RouteSection::Arc {
                bend_radius: None,
                angle_deg: None,
                azimuth_deg: 0.0,
            },
            crate::scenario::RouteSection::Helix {
                radius: 1.0,
                pitch: 1.0,
                turns: 1.0,
                azimuth_deg: 0.0,
            },
        ];
        let tags: Vec<String> = sections
            .iter()
            .map(|s| {
                toml::Table::try_from(s).unwrap()["kind"]
                    .as_str()
                    .unwrap()
                    .to_string()
            })
            .collect();
        assert_eq!(*kinds, tags.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(closed, 8, "every closed set is checked above");
    }
}
