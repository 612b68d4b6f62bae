//! Accuracy at the shipped substep (issue 13, docs/physics.md "Solver"):
//! `braidworm converge` runs a scenario at its substep h, h/2 and h/4, and
//! the speed at h must lie within 2 % of the Richardson estimate of its
//! h -> 0 limit (or of the h/4 run where the three do not converge
//! monotonically), the frame-filtered cable tension within 5 % of it, and
//! the largest strand strain must fall as the substep shrinks and stay
//! below 0.5 %. The planar chain meets this today; the prototype and the
//! continuous mesh do not yet (their tension is still 7 % and 28 % below
//! its limit, and three steady cycles scatter their speed by ~1 %), so
//! they are not here yet: see docs/physics.md.

mod support;

use support::cli::run_args;
use support::files::{read_json, temp_dir};

fn converge(name: &str, extra: &[&str]) -> serde_json::Value {
    let dir = temp_dir(&format!("convergence-{name}"));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("converge.json");
    let scenario = format!(
        "{}/assets/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut args = vec![
        "converge",
        scenario.as_str(),
        "--backend",
        "cpu",
        "--json",
        json.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = run_args(&args).ok();
    println!("{}", out.stdout);
    let report = read_json(&json);
    let _ = std::fs::remove_dir_all(&dir);
    report
}

/// (values at h, h/2, h/4; relative error at h against the estimate).
fn figure(report: &serde_json::Value, name: &str) -> (Vec<f64>, f64) {
    let f = report["figures"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == name)
        .unwrap_or_else(|| panic!("no figure {name}"));
    let values = f["values"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    (values, f["relative_error"].as_f64().unwrap())
}

fn check(name: &str, report: &serde_json::Value) {
    let (speed, speed_error) = figure(report, "speed");
    assert!(
        speed_error.abs() <= 0.02,
        "{name}: speed {speed:?} m/s, error at the default substep {:.2} %",
        100.0 * speed_error
    );
    let (tension, tension_error) = figure(report, "peak cable tension");
    assert!(
        tension_error.abs() <= 0.05,
        "{name}: frame-filtered peak tension {tension:?} N, error at the default substep {:.2} %",
        100.0 * tension_error
    );
    let (strain, _) = figure(report, "max strand strain");
    assert!(
        strain[2] < strain[1] && strain[1] < strain[0] && strain[2] < 0.005,
        "{name}: largest strand strain {strain:?} must fall with the substep"
    );
}

#[test]
fn segmented_chain_is_converged_at_its_substep() {
    let report = converge("segmented_2d", &[]);
    check("segmented_2d", &report);
    let (strain, _) = figure(&report, "max strand strain");
    assert!(
        strain[0] < 0.005,
        "segmented_2d: strain {strain:?} at the default substep"
    );
}
