//! The heading controller steering with longitudinal cables
//! (`control.cables`, docs/control.md "Steering with cables"): the
//! prototype with 2-sector hoops and a cable along each side against the
//! same prototype with the sectors alone, and the small fast robot of
//! `tests/steering.rs`, each told to turn to 90 deg; and the prototype on
//! its cables alone (whole hoops), with the proportional law and with the
//! integral term (`control.heading_integral_gain = 0.5`). Prints, per robot,
//! when the heading first comes within 5 deg of the goal, the largest
//! error after that (of the frame's heading and of its mean over one
//! wave cycle), the mean turning rate until then (or over the run) and
//! writes a figure of the headings against time with its CSV.
//!
//! Run with `cargo run --release --example heading_cables -- [SECONDS]
//! [OUT.png] [SUBSTEP_SCALE]` (default 60 s for the prototypes, the small
//! robot always 22 s as in tests/steering.rs; `heading_cables.png`;
//! SUBSTEP_SCALE 0.5 runs every robot at half its auto substep, the
//! convergence check: the small robot's turn agrees while its cable pulls
//! fully, its reach time does not; `examples/cable_roll.rs` shows why).

use braidworm::builder::build_batch;
use braidworm::plot::{write_stacked_with_csv, LegendPosition, LineChart, Rgb, Series};
use braidworm::scenario::{Scenario, PROTOTYPE_TOML};
use braidworm::sensors::BatchSensors;
use braidworm::sim::Simulation;

#[path = "common/small_cable_robot.rs"]
mod small_cable_robot;

use small_cable_robot::{sides, BODY as SMALL, HEADING, LAST_RING};

fn scenario(keys: &[(&str, &str)], extra: &[(&str, String)]) -> Result<Scenario, braidworm::Error> {
    let mut all: Vec<(String, String)> = HEADING
        .iter()
        .chain(keys)
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    all.extend(extra.iter().map(|(k, v)| (k.to_string(), v.clone())));
    Scenario::from_toml_with_overrides(PROTOTYPE_TOML, "prototype.toml", &all)
}

/// Per robot its (time, heading in deg) per frame; the substep and the
/// wave's period, s.
type Headings = (Vec<Vec<(f64, f64)>>, f64, f64);

/// Runs `scenarios` as one batch for `seconds` at `scale` times the auto
/// substep; returns per robot its (time, heading in deg) per frame.
fn headings(
    scenarios: &[Scenario],
    seconds: f64,
    scale: f64,
) -> Result<Headings, Box<dyn std::error::Error>> {
    let specs = scenarios
        .iter()
        .map(|s| s.robot_spec())
        .collect::<Result<Vec<_>, _>>()?;
    let s = &scenarios[0];
    let frame = s.solver.frame_dt;
    let substeps = (s.substeps_per_frame() as f64 / scale).round() as u32;
    let h = frame / substeps as f64;
    let mut sim = Simulation::new(build_batch(&specs), h, substeps);
    sim.run_for(seconds);
    let mut out = Vec::new();
    for r in 0..scenarios.len() {
        let names = BatchSensors::names(&sim.model, &sim.sensor_map, r);
        let k = names
            .iter()
            .position(|n| n == "heading_rad")
            .ok_or("no heading")?;
        out.push(
            sim.sensor_log[r]
                .iter()
                .enumerate()
                .map(|(i, v)| ((i + 1) as f64 * frame, v[k].to_degrees()))
                .collect(),
        );
    }
    let period = s.wave(s.body_length())?.period();
    Ok((out, h, period))
}

/// When the heading's mean over one wave cycle first comes within 5 deg
/// of 90 (the end of that cycle), the largest error after (of that mean,
/// and of the frame's heading from the end of that cycle), and the mean
/// rate until then (deg/s).
fn judge(series: &[(f64, f64)], period: f64, frame: f64) -> (Option<f64>, f64, f64, f64) {
    let window = ((period / frame).round() as usize).max(1);
    let mean: Vec<f64> = series
        .windows(window)
        .map(|w| w.iter().map(|p| p.1).sum::<f64>() / window as f64)
        .collect();
    let reach = mean.iter().position(|h| (h - 90.0).abs() < 5.0);
    let worst = |v: &mut dyn Iterator<Item = f64>| v.map(|h| (h - 90.0).abs()).fold(0.0, f64::max);
    let (after, after_mean) = match reach {
        Some(i) => (
            worst(&mut series[i + window - 1..].iter().map(|p| p.1)),
            worst(&mut mean[i..].iter().copied()),
        ),
        None => (f64::NAN, f64::NAN),
    };
    let end = reach.map_or(series.len() - 1, |i| i + window - 1);
    let rate = series[end].1 / series[end].0;
    (
        reach.map(|i| series[i + window - 1].0),
        after,
        after_mean,
        rate,
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map_or(Ok(60.0), |s| s.parse())?;
    let out = args
        .next()
        .unwrap_or_else(|| "heading_cables.png".to_string());
    let scale: f64 = args.next().map_or(Ok(1.0), |s| s.parse())?;
    let prototype = [
        scenario(
            &[("control.sectors", "2")],
            &[("control.cables", sides(42))],
        )?,
        scenario(&[("control.sectors", "2")], &[])?,
        scenario(&[], &[("control.cables", sides(42))])?,
        scenario(
            &[("control.heading_integral_gain", "0.5")],
            &[("control.cables", sides(42))],
        )?,
    ];
    let small = [scenario(SMALL, &[("control.cables", sides(LAST_RING))])?];
    let (big, h_big, period_big) = headings(&prototype, seconds, scale)?;
    let small_seconds = 22.0;
    let (little, h_small, period_small) = headings(&small, small_seconds, scale)?;
    let frame = prototype[0].solver.frame_dt;
    let robots = [
        ("prototype, sectors + cables", &big[0], period_big, h_big),
        ("prototype, sectors alone", &big[1], period_big, h_big),
        ("prototype, cables", &big[2], period_big, h_big),
        ("prototype, cables, integral", &big[3], period_big, h_big),
        ("small robot, cables", &little[0], period_small, h_small),
    ];
    let mut chart = LineChart::new(
        "heading controller, goal 90 deg",
        "time (s)",
        "heading (deg)",
    );
    chart.legend = LegendPosition::LowerRight;
    println!(
        "robot | substep (s) | cycle mean within 5 deg at (s) | largest frame error after (deg) | largest cycle-mean error after (deg) | mean turning rate until then (deg/s)"
    );
    for (i, (name, series, period, h)) in robots.iter().enumerate() {
        let (reach, after, after_mean, rate) = judge(series, *period, frame);
        println!(
            "{name} | {h:.4e} | {} | {after:.2} | {after_mean:.2} | {rate:.3}",
            reach.map_or("not reached".to_string(), |t| format!("{t:.2}"))
        );
        chart
            .series
            .push(Series::new(*name, series.to_vec()).color(Rgb::palette(i)));
    }
    write_stacked_with_csv(std::path::Path::new(&out), &[chart])?;
    println!("wrote {out} and its CSV");
    Ok(())
}
