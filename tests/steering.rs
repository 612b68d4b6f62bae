//! The steering acceptance of issue 15 (docs/control.md, "Steering with
//! cables"): the heading controller turns a robot by 90 deg on its
//! longitudinal cables and then holds the new heading within 5 deg. A
//! small fast robot (10 cm across, 25 cm long, 8 strands per family, one
//! segment per bar, its wave at 0.3 m/s), so that it runs in CI time on
//! the CPU reference at the auto substep (1e-4 s): 22 s simulated, about
//! 25 s of wall time on one core. `examples/heading_cables.rs` runs the
//! same robot and the prototype. The turn is not converged in the
//! substep: at half of it the robot comes within 5 deg of the goal at
//! 20.3 s instead of 13.4 s (docs/control.md), so this checks the auto
//! substep's run only.

use braidworm::sensors::BatchSensors;
use braidworm::sim::Simulation;

mod support;

/// The robot and its controller (the keys of examples/heading_cables.rs).
const KEYS: &[(&str, &str)] = &[
    ("geometry.rest_radius", "0.05"),
    ("geometry.length", "0.25"),
    ("geometry.strands_per_family", "8"),
    ("geometry.segments_per_bar", "1"),
    ("actuation.actuators", "6"),
    ("actuation.wave_speed", "0.3"),
    ("control.controller", "\"heading\""),
    ("control.goal_heading_deg", "90"),
    ("control.heading_gain", "3"),
    ("control.max_turn", "1"),
    ("control.min_stroke_time", "0.3"),
    ("control.cable_stroke", "0.9"),
    ("control.cable_slack", "0.5"),
    (
        "control.cables",
        "[{ from_ring = 0, to_ring = 22, side = \"left\" }, \
          { from_ring = 0, to_ring = 22, side = \"right\" }]",
    ),
];

#[test]
fn the_heading_controller_turns_a_robot_by_90_degrees_on_its_cables_and_holds_it() {
    let s = support::scenarios::prototype(KEYS);
    let mut sim = Simulation::from_scenario(&s).expect("simulation");
    let seconds = 22.0;
    sim.run_for(seconds);
    assert!(sim.failed.iter().all(|f| !f), "the robot failed");
    let names = BatchSensors::names(&sim.model, &sim.sensor_map, 0);
    let k = names.iter().position(|n| n == "heading_rad").unwrap();
    let heading: Vec<f64> = sim.sensor_log[0]
        .iter()
        .map(|v| v[k].to_degrees())
        .collect();
    let frame = s.solver.frame_dt;
    // the heading's mean over one wave cycle (the stride rocks the
    // tail-to-head line by a few degrees within a cycle)
    let period = s.wave(s.body_length()).unwrap().period();
    let window = (period / frame).round() as usize;
    let mean: Vec<f64> = heading
        .windows(window)
        .map(|w| w.iter().sum::<f64>() / window as f64)
        .collect();
    let reach = mean
        .iter()
        .position(|h| (h - 90.0).abs() < 5.0)
        .expect("the heading comes within 5 deg of 90");
    let worst = mean[reach..]
        .iter()
        .map(|h| (h - 90.0).abs())
        .fold(0.0, f64::max);
    let after = (mean.len() - reach) as f64 * frame;
    println!(
        "cycle-mean heading within 5 deg of 90 after {:.2} s, then at most {worst:.2} deg off \
         for {after:.2} s; frame heading at the end {:.2} deg",
        (reach + window) as f64 * frame,
        heading[heading.len() - 1]
    );
    assert!(reach as f64 * frame < 16.0, "{reach}");
    assert!(after > 5.0, "held for {after} s only");
    assert!(worst < 5.0, "{worst} deg");
}
