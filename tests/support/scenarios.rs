//! Embedded scenarios with `--set`-style overrides, and their models.

use braidworm::builder::build_batch;
use braidworm::model::Model;
use braidworm::scenario::{Scenario, CONTINUOUS_TOML, PROTOTYPE_TOML};

/// A scenario from embedded TOML (`braidworm::scenario::*_TOML`) with
/// `--set`-style overrides, e.g. `("solver.duration", "0.5")` for a short
/// run; panics on an invalid one.
#[track_caller]
pub fn scenario(text: &str, overrides: &[(&str, &str)]) -> Scenario {
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    match Scenario::from_toml_with_overrides(text, "test scenario", &overrides) {
        Ok(s) => s,
        Err(e) => panic!("test scenario: {e}"),
    }
}

/// The prototype with overrides.
#[track_caller]
pub fn prototype(overrides: &[(&str, &str)]) -> Scenario {
    scenario(PROTOTYPE_TOML, overrides)
}

/// The continuous mesh with overrides.
#[track_caller]
pub fn continuous(overrides: &[(&str, &str)]) -> Scenario {
    scenario(CONTINUOUS_TOML, overrides)
}

/// A one-robot model of a scenario.
#[track_caller]
pub fn model_of(s: &Scenario) -> Model {
    models(std::slice::from_ref(s))
}

/// One model holding a robot of each scenario, side by side.
#[track_caller]
pub fn models(scenarios: &[Scenario]) -> Model {
    let specs: Vec<_> = scenarios
        .iter()
        .map(|s| match s.robot_spec() {
            Ok(spec) => spec,
            Err(e) => panic!("robot spec: {e}"),
        })
        .collect();
    build_batch(&specs)
}
