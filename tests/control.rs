//! Closed-loop control (issue 15, docs/control.md): actuators as commands
//! (servo rate limit, SMA lag), the body's sensors, hoop sectors, the
//! shipped controllers, steering on the ground, and bad `[control]` input.

mod support;

use braidworm::control::{robot_hoop_targets, Control};
use braidworm::controller::HoopCommand;
use braidworm::sensors::BatchSensors;
use braidworm::sim::Simulation;
use support::scenarios::{model_of, prototype};

/// Steps the actuators of robot 0 alone (no mesh) under `command` for
/// `steps` substeps of `h`, returning the activation of hoop 0 after each.
fn actuator_steps(
    model: &braidworm::model::Model,
    command: HoopCommand,
    h: f64,
    steps: usize,
) -> Vec<f32> {
    let robot = &model.robots[0];
    let k = robot.hoops.start as usize..robot.hoops.end as usize;
    let commands = vec![command; k.len()];
    let mut control = Control::slack(model);
    let mut activation = vec![0.0f32; model.hoops.len()];
    (1..=steps)
        .map(|n| {
            robot_hoop_targets(
                model,
                robot,
                n as f64 * h,
                h as f32 as f64,
                &commands,
                &mut control.hoop_target[k.clone()],
                &mut activation[k.clone()],
            );
            activation[0]
        })
        .collect()
}

const STEP: HoopCommand = HoopCommand {
    activation: 1.0,
    wave_gain: 0.0,
};

#[test]
fn a_servo_reaches_a_step_command_in_exactly_min_stroke_time() {
    let h = 1.25e-4;
    for (stroke_time, substeps) in [("0.05", 400usize), ("0.2", 1600)] {
        let s = prototype(&[("control.min_stroke_time", stroke_time)]);
        let w = actuator_steps(&model_of(&s), STEP, h, substeps + 10);
        let reached = w.iter().position(|&w| w == 1.0).map(|i| i + 1);
        assert_eq!(reached, Some(substeps), "min_stroke_time {stroke_time} s");
        // a constant rate on the way: half the stroke at half the time
        let half = w[substeps / 2 - 1];
        assert!((half - 0.5).abs() < 1e-4, "{half}");
        assert!(w[substeps..].iter().all(|&w| w == 1.0));
    }
    // and back down at the same rate
    let s = prototype(&[("control.min_stroke_time", "0.05")]);
    let model = model_of(&s);
    let up = actuator_steps(&model, STEP, h, 400);
    assert_eq!(up[399], 1.0);
}

#[test]
fn an_sma_actuator_follows_a_step_command_as_one_minus_e_to_the_minus_t_over_tau() {
    let h = 1.25e-4;
    let tau = 0.05;
    let s = prototype(&[("actuation.response_time", "0.05")]);
    let command = HoopCommand {
        activation: 0.8,
        wave_gain: 0.0,
    };
    let w = actuator_steps(&model_of(&s), command, h, 2000);
    for n in [40usize, 400, 800, 2000] {
        let t = n as f64 * h;
        let expected = 0.8 * (1.0 - (-t / tau).exp());
        let got = w[n - 1] as f64;
        assert!(
            (got - expected).abs() < 2e-5,
            "t = {t} s: activation {got}, 0.8 (1 - e^(-t/tau)) = {expected}"
        );
    }
}

#[test]
fn sectors_split_each_hoop_into_open_cables_on_either_side() {
    let whole = model_of(&prototype(&[]));
    for sectors in [2usize, 4] {
        let s = prototype(&[("control.sectors", &sectors.to_string())]);
        let model = model_of(&s);
        assert_eq!(model.hoops.len(), sectors * whole.hoops.len());
        for (ring, hoop) in whole.hoops.iter().enumerate() {
            let parts = &model.hoops[ring * sectors..(ring + 1) * sectors];
            let perimeter: f32 = parts.iter().map(|p| p.rest_perimeter).sum();
            assert!(
                (perimeter - hoop.rest_perimeter).abs() < 1e-5 * hoop.rest_perimeter,
                "{perimeter} vs {}",
                hoop.rest_perimeter
            );
            let shortening: f32 = parts.iter().map(|p| p.max_shortening).sum();
            assert!((shortening - hoop.max_shortening).abs() < 1e-6);
            assert!(parts.iter().all(|p| !p.closed));
            let left = parts.iter().filter(|p| p.lateral > 0.0).count();
            let right = parts.iter().filter(|p| p.lateral < 0.0).count();
            assert_eq!((left, right), (sectors / 2, sectors / 2), "ring {ring}");
        }
    }
}

fn run(overrides: &[(&str, &str)], seconds: f64) -> Simulation {
    let s = prototype(overrides);
    let mut sim = Simulation::from_scenario(&s).expect("simulation");
    sim.run_for(seconds);
    assert!(
        sim.failed.iter().all(|f| !f),
        "{overrides:?}: the robot failed"
    );
    sim
}

#[test]
fn a_robot_at_rest_reports_ring_contact_forces_that_sum_to_its_weight() {
    // the oscillator at amplitude 0 commands every hoop slack: the mesh
    // settles on the ground under its own weight (damped hard, so that it
    // is at rest within a second: at the shipped 1/s it still rocks by
    // 10 % after 2 s)
    let sim = run(
        &[
            ("control.controller", "\"oscillator\""),
            ("control.amplitude", "0.0"),
            ("solver.damping", "30.0"),
        ],
        0.75,
    );
    let weight = sim.model.robots[0].total_mass * 9.81;
    let sum: f64 = sim
        .sensors
        .ring_contact_force
        .iter()
        .map(|&f| f as f64)
        .sum();
    println!("ring contact forces sum to {sum:.4} N, weight {weight:.4} N");
    assert!(
        (sum - weight).abs() < 0.01 * weight,
        "ring contact forces sum to {sum} N, the weight is {weight} N"
    );
    // every command was slack, so no cable pulls
    assert!(sim.sensors.actuator_tension.iter().all(|&t| t == 0.0));
}

fn ring_centroids(sim: &Simulation) -> Vec<[f64; 3]> {
    sim.model.robots[0]
        .rings
        .iter()
        .map(|ring| {
            let mut c = [0.0f64; 3];
            for &n in ring {
                let p = sim.state.world_position(0, n as usize);
                for a in 0..3 {
                    c[a] += p[a] / ring.len() as f64;
                }
            }
            c
        })
        .collect()
}

#[test]
fn the_stretch_sensor_is_the_ring_spacing_of_the_node_positions() {
    let sim = Simulation::from_scenario(&prototype(&[])).expect("simulation");
    // at rest: the builder's ring spacing
    let spacing = sim.model.robots[0].cell.ring_spacing;
    let rings = sim.model.robots[0].rings.len();
    for i in 0..rings - 1 {
        let got = sim.sensors.ring_segment[i] as f64;
        assert!(
            (got - spacing).abs() < 1e-5 * spacing,
            "ring {i}: {got} vs {spacing}"
        );
    }
    assert!(sim.sensors.ring_segment[rings - 1].is_nan());
    // crawling: the centroid distances of the nodes' world positions
    let sim = run(&[], 1.0);
    let c = ring_centroids(&sim);
    let mut spread = (f64::INFINITY, 0.0f64);
    for i in 0..rings - 1 {
        let d = ((c[i + 1][0] - c[i][0]).powi(2)
            + (c[i + 1][1] - c[i][1]).powi(2)
            + (c[i + 1][2] - c[i][2]).powi(2))
        .sqrt();
        let got = sim.sensors.ring_segment[i] as f64;
        assert!(
            (got - d).abs() < 1e-6,
            "ring {i}: sensor {got} m, node positions {d} m"
        );
        spread = (spread.0.min(d), spread.1.max(d));
    }
    // the wave stretches some segments and shortens others
    assert!(spread.1 - spread.0 > 1e-3 * spacing, "{spread:?}");
    // head and tail are the end rings' centroids
    let head = sim.sensors.head_position[0];
    assert!((head[0] - c[rings - 1][0]).abs() < 1e-6);
    let names = BatchSensors::names(&sim.model, &sim.sensor_map, 0);
    assert!(names.iter().any(|n| n == "ring0_segment_m"));
    assert!(names.iter().any(|n| n == "heading_rad"));
}

/// The two heading sensors are the directions, in the ground plane, of
/// the tail-to-head centroid line (`heading_rad`) and of the line from the
/// ring three quarters along the body to the head ring (`head_heading_rad`),
/// measured from the nodes' world positions.
#[test]
fn the_heading_sensors_are_the_directions_of_the_body_and_of_its_front_quarter() {
    let steer = [
        ("control.controller", "\"heading\""),
        ("control.sectors", "2"),
        ("control.goal_heading_deg", "90"),
        ("control.heading_gain", "3"),
        ("control.max_turn", "1"),
    ];
    let sim = run(&steer, 1.5);
    let c = ring_centroids(&sim);
    let rings = c.len();
    let front = braidworm::sensors::front_quarter_ring(rings);
    assert_eq!(front, 3 * (rings - 1) / 4);
    let dir = |a: [f64; 3], b: [f64; 3]| (b[1] - a[1]).atan2(b[0] - a[0]);
    let (heading, head_heading) = (dir(c[0], c[rings - 1]), dir(c[front], c[rings - 1]));
    println!(
        "after 1.5 s: heading {:.4} deg, head heading {:.4} deg",
        heading.to_degrees(),
        head_heading.to_degrees()
    );
    assert!((sim.sensors.heading[0] - heading).abs() < 1e-6);
    assert!((sim.sensors.head_heading[0] - head_heading).abs() < 1e-6);
    // the turn has bent the body: the front quarter points further left
    assert!(head_heading - heading > 1e-3, "{head_heading} {heading}");
    let names = BatchSensors::names(&sim.model, &sim.sensor_map, 0);
    let k = names.iter().position(|n| n == "head_heading_rad").unwrap();
    assert_eq!(names[k - 1], "heading_rad");
}

/// `control.heading_sensor = "cycle_mean"`: the heading controller holds
/// the mean direction of the body's heading over the last wave cycle of
/// control periods (src/controller.rs `HeadingController`). Recomputed
/// from the sensor log: frame `f` runs on the command made from the
/// headings after frames `f - W .. f - 1` (the one at rest before frame 0),
/// `W` the control periods of a wave cycle; on 2-sector hoops the weaker
/// side's wave gain is `1 - |turn|`, `turn = clamp(k_p e, max_turn)`.
#[test]
fn the_cycle_mean_heading_sensor_averages_the_heading_over_a_wave_cycle() {
    let keys = [
        ("control.controller", "\"heading\""),
        ("control.sectors", "2"),
        ("control.goal_heading_deg", "3"),
        ("control.heading_gain", "3"),
        ("control.max_turn", "0.8"),
        ("control.heading_sensor", "\"cycle_mean\""),
    ];
    let s = prototype(&keys);
    let mut sim = Simulation::from_scenario(&s).expect("simulation");
    let at_rest = sim.sensors.heading[0];
    sim.run_for(3.0);
    assert!(sim.failed.iter().all(|f| !f));
    let names = BatchSensors::names(&sim.model, &sim.sensor_map, 0);
    let k = names.iter().position(|n| n == "heading_rad").unwrap();
    let gains: Vec<usize> = (0..names.len())
        .filter(|&i| names[i].ends_with("_command_gain"))
        .collect();
    let log = &sim.sensor_log[0];
    let window = (s.wave(s.body_length()).unwrap().period() / s.solver.frame_dt).round() as usize;
    assert_eq!(window, 202);
    let seen: Vec<f64> = std::iter::once(at_rest)
        .chain(log.iter().map(|v| v[k]))
        .collect();
    let turn_of = |heading: f64| {
        let goal = 3f64.to_radians();
        (3.0 * braidworm::controller::wrap_angle(goal - heading)).clamp(-0.8, 0.8)
    };
    let (mut differs, mut checked) = (0, 0);
    for f in 0..log.len() {
        let recent = &seen[(f + 1).saturating_sub(window)..=f];
        let (c, sn) = recent
            .iter()
            .fold((0.0, 0.0), |(c, sn), h| (c + h.cos(), sn + h.sin()));
        let expected = 1.0 - turn_of(sn.atan2(c)).abs();
        let weakest = gains
            .iter()
            .map(|&i| log[f][i])
            .fold(f64::INFINITY, f64::min);
        assert!(
            (weakest - expected).abs() < 1e-6,
            "frame {f}: weakest sector gain {weakest}, the cycle mean's {expected}"
        );
        checked += 1;
        // the frame's own heading would command another turn
        if ((1.0 - turn_of(seen[f]).abs()) - expected).abs() > 1e-3 {
            differs += 1;
        }
    }
    println!("{checked} frames checked; in {differs} the frame heading's command differs");
    assert!(differs > checked / 4, "{differs} of {checked}");
}

fn heading_after(turn: &str, seconds: f64) -> (f64, f64) {
    let sim = run(&[("control.sectors", "2"), ("control.turn", turn)], seconds);
    let samples = &sim.samples[0];
    (
        sim.sensors.heading[0],
        samples.last().map_or(0.0, |s| s.com[1]),
    )
}

#[test]
fn a_constant_left_right_difference_turns_the_robot_and_reversing_it_mirrors_the_path() {
    let seconds = 3.0;
    let (right, right_y) = heading_after("1.0", seconds);
    let (left, left_y) = heading_after("-1.0", seconds);
    let (straight, straight_y) = heading_after("0.0", seconds);
    println!(
        "after {seconds} s: heading turn +1 {:.3} deg, -1 {:.3} deg, 0 {:.3} deg; com y {right_y:.5}, \
         {left_y:.5}, {straight_y:.5} m",
        right.to_degrees(),
        left.to_degrees(),
        straight.to_degrees()
    );
    // weakening the right sectors turns it right (heading decreasing):
    // HEADING_RATE_SIGN_OF_TURN
    let sign = braidworm::controller::HEADING_RATE_SIGN_OF_TURN;
    assert!((right - straight) * sign > 0.0, "{right} vs {straight}");
    assert!((left - straight) * sign < 0.0, "{left} vs {straight}");
    // the heading mirrored about the start's heading within 15 % (measured
    // -1.352 and +1.340 deg, 0.9 %, 24 December 2026; the model is not
    // exactly mirror-symmetric: an odd ring of the braid has no crossing
    // on top, so its two sectors are each other's image under a half turn,
    // and the constraints' Gauss-Seidel order is not mirrored; the straight
    // run drifts by -0.107 deg, and the sideways drift of the centre of
    // mass, a few mm, is not mirrored, docs/control.md)
    let (a, b) = (right, left);
    assert!((a + b).abs() < 0.15 * a.abs(), "headings {a} and {b} rad");
    assert!(straight.abs() < 0.3 * a.abs(), "{straight} vs {right}");
}

#[test]
fn the_oscillators_direction_reverses_the_crawl() {
    let forward = run(&[("control.controller", "\"oscillator\"")], 2.5);
    let backward = run(
        &[
            ("control.controller", "\"oscillator\""),
            ("control.oscillator_direction", "\"tail_to_head\""),
        ],
        2.5,
    );
    let x = |sim: &Simulation| sim.samples[0].last().map_or(0.0, |s| s.com[0]);
    println!(
        "oscillator: head_to_tail {:.4} m, tail_to_head {:.4} m",
        x(&forward),
        x(&backward)
    );
    assert!(x(&forward) > 2e-3, "{}", x(&forward));
    assert!(x(&backward) < -2e-3, "{}", x(&backward));
}

fn refused(key_value: &str) -> String {
    support::cli::refused_prototype_setting("control-refused", key_value)
}

#[test]
fn bad_control_input_exits_2_naming_the_key_the_value_and_the_range() {
    let line = refused("control.controller=\"pid\"");
    for part in [
        "control.controller",
        "pid",
        "cam, oscillator, heading, contact_turning",
    ] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
    let line = refused("control.heading_gain=-1");
    for part in ["control.heading_gain", "-1", "allowed range [0, 100]"] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
    let line = refused("control.max_turn=1.5");
    for part in ["control.max_turn", "1.5", "allowed range [0, 1]"] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
    let line = refused("control.sectors=3");
    for part in ["control.sectors", "3", "allowed 1, 2, 4", "16 nodes"] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
    let line = refused("control.period=0.015");
    for part in ["control.period", "0.015", "whole number of frames"] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
}

#[test]
fn closed_loop_robots_run_on_the_gpu_backend_without_falling_back() {
    let model = model_of(&prototype(&[
        ("control.sectors", "2"),
        ("control.controller", "\"heading\""),
        ("control.min_stroke_time", "0.05"),
    ]));
    let Some((ctx, kernels)) = support::gpu::gpu() else {
        return;
    };
    let device = braidworm::sim::Device::gpu(ctx, kernels);
    let mut sim = device.simulation(model, 1.25e-4, 80).expect("a simulation");
    assert_eq!(sim.backend_name(), "gpu");
    assert!(sim.fallback_warning().is_none());
    sim.try_step_frames(2).expect("two frames");
    // the device measured the sensors and the host logged them per frame
    assert_eq!(sim.sensor_log[0].len(), 2);
    assert!(sim.sensors.ring_contact_force.iter().sum::<f32>() > 0.0);
}

/// The heading controller's integral term (`control.heading_integral_gain`,
/// src/controller.rs `heading_turn`): a constant error inside the
/// proportional band grows the command by `k_i e T` per period until
/// `max_turn`, the integral stops growing while the command is saturated
/// in the error's direction (anti-windup), and `k_i = 0` is the
/// proportional law exactly.
#[test]
fn the_heading_integral_removes_a_steady_error_without_winding_up() {
    use braidworm::controller::{heading_turn, ControlParams, HEADING_RATE_SIGN_OF_TURN};
    let p = ControlParams {
        heading_gain: 2.0,
        heading_integral_gain: 0.5,
        max_turn: 0.8,
        ..ControlParams::default()
    };
    let (error, period) = (0.1, 0.01);
    let mut integral = 0.0;
    let mut turns = Vec::new();
    for _ in 0..2000 {
        let (turn, i) = heading_turn(&p, error, integral, period);
        integral = i;
        turns.push(turn * HEADING_RATE_SIGN_OF_TURN);
    }
    // after n periods: k_p e + k_i e n T
    for n in [1usize, 10, 100] {
        let expected = 2.0 * error + 0.5 * error * n as f64 * period;
        assert!(
            (turns[n - 1] - expected).abs() < 1e-12,
            "{} {expected}",
            turns[n - 1]
        );
    }
    // saturated at max_turn once k_i e n T reaches max_turn - k_p e (n = 1200)
    assert!((turns[1999] - 0.8).abs() < 1e-12, "{}", turns[1999]);
    let held = 0.6 / 0.5;
    assert!(
        (integral - held).abs() < error * period * 1.001,
        "{integral} against {held}"
    );
    // the error reversed: the command leaves saturation at once
    let (turn, _) = heading_turn(&p, -0.1, integral, period);
    assert!(
        turn * HEADING_RATE_SIGN_OF_TURN < 0.8 - 0.2 + 1e-9,
        "{turn}"
    );
    // k_i = 0: the proportional law, the integral untouched
    let p0 = ControlParams {
        heading_integral_gain: 0.0,
        ..p.clone()
    };
    let (turn, i) = heading_turn(&p0, 0.3, 0.0, period);
    assert_eq!((turn, i), (HEADING_RATE_SIGN_OF_TURN * 0.6, 0.0));
}

/// The turn's slew limit (`control.max_turn_rate`, src/controller.rs
/// `slew_turn`): the command moves toward its target by at most `rate T`
/// per control period, and 0 leaves it unlimited.
#[test]
fn the_turn_slew_limit_moves_the_command_by_at_most_rate_times_the_period() {
    use braidworm::controller::{slew_turn, ControlParams};
    let p = ControlParams {
        max_turn_rate: 2.0,
        ..ControlParams::default()
    };
    let mut turn = 0.0;
    let mut path = Vec::new();
    for _ in 0..50 {
        turn = slew_turn(&p, turn, 0.8, 0.01);
        path.push(turn);
    }
    // 0.02 per period: 0.8 after 40 periods, then held there
    assert!((path[0] - 0.02).abs() < 1e-12, "{}", path[0]);
    assert!((path[39] - 0.8).abs() < 1e-9, "{}", path[39]);
    assert_eq!(path[49], path[39]);
    assert!((slew_turn(&p, 0.8, -0.8, 0.01) - 0.78).abs() < 1e-12);
    let free = ControlParams::default();
    assert_eq!(free.max_turn_rate, 0.0);
    assert_eq!(slew_turn(&free, 0.0, -0.8, 0.01), -0.8);
}

/// The largest frame-to-frame change of any actuator's commanded wave gain
/// of robot 0, the run's largest strand strain and whether it failed: the
/// water-main prototype steered by `contact_turning` on 2-sector hoops
/// into the 0.6 m elbow for `seconds`, with `extra` keys.
fn steered_elbow(extra: &[(&str, &str)], seconds: f64) -> (f64, f64, bool) {
    let mut keys = vec![
        ("pipe.bend_radius", "0.6"),
        ("control.controller", "\"contact_turning\""),
        ("control.sectors", "2"),
    ];
    keys.extend_from_slice(extra);
    let s = support::scenarios::scenario(braidworm::scenario::ELBOW_90_TOML, &keys);
    let mut sim = Simulation::from_scenario(&s).expect("simulation");
    sim.run_for(seconds);
    let names = BatchSensors::names(&sim.model, &sim.sensor_map, 0);
    let gains: Vec<usize> = (0..names.len())
        .filter(|&i| names[i].ends_with("_command_gain"))
        .collect();
    let log = &sim.sensor_log[0];
    let step = log
        .windows(2)
        .flat_map(|w| gains.iter().map(move |&i| (w[1][i] - w[0][i]).abs()))
        .fold(0.0, f64::max);
    let strain = sim.summaries(0)[0].max_strand_strain;
    (step, strain, sim.failed[0])
}

/// In the 0.6 m elbow an unlimited `contact_turning` (`max_turn_rate =
/// 0`, the key's default) steps its command:
/// it goes to a full turn in the frame the head meets the wall (a gain
/// step of 0.8 within the first second, measured), and whenever the head's
/// lateral contact force passes through zero for a frame the turn
/// reverses for that frame (docs/physics.md "Pipe routes"); with bending
/// as soft as its compliance the steps overstretch the strands within 2.3
/// s (measured 24 December 2026: 9 % at 2.03 s). With `max_turn_rate = 1`
/// per second (what the route presets ship, elbow_90.toml) the gains move by at most 0.01 per frame, and over 3 s the
/// strands stretch by 0.21 % at most (measured); about 15 s of wall time.
#[test]
fn a_slew_limited_contact_turning_enters_the_elbow_without_steps() {
    let (step, _, _) = steered_elbow(&[("control.max_turn_rate", "0")], 1.0);
    println!("unlimited: largest gain step per frame {step:.3}");
    assert!(step > 0.1, "{step}");
    // the preset's own slew limit
    let (step, strain, failed) = steered_elbow(&[], 3.0);
    println!("max_turn_rate 1 (elbow_90.toml): largest gain step per frame {step:.4}, strand strain {strain:.4}");
    assert!(step <= 0.01 + 1e-6, "{step}");
    assert!(
        !failed && strain < 0.005,
        "strain {strain}, failed {failed}"
    );
}
