//! `solver.substep = "auto"` (src/substep.rs, docs/physics.md "Choosing
//! the substep"): the stiffest modes against closed forms, the fit to the
//! frame, the warning for a coarser explicit step, and the record of the
//! substep in `summary.json`.

mod support;

#[path = "../examples/common/small_cable_robot.rs"]
mod small_cable_robot;

use braidworm::layout::{BendConstraint, DistanceConstraint};
use braidworm::model::Model;
use braidworm::scenario::{Scenario, Substep};
use braidworm::substep::{
    choose, stiffest_modes, MAX_AUTO_SUBSTEP, MAX_AUTO_SUBSTEP_CABLES, OMEGA_H,
};
use support::cli::{braidworm, run};
use support::files::{read_json, temp_dir};
use support::scenarios::{model_of, prototype};

/// A three-node strand of masses m_a, m_b, m_c with one bend triple and
/// one spring, by hand.
fn three_nodes(masses: [f32; 3], bend_compliance: f32, spring_compliance: f32) -> Model {
    let mut model = Model::default();
    let prototype = model_of(&prototype(&[]));
    let mut robot = prototype.robots[0].clone();
    robot.robot_node_start = 0;
    robot.node_count = 3;
    robot.hoops = 0..0;
    robot.chambers = 0..0;
    model.robots = vec![robot];
    model.rest_position = vec![[0.0, 0.0, 0.0], [0.01, 0.001, 0.0], [0.02, 0.0, 0.0]];
    model.inv_mass = masses.iter().map(|m| 1.0 / m).collect();
    model.bend = vec![BendConstraint {
        a: 0,
        b: 1,
        c: 2,
        rest_sagitta: 0.001,
        compliance: bend_compliance,
    }];
    model.springs = vec![DistanceConstraint {
        a: 0,
        b: 2,
        rest_length: 0.02,
        compliance: spring_compliance,
    }];
    model
}

#[test]
fn stiffest_modes_match_closed_forms() {
    let (m_a, m_b, m_c) = (2e-3f32, 1e-3f32, 4e-3f32);
    let model = three_nodes([m_a, m_b, m_c], 1e-5, 1e-3);
    let modes = stiffest_modes(&model, &model.robots[0]);
    // sagitta: gradient n at b, -n/2 at a and c
    let w_bend = 1.0 / m_b as f64 + 0.25 * (1.0 / m_a as f64 + 1.0 / m_c as f64);
    let bend = (w_bend / 1e-5f32 as f64).sqrt();
    let spring = ((1.0 / m_a as f64 + 1.0 / m_c as f64) / 1e-3f32 as f64).sqrt();
    assert!(
        (modes.bend / bend - 1.0).abs() < 1e-6,
        "{modes:?} vs {bend}"
    );
    assert!(
        (modes.springs / spring - 1.0).abs() < 1e-6,
        "{modes:?} vs {spring}"
    );
    assert_eq!(modes.max().1, "bending");
}

#[test]
fn auto_fits_whole_substeps_under_the_bound() {
    // omega = 2e4 and 2.2e4 rad/s: bounds 0.75 / omega = 3.75e-5 s (a hair
    // less in f32: 267 substeps in 0.01 s) and 3.41e-5 s (294)
    for (compliance, per_frame) in [
        (1.0 / (2e4f64 * 2e4) as f32, 267.0),
        (1.0 / (2.2e4f64 * 2.2e4) as f32, 294.0),
    ] {
        // unit masses: w_eff = 1.5
        let model = three_nodes([1.0, 1.0, 1.0], 1.5 * compliance, 0.0);
        let choice = choose(&model, 0.01, None);
        let omega = (1.5 / (1.5 * compliance) as f64).sqrt();
        assert!(
            (choice.bound / (OMEGA_H / omega) - 1.0).abs() < 1e-6,
            "{choice:?}"
        );
        assert!(choice.seconds <= choice.bound * (1.0 + 1e-12));
        // the fewest whole substeps under the bound
        assert!(0.01 / (per_frame - 1.0) > choice.bound, "{choice:?}");
        assert!(
            (0.01 / choice.seconds - per_frame).abs() < 1e-6,
            "{choice:?}"
        );
        assert!(choice.auto && choice.warning().is_none());
    }
    // a soft mesh: the cap
    let soft = three_nodes([1.0, 1.0, 1.0], 1.0, 1.0);
    assert_eq!(choose(&soft, 0.01, None).seconds, MAX_AUTO_SUBSTEP);
}

#[test]
fn shipped_scenarios_run_at_the_rule() {
    for (name, _) in braidworm::scenario::EMBEDDED {
        let s = Scenario::embedded(name).unwrap();
        assert_eq!(
            s.solver.substep,
            Substep::Auto,
            "{name} ships substep = \"auto\""
        );
        let choice = s.substep_choice();
        assert_eq!(s.substep(), choice.seconds);
        let per_frame = s.solver.frame_dt / choice.seconds;
        assert!(
            (per_frame - per_frame.round()).abs() < 1e-9,
            "{name}: {choice:?}"
        );
        assert!(choice.seconds <= choice.bound * (1.0 + 1e-12));
    }
    // a finer mesh gets a finer step (stiffer, lighter bend triples)
    let fine = prototype(&[("geometry.segments_per_bar", "4")]);
    assert!(fine.substep() < 0.5 * prototype(&[]).substep());
}

#[test]
fn a_coarser_explicit_substep_warns_once_and_the_summary_says_why() {
    let dir = temp_dir("substep-warning");
    let out = run(braidworm()
        .args([
            "run",
            "prototype",
            "--backend",
            "cpu",
            "--set",
            "solver.substep=2.5e-4",
            "--set",
            "solver.warmup_cycles=0",
            "--duration",
            "2.02",
            "--out",
        ])
        .arg(&dir));
    let warnings: Vec<&str> = out
        .stderr
        .lines()
        .filter(|l| l.starts_with("warning: solver.substep"))
        .collect();
    assert_eq!(warnings.len(), 1, "{}", out.stderr);
    let bound = prototype(&[]).substep_choice().bound;
    assert!(
        warnings[0].contains(&format!("{bound:.3e}")),
        "{}",
        warnings[0]
    );
    let summary = read_json(&dir.join("summary.json"));
    assert_eq!(summary["substep_s"].as_f64(), Some(2.5e-4));
    assert!(summary["substep_reason"]
        .as_str()
        .unwrap()
        .contains("set in the scenario"));

    // at "auto": no warning, the rule's substep and its reason
    let out = run(braidworm()
        .args([
            "run",
            "prototype",
            "--backend",
            "cpu",
            "--set",
            "solver.warmup_cycles=0",
            "--duration",
            "2.02",
            "--out",
        ])
        .arg(&dir));
    assert!(
        !out.stderr.contains("warning: solver.substep"),
        "{}",
        out.stderr
    );
    let summary = read_json(&dir.join("summary.json"));
    assert_eq!(
        summary["substep_s"].as_f64(),
        Some(prototype(&[]).substep())
    );
    assert!(summary["substep_reason"]
        .as_str()
        .unwrap()
        .contains("auto: bending omega_max"));
    assert!(out.stdout.contains("substep"), "{}", out.stdout);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A robot with longitudinal cables runs at most at their cap
/// (`MAX_AUTO_SUBSTEP_CABLES`): the small robot of tests/steering.rs, whose
/// soft one-segment-per-bar mesh alone gets the general cap.
#[test]
fn longitudinal_cables_lower_the_cap() {
    let keys = small_cable_robot::keys();
    let with: Vec<(&str, &str)> = keys.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let without: Vec<(&str, &str)> = with
        .iter()
        .copied()
        .filter(|(k, _)| *k != "control.cables")
        .collect();
    let cabled = prototype(&with).substep_choice();
    let bare = prototype(&without).substep_choice();
    assert_eq!(bare.seconds, MAX_AUTO_SUBSTEP, "{}", bare.reason);
    assert_eq!(cabled.seconds, MAX_AUTO_SUBSTEP_CABLES, "{}", cabled.reason);
    assert!(
        cabled.reason.contains("longitudinal cables"),
        "{}",
        cabled.reason
    );
}

/// The f32 precision floor (`substep::precision_floor`, docs/physics.md
/// "The precision floor"): `sqrt(L_max eps / (2 g))` from the longest
/// strand segment, none without gravity; an explicit substep below it
/// warns, the rule's own substeps lie above it.
#[test]
fn a_substep_below_the_precision_floor_warns() {
    let with = |keys: &[(&str, &str)]| {
        let text = braidworm::scenario::EMBEDDED
            .iter()
            .find(|(n, _)| *n == "sma_1cm")
            .unwrap()
            .1;
        let keys: Vec<(String, String)> = keys
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        Scenario::from_toml_with_overrides(text, "sma_1cm", &keys).unwrap()
    };
    let auto = with(&[]);
    let choice = auto.substep_choice();
    let model = model_of(&auto);
    let longest = model
        .stretch
        .iter()
        .map(|c| f64::from(c.rest_length))
        .fold(0.0, f64::max);
    // the 1 cm worm's bars, two segments each: about 1.011 mm
    assert!((longest - 1.0111e-3).abs() < 1e-6, "{longest}");
    let floor = choice.floor.expect("a floor under gravity");
    let expected = (longest * 2f64.powi(-23) / (2.0 * 9.81)).sqrt();
    assert!((floor / expected - 1.0).abs() < 1e-6, "{floor} {expected}");
    assert!((floor - 2.479e-6).abs() < 0.001e-6, "{floor}");
    assert!(choice.seconds > floor && choice.warning().is_none());

    let fine = with(&[("solver.substep", "1e-6")]).substep_choice();
    let warning = fine.warning().expect("a warning below the floor");
    assert!(
        warning.contains("precision floor") && warning.contains(&format!("{floor:.3e}")),
        "{warning}"
    );
    assert!(with(&[("solver.substep", "5e-6")])
        .substep_choice()
        .warning()
        .is_none());
    assert_eq!(
        with(&[("ground.gravity", "0")]).substep_choice().floor,
        None
    );

    // every shipped scenario's auto substep, and its h/4, lie above its floor
    for (name, text) in braidworm::scenario::EMBEDDED {
        let s = Scenario::from_toml_with_overrides(text, name, &[]).unwrap();
        let c = s.substep_choice();
        if let Some(floor) = c.floor {
            assert!(
                c.seconds / 4.0 > floor,
                "{name}: h/4 {:e} below {floor:e}",
                c.seconds / 4.0
            );
        }
    }
}

/// `braidworm converge` warns when its h/4 run lies below the precision
/// floor and records the floor in its JSON: the planar chain (floor
/// 2.09e-5 s from its 72 mm segments) from 5e-5 s, whose h/4 is 1.25e-5 s.
#[test]
fn converge_warns_below_the_precision_floor() {
    let dir = temp_dir("substep-floor");
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("converge.json");
    let out = run(braidworm()
        .args([
            "converge",
            "segmented_2d",
            "--backend",
            "cpu",
            "--set",
            "solver.substep=5e-5",
            "--set",
            "solver.warmup_cycles=0",
            "--duration",
            "4.82",
            "--json",
        ])
        .arg(&json));
    let warnings: Vec<&str> = out
        .stderr
        .lines()
        .filter(|l| l.contains("precision floor"))
        .collect();
    assert_eq!(warnings.len(), 1, "{}", out.stderr);
    assert!(warnings[0].contains("h/4 = 1.25e-5 s"), "{}", warnings[0]);
    let report = read_json(&json);
    let floor = report["precision_floor_s"].as_f64().unwrap();
    assert!((floor - 2.094e-5).abs() < 0.001e-5, "{floor}");
    let _ = std::fs::remove_dir_all(&dir);
}
