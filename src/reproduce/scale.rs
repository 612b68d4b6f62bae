//! A scenario scaled by a geometric factor `s` (claim 8: the 1 cm worm and
//! the same robot at 25 cm), done on the TOML text so that sections this
//! module does not know (a future `[volume]`, an SMA time constant) come
//! through unchanged unless their key names say what they are.
//!
//! Two similarities ([`Similarity`]):
//!
//! - **Same material** (as a sweep's `scale`): every length by `s`, masses
//!   by `s^3`, linear density by `s^2`, Young's modulus kept, a spring's
//!   stiffness (`E A / L`) by `s`. Weight and friction then grow as `s^3`
//!   but the mesh's elastic forces only as `s`: a small robot of the same
//!   material is far too stiff for its weight.
//! - **Elastic** (the paper: "at any given scale, a cross-hatched mesh needs
//!   to be constructed with the correct stiffness"): moduli by `s` as well,
//!   so that elastic forces (`E s^2`), weight and friction (`s^3`) keep their
//!   ratios; a spring's stiffness then goes by `s^2`.
//!
//! In both, `actuation.wave_speed` goes by `s` so the cycle time (and every
//! time constant) is kept and speeds in body lengths per cycle compare
//! directly, and `solver.substep` follows the mesh's stiffness-to-mass time
//! scale (`s` for the same material, `sqrt(s)` for elastic similarity),
//! rounded so that `frame_dt` stays a whole number of substeps and at most
//! the larger of the original substep and [`MAX_SUBSTEP`].
//!
//! Keys by name: the known ones of the schema (the table shared with a
//! sweep's `scale`, [`crate::scenario::scaling::SCALE_RULES`]), then any
//! other numeric key ending in `radius` or `length` (a length), `_mass` or
//! `volume` (`s^3`), `area` (`s^2`), `_modulus` (a modulus) or `stiffness`
//! (a spring).
//! Everything else (angles, `c_max`, friction, gravity, counts, times,
//! names) is kept.

use crate::error::{Error, Result};
use crate::scenario::scaling::scale_rule;
use crate::scenario::Scenario;

/// Largest substep a scaled scenario is given, s (the prototype's), unless
/// the original was larger.
pub const MAX_SUBSTEP: f64 = 1.25e-4;

pub use crate::scenario::scaling::Similarity;

/// Exponent of `s` for a key: the keys of the table
/// ([`crate::scenario::scaling::SCALE_RULES`]) first, then by name.
fn exponent(key: &str, similarity: Similarity) -> Option<i32> {
    if let Some(rule) = scale_rule(key) {
        return Some(rule.exponent(similarity));
    }
    let modulus = match similarity {
        Similarity::SameMaterial => 0,
        Similarity::Elastic => 1,
    };
    let leaf = key.rsplit('.').next().unwrap_or(key);
    if leaf.ends_with("radius") || leaf.ends_with("length") {
        Some(1)
    } else if leaf.ends_with("_mass") || leaf.ends_with("volume") {
        Some(3)
    } else if leaf.ends_with("area") {
        Some(2)
    } else if leaf.ends_with("_modulus") {
        Some(modulus)
    } else if leaf.ends_with("stiffness") {
        Some(1 + modulus)
    } else {
        None
    }
}

/// A scaled scenario and what was changed.
#[derive(Debug, Clone)]
pub struct Scaled {
    /// The scaled scenario, validated.
    pub scenario: Scenario,
    /// Its TOML text.
    pub text: String,
    /// `(dotted key, exponent of s)` for every key that was scaled.
    pub scaled_keys: Vec<(String, f64)>,
}

fn numeric(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Scales the scenario `text` by `s` (see the module documentation).
pub fn scale_scenario(text: &str, origin: &str, s: f64, similarity: Similarity) -> Result<Scaled> {
    if !(s.is_finite() && s > 0.0) {
        return Err(Error::out_of_domain(
            "scale",
            s,
            "a finite number > 0",
            "a factor on every length of the robot",
        ));
    }
    let mut table: toml::Table = toml::from_str(text).map_err(|e| Error::ScenarioSyntax {
        location: format!("{origin}: "),
        message: e.message().trim().to_string(),
    })?;
    let mut scaled_keys = Vec::new();
    let frame_dt = table
        .get("solver")
        .and_then(|v| v.get("frame_dt"))
        .and_then(numeric)
        .unwrap_or(0.01);
    for (section_name, section) in table.iter_mut() {
        let Some(section) = section.as_table_mut() else {
            continue;
        };
        for (key, value) in section.iter_mut() {
            let dotted = format!("{section_name}.{key}");
            let Some(v) = numeric(value) else {
                continue;
            };
            if dotted == "solver.substep" {
                let factor = match similarity {
                    Similarity::SameMaterial => s,
                    Similarity::Elastic => s.sqrt(),
                };
                let target = (v * factor).min(v.max(MAX_SUBSTEP)).min(frame_dt);
                let per_frame = (frame_dt / target).round().max(1.0);
                *value = toml::Value::Float(frame_dt / per_frame);
                let e = match similarity {
                    Similarity::SameMaterial => 1.0,
                    Similarity::Elastic => 0.5,
                };
                scaled_keys.push((dotted, e));
                continue;
            }
            if let Some(e) = exponent(&dotted, similarity).filter(|&e| e != 0) {
                *value = toml::Value::Float(v * s.powi(e));
                scaled_keys.push((dotted, e as f64));
            }
        }
    }
    let text = toml::to_string(&table).map_err(|e| Error::InvalidScenario {
        location: format!("{origin}: "),
        key: "(scaled)".into(),
        value: s.to_string(),
        reason: e.to_string(),
    })?;
    let scenario = Scenario::from_toml_str(&text, &format!("{origin} scaled by {s}"))?;
    Ok(Scaled {
        scenario,
        text,
        scaled_keys,
    })
}
