//! `braidworm converge`: the figures at h, h/2 and h/4 are those of plain
//! `braidworm run`s at those substeps, and the extrapolation follows
//! Richardson's formula (metrics::convergence has the closed-form tests).

mod support;

use support::cli::run_args;
use support::files::{read_json, temp_dir};

const SCENARIO: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/scenarios/segmented_2d.toml"
);

/// `braidworm converge SCENARIO --duration 10 --backend cpu` with `extra`
/// flags, its JSON report written into `dir`: (stdout, report).
fn converge_in(dir: &std::path::Path, extra: &[&str]) -> (String, serde_json::Value) {
    std::fs::create_dir_all(dir).unwrap();
    let json = dir.join("converge.json");
    let mut args = vec!["converge", SCENARIO, "--duration", "10", "--backend", "cpu"];
    args.extend_from_slice(extra);
    args.extend(["--json", json.to_str().unwrap()]);
    let out = run_args(&args).ok();
    println!("{}", out.stdout);
    (out.stdout, read_json(&json))
}

/// The steady speed of `braidworm run SCENARIO --duration 10 --backend cpu`
/// with `sets` (`KEY=VALUE`), its folder in `dir`, m/s.
fn run_speed(dir: &std::path::Path, sets: &[String]) -> f64 {
    let out = dir.to_str().unwrap();
    let mut args = vec!["run", SCENARIO, "--duration", "10", "--backend", "cpu"];
    for set in sets {
        args.extend(["--set", set.as_str()]);
    }
    args.extend(["--out", out]);
    run_args(&args).ok();
    read_json(&dir.join("summary.json"))["summary"]["speed_m_per_s"]
        .as_f64()
        .unwrap()
}

/// The values at h, h/2 and h/4 of the report's figure `name`.
fn values_of(report: &serde_json::Value, name: &str) -> Vec<f64> {
    report["figures"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == name)
        .unwrap()["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

#[test]
fn converge_reports_the_runs_at_each_substep_and_their_extrapolation() {
    let dir = temp_dir("converge");
    let (stdout, report) = converge_in(&dir, &[]);
    assert!(stdout.contains("estimate") && stdout.contains("speed"));
    let h: Vec<f64> = report["substeps_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(h.len(), 3);
    assert_eq!(h[1], h[0] / 2.0);
    assert_eq!(h[2], h[0] / 4.0);
    let figures = report["figures"].as_array().unwrap();
    assert_eq!(figures.len(), 7);
    let values = values_of(&report, "speed");
    // each value is what `braidworm run` gives at that substep
    for (k, &hk) in h.iter().enumerate() {
        let v = run_speed(
            &dir.join(format!("run{k}")),
            &[format!("solver.substep={hk:e}")],
        );
        assert_eq!(
            v, values[k],
            "speed at h = {hk}: run {v}, converge {}",
            values[k]
        );
    }
    // Richardson: with an observed order p, estimate = f3 + (f3 - f2) / (2^p - 1)
    for f in figures {
        let v: Vec<f64> = f["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let estimate = f["estimate"].as_f64().unwrap();
        match f["order"].as_f64() {
            Some(p) => {
                let expected = v[2] + (v[2] - v[1]) / (2f64.powf(p) - 1.0);
                assert!((estimate - expected).abs() <= 1e-12 * expected.abs().max(1e-30));
            }
            None => assert_eq!(estimate, v[2]),
        }
        let error = f["relative_error"].as_f64().unwrap();
        if estimate != 0.0 {
            assert!((error - (v[0] - estimate) / estimate.abs()).abs() < 1e-12);
        }
    }
}

#[test]
fn converge_refuses_a_bad_duration() {
    let run = run_args(&["converge", SCENARIO, "--duration", "-1"]);
    let line = run.refused();
    assert!(line.contains("--duration"), "{line}");
}

/// With `--shared-warmup` the warm-up cycle runs once at h and the three
/// runs go on from its state: the run at h is then exactly the plain run
/// (a refined copy with factor 1 continues bit for bit), the report states
/// the shared time (the whole frames of the warm-up cycle), and the finer
/// runs differ from it.
#[test]
fn a_shared_warmup_runs_once_and_the_run_at_h_is_the_plain_run() {
    let dir = temp_dir("converge-shared");
    let (stdout, report) = converge_in(&dir, &["--shared-warmup"]);
    assert!(stdout.contains("(the warm-up) run once at h"));
    // the whole 0.01 s frames of its one warm-up cycle
    let s = braidworm::scenario::Scenario::from_toml_with_overrides(
        braidworm::scenario::SEGMENTED_2D_TOML,
        "segmented_2d",
        &[],
    )
    .unwrap();
    let period = s.wave(s.body_length()).unwrap().period();
    let shared = report["shared_warmup_s"].as_f64().unwrap();
    assert!(
        shared <= period && shared > period - s.solver.frame_dt,
        "shared {shared} s, period {period} s"
    );
    let speed = values_of(&report, "speed");
    let plain = run_speed(&dir.join("run"), &[]);
    assert_eq!(
        speed[0], plain,
        "the run at h continues the warm-up exactly"
    );
    assert!(speed[1] != speed[0] && speed[2] != speed[1], "{speed:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A shared warm-up needs the CPU and open-loop control: anything else is
/// refused with exit code 2 naming the flag.
#[test]
fn a_shared_warmup_is_refused_on_the_gpu_and_with_a_closed_loop() {
    let run = run_args(&[
        "converge",
        SCENARIO,
        "--shared-warmup",
        "--set",
        "control.controller=\"heading\"",
        "--backend",
        "cpu",
    ]);
    let line = run.refused();
    assert!(
        line.contains("--shared-warmup") && line.contains("open-loop"),
        "{line}"
    );
    if support::gpu::gpu().is_some() {
        let run = run_args(&["converge", SCENARIO, "--shared-warmup", "--backend", "gpu"]);
        let line = run.refused();
        assert!(
            line.contains("--shared-warmup") && line.contains("--backend cpu"),
            "{line}"
        );
    }
}
