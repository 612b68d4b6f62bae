//! `braidworm reproduce --quick`: the report, the figures and claims.json
//! exist; every claim's verdict follows from its own numbers by its
//! criterion (recomputed here from the numbers, never read from a string);
//! bad input exits with code 2 and one line.

mod support;

use braidworm::reproduce::claims::{
    EQ12_TOLERANCE, FRICTION_FLAT_FROM, FRICTION_FLAT_TOLERANCE, QUILLIN_OVERESTIMATE,
    Q_RISE_TOLERANCE, REVERSAL_TOLERANCE, SCALE_TOLERANCE, SETTLING_DIFFERENCE_CYCLES,
    TENSION_RISE_TOLERANCE, WAVES_SPEEDUP_TOLERANCE,
};
use serde_json::Value;
use std::path::Path;
use support::cli::{braidworm, run, run_args};
use support::files::{fresh_dir, read_json, read_text, temp_dir};

fn numbers(v: &Value, key: &str) -> Vec<f64> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("{key} is not an array: {v}"))
        .iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("{key}: {x} is not a number"))
        })
        .collect()
}

fn healthy(n: &Value) -> bool {
    n["failed"]
        .as_array()
        .expect("failed list")
        .iter()
        .all(|f| f == &Value::Bool(false))
}

fn decreasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] < w[0])
}

fn increasing(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] > w[0])
}

/// Each claim's criterion, recomputed from its numbers.
fn expected_verdict(id: u64, n: &Value) -> bool {
    if !healthy(n) {
        return false;
    }
    match id {
        1 => {
            let v = numbers(n, "speed_m_per_s");
            let travel = numbers(n, "wave_travel_sign_x");
            v.iter().zip(&travel).all(|(v, t)| v * t < 0.0)
                && (v[0] + v[1]).abs() <= REVERSAL_TOLERANCE * v[0].abs()
        }
        2 => {
            let mu = numbers(n, "mu_static");
            let v = numbers(n, "speed_m_per_s");
            let t = numbers(n, "t_steady_s");
            let period = n["cycle_time_s"].as_f64().unwrap();
            let flat: Vec<f64> = mu
                .iter()
                .zip(&v)
                .filter(|(m, _)| **m >= FRICTION_FLAT_FROM)
                .map(|(_, v)| *v)
                .collect();
            let mean = flat.iter().sum::<f64>() / flat.len() as f64;
            mean > 0.0
                && flat
                    .iter()
                    .all(|x| (x / mean - 1.0).abs() <= FRICTION_FLAT_TOLERANCE)
                && mu
                    .iter()
                    .zip(&t)
                    .filter(|(m, _)| **m >= FRICTION_FLAT_FROM)
                    .all(|(_, t_flat)| t[0] - t_flat >= SETTLING_DIFFERENCE_CYCLES * period)
        }
        3 => {
            let v = numbers(n, "speed_m_per_s");
            let stride = numbers(n, "stride_per_cycle_m");
            decreasing(&stride)
                && v.iter()
                    .all(|&x| x <= (1.0 + WAVES_SPEEDUP_TOLERANCE) * v[0])
        }
        4 => {
            increasing(&numbers(n, "speed_vs_wave_speed_m_per_s"))
                && increasing(&numbers(n, "speed_vs_c_max_m_per_s"))
        }
        5 => {
            let v = numbers(n, "speed_m_per_s");
            let ideal = numbers(n, "ideal_speed_m_per_s");
            let q = numbers(n, "fitted_q");
            let s = n["segmented_index"].as_u64().unwrap() as usize;
            let l = v.len() - 1;
            v[l] > v[s]
                && (1.0 - v[l] / ideal[l]).abs() < (1.0 - v[s] / ideal[s]).abs()
                && q[l] < q[0]
                && q.windows(2).all(|w| w[1] <= w[0] + Q_RISE_TOLERANCE)
        }
        6 => {
            let v = numbers(n, "speed_m_per_s");
            let quillin = numbers(n, "quillin_speed_m_per_s");
            let eq12 = numbers(n, "eq12_speed_m_per_s");
            let rms_fit = numbers(n, "rms_eq12_m");
            let rms_ideal = numbers(n, "rms_q0_m");
            !v.is_empty()
                && (0..v.len()).all(|i| {
                    quillin[i] >= (1.0 + QUILLIN_OVERESTIMATE) * v[i]
                        && (eq12[i] / v[i] - 1.0).abs() <= EQ12_TOLERANCE
                        && rms_fit[i] < rms_ideal[i]
                })
        }
        7 => {
            let v = numbers(n, "speed_m_per_s");
            v.iter().all(|&x| x > 0.0) && v[1..].iter().all(|&x| x < v[0])
        }
        8 => {
            let bl = numbers(n, "body_lengths_per_cycle");
            bl.iter().all(|&b| b > 0.0) && (bl[0] / bl[1] - 1.0).abs() <= SCALE_TOLERANCE
        }
        9 => {
            let strain = numbers(n, "strain_simulated");
            let tension = numbers(n, "peak_tension_n");
            strain.len() == numbers(n, "alpha_deg").len()
                && decreasing(&strain)
                && tension[0] > tension[tension.len() - 1]
                && tension
                    .windows(2)
                    .all(|w| w[1] <= (1.0 + TENSION_RISE_TOLERANCE) * w[0])
        }
        other => panic!("unexpected claim id {other}"),
    }
}

fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} is not a PNG",
        path.display()
    );
    assert!(
        bytes.len() > 10_000,
        "{} is only {} bytes",
        path.display(),
        bytes.len()
    );
}

#[test]
fn quick_reproduction_reports_every_claim_with_verdicts_from_its_numbers() {
    let out = temp_dir("reproduce_quick");
    let result = run(braidworm()
        .args(["reproduce", "--quick", "--backend", "cpu", "--out"])
        .arg(&out))
    .ok();
    println!("{}", result.stdout);

    let report = read_text(&out.join("report.md"));
    assert!(report.len() > 2000, "report.md is too short:\n{report}");
    let claims = read_json(&out.join("claims.json"));
    let figures: Vec<String> = claims["figures"]
        .as_array()
        .expect("figures")
        .iter()
        .map(|f| f.as_str().unwrap().to_string())
        .collect();
    for required in [
        "fig11_cam_waveforms.png",
        "fig12_strain_vs_alpha.png",
        "fig13_point_kinematics.png",
        "speed_vs_friction.png",
        "waves.png",
        "speed_vs_wave_speed.png",
        "speed_vs_actuators.png",
        "speed_vs_failed.png",
    ] {
        assert!(figures.iter().any(|f| f == required), "{required} missing");
    }
    for f in &figures {
        assert_png(&out.join(f));
        assert!(report.contains(f.as_str()), "report.md does not link {f}");
    }

    let list = claims["claims"].as_array().expect("claims");
    let ids: Vec<u64> = list.iter().map(|c| c["id"].as_u64().unwrap()).collect();
    assert_eq!(ids, (1..=9).collect::<Vec<u64>>());
    for c in list {
        let id = c["id"].as_u64().unwrap();
        let verdict = c["verdict"].as_bool().expect("verdict is a bool");
        let expected = expected_verdict(id, &c["numbers"]);
        assert_eq!(
            verdict, expected,
            "claim {id}: reported {verdict}, its numbers give {expected}: {}",
            c["numbers"]
        );
        // the table states the verdict the numbers give
        let row = report
            .lines()
            .find(|l| l.starts_with(&format!("| {id} |")))
            .unwrap_or_else(|| panic!("no table row for claim {id}"));
        let said = if expected {
            "**holds**"
        } else {
            "**does not hold**"
        };
        assert!(row.ends_with(&format!("{said} |")), "claim {id} row: {row}");
        for key in ["criterion", "method", "reason", "headline"] {
            assert!(
                !c[key].as_str().unwrap_or("").is_empty(),
                "claim {id} has no {key}"
            );
        }
    }
}

fn one_line_exit_2(args: &[&str]) {
    run_args(args).refused();
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = fresh_dir("reproduce_bad");
    let file = dir.join("a_file");
    std::fs::write(&file, b"not a folder").unwrap();
    let file = file.to_str().unwrap();
    one_line_exit_2(&["reproduce", "--quick", "--out", file]);
    one_line_exit_2(&["reproduce", "--quick", "--out", file, "--no-such-flag"]);
    one_line_exit_2(&["reproduce", "--quick"]);
    one_line_exit_2(&["reproduce", "--quick", "--out", "", "--backend", "cpu"]);
    one_line_exit_2(&["reproduce", "--out", file, "--backend", "tpu"]);
}

#[test]
fn scaling_a_scenario_follows_its_similarity() {
    use braidworm::reproduce::scale::{scale_scenario, Similarity};
    use braidworm::scenario::{Scenario, PROTOTYPE_TOML};
    let base = Scenario::prototype();
    let close = |a: f64, b: f64| (a / b - 1.0).abs() < 1e-12;
    let same = scale_scenario(PROTOTYPE_TOML, "prototype", 2.0, Similarity::SameMaterial)
        .unwrap()
        .scenario;
    assert!(close(
        same.geometry.rest_radius,
        2.0 * base.geometry.rest_radius
    ));
    assert!(close(same.geometry.length, 2.0 * base.geometry.length));
    assert!(close(
        same.material.strand_radius,
        2.0 * base.material.strand_radius
    ));
    assert!(close(
        same.material.linear_density,
        4.0 * base.material.linear_density
    ));
    assert!(close(
        same.material.hoop_mass,
        8.0 * base.material.hoop_mass
    ));
    assert!(close(
        same.material.spring_stiffness,
        2.0 * base.material.spring_stiffness
    ));
    assert!(close(
        same.material.youngs_modulus,
        base.material.youngs_modulus
    ));
    assert!(close(
        same.actuation.wave_speed.unwrap(),
        2.0 * base.actuation.wave_speed.unwrap()
    ));
    // kept: angle, contraction, friction, cycle time; the substep at most the prototype's
    assert_eq!(same.geometry.alpha_deg, base.geometry.alpha_deg);
    assert_eq!(same.actuation.c_max, base.actuation.c_max);
    assert_eq!(same.ground.mu_static, base.ground.mu_static);
    let period = |s: &Scenario| s.wave(s.body_length()).unwrap().period();
    assert!(close(period(&same), period(&base)));
    assert!(same.solver.substep <= base.solver.substep);

    let small = scale_scenario(PROTOTYPE_TOML, "prototype", 0.04, Similarity::Elastic).unwrap();
    let s = &small.scenario;
    assert!(close(
        s.material.youngs_modulus,
        0.04 * base.material.youngs_modulus
    ));
    assert!(close(
        s.material.spring_stiffness,
        0.04 * 0.04 * base.material.spring_stiffness
    ));
    // the substep follows sqrt(s) and stays a whole fraction of the frame
    assert!(close(s.solver.substep, 0.2 * base.solver.substep));
    let per_frame = s.solver.frame_dt / s.solver.substep;
    assert!((per_frame - per_frame.round()).abs() < 1e-9);
    assert!(small
        .scaled_keys
        .iter()
        .any(|(k, e)| k == "material.youngs_modulus" && *e == 1.0));
    assert!(scale_scenario(PROTOTYPE_TOML, "prototype", 0.0, Similarity::Elastic).is_err());
}
