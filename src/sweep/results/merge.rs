//! `braidworm merge`: joining the results folders of a sweep's shards.

use super::{pretty, RESULTS_CSV, RESULTS_JSON};
use crate::output::table::{parse as parse_csv, Table};
use crate::sweep::SweepError;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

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
    let bad_table = |e: crate::Error| SweepError::Merge(format!("results.csv: {e}"));
    let mut csv = Table::new(&head).map_err(bad_table)?;
    let mut failed = 0;
    let mut records = Vec::with_capacity(rows.len());
    for (record, json_record, _) in rows.into_values() {
        if status_col.map(|c| record[c] == "failed").unwrap_or(false) {
            failed += 1;
        }
        csv.row(&record).map_err(bad_table)?;
        records.push(json_record);
    }
    sweep_meta["shard"] = Value::Null;
    let json = pretty(&json!({"sweep": sweep_meta, "variants": records}));
    Ok(Merged {
        csv: csv.finish(),
        json,
        variants: total,
        failed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn id_ranges_are_compact() {
        assert_eq!(id_ranges(&[1, 2, 3, 7, 9, 10]), "1-3, 7, 9-10");
        assert_eq!(id_ranges(&[]), "");
    }
}
