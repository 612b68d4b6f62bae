//! The `scale` pseudo-key (see [`crate::sweep`]): checking a factor and
//! applying it to a scenario.

use crate::scenario::scaling::{scale_in_place, Similarity};
use crate::scenario::Scenario;

/// Multiplies every length of `scenario` by `s`, the same material (see
/// the `scale` item of [`crate::sweep`] and [`crate::scenario::scaling`]).
pub(super) fn apply_scale(scenario: &mut Scenario, s: f64) {
    scale_in_place(scenario, s, Similarity::SameMaterial);
}

/// Checks a scale factor.
pub(super) fn scale_factor(value: &toml::Value) -> std::result::Result<f64, String> {
    let s = match value {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as f64,
        other => return Err(format!("scale = {other}: must be a number")),
    };
    if s.is_finite() && s > 0.0 && s <= 1000.0 {
        Ok(s)
    } else {
        Err(format!(
            "scale = {s}: allowed range (0, 1000]; a factor on every length of the robot"
        ))
    }
}
