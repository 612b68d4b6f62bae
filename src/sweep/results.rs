//! Results of a sweep: one row per variant, written as `results.csv` (the
//! CSV dialect of [`crate::output::table`]: a header row, a field quoted
//! where it holds a comma, a quote or a line break, numbers in Rust's
//! shortest round-trip form, an empty cell for a value that does not exist) and `results.json`; reading them back to
//! resume; shards; and merging shard outputs.
//!
//! Columns of `results.csv`: `id`, `repeat`, every swept parameter by the
//! name written in the sweep file, every metric of
//! [`Summary`] ([`METRICS`], units in the names),
//! `status` (`ok` or `failed`), `failure_check`, `failure_time_s`,
//! `failure_reason`, `backend` and `fingerprint`. The measured metrics of a
//! failed variant (speed, slip, work, ...) are empty: its state was not
//! physical.
//!
//! This file holds the columns and writes both files; `results/` holds
//! shards (`shard.rs`), reading back to resume
//! (`resume.rs`) and `braidworm merge` (`merge.rs`).

use super::{Sweep, SweepError, Variant};
use crate::metrics::convergence::{two_step_relative_error, HEADLINE};
use crate::metrics::{Failure, Summary};
use crate::output::write_all_atomic;
use serde_json::{json, Map, Value};
use std::path::Path;

mod merge;
mod resume;
mod shard;

use crate::output::table::{number as format_number, Table};
pub use merge::{id_ranges, merge, Merged};
pub use resume::read_existing;
pub use shard::Shard;

/// File names in a results folder.
pub const RESULTS_CSV: &str = "results.csv";
/// See [`RESULTS_CSV`].
pub const RESULTS_JSON: &str = "results.json";

/// One metric column of `results.csv`.
#[derive(Debug, Clone, Copy)]
pub struct MetricColumn {
    /// Column name, unit included (`speed_m_per_s`).
    pub column: &'static str,
    /// What it is, for plot axes.
    pub label: &'static str,
    /// Unit (`-` for none).
    pub unit: &'static str,
    /// Measured from the motion: empty when the variant failed.
    pub measured: bool,
    /// Written as an integer.
    pub integer: bool,
    /// The value of a summary.
    pub value: fn(&Summary) -> f64,
}

macro_rules! metric {
    ($field:ident, $label:expr, $unit:expr, $measured:expr) => {
        MetricColumn {
            column: stringify!($field),
            label: $label,
            unit: $unit,
            measured: $measured,
            integer: false,
            value: |s: &Summary| s.$field,
        }
    };
    ($field:ident, $label:expr, int) => {
        MetricColumn {
            column: stringify!($field),
            label: $label,
            unit: "-",
            measured: false,
            integer: true,
            value: |s: &Summary| s.$field as f64,
        }
    };
}

/// Every metric of a variant, in the order of the columns (the fields of
/// [`Summary`] but its `failure`, which has columns of its own).
pub const METRICS: &[MetricColumn] = &[
    metric!(speed_m_per_s, "speed", "m/s", true),
    metric!(speed_m_per_min, "speed", "m/min", true),
    metric!(
        body_lengths_per_cycle,
        "speed",
        "body lengths per cycle",
        true
    ),
    metric!(stride_per_cycle_m, "stride per cycle", "m", true),
    metric!(
        ideal_speed_m_per_s,
        "analytic ideal speed (Q = 0)",
        "m/s",
        false
    ),
    metric!(slip_ratio, "slip ratio 1 - v / v_ideal", "-", true),
    metric!(fitted_q, "fitted Q (eq. 12)", "-", true),
    metric!(mean_strain, "mean strain <eps> (eq. 8)", "-", false),
    metric!(wave_speed_m_per_s, "wave speed", "m/s", false),
    metric!(cycle_time_s, "cycle time", "s", false),
    metric!(
        cost_of_transport,
        "cost of transport W / (m g d)",
        "-",
        true
    ),
    metric!(actuator_work_j, "actuator work", "J", true),
    metric!(
        peak_cable_tension_n,
        "peak cable tension (frame-filtered)",
        "N",
        true
    ),
    metric!(
        p99_cable_tension_n,
        "p99 cable tension (frame-filtered)",
        "N",
        true
    ),
    metric!(
        peak_substep_cable_tension_n,
        "one-substep peak cable tension (not converged)",
        "N",
        true
    ),
    metric!(contact_fraction, "ground contact fraction", "-", true),
    metric!(max_strand_strain, "largest strand strain", "-", false),
    metric!(
        route_speed_m_per_s,
        "speed along the pipe route",
        "m/s",
        true
    ),
    metric!(route_progress_m, "progress along the pipe route", "m", true),
    metric!(
        traverse_time_s,
        "time to traverse the route's bends",
        "s",
        true
    ),
    metric!(stuck_time_s, "time stuck in the pipe route", "s", true),
    metric!(
        peak_wall_force_n,
        "one-substep peak wall force on a node (not converged)",
        "N",
        true
    ),
    metric!(
        peak_ring_wall_force_n,
        "peak frame-mean wall force on a ring",
        "N",
        true
    ),
    metric!(
        p99_ring_wall_force_n,
        "p99 frame-mean wall force on a ring",
        "N",
        true
    ),
    metric!(warmup_cycles, "warm-up cycles", int),
    metric!(steady_cycles, "steady cycles", int),
    metric!(mass_kg, "mass", "kg", false),
    metric!(body_length_m, "body length", "m", false),
    metric!(nodes, "nodes", int),
];

/// The result of one variant.
#[derive(Debug, Clone, PartialEq)]
pub struct ResultRow {
    /// Variant id.
    pub id: usize,
    /// Repeat index.
    pub repeat: u32,
    /// The variant's fingerprint.
    pub fingerprint: String,
    /// One value per [`METRICS`] column (`None`: empty cell).
    pub metrics: Vec<Option<f64>>,
    /// Why the variant failed, if it did.
    pub failure: Option<Failure>,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// With `--error-estimate`: the relative error at h of each
    /// [`HEADLINE`] figure, from its h/2 twin (`None`: empty cell; either
    /// run failed, or the figure is not finite). Empty otherwise.
    pub relative_errors: Vec<Option<f64>>,
}

impl ResultRow {
    /// The row of `variant` from its summary.
    pub fn from_summary(variant: &Variant, summary: &Summary, backend: &str) -> Self {
        let failed = summary.failure.is_some();
        let metrics = METRICS
            .iter()
            .map(|m| {
                let v = (m.value)(summary);
                (v.is_finite() && !(failed && m.measured)).then_some(v)
            })
            .collect();
        ResultRow {
            id: variant.id,
            repeat: variant.repeat,
            fingerprint: variant.fingerprint.clone(),
            metrics,
            failure: summary.failure.clone(),
            backend: backend.to_string(),
            relative_errors: Vec::new(),
        }
    }

    /// The row with the relative error at h of each headline figure,
    /// measured against `twin`, the summary of the same variant at h/2
    /// ([`two_step_relative_error`]; empty cells where either run failed).
    pub fn with_twin(mut self, summary: &Summary, twin: &Summary) -> Self {
        let failed = summary.failure.is_some() || twin.failure.is_some();
        self.relative_errors = HEADLINE
            .iter()
            .map(|f| {
                if failed {
                    None
                } else {
                    two_step_relative_error((f.value)(summary), (f.value)(twin))
                }
            })
            .collect();
        self
    }

    /// The value of metric `column`.
    pub fn metric(&self, column: &str) -> Option<f64> {
        METRICS
            .iter()
            .position(|m| m.column == column)
            .and_then(|i| self.metrics[i])
    }
}

/// The header of `results.csv`.
pub fn header(sweep: &Sweep) -> Vec<String> {
    let mut h = vec!["id".to_string(), "repeat".to_string()];
    h.extend(sweep.parameters.iter().map(|p| p.name.clone()));
    h.extend(METRICS.iter().map(|m| m.column.to_string()));
    h.extend(error_columns(sweep));
    for c in [
        "status",
        "failure_check",
        "failure_time_s",
        "failure_reason",
        "backend",
        "fingerprint",
    ] {
        h.push(c.to_string());
    }
    h
}

/// The relative-error columns of a sweep with error estimates
/// (`speed_m_per_s_rel_error`, ...; one per [`HEADLINE`] figure), else none.
pub fn error_columns(sweep: &Sweep) -> Vec<String> {
    if sweep.error_estimate {
        HEADLINE
            .iter()
            .map(|f| format!("{}{ERROR_SUFFIX}", f.column))
            .collect()
    } else {
        Vec::new()
    }
}

/// Suffix of a relative-error column.
pub const ERROR_SUFFIX: &str = "_rel_error";

/// A parameter value as a CSV cell: numbers and words as they are, arrays
/// in TOML form (`[0, 9]`).
pub fn value_cell(value: &toml::Value) -> String {
    match value {
        toml::Value::String(s) => s.clone(),
        // `60.0`, not `60`: a float parameter stays a float column in pandas.
        toml::Value::Float(f) => format!("{f:?}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// The cells of one row.
fn cells(sweep: &Sweep, row: &ResultRow) -> Vec<String> {
    let mut c = vec![row.id.to_string(), row.repeat.to_string()];
    c.extend(sweep.values(row.id).into_iter().map(value_cell));
    for (m, v) in METRICS.iter().zip(&row.metrics) {
        c.push(match v {
            None => String::new(),
            Some(v) if m.integer => format!("{}", v.round() as i64),
            Some(v) => format_number(*v),
        });
    }
    if sweep.error_estimate {
        for i in 0..HEADLINE.len() {
            c.push(
                row.relative_errors
                    .get(i)
                    .copied()
                    .flatten()
                    .map_or(String::new(), format_number),
            );
        }
    }
    match &row.failure {
        None => c.extend(["ok".into(), String::new(), String::new(), String::new()]),
        Some(f) => c.extend([
            "failed".into(),
            f.check.clone(),
            format_number(f.time),
            f.detail.clone(),
        ]),
    }
    c.push(row.backend.clone());
    c.push(row.fingerprint.clone());
    c
}

/// `results.csv` of `rows` (sorted by id), in the CSV dialect of
/// [`crate::output::table`].
pub fn csv_text(sweep: &Sweep, rows: &[ResultRow]) -> String {
    let mut table = Table::new(header(sweep)).expect("a sweep has columns");
    let mut sorted: Vec<&ResultRow> = rows.iter().collect();
    sorted.sort_by_key(|r| r.id);
    for row in sorted {
        table
            .row(cells(sweep, row))
            .expect("a row has one cell per column");
    }
    table.finish()
}

/// The `sweep` object of `results.json`.
fn metadata(sweep: &Sweep, shard: Option<Shard>, shard_variants: usize) -> Value {
    let parameters: Vec<Value> = sweep
        .parameters
        .iter()
        .map(|p| {
            json!({
                "name": p.name,
                "key": p.key,
                "unit": p.unit,
                "values": p.values.iter().map(toml_to_json).collect::<Vec<_>>(),
            })
        })
        .collect();
    let file = Path::new(&sweep.origin)
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    json!({
        "name": sweep.name,
        "description": sweep.description,
        "sweep_file": file,
        "base": {
            "source": sweep.base_description(),
            "scenario": toml_to_json(&toml::Value::Table(sweep.base_table().clone())),
        },
        "set": sweep.set_values().iter().map(|(k, v)| (k.clone(), toml_to_json(v))).collect::<Map<String, Value>>(),
        "fingerprint": sweep.fingerprint,
        "error_estimate": sweep.error_estimate,
        "mode": sweep.mode.name(),
        "repeat": sweep.repeat,
        "total_variants": sweep.variants.len(),
        "shard": shard.map(|s| json!({"index": s.index, "count": s.count, "variants": shard_variants})),
        "parameters": parameters,
        "columns": header(sweep),
        "metric_units": METRICS.iter().map(|m| (m.column.to_string(), Value::String(m.unit.to_string()))).collect::<Map<String, Value>>(),
        "braidworm_version": crate::VERSION,
        "git_revision": crate::GIT_REVISION,
    })
}

fn toml_to_json(v: &toml::Value) -> Value {
    serde_json::to_value(v).unwrap_or(Value::Null)
}

fn number(v: f64) -> Value {
    serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number)
}

/// One variant's record in `results.json`.
fn record(sweep: &Sweep, row: &ResultRow) -> Value {
    let parameters: Map<String, Value> = sweep
        .parameters
        .iter()
        .zip(sweep.values(row.id))
        .map(|(p, v)| (p.name.clone(), toml_to_json(v)))
        .collect();
    let metrics: Map<String, Value> = METRICS
        .iter()
        .zip(&row.metrics)
        .map(|(m, v)| {
            let value = match v {
                None => Value::Null,
                Some(v) if m.integer => json!(v.round() as i64),
                Some(v) => number(*v),
            };
            (m.column.to_string(), value)
        })
        .collect();
    let mut record = json!({
        "id": row.id,
        "repeat": row.repeat,
        "parameters": parameters,
        "status": if row.failure.is_some() { "failed" } else { "ok" },
        "failure": row.failure.as_ref().map(|f| json!({"check": f.check, "time_s": number(f.time), "reason": f.detail})),
        "backend": row.backend,
        "fingerprint": row.fingerprint,
        "metrics": metrics,
    });
    if sweep.error_estimate {
        let errors: Map<String, Value> = HEADLINE
            .iter()
            .enumerate()
            .map(|(i, f)| {
                let e = row.relative_errors.get(i).copied().flatten();
                (f.column.to_string(), e.map_or(Value::Null, number))
            })
            .collect();
        record["relative_errors"] = Value::Object(errors);
    }
    record
}

/// `results.json` of `rows` (sorted by id) of the part `shard` of a sweep.
pub fn json_text(sweep: &Sweep, rows: &[ResultRow], shard: Option<Shard>) -> String {
    let mut sorted: Vec<&ResultRow> = rows.iter().collect();
    sorted.sort_by_key(|r| r.id);
    let shard_variants = match shard {
        Some(s) => (0..sweep.variants.len()).filter(|&i| s.contains(i)).count(),
        None => sweep.variants.len(),
    };
    let doc = json!({
        "sweep": metadata(sweep, shard, shard_variants),
        "variants": sorted.iter().map(|r| record(sweep, r)).collect::<Vec<_>>(),
    });
    pretty(&doc)
}

fn pretty(doc: &Value) -> String {
    let mut text = serde_json::to_string_pretty(doc).unwrap_or_else(|_| doc.to_string());
    text.push('\n');
    text
}

/// Writes `results.json` and `results.csv` atomically: both to temporary
/// files, then renamed, `results.json` first: a reader never sees half a
/// file, a failed write (a full disk) leaves both as they were, and
/// `results.csv` never holds a variant that `results.json` lacks.
pub fn write_results(
    dir: &Path,
    sweep: &Sweep,
    rows: &[ResultRow],
    shard: Option<Shard>,
) -> Result<(), SweepError> {
    let json = json_text(sweep, rows, shard);
    let csv = csv_text(sweep, rows);
    write_all_atomic(&[
        (&dir.join(RESULTS_JSON), json.as_bytes()),
        (&dir.join(RESULTS_CSV), csv.as_bytes()),
    ])?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_summary_field_has_a_column() {
        let scenario = crate::scenario::Scenario::embedded("segmented_2d").unwrap();
        let model = crate::builder::build_batch(&[scenario.robot_spec().unwrap()]);
        let summary = crate::metrics::summarise(&model.robots[0], &[], 1);
        let value = serde_json::to_value(&summary).unwrap();
        let mut fields: Vec<&str> = value
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .filter(|k| *k != "failure")
            .collect();
        // a robot in a pipe route has the route's figures too (one frame)
        let elbow = crate::scenario::Scenario::embedded("elbow_90").unwrap();
        let mut sim = crate::sim::Simulation::from_scenario(&elbow).unwrap();
        sim.step_frame();
        let mut summary = sim.summaries(0)[0].clone();
        // NaN (and so not written) until a steady cycle, a traverse and a
        // stuck robot exist
        summary.route_speed_m_per_s = 0.0;
        summary.traverse_time_s = 0.0;
        summary.stuck_time_s = 0.0;
        let routed = serde_json::to_value(summary).unwrap();
        let extra: Vec<String> = routed
            .as_object()
            .unwrap()
            .keys()
            .filter(|k| *k != "failure" && *k != "route" && !fields.contains(&k.as_str()))
            .cloned()
            .collect();
        fields.extend(extra.iter().map(String::as_str));
        fields.sort_unstable();
        let mut columns: Vec<&str> = METRICS.iter().map(|m| m.column).collect();
        columns.sort_unstable();
        assert_eq!(columns, fields, "METRICS must list every field of Summary");
    }
}
