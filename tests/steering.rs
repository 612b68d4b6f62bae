//! The steering acceptance of issue 15 (docs/control.md, "Steering with
//! cables"): the heading controller turns a robot by 90 deg on its
//! longitudinal cables and then holds the new heading within 5 deg.
//!
//! The prototype does, with the controller's integral term (the last
//! test): its turn converges in the substep, and the integral takes up the
//! cables' dead zone, where the proportional law alone stops short.
//!
//! A small fast robot (10 cm across, 25 cm long, 8 strands per family, one
//! segment per bar, its wave at 0.3 m/s) on the proportional law runs in
//! less CI time on the CPU reference at the auto substep (2.5e-5 s, the
//! cap of a robot with cables, `substep::MAX_AUTO_SUBSTEP_CABLES`): 22 s
//! simulated. `examples/heading_cables.rs` runs the same robot and the
//! prototype. Neither its turn nor its approach to the goal is converged in the
//! substep: the round body rolls about its long axis from one face of its
//! footprint to another while it turns, and where it lands sets the turn
//! rate (cycle-mean heading at 8 s: 73.3, 53.6, 49.7, 56.3 deg at 1e-4,
//! 5e-5, 2.5e-5, 1.25e-5 s) and the reach time (9.9, 12.9, 15.2, 20.7 s;
//! measured 24 December 2026 after the bend sweeps began to accumulate
//! their multipliers, docs/physics.md "Bending: more sweeps"; before, with
//! bending up to twice too stiff, 53.0, 52.3, 51.1 deg at 8 s at 1e-4, 5e-5,
//! 2.5e-5 s; docs/control.md, `examples/cable_roll.rs`). So the small
//! robot's reach and hold checked here are the auto substep's, its hold
//! 5.8 deg; its integral term did not help (docs/control.md). The small
//! robot's tests: about 40 s of wall time on one core; the prototype's
//! about 3 minutes.

use braidworm::sensors::BatchSensors;
use braidworm::sim::Simulation;

mod support;

#[path = "../examples/common/small_cable_robot.rs"]
mod small_cable_robot;

/// The cycle-mean heading (deg) of the small robot run for `seconds` with
/// `extra` keys: per frame from the end of the first wave cycle, the
/// frame heading's mean over the cycle before it (the stride rocks the
/// tail-to-head line by a few degrees within a cycle); and the frame, s.
fn cycle_mean_heading(extra: &[(&str, &str)], seconds: f64) -> (Vec<f64>, Vec<f64>, f64) {
    // the robot and its controller (examples/common/small_cable_robot.rs,
    // shared with examples/heading_cables.rs and examples/cable_roll.rs)
    cycle_mean_heading_of(small_cable_robot::keys(), extra, seconds)
}

/// [`cycle_mean_heading`] of the prototype with the keys `robot` and
/// `extra`.
fn cycle_mean_heading_of(
    robot: Vec<(String, String)>,
    extra: &[(&str, &str)],
    seconds: f64,
) -> (Vec<f64>, Vec<f64>, f64) {
    let keys: Vec<(&str, &str)> = robot
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .chain(extra.iter().copied())
        .collect();
    let s = support::scenarios::prototype(&keys);
    let mut sim = Simulation::from_scenario(&s).expect("simulation");
    sim.run_for(seconds);
    assert!(sim.failed.iter().all(|f| !f), "the robot failed");
    let names = BatchSensors::names(&sim.model, &sim.sensor_map, 0);
    let k = names.iter().position(|n| n == "heading_rad").unwrap();
    let heading: Vec<f64> = sim.sensor_log[0]
        .iter()
        .map(|v| v[k].to_degrees())
        .collect();
    let frame = s.solver.frame_dt;
    let period = s.wave(s.body_length()).unwrap().period();
    let window = (period / frame).round() as usize;
    let mean: Vec<f64> = heading
        .windows(window)
        .map(|w| w.iter().sum::<f64>() / window as f64)
        .collect();
    (mean, heading, frame)
}

/// The index of the first cycle-mean heading within 5 deg of 90, and the
/// largest error (deg) from there on.
fn reach_and_hold(mean: &[f64]) -> (usize, f64) {
    let reach = mean
        .iter()
        .position(|h| (h - 90.0).abs() < 5.0)
        .expect("the heading comes within 5 deg of 90");
    let worst = mean[reach..]
        .iter()
        .map(|h| (h - 90.0).abs())
        .fold(0.0, f64::max);
    (reach, worst)
}

#[test]
fn the_heading_controller_turns_a_robot_by_90_degrees_on_its_cables_and_holds_it() {
    let (mean, heading, frame) = cycle_mean_heading(&[], 22.0);
    let window = heading.len() - mean.len() + 1;
    let (reach, worst) = reach_and_hold(&mean);
    let after = (mean.len() - reach) as f64 * frame;
    println!(
        "cycle-mean heading within 5 deg of 90 after {:.2} s, then at most {worst:.2} deg off \
         for {after:.2} s; frame heading at the end {:.2} deg",
        (reach + window) as f64 * frame,
        heading[heading.len() - 1]
    );
    assert!(reach as f64 * frame < 16.0, "{reach}");
    assert!(after > 5.0, "held for {after} s only");
    // measured 5.82 deg at the auto substep (4.96 at 1.25e-5 s, 10.7 at
    // 5e-5 s, 21.9 at 1e-4 s): not the 5 deg of issue 15 yet
    assert!(worst < 7.0, "{worst} deg");
}

/// While the cable pulls fully (the heading error above `1 / heading_gain`
/// rad, the turn at `max_turn`) the cycle-mean heading at 8 s at the auto
/// substep (2.5e-5 s) and at half of it agree within 15 % (measured 49.70
/// and 56.33 deg, 12 %: the roll, above; docs/control.md, "Steering with
/// cables"). 8 s at both substeps: about 20 s of wall time on one core.
#[test]
fn the_cables_full_pull_turns_the_robot_alike_at_half_the_substep() {
    let at = |extra: &[(&str, &str)]| {
        let (mean, _, frame) = cycle_mean_heading(extra, 8.0);
        // the mean over the last whole cycle
        let last = mean[mean.len() - 1];
        println!("{extra:?}: cycle-mean heading at 8 s {last:.2} deg (frame {frame} s)");
        last
    };
    let auto = at(&[]);
    let half = at(&[("solver.substep", "1.25e-5")]);
    assert!(auto > 40.0 && half > 40.0, "{auto} {half} deg: not turning");
    assert!(
        (auto - half).abs() < 0.15 * half,
        "{auto} deg at the auto substep against {half} deg at half of it"
    );
}

/// The prototype itself (25 cm, 1.2e3 nodes) on a cable along each side
/// (ring 0 to 42, whole hoops), told by the heading controller with its
/// integral term (`control.heading_integral_gain = 0.5`, the small robot's
/// gains otherwise) to turn to 90 deg: it turns steadily (about 4.2 deg/s)
/// and its cycle-mean heading comes within 5 deg of the goal at 23.6 s,
/// then stays within 5 deg (89.2 to 90.4 deg from 38 to 60 s). Measured 24
/// December 2026 over 60 s: at half the auto substep (1.25e-5 s) it comes
/// within 5 deg at 23.95 s and holds within 5 deg to 60 s (its heading at
/// 10 s and 18 s 40.7 and 73.8 deg against 40.4 and 73.3 at the auto
/// substep; it settles at 94 deg from 50 s on); with the proportional law
/// alone it stops 13 to 16 deg short (cycle-mean 74 to 77 deg from 20 to
/// 40 s: the cables' dead zone, docs/control.md "Steering with cables").
/// 40 s at the auto substep (2.5e-5 s): about 3 minutes of wall time on
/// one core.
#[test]
fn the_heading_integral_turns_the_prototype_by_90_degrees_on_its_cables_and_holds_it() {
    let robot: Vec<(String, String)> = small_cable_robot::HEADING
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .chain([
            (
                "control.heading_integral_gain".to_string(),
                "0.5".to_string(),
            ),
            ("control.cables".to_string(), small_cable_robot::sides(42)),
        ])
        .collect();
    let (mean, heading, frame) = cycle_mean_heading_of(robot, &[], 40.0);
    let window = heading.len() - mean.len() + 1;
    let (reach, worst) = reach_and_hold(&mean);
    let reached = (reach + window) as f64 * frame;
    let last = mean[mean.len() - 1];
    println!(
        "prototype: cycle-mean heading within 5 deg of 90 after {reached:.2} s, then at most \
         {worst:.2} deg off; {last:.2} deg at the end"
    );
    assert!(reached < 28.0, "reached at {reached} s");
    assert!(worst < 5.0, "{worst} deg off after reaching the goal");
    assert!((last - 90.0).abs() < 2.0, "{last} deg at the end");
}
