//! Results of a sweep: one row per variant, written as `results.csv` (plain
//! comma-separated, a header row, strings with commas or quotes quoted as
//! RFC 4180 says, numbers in Rust's shortest round-trip form, an empty cell
//! for a value that does not exist) and `results.json`; reading them back to
//! resume; shards; and merging shard outputs.
//!
//! Columns of `results.csv`: `id`, `repeat`, every swept parameter by the
//! name written in the sweep file, every metric of
//! [`Summary`] ([`METRICS`], units in the names),
//! `status` (`ok` or `failed`), `failure_check`, `failure_time_s`,
//! `failure_reason`, `backend` and `fingerprint`. The measured metrics of a
//! failed variant (speed, slip, work, ...) are empty: its state was not
//! physical.

use super::{Sweep, SweepError, Variant};
use crate::metrics::{Failure, Summary};
use crate::output::write_atomic;
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::path::Path;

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
    metric!(peak_cable_tension_n, "peak cable tension", "N", true),
    metric!(contact_fraction, "ground contact fraction", "-", true),
    metric!(max_strand_strain, "largest strand strain", "-", false),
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
        }
    }

    /// The value of metric `column`.
    pub fn metric(&self, column: &str) -> Option<f64> {
        METRICS
            .iter()
            .position(|m| m.column == column)
            .and_then(|i| self.metrics[i])
    }
}

/// A part of a sweep: every `count`-th variant starting at `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based shard index, `< count`.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Whether variant `id` belongs to this shard.
    pub fn contains(&self, id: usize) -> bool {
        id % self.count == self.index
    }

    /// `K/N`.
    pub fn label(&self) -> String {
        format!("{}/{}", self.index, self.count)
    }

    /// The shard of a run: `--shard K/N`, or `--shard N` with the index from
    /// the environment, or both from the environment: Slurm's
    /// `SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT`,
    /// or Kubernetes' `JOB_COMPLETION_INDEX` of `BRAIDWORM_SHARD_COUNT`.
    /// `None`: the whole sweep (also for `0/1`).
    pub fn resolve(
        arg: Option<&str>,
        env: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<Shard>, SweepError> {
        let usage = |m: String| SweepError::Usage(m);
        let number = |name: &str, text: &str| -> Result<usize, SweepError> {
            text.trim().parse::<usize>().map_err(|_| {
                usage(format!(
                    "{name} = {text:?}: expected a non-negative whole number"
                ))
            })
        };
        let env_index = || -> Result<Option<(usize, &'static str)>, SweepError> {
            if let Some(id) = env("SLURM_ARRAY_TASK_ID") {
                let id = number("SLURM_ARRAY_TASK_ID", &id)?;
                let min = match env("SLURM_ARRAY_TASK_MIN") {
                    Some(m) => number("SLURM_ARRAY_TASK_MIN", &m)?,
                    None => 0,
                };
                let index = id.checked_sub(min).ok_or_else(|| {
                    usage(format!(
                        "SLURM_ARRAY_TASK_ID = {id} is below SLURM_ARRAY_TASK_MIN = {min}"
                    ))
                })?;
                return Ok(Some((index, "SLURM_ARRAY_TASK_ID")));
            }
            if let Some(i) = env("JOB_COMPLETION_INDEX") {
                return Ok(Some((
                    number("JOB_COMPLETION_INDEX", &i)?,
                    "JOB_COMPLETION_INDEX",
                )));
            }
            Ok(None)
        };
        let (index, count, source) = match arg {
            Some(text) => match text.split_once('/') {
                Some((k, n)) => (
                    number("--shard K", k)?,
                    number("--shard N", n)?,
                    "--shard".to_string(),
                ),
                None => {
                    let count = number("--shard N", text)?;
                    let (index, from) = env_index()?.ok_or_else(|| {
                        usage(format!(
                            "--shard {text}: the shard index comes from SLURM_ARRAY_TASK_ID or \
                             JOB_COMPLETION_INDEX, and neither is set; give --shard K/{text}"
                        ))
                    })?;
                    (index, count, from.to_string())
                }
            },
            None => match env_index()? {
                None => return Ok(None),
                Some((index, from)) => {
                    let count_var = if from == "SLURM_ARRAY_TASK_ID" {
                        "SLURM_ARRAY_TASK_COUNT"
                    } else {
                        "BRAIDWORM_SHARD_COUNT"
                    };
                    let count = env(count_var).ok_or_else(|| {
                        usage(format!(
                            "{from} is set but {count_var} is not: set it to the number of \
                             shards, or pass --shard N"
                        ))
                    })?;
                    (index, number(count_var, &count)?, from.to_string())
                }
            },
        };
        if count == 0 || index >= count {
            return Err(usage(format!(
                "shard {index}/{count} (from {source}): need 0 <= K < N, N >= 1 (K is 0-based)"
            )));
        }
        Ok((count > 1).then_some(Shard { index, count }))
    }
}

/// The header of `results.csv`.
pub fn header(sweep: &Sweep) -> Vec<String> {
    let mut h = vec!["id".to_string(), "repeat".to_string()];
    h.extend(sweep.parameters.iter().map(|p| p.name.clone()));
    h.extend(METRICS.iter().map(|m| m.column.to_string()));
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

/// Shortest round-trip form of a number, in exponent form when very small
/// or very large.
pub fn format_number(v: f64) -> String {
    let magnitude = v.abs();
    if v == 0.0 || (1e-5..1e16).contains(&magnitude) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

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

/// One CSV field, quoted when it holds a comma, a quote, a line break or
/// leading or trailing space.
fn escape(field: &str) -> String {
    let needs_quotes =
        field.contains([',', '"', '\n', '\r']) || field.starts_with(' ') || field.ends_with(' ');
    if needs_quotes {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

fn csv_line(out: &mut String, fields: &[String]) {
    let escaped: Vec<String> = fields.iter().map(|f| escape(f)).collect();
    out.push_str(&escaped.join(","));
    out.push('\n');
}

/// Parses CSV text (RFC 4180: quoted fields, doubled quotes) into records.
pub fn parse_csv(text: &str) -> Result<Vec<Vec<String>>, String> {
    let mut records = Vec::new();
    let mut record = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut line = 1usize;
    let mut quoted = false;
    let mut at_field_start = true;
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                '\n' => {
                    line += 1;
                    field.push(c);
                }
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' if at_field_start => {
                quoted = true;
                at_field_start = false;
            }
            '"' => return Err(format!("line {line}: a quote inside an unquoted field")),
            ',' => {
                record.push(std::mem::take(&mut field));
                at_field_start = true;
            }
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                record.push(std::mem::take(&mut field));
                records.push(std::mem::take(&mut record));
                line += 1;
                at_field_start = true;
            }
            _ => {
                field.push(c);
                at_field_start = false;
            }
        }
    }
    if quoted {
        return Err(format!("line {line}: an unterminated quoted field"));
    }
    if !field.is_empty() || !record.is_empty() {
        record.push(field);
        records.push(record);
    }
    Ok(records)
}

/// `results.csv` of `rows` (sorted by id).
pub fn csv_text(sweep: &Sweep, rows: &[ResultRow]) -> String {
    let mut out = String::new();
    csv_line(&mut out, &header(sweep));
    let mut sorted: Vec<&ResultRow> = rows.iter().collect();
    sorted.sort_by_key(|r| r.id);
    for row in sorted {
        csv_line(&mut out, &cells(sweep, row));
    }
    out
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
        "fingerprint": sweep.fingerprint,
        "mode": sweep.mode.name(),
        "repeat": sweep.repeat,
        "total_variants": sweep.variants.len(),
        "shard": shard.map(|s| json!({"index": s.index, "count": s.count, "variants": shard_variants})),
        "parameters": parameters,
        "columns": header(sweep),
        "metric_units": METRICS.iter().map(|m| (m.column.to_string(), Value::String(m.unit.to_string()))).collect::<Map<String, Value>>(),
        "braidworm_version": env!("CARGO_PKG_VERSION"),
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
    json!({
        "id": row.id,
        "repeat": row.repeat,
        "parameters": parameters,
        "status": if row.failure.is_some() { "failed" } else { "ok" },
        "failure": row.failure.as_ref().map(|f| json!({"check": f.check, "time_s": number(f.time), "reason": f.detail})),
        "backend": row.backend,
        "fingerprint": row.fingerprint,
        "metrics": metrics,
    })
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

/// Writes `results.json`, then `results.csv`, each atomically (temporary
/// file, rename): a reader never sees half a file, and `results.csv` never
/// holds a variant that `results.json` lacks.
pub fn write_results(
    dir: &Path,
    sweep: &Sweep,
    rows: &[ResultRow],
    shard: Option<Shard>,
) -> Result<(), SweepError> {
    write_atomic(
        &dir.join(RESULTS_JSON),
        json_text(sweep, rows, shard).as_bytes(),
    )?;
    write_atomic(&dir.join(RESULTS_CSV), csv_text(sweep, rows).as_bytes())?;
    Ok(())
}

/// Removes temporary files that a killed run left in `dir`
/// (`.results.csv.tmp-PID`, ...).
pub fn remove_stale_temporaries(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with(".results.csv.tmp-") || name.starts_with(".results.json.tmp-") {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

fn results_error(path: &Path, message: impl Into<String>) -> SweepError {
    SweepError::Results {
        path: path.display().to_string(),
        message: message.into(),
    }
}

const ELSEWHERE: &str = "use another --out folder, or move the old results away";

/// Parses one row of `results.csv` of `sweep` (the header already checked).
fn parse_row(sweep: &Sweep, record: &[String]) -> Result<ResultRow, String> {
    let p = sweep.parameters.len();
    let id: usize = record[0]
        .parse()
        .map_err(|_| format!("id {:?} is not a whole number", record[0]))?;
    let repeat: u32 = record[1]
        .parse()
        .map_err(|_| format!("repeat {:?} is not a whole number", record[1]))?;
    let mut metrics = Vec::with_capacity(METRICS.len());
    for (m, cell) in METRICS.iter().zip(&record[2 + p..]) {
        metrics.push(if cell.is_empty() {
            None
        } else {
            Some(
                cell.parse::<f64>()
                    .map_err(|_| format!("{} = {cell:?} is not a number", m.column))?,
            )
        });
    }
    let rest = &record[2 + p + METRICS.len()..];
    let failure = match rest[0].as_str() {
        "ok" => None,
        "failed" => Some(Failure {
            check: rest[1].clone(),
            time: rest[2]
                .parse()
                .map_err(|_| format!("failure_time_s = {:?} is not a number", rest[2]))?,
            detail: rest[3].clone(),
        }),
        other => return Err(format!("status = {other:?}: expected ok or failed")),
    };
    Ok(ResultRow {
        id,
        repeat,
        fingerprint: rest[5].clone(),
        metrics,
        failure,
        backend: rest[4].clone(),
    })
}

/// The rows already in `dir` for this sweep and shard (empty when there are
/// none). Refuses a folder that holds another sweep's results, another
/// shard's, or a file it cannot read, naming what differs.
pub fn read_existing(
    dir: &Path,
    sweep: &Sweep,
    shard: Option<Shard>,
) -> Result<Vec<ResultRow>, SweepError> {
    let json_path = dir.join(RESULTS_JSON);
    if let Ok(text) = std::fs::read_to_string(&json_path) {
        let doc: Value = serde_json::from_str(&text).map_err(|e| {
            results_error(
                &json_path,
                format!("is not a braidworm results file ({e}); {ELSEWHERE}"),
            )
        })?;
        let theirs = &doc["sweep"];
        if theirs["fingerprint"].as_str() != Some(sweep.fingerprint.as_str()) {
            return Err(results_error(
                &json_path,
                format!(
                    "holds the results of a different sweep (`{}`, fingerprint {}; this sweep's \
                     is {}: its base, [set] or parameters differ); {ELSEWHERE}",
                    theirs["name"].as_str().unwrap_or("?"),
                    theirs["fingerprint"].as_str().unwrap_or("none"),
                    sweep.fingerprint
                ),
            ));
        }
        let their_shard = match &theirs["shard"] {
            Value::Null => None,
            s => Some(Shard {
                index: s["index"].as_u64().unwrap_or(0) as usize,
                count: s["count"].as_u64().unwrap_or(1) as usize,
            }),
        };
        if their_shard != shard {
            let name = |s: Option<Shard>| s.map_or("the whole sweep".to_string(), |s| s.label());
            return Err(results_error(
                &json_path,
                format!(
                    "holds the results of shard {} but this run is shard {}: give each shard \
                     its own --out folder and join them with `braidworm merge`",
                    name(their_shard),
                    name(shard)
                ),
            ));
        }
    }
    let csv_path = dir.join(RESULTS_CSV);
    let text = match std::fs::read_to_string(&csv_path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(results_error(&csv_path, format!("cannot be read: {e}"))),
    };
    let records = parse_csv(&text).map_err(|e| {
        results_error(
            &csv_path,
            format!("is not a valid CSV file ({e}); {ELSEWHERE}"),
        )
    })?;
    let expected = header(sweep);
    let Some((their_header, rows)) = records.split_first() else {
        return Ok(Vec::new());
    };
    if *their_header != expected {
        return Err(results_error(
            &csv_path,
            format!(
                "holds the results of a different sweep (its columns are {}, this sweep's \
                 are {}); {ELSEWHERE}",
                their_header.join(","),
                expected.join(",")
            ),
        ));
    }
    let mut seen = std::collections::BTreeSet::new();
    let mut out = Vec::with_capacity(rows.len());
    for (i, record) in rows.iter().enumerate() {
        let line = i + 2;
        if record.len() != expected.len() {
            return Err(results_error(
                &csv_path,
                format!(
                    "line {line} has {} fields, the header {}; {ELSEWHERE}",
                    record.len(),
                    expected.len()
                ),
            ));
        }
        let row = parse_row(sweep, record)
            .map_err(|e| results_error(&csv_path, format!("line {line}: {e}; {ELSEWHERE}")))?;
        let expected_fp = sweep.variants.get(row.id).map(|v| v.fingerprint.as_str());
        if expected_fp != Some(row.fingerprint.as_str()) {
            return Err(results_error(
                &csv_path,
                format!(
                    "holds the results of a different sweep: line {line}, variant {} has \
                     fingerprint {}, but this sweep's variant {} is {} ({}); {ELSEWHERE}",
                    row.id,
                    row.fingerprint,
                    row.id,
                    expected_fp.unwrap_or("missing (it has fewer variants)"),
                    if expected_fp.is_some() {
                        "its scenario differs"
                    } else {
                        "no such variant"
                    }
                ),
            ));
        }
        if let Some(s) = shard {
            if !s.contains(row.id) {
                return Err(results_error(
                    &csv_path,
                    format!(
                        "line {line}: variant {} is not in shard {}; {ELSEWHERE}",
                        row.id,
                        s.label()
                    ),
                ));
            }
        }
        if !seen.insert(row.id) {
            return Err(results_error(
                &csv_path,
                format!("line {line}: variant {} appears twice; {ELSEWHERE}", row.id),
            ));
        }
        out.push(row);
    }
    Ok(out)
}

/// Ids as compact ranges: `3, 7-12, 15`.
pub fn id_ranges(ids: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < ids.len() {
        let mut j = i;
        while j + 1 < ids.len() && ids[j + 1] == ids[j] + 1 {
            j += 1;
        }
        parts.push(if j == i {
            ids[i].to_string()
        } else {
            format!("{}-{}", ids[i], ids[j])
        });
        i = j + 1;
        if parts.len() == 20 && i < ids.len() {
            parts.push(format!("... ({} ids in all)", ids.len()));
            break;
        }
    }
    parts.join(", ")
}

/// Joined shard outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Merged {
    /// The merged `results.csv` (rows sorted by id).
    pub csv: String,
    /// The merged `results.json`.
    pub json: String,
    /// Variants in all.
    pub variants: usize,
    /// Of which failed.
    pub failed: usize,
}

/// Joins the results folders of a sweep's shards: the same sweep
/// (fingerprint and columns) everywhere, every variant exactly once. The
/// merged `results.csv` equals the unsharded run's row for row.
pub fn merge(dirs: &[&Path]) -> Result<Merged, SweepError> {
    if dirs.is_empty() {
        return Err(SweepError::Merge("give at least one results folder".into()));
    }
    let mut meta: Option<(Value, String, Vec<String>)> = None;
    let mut rows: BTreeMap<usize, (Vec<String>, Value, usize)> = BTreeMap::new();
    let mut duplicates: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    for (d, dir) in dirs.iter().enumerate() {
        let json_path = dir.join(RESULTS_JSON);
        let csv_path = dir.join(RESULTS_CSV);
        let read = |p: &Path| {
            std::fs::read_to_string(p).map_err(|e| {
                SweepError::Merge(format!(
                    "{}: {e} (is {} a `braidworm sweep` output folder?)",
                    p.display(),
                    dir.display()
                ))
            })
        };
        let doc: Value = serde_json::from_str(&read(&json_path)?).map_err(|e| {
            SweepError::Merge(format!("{}: not a results file: {e}", json_path.display()))
        })?;
        let fingerprint = doc["sweep"]["fingerprint"]
            .as_str()
            .unwrap_or("")
            .to_string();
        let records = parse_csv(&read(&csv_path)?)
            .map_err(|e| SweepError::Merge(format!("{}: {e}", csv_path.display())))?;
        let Some((head, body)) = records.split_first() else {
            return Err(SweepError::Merge(format!(
                "{}: empty (no header)",
                csv_path.display()
            )));
        };
        match &meta {
            None => meta = Some((doc["sweep"].clone(), fingerprint.clone(), head.clone())),
            Some((_, fp, h)) => {
                if *fp != fingerprint {
                    return Err(SweepError::Merge(format!(
                        "{} holds sweep fingerprint {fingerprint}, {} holds {fp}: these are \
                         different sweeps",
                        dir.display(),
                        dirs[0].display()
                    )));
                }
                if h != head {
                    return Err(SweepError::Merge(format!(
                        "{} has other columns than {}",
                        csv_path.display(),
                        dirs[0].display()
                    )));
                }
            }
        }
        let json_records: BTreeMap<u64, &Value> = doc["variants"]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|r| Some((r["id"].as_u64()?, r)))
                    .collect()
            })
            .unwrap_or_default();
        for (i, record) in body.iter().enumerate() {
            let id: usize = record
                .first()
                .and_then(|c| c.parse().ok())
                .filter(|_| record.len() == head.len())
                .ok_or_else(|| {
                    SweepError::Merge(format!(
                        "{} line {}: not a result row",
                        csv_path.display(),
                        i + 2
                    ))
                })?;
            let json_record = json_records.get(&(id as u64)).ok_or_else(|| {
                SweepError::Merge(format!(
                    "{}: variant {id} is in results.csv but not in results.json",
                    dir.display()
                ))
            })?;
            if let Some((_, _, first)) = rows.get(&id) {
                duplicates
                    .entry(id)
                    .or_insert_with(|| vec![dirs[*first].display().to_string()]);
                if let Some(list) = duplicates.get_mut(&id) {
                    list.push(dir.display().to_string());
                }
                continue;
            }
            rows.insert(id, (record.clone(), (*json_record).clone(), d));
        }
    }
    let Some((mut sweep_meta, _, head)) = meta else {
        return Err(SweepError::Merge("no input".into()));
    };
    if !duplicates.is_empty() {
        let ids: Vec<usize> = duplicates.keys().copied().collect();
        let (first, places) = duplicates
            .iter()
            .next()
            .map(|(k, v)| (*k, v.join(", ")))
            .unwrap_or_default();
        return Err(SweepError::Merge(format!(
            "variants {} appear more than once (variant {first} in {places}): were shards \
             given twice or run with different --shard counts?",
            id_ranges(&ids)
        )));
    }
    let total = sweep_meta["total_variants"].as_u64().unwrap_or(0) as usize;
    let missing: Vec<usize> = (0..total).filter(|i| !rows.contains_key(i)).collect();
    if !missing.is_empty() {
        return Err(SweepError::Merge(format!(
            "variants {} of {total} are missing: run their shards (again; a rerun resumes) \
             and merge all shard folders",
            id_ranges(&missing)
        )));
    }
    if let Some(extra) = rows.keys().find(|&&i| i >= total) {
        return Err(SweepError::Merge(format!(
            "variant {extra} is beyond the sweep's {total} variants"
        )));
    }
    let status_col = head.iter().position(|h| h == "status");
    let mut csv = String::new();
    csv_line(&mut csv, &head);
    let mut failed = 0;
    let mut records = Vec::with_capacity(rows.len());
    for (record, json_record, _) in rows.into_values() {
        if status_col.map(|c| record[c] == "failed").unwrap_or(false) {
            failed += 1;
        }
        csv_line(&mut csv, &record);
        records.push(json_record);
    }
    sweep_meta["shard"] = Value::Null;
    let json = pretty(&json!({"sweep": sweep_meta, "variants": records}));
    Ok(Merged {
        csv,
        json,
        variants: total,
        failed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_quotes_commas_and_empty_cells() {
        let fields: Vec<String> = ["a", "b,c", "say \"hi\"", "", "[0, 9]", "x\ny"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let mut text = String::new();
        csv_line(&mut text, &fields);
        csv_line(&mut text, &fields);
        assert_eq!(
            text.lines().next(),
            Some("a,\"b,c\",\"say \"\"hi\"\"\",,\"[0, 9]\",\"x")
        );
        let parsed = parse_csv(&text).unwrap();
        assert_eq!(parsed, vec![fields.clone(), fields]);
        assert!(parse_csv("a,\"b\n").is_err());
        assert!(parse_csv("a,b\"c\n").is_err());
    }

    #[test]
    fn numbers_round_trip() {
        for v in [0.0, 1.0, -2.5, 1e-20, 0.1 + 0.2, 123456.789, 1e17, 6.02e23] {
            assert_eq!(format_number(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(format_number(60.0), "60");
        assert_eq!(format_number(1e-20), "1e-20");
    }

    #[test]
    fn shards_from_arguments_and_environment() {
        let none = |_: &str| None;
        assert_eq!(Shard::resolve(None, none).unwrap(), None);
        assert_eq!(
            Shard::resolve(Some("2/5"), none).unwrap(),
            Some(Shard { index: 2, count: 5 })
        );
        assert_eq!(Shard::resolve(Some("0/1"), none).unwrap(), None);
        assert!(Shard::resolve(Some("5/5"), none).is_err());
        assert!(Shard::resolve(Some("1/0"), none).is_err());
        assert!(Shard::resolve(Some("a/2"), none).is_err());
        assert!(Shard::resolve(Some("4"), none).is_err());
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("7".to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some("1".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("10".to_string()),
            _ => None,
        };
        assert_eq!(
            Shard::resolve(None, slurm).unwrap(),
            Some(Shard {
                index: 6,
                count: 10
            })
        );
        let k8s = |k: &str| match k {
            "JOB_COMPLETION_INDEX" => Some("3".to_string()),
            _ => None,
        };
        let e = Shard::resolve(None, k8s).unwrap_err().to_string();
        assert!(e.contains("BRAIDWORM_SHARD_COUNT"), "{e}");
        assert_eq!(
            Shard::resolve(Some("8"), k8s).unwrap(),
            Some(Shard { index: 3, count: 8 })
        );
        let k8s_count = |k: &str| match k {
            "JOB_COMPLETION_INDEX" => Some("3".to_string()),
            "BRAIDWORM_SHARD_COUNT" => Some("4".to_string()),
            _ => None,
        };
        assert_eq!(
            Shard::resolve(None, k8s_count).unwrap(),
            Some(Shard { index: 3, count: 4 })
        );
    }

    #[test]
    fn id_ranges_are_compact() {
        assert_eq!(id_ranges(&[1, 2, 3, 7, 9, 10]), "1-3, 7, 9-10");
        assert_eq!(id_ranges(&[]), "");
    }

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
        fields.sort_unstable();
        let mut columns: Vec<&str> = METRICS.iter().map(|m| m.column).collect();
        columns.sort_unstable();
        assert_eq!(columns, fields, "METRICS must list every field of Summary");
    }
}
