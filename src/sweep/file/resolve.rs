//! The scenario of a combination: the base, its `[set]` entries and swept
//! values applied, scaled and validated; an error is located at the value
//! that caused it (the swept value, the `[set]` entry, the scale factor or
//! the key in the base).

use super::scale::{apply_scale, scale_factor};
use super::{at, BaseSource, Sweep};
use crate::error::Error;
use crate::scenario::ranges::keyed_error;
use crate::scenario::scaling::{is_scaled, Similarity};
use crate::scenario::Scenario;
use crate::sweep::{SweepError, SCALE};
use crate::toml_keys::{from_table_keyed, set_dotted, value_span, KeyedError};
use std::ops::Range;

/// Sets `key` in a scenario table; `frequency` and `wave_speed` replace
/// each other (a scenario gives one of them).
pub(super) fn apply(table: &mut toml::Table, key: &str, value: toml::Value) -> crate::Result<()> {
    let other = match key {
        "actuation.frequency" => Some("wave_speed"),
        "actuation.wave_speed" => Some("frequency"),
        _ => None,
    };
    if let Some(other) = other {
        if let Some(toml::Value::Table(actuation)) = table.get_mut("actuation") {
            actuation.remove(other);
        }
    }
    set_dotted(table, key, value)
}

/// A scenario error: the dotted key it is about (if known) and its text
/// without location.
pub(super) fn scenario_error_key(e: &Error) -> (Option<String>, String) {
    match e {
        Error::InvalidScenario {
            key, value, reason, ..
        } => (Some(key.clone()), format!("{key} = {value}: {reason}")),
        Error::ScenarioSyntax { message, .. } => (None, message.clone()),
        other => (None, other.to_string()),
    }
}

/// The dotted key a serde error of a scenario table is about (its path,
/// `serde_path_to_error`'s); unknown and missing fields add the field.
/// A spelling outside a closed set or a value of the wrong type is the
/// error of its key, as a range error is.
fn structural_error(e: &KeyedError) -> (Option<String>, String) {
    if let Some(choice) = keyed_error(e) {
        return scenario_error_key(&choice);
    }
    let message = e.error.message().trim().to_string();
    let path = e.key.clone();
    let field = ["unknown field `", "missing field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
        .and_then(|rest| rest.split('`').next())
        .map(str::to_string);
    let key = match (&path, field) {
        (Some(p), Some(f)) if *p == f || p.ends_with(&format!(".{f}")) => Some(p.clone()),
        (Some(p), Some(f)) => Some(format!("{p}.{f}")),
        (None, Some(f)) => Some(f),
        (Some(p), None) => Some(p.clone()),
        (None, None) => None,
    };
    let message = match &path {
        Some(p) => format!("{p}: {message}"),
        None => message,
    };
    (key, message)
}

impl Sweep {
    /// The scenario of variant `id`.
    pub fn scenario(&self, id: usize) -> Result<Scenario, SweepError> {
        self.combination_scenario(id / self.repeat as usize)
            .map_err(|(location, reason)| SweepError::Variant {
                location,
                id,
                parameters: self.describe(id),
                reason,
                more: String::new(),
            })
    }

    /// The scenario of combination `c`, or the error's location and text.
    pub(super) fn combination_scenario(&self, c: usize) -> Result<Scenario, (String, String)> {
        let indices = self.value_indices(c);
        let mut table = self.base.clone();
        let mut scale = self.base_scale;
        for (p, &i) in self.parameters.iter().zip(&indices) {
            let value = p.values[i].clone();
            if p.key == SCALE {
                scale *= scale_factor(&value)
                    .map_err(|m| (at(&self.origin, &self.text, p.value_spans[i].start), m))?;
                continue;
            }
            apply(&mut table, &p.key, value).map_err(|e| {
                (
                    at(&self.origin, &self.text, p.value_spans[i].start),
                    scenario_error_key(&e).1,
                )
            })?;
        }
        Scenario::check_body_keys(&table).map_err(|e| {
            let (key, message) = scenario_error_key(&e);
            (self.locate(key.as_deref(), &indices), message)
        })?;
        let mut scenario = from_table_keyed::<Scenario>(table).map_err(|e| {
            let (key, message) = structural_error(&e);
            (self.locate(key.as_deref(), &indices), message)
        })?;
        if scale != 1.0 {
            apply_scale(&mut scenario, scale);
        }
        scenario
            .validate()
            .and_then(|()| scenario.check_run_duration())
            .map_err(|e| {
                let (key, message) = scenario_error_key(&e);
                (self.locate(key.as_deref(), &indices), message)
            })?;
        Ok(scenario)
    }

    /// `file:line:column: ` of where the value of `key` in the combination
    /// with `indices` comes from: the swept value, the `[set]` entry, the
    /// scale factor, or the base.
    fn locate(&self, key: Option<&str>, indices: &[usize]) -> String {
        let in_sweep = |span: &Range<usize>| at(&self.origin, &self.text, span.start);
        let Some(key) = key else {
            return format!("{}: ", self.origin);
        };
        if let Some((p, &i)) = self
            .parameters
            .iter()
            .zip(indices)
            .find(|(p, _)| p.key == key)
        {
            return in_sweep(&p.value_spans[i]);
        }
        if let Some((_, option)) = self.overrides.iter().find(|(k, _)| k == key) {
            return format!("{option}: ");
        }
        if let Some((_, span)) = self.set_spans.iter().find(|(k, _)| k == key) {
            return in_sweep(span);
        }
        if is_scaled(key, Similarity::SameMaterial) {
            if let Some((p, &i)) = self
                .parameters
                .iter()
                .zip(indices)
                .find(|(p, _)| p.key == SCALE)
            {
                return in_sweep(&p.value_spans[i]);
            }
            if let Some((_, option)) = self.overrides.iter().find(|(k, _)| k == SCALE) {
                return format!("{option}: ");
            }
            if let Some((_, span)) = self.set_spans.iter().find(|(k, _)| k == SCALE) {
                return in_sweep(span);
            }
        }
        match &self.base_source {
            BaseSource::Inline => value_span(&self.text, &format!("base.{key}"))
                .map(|s| in_sweep(&s))
                .unwrap_or_else(|| format!("{}: ", self.origin)),
            BaseSource::File { path, text } => {
                let origin = path.display().to_string();
                value_span(text, key)
                    .map(|s| at(&origin, text, s.start))
                    .unwrap_or_else(|| format!("{origin}: "))
            }
            BaseSource::Embedded { name, text } => {
                let origin = format!("{name}.toml (embedded)");
                value_span(text, key)
                    .map(|s| at(&origin, text, s.start))
                    .unwrap_or_else(|| format!("{}: base {name}: ", self.origin))
            }
        }
    }
}
