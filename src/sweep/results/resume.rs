//! Reading back the results a folder already holds, to resume a sweep:
//! refuses another sweep's or another shard's results.

use super::{error_columns, header, ResultRow, Shard, METRICS, RESULTS_CSV, RESULTS_JSON};
use crate::metrics::Failure;
use crate::output::table::parse as parse_csv;
use crate::sweep::{Sweep, SweepError};
use serde_json::Value;
use std::path::Path;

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
    let errors = error_columns(sweep).len();
    let mut relative_errors = Vec::with_capacity(errors);
    for (name, cell) in error_columns(sweep)
        .iter()
        .zip(&record[2 + p + METRICS.len()..])
    {
        relative_errors.push(if cell.is_empty() {
            None
        } else {
            Some(
                cell.parse::<f64>()
                    .map_err(|_| format!("{name} = {cell:?} is not a number"))?,
            )
        });
    }
    let rest = &record[2 + p + METRICS.len() + errors..];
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
        relative_errors,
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
