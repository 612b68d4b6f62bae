//! `--plot`: one PNG (or SVG, `--plot-format svg`) per metric and swept
//! parameter, in `DIR/plots/`, named `METRIC_vs_PARAMETER.png`.
//!
//! The x axis is the parameter (its values, or their index in the list
//! when they are not numbers); with two parameters in a cartesian sweep
//! there is one line per value of the other one; with more, one line per
//! value of the next parameter in the file while the rest stay at their
//! first values (named in the title). A zip sweep has one line. Each
//! swept value is a marked point (the values are discrete), and a
//! parameter of whole numbers (waves, actuators) or list indices has
//! whole-number ticks. A figure that follows from the inputs alone (mass,
//! nodes, the analytic ideal: not measured) is drawn only against a
//! parameter it depends on, never as flat lines. Failed variants and repeats past the
//! first are left out (repeats are identical). Axis labels carry units.

use super::results::{ResultRow, METRICS};
use super::{Mode, Sweep, SweepError};
use crate::output::ensure_dir;
use crate::plot::{ImageFormat, LineChart, Rgb, Series};
use std::path::{Path, PathBuf};

/// Metrics that are not worth a plot (bookkeeping).
const UNPLOTTED: &[&str] = &["warmup_cycles", "steady_cycles"];

/// Lines per chart at most (the palette repeats after 7).
const MAX_LINES: usize = 12;

/// The x coordinate of each value of a parameter: the number itself when
/// every value is a number, else the index in the list.
fn coordinates(values: &[toml::Value]) -> (Vec<f64>, bool) {
    let numbers: Option<Vec<f64>> = values
        .iter()
        .map(|v| match v {
            toml::Value::Float(f) => Some(*f),
            toml::Value::Integer(i) => Some(*i as f64),
            _ => None,
        })
        .collect();
    match numbers {
        Some(n) => (n, true),
        None => ((0..values.len()).map(|i| i as f64).collect(), false),
    }
}

fn with_unit(label: &str, unit: &str) -> String {
    if unit == "-" {
        label.to_string()
    } else {
        format!("{label} ({unit})")
    }
}

fn file_part(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Whether every line of `chart` is flat (its y the same at every x: the
/// figure does not depend on the chart's parameter).
fn flat(chart: &LineChart) -> bool {
    chart.series.iter().all(|s| {
        let first = s.points.first().map_or(0.0, |p| p.1);
        s.points
            .iter()
            .all(|p| (p.1 - first).abs() <= 1e-12 * first.abs())
    })
}

/// Writes the plots of `rows` into `dir/plots/` as PNG; returns their paths.
pub fn write_plots(
    sweep: &Sweep,
    rows: &[ResultRow],
    dir: &Path,
) -> Result<Vec<PathBuf>, SweepError> {
    write_plots_as(sweep, rows, dir, ImageFormat::Png)
}

/// [`write_plots`] in `format` (`METRIC_vs_PARAMETER.png` or `.svg`).
pub fn write_plots_as(
    sweep: &Sweep,
    rows: &[ResultRow],
    dir: &Path,
    format: ImageFormat,
) -> Result<Vec<PathBuf>, SweepError> {
    let plots = dir.join("plots");
    let p = sweep.parameters.len();
    if p == 0 || rows.is_empty() {
        return Ok(Vec::new());
    }
    ensure_dir(&plots)?;
    let repeat = sweep.repeat as usize;
    // Value indices of every usable row.
    let usable: Vec<(&ResultRow, Vec<usize>)> = rows
        .iter()
        .filter(|r| r.repeat == 0 && r.failure.is_none())
        .map(|r| (r, sweep.value_indices(r.id / repeat)))
        .collect();
    let mut written = Vec::new();
    for (x, px) in sweep.parameters.iter().enumerate() {
        let (xs, numeric) = coordinates(&px.values);
        let line_param = match (sweep.mode, p) {
            (Mode::Zip, _) | (_, 1) => None,
            _ => Some((x + 1) % p),
        };
        let fixed: Vec<usize> = (0..p)
            .filter(|&k| k != x && Some(k) != line_param)
            .collect();
        let mut x_label = with_unit(&px.name, &px.unit);
        if !numeric {
            let legend: Vec<String> = px
                .values
                .iter()
                .enumerate()
                .take(8)
                .map(|(i, v)| format!("{i} = {v}"))
                .collect();
            x_label = format!("{} (list index: {})", px.name, legend.join(", "));
        }
        let note = if fixed.is_empty() {
            String::new()
        } else {
            let parts: Vec<String> = fixed
                .iter()
                .map(|&k| {
                    let q = &sweep.parameters[k];
                    format!("{} = {}", q.name, q.values[0])
                })
                .collect();
            format!(" ({})", parts.join(", "))
        };
        for (m_index, metric) in METRICS.iter().enumerate() {
            if UNPLOTTED.contains(&metric.column) {
                continue;
            }
            let lines: Vec<Option<usize>> = match line_param {
                None => vec![None],
                Some(l) => (0..sweep.parameters[l].values.len())
                    .take(MAX_LINES)
                    .map(Some)
                    .collect(),
            };
            let mut chart = LineChart::new(
                format!("{} vs {}{note}", metric.label, px.name),
                x_label.clone(),
                with_unit(metric.label, metric.unit),
            );
            for (colour, line) in lines.iter().enumerate() {
                let mut points: Vec<(f64, f64)> = usable
                    .iter()
                    .filter(|(_, idx)| fixed.iter().all(|&k| idx[k] == 0))
                    .filter(|(_, idx)| {
                        line.is_none_or(|l| line_param.is_some_and(|lp| idx[lp] == l))
                    })
                    .filter_map(|(row, idx)| row.metrics[m_index].map(|y| (xs[idx[x]], y)))
                    .collect();
                if points.is_empty() {
                    continue;
                }
                points.sort_by(|a, b| a.0.total_cmp(&b.0));
                let name = match (line, line_param) {
                    (Some(l), Some(lp)) => {
                        let q = &sweep.parameters[lp];
                        format!("{} = {}", q.name, q.values[*l])
                    }
                    _ => metric.column.to_string(),
                };
                chart = chart.with_series(
                    Series::new(name, points)
                        .color(Rgb::palette(colour))
                        .marked(),
                );
            }
            // an input-derived figure (mass, nodes) that does not depend on
            // this parameter: no flat lines
            if chart.series.is_empty() || (!metric.measured && flat(&chart)) {
                continue;
            }
            // ... and one line where it does not depend on the lines' parameter
            if !metric.measured && chart.series.windows(2).all(|w| w[0].points == w[1].points) {
                chart.series.truncate(1);
                chart.series[0].name = metric.column.to_string();
            }
            let path = plots.join(format!(
                "{}_vs_{}.{}",
                metric.column,
                file_part(&px.name),
                format.extension()
            ));
            chart.write(&path)?;
            written.push(path);
        }
    }
    Ok(written)
}
