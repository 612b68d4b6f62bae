//! Longitudinal cables (`control.cables`, docs/control.md "Longitudinal
//! cables"): their paths along a side, their targets from the commanded
//! activation (never the wave), the pull-only projection with its sensors,
//! the controllers' commands of them, the hoops' bits unchanged by them,
//! and bad input. (The GPU: tests/gpu_cables.rs; steering: tests/steering.rs.)

mod support;

use braidworm::control::{robot_hoop_targets, Control};
use braidworm::controller::HoopCommand;
use braidworm::sim::Simulation;
use support::scenarios::{model_of, prototype};

const SIDES: &str = "[{ from_ring = 0, to_ring = 42, side = \"left\" }, \
                     { from_ring = 42, to_ring = 3, side = \"right\" }]";

#[test]
fn a_cable_runs_along_its_side_through_one_crossing_per_ring_after_the_hoops() {
    let plain = model_of(&prototype(&[]));
    let model = model_of(&prototype(&[("control.cables", SIDES)]));
    let robot = &model.robots[0];
    // the hoops first, unchanged; the cables after them
    assert_eq!(model.hoops.len(), plain.hoops.len() + 2);
    assert_eq!(&model.hoops[..plain.hoops.len()], &plain.hoops[..]);
    assert_eq!(robot.ring_hoops(), 0..plain.hoops.len());
    assert_eq!(robot.cable_count(), 2);
    let radius = 0.125f32;
    let dz = robot.cell.ring_spacing as f32;
    for (k, (sign, first, last)) in [(1.0f32, 0usize, 42usize), (-1.0, 42, 3)]
        .into_iter()
        .enumerate()
    {
        let cable = &model.hoops[plain.hoops.len() + k];
        assert!(cable.cable && !cable.closed && !cable.failed);
        assert_eq!(cable.lateral, sign);
        let path = &model.hoop_nodes
            [cable.path_start as usize..(cable.path_start + cable.path_len) as usize];
        // anchored on its end rings, in order
        let ring_of = |n: u32| robot.rings.iter().position(|r| r.contains(&n)).unwrap();
        assert_eq!(ring_of(path[0]), first);
        assert_eq!(ring_of(path[path.len() - 1]), last);
        // the left side's crossings sit on the even rings (y = +R); the
        // right side's on the even rings too (theta = pi), and an odd end
        // ring anchors it on one of its two nearest crossings
        let rings: Vec<usize> = path.iter().map(|&n| ring_of(n)).collect();
        for w in rings.windows(2) {
            assert_eq!(w[0].abs_diff(w[1]), if w.contains(&3) { 1 } else { 2 });
        }
        for &n in path {
            let p = model.rest_position[n as usize];
            assert!(p[1] * sign > 0.95 * radius, "{p:?}");
        }
        // free length: the rest path plus the default slack (0.5 of it);
        // stroke: 0.9 of it
        let rest = braidworm::cpu::hoops::path_length(path, false, 0, &model.rest_position);
        assert!(
            (cable.rest_perimeter - 1.5 * rest).abs() < 1e-6,
            "{cable:?}"
        );
        assert!((cable.max_shortening - 0.9 * rest).abs() < 1e-6);
        // straight along the body but for an odd end ring's anchor (its
        // crossing half a cell round the ring: about 2.6 %)
        let straight = first.abs_diff(last) as f32 * dz;
        let off = if last % 2 == 1 { 0.04 } else { 1e-4 };
        assert!((rest - straight).abs() < off * rest, "{rest} vs {straight}");
    }
    assert_eq!(model.check_colouring(), Ok(()));
    // each cable is a colour of its own after the hoops'
    let sets = braidworm::model::Model::hoop_colour_sets(robot);
    assert_eq!(sets.len(), 3);
    assert_eq!(sets[1..], [vec![10], vec![11]]);
}

#[test]
fn a_cable_follows_its_commanded_activation_never_the_wave() {
    let model = model_of(&prototype(&[("control.cables", SIDES)]));
    let robot = &model.robots[0];
    let hoops = robot.hoops.start as usize..robot.hoops.end as usize;
    let mut control = Control::slack(&model);
    let mut activation = vec![0.0f32; model.hoops.len()];
    // every actuator on the wave's command, at a time when the wave is on
    let mut commands = vec![HoopCommand::WAVE; hoops.len()];
    commands[11] = HoopCommand {
        activation: 0.25,
        wave_gain: 3.0,
    };
    for t in [0.3, 1.0, 1.7] {
        robot_hoop_targets(
            &model,
            robot,
            t,
            1e-4,
            &commands,
            &mut control.hoop_target[hoops.clone()],
            &mut activation[hoops.clone()],
        );
        // the hoops' wave is on, the cables' is not
        assert!(activation[..10].iter().any(|&w| w > 0.1));
        assert_eq!(activation[10], 0.0);
        assert_eq!(activation[11], 0.25);
        let c = &model.hoops[11];
        assert_eq!(
            control.hoop_target[11],
            c.rest_perimeter - c.max_shortening * 0.25
        );
        assert_eq!(control.hoop_target[10], model.hoops[10].rest_perimeter);
    }
    // a robot starts with its cables slack and its hoops on the wave
    let sim = Simulation::from_scenario(&prototype(&[("control.cables", SIDES)])).unwrap();
    assert_eq!(sim.state.hoop_command[0], HoopCommand::WAVE);
    assert_eq!(sim.state.hoop_command[10], HoopCommand::SLACK);
}

#[test]
fn a_contracted_cable_pulls_its_side_in_reports_tension_and_stroke_and_never_pushes() {
    // the cam's constant turn to the left contracts the left cable fully
    // (through a servo: a full stroke in 0.2 s)
    let s = prototype(&[
        ("control.cables", SIDES),
        ("control.turn", "-1"),
        ("control.min_stroke_time", "0.2"),
    ]);
    let mut sim = Simulation::from_scenario(&s).unwrap();
    let mut seen = [0.0f32; 2];
    for _ in 0..40 {
        sim.step_frame();
        for (k, seen) in seen.iter_mut().enumerate() {
            let t = sim.sensors.actuator_tension[10 + k];
            assert!(t >= 0.0, "cable {k}: tension {t} N");
            *seen = seen.max(t);
        }
    }
    assert!(sim.failed.iter().all(|f| !f));
    assert_eq!(sim.state.hoop_command[10].activation, 1.0);
    assert_eq!(sim.state.hoop_command[11].activation, 0.0);
    assert_eq!(sim.sensors.actuator_activation[10], 1.0);
    // the left cable is taut, pulled in past its rest length: its stroke
    // (from its free length) beyond the slack
    let left = &sim.model.hoops[10];
    let stroke = sim.sensors.actuator_stroke[10];
    let slack = left.rest_perimeter - left.rest_perimeter / 1.5;
    println!("after 0.4 s: left cable {} N, stroke {stroke} m", seen[0]);
    assert!(seen[0] > 1.0, "{seen:?}");
    assert!(stroke > slack, "{stroke} m");
    assert!(
        stroke <= left.max_shortening * 1.001,
        "{stroke} m > {}",
        left.max_shortening
    );
    // the sensors' names count the cables as actuators
    let names = braidworm::sensors::BatchSensors::names(&sim.model, &sim.sensor_map, 0);
    assert!(names.iter().any(|n| n == "actuator11_stroke_m"));
}

#[test]
fn the_heading_and_contact_controllers_contract_the_cable_on_the_side_of_the_turn() {
    for (goal, left, right) in [("90", 1.0, 0.0), ("-30", 0.0, std::f32::consts::FRAC_PI_6)] {
        let s = prototype(&[
            ("control.cables", SIDES),
            ("control.controller", "\"heading\""),
            ("control.goal_heading_deg", goal),
            ("control.heading_gain", "1"),
            ("control.max_turn", "1"),
        ]);
        let mut sim = Simulation::from_scenario(&s).unwrap();
        sim.step_frame();
        let c = &sim.state.hoop_command;
        // heading 0 at rest: a goal to the left (> 0) contracts the left
        // cable by the clamped turn, the right stays slack
        assert!(
            (c[10].activation - left).abs() < 1e-3,
            "{goal}: {:?}",
            c[10]
        );
        assert!(
            (c[11].activation - right).abs() < 1e-3,
            "{goal}: {:?}",
            c[11]
        );
        assert_eq!((c[10].wave_gain, c[11].wave_gain), (0.0, 0.0));
        // the hoops keep the wave
        assert!(c[..10].iter().all(|c| *c == HoopCommand::WAVE));
    }
    // contact turning with no contact across the body: straight on
    let s = prototype(&[
        ("control.cables", SIDES),
        ("control.controller", "\"contact_turning\""),
    ]);
    let mut sim = Simulation::from_scenario(&s).unwrap();
    sim.step_frame();
    assert!(sim.state.hoop_command[10..]
        .iter()
        .all(|c| c.activation < 0.05));
}

fn refused(key_value: &str) -> String {
    support::cli::refused_prototype_setting("cables-refused", key_value)
}

#[test]
fn bad_cables_exit_2_naming_the_key_the_value_and_the_range() {
    let line = refused("control.cables=[{from_ring=0, to_ring=44, side=\"left\"}]");
    for part in [
        "control.cables",
        "to_ring = 44",
        "ring 44 is out of range",
        "allowed rings 0..=43",
    ] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
    let line = refused("control.cables=[{from_ring=5, to_ring=5, side=\"left\"}]");
    for part in [
        "control.cables",
        "from_ring = 5",
        "two distinct rings in 0..=43",
    ] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
    let line = refused("control.cables=[{from_ring=0, to_ring=9, side=\"up\"}]");
    for part in [
        "control.cables",
        "side = \"up\"",
        "allowed left, right, top, bottom",
    ] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
    let line = refused("control.cable_stroke=0.95");
    for part in ["control.cable_stroke", "0.95", "allowed range [0, 0.9]"] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
    let line = refused("control.cable_slack=-0.1");
    for part in ["control.cable_slack", "-0.1", "allowed range [0, 1]"] {
        assert!(line.contains(part), "{part:?} not in {line:?}");
    }
}
