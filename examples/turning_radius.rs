//! The prototype with left/right hoop sectors (`control.sectors = 2`) and a
//! constant left/right difference `control.turn`: one batch of robots, one
//! per difference, on the CPU reference; prints each robot's turning radius
//! and heading change and writes a figure (radius against difference, and
//! the paths of the centre of mass) with its CSV.
//!
//! Run with `cargo run --release --example turning_radius -- [SECONDS] [OUT.png]`
//! (default 12.11 s: one warm-up cycle and five steady cycles of 2.018 s;
//! `turning_radius.png`).

use braidworm::builder::build_batch;
use braidworm::plot::{write_stacked_with_csv, LegendPosition, LineChart, Rgb, Series};
use braidworm::scenario::{Scenario, PROTOTYPE_TOML};
use braidworm::sim::Simulation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map_or(Ok(12.11), |s| s.parse())?;
    let out = args
        .next()
        .unwrap_or_else(|| "turning_radius.png".to_string());
    let turns = [-1.0, -0.75, -0.5, -0.25, 0.25, 0.5, 0.75, 1.0];
    let scenarios = turns
        .iter()
        .map(|t| {
            Scenario::from_toml_with_overrides(
                PROTOTYPE_TOML,
                "prototype.toml",
                &[
                    ("control.sectors".to_string(), "2".to_string()),
                    ("control.turn".to_string(), t.to_string()),
                ],
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let specs = scenarios
        .iter()
        .map(|s| s.robot_spec())
        .collect::<Result<Vec<_>, _>>()?;
    let s = &scenarios[0];
    let mut sim = Simulation::new(build_batch(&specs), s.substep(), s.substeps_per_frame());
    sim.run_for(seconds);
    let warmup = s.solver.warmup_cycles as f64 * s.wave(s.body_length())?.period();
    let mut radius_left = Vec::new();
    let mut radius_right = Vec::new();
    let mut paths = LineChart::new("centre of mass paths", "x (m)", "y (m)");
    println!("turn   heading change (deg)   turning rate (deg/s)   turning radius (m)");
    for (r, &turn) in turns.iter().enumerate() {
        let st = sim.steering(r, warmup).ok_or("no sensors recorded")?;
        println!(
            "{turn:+.2}   {:+10.2}   {:+10.3}   {:8.3}",
            st.heading_change_rad.to_degrees(),
            st.turning_rate_rad_per_s.to_degrees(),
            st.turning_radius_m
        );
        if st.turning_radius_m.is_finite() {
            let point = (f64::abs(turn), st.turning_radius_m);
            if turn < 0.0 {
                radius_left.push(point);
            } else {
                radius_right.push(point);
            }
        }
        let path: Vec<(f64, f64)> = sim.samples[r]
            .iter()
            .map(|s| (s.com[0], s.com[1]))
            .collect();
        paths
            .series
            .push(Series::new(format!("turn {turn:+.2}"), path).color(Rgb::palette(r)));
    }
    let mut radius = LineChart::new(
        format!("prototype, 2 sectors per hoop: turning radius after {seconds:.1} s"),
        "left/right difference |turn| (-)",
        "turning radius (m)",
    );
    radius.legend = LegendPosition::UpperRight;
    radius.series.push(
        Series::new("turn > 0 (right sectors weakened)", radius_right)
            .marked()
            .color(Rgb::BLUE),
    );
    radius.series.push(
        Series::new("turn < 0 (left sectors weakened)", radius_left)
            .marked()
            .dashed()
            .color(Rgb::RED),
    );
    write_stacked_with_csv(std::path::Path::new(&out), &[radius, paths])?;
    println!("wrote {out} and its CSV");
    Ok(())
}
