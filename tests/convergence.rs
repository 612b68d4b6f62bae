//! Accuracy at the auto substep (issue 13; docs/physics.md "Choosing the
//! substep"): at `solver.substep = "auto"` the speed must lie within 2 % of
//! a Richardson estimate of its h -> 0 limit from finer runs, and the
//! largest strand strain below 0.5 %, for the shipped scenarios and for the
//! prototype with a finer mesh (24 strands per family). The prototype runs
//! `braidworm converge --shared-warmup` (h, h/2, h/4; the estimate from the
//! three, or the h/4 value where they do not converge monotonically: its
//! stick-slip gait scatters by about 1.5 % between nearby substeps);
//! `segmented_2d` too, over its shipped duration (the planar chain is
//! cheap). The others, which converge smoothly (water_main, hydraulic) or
//! cost several times more (the finer mesh), compare h with h/2 only, the
//! two runs side by side on two threads (the estimate `f(h/2) + (f(h/2) -
//! f(h)) / 3` of a second-order error). Each run is one warm-up and one
//! steady cycle, the warm-up run once at h and shared
//! ([`braidworm::sim::Simulation::refined`]): the runs differ only by the
//! substep of the measured cycle. The largest strand strain of a run is
//! then its warm-up's at h (the start's transient) or the steady cycle's,
//! whichever is larger; it must stay below 0.5 % at auto.
//!
//! The converge-based checks also hold the frame-filtered peak cable
//! tension within 3 % from h to h/2.
//!
//! Measured 24 December 2026, after the bend sweeps began to accumulate
//! their multipliers (docs/physics.md, "Bending: more sweeps"): prototype
//! 17.98, 17.94, 18.31 mm/s (−1.79 % from the h/4 value), tension 11.05,
//! 10.94, 11.03 N; continuous 21.47, 21.33, 21.45 mm/s (0.14 %), tension
//! 4.09, 4.08, 4.17 N; four segments per bar 17.68, 17.83 mm/s at h, h/2
//! (−1.09 %), strain 0.04 %. Before the fix the continuous mesh converged
//! slowly and monotonically (21.59, 21.26, 21.01 mm/s; tension 10 % low at
//! auto) and four segments per bar was 2.5 % off: both were the sweeps'
//! stiffening. `sma_1cm` (the hydrostat) is checked over eight steady
//! cycles at h and h/2 (its one-cycle speed scatters by about 4 % between
//! nearby substeps, ±5 % from cycle to cycle): 0.093890, 0.094496 mm/s,
//! −0.85 % (25 December 2026); below h/4 its finer runs drift low, which
//! is round-off, not a smaller error (docs/physics.md "The precision
//! floor"). Not here yet: one segment per bar's speed (below).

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
        "--shared-warmup",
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

/// The embedded scenario `name` with `overrides`.
fn embedded(name: &str, overrides: &[(&str, &str)]) -> braidworm::scenario::Scenario {
    let text = braidworm::scenario::EMBEDDED
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1;
    let overrides: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    braidworm::scenario::Scenario::from_toml_with_overrides(text, name, &overrides).unwrap()
}

/// One warm-up cycle and one steady cycle of `name` (its wave period
/// from the scenario).
fn two_cycles(name: &str, overrides: &[(&str, &str)]) -> String {
    cycles(name, overrides, 2)
}

/// `count` wave cycles of `name` (the first the warm-up), plus one frame.
fn cycles(name: &str, overrides: &[(&str, &str)], count: u32) -> String {
    let s = embedded(name, overrides);
    let period = s.wave(s.body_length()).unwrap().period();
    let frames = (f64::from(count) * period / s.solver.frame_dt).ceil() + 1.0;
    format!("{}", frames * s.solver.frame_dt)
}

fn check(name: &str, report: &serde_json::Value) {
    let (speed, speed_error) = figure(report, "speed");
    println!(
        "{name}: speed {speed:?} m/s, error at auto {:.2} %",
        100.0 * speed_error
    );
    assert!(
        speed_error.abs() <= 0.02,
        "{name}: speed {speed:?} m/s, error at the auto substep {:.2} %",
        100.0 * speed_error
    );
    // the frame-filtered peak cable tension within 3 % from h to h/2
    let (tension, _) = figure(report, "peak cable tension");
    let change = tension[1] / tension[0] - 1.0;
    println!(
        "{name}: peak cable tension {tension:?} N, h to h/2 {:.2} %",
        100.0 * change
    );
    assert!(
        change.abs() <= 0.03,
        "{name}: peak cable tension {tension:?} N changes by {:.2} % from h to h/2",
        100.0 * change
    );
    let (strain, _) = figure(report, "max strand strain");
    assert!(
        strain[2] <= strain[1] && strain[1] <= strain[0] && strain[0] < 0.005,
        "{name}: largest strand strain {strain:?} must not grow as the substep falls and stay \
         below 0.5 %"
    );
}

fn converged_at_auto(name: &str) {
    let duration = two_cycles(name, &[]);
    let report = converge(name, &["--duration", &duration]);
    check(name, &report);
}

#[test]
fn prototype_is_converged_at_auto() {
    converged_at_auto("prototype");
}

#[test]
fn continuous_mesh_is_converged_at_auto() {
    converged_at_auto("continuous");
}

#[test]
fn segmented_chain_is_converged_at_auto() {
    // its shipped duration (one warm-up and three steady cycles of 4.8 s):
    // the planar chain is cheap, and over one cycle its speed scatters by
    // 2 % between h, h/2 and h/4 (17.36, 17.24, 17.01 mm/s; over three:
    // 17.19, 17.15, 17.14, observed order 3.8; before the bend fix). At
    // the 1e-4 s cap it runs with one strand pass ("auto"): 16.42, 16.26,
    // 16.40 mm/s, +0.13 % from the h/4 value, peak tension 21.29, 21.50,
    // 21.15 N (25 December 2026, `braidworm converge segmented_2d
    // --backend cpu --shared-warmup`)
    let report = converge("segmented_2d", &[]);
    check("segmented_2d", &report);
}

/// The 1 cm hydrostat over eight steady cycles at h and h/2 (its
/// per-cycle speed scatters by ±5 %, so one cycle cannot show 2 %): speed
/// within 2 % of the second-order estimate, strain below 0.5 %, the
/// frame-filtered peak hoop tension within 3 % from h to h/2. Its finer
/// runs are no reference below h/4: from about its precision floor
/// (2.48e-6 s, `substep::precision_floor`) down the speed drifts low
/// whatever the fluid (docs/physics.md "The precision floor").
#[test]
fn hydrostat_is_converged_at_auto() {
    let [(v1, strain1, t1), (v2, strain2, t2)] = half_step_runs("sma_1cm", &[], 8);
    let estimate = v2 + (v2 - v1) / 3.0;
    let error = v1 / estimate - 1.0;
    let change = t2 / t1 - 1.0;
    println!(
        "sma_1cm: speed {v1} m/s, at h/2 {v2}; estimate {estimate}, error {:.2} %; strain \
         {strain1}, {strain2}; peak tension {t1} N, {t2} N ({:.2} %)",
        100.0 * error,
        100.0 * change
    );
    assert!(
        error.abs() <= 0.02,
        "sma_1cm: error at auto {:.2} %",
        100.0 * error
    );
    assert!(
        strain1 < 0.005 && strain2 <= strain1,
        "sma_1cm: strain {strain1}, {strain2}"
    );
    assert!(change.abs() <= 0.03, "sma_1cm: tension {t1} N, {t2} N");
}

#[test]
fn water_main_is_converged_at_auto() {
    half_step_converged_at_auto("water_main", &[]);
}

#[test]
fn hydraulic_is_converged_at_auto() {
    half_step_converged_at_auto("hydraulic", &[]);
}

/// Scenario `name` with `overrides` at the auto substep h and at h/2, the
/// two side by side after their shared warm-up at h: the speed within 2 %
/// of the second-order estimate, the strain below 0.5 % at auto and not
/// larger at h/2.
fn half_step_converged_at_auto(name: &str, overrides: &[(&str, &str)]) {
    let [(v1, strain1, _), (v2, strain2, _)] = half_step_runs(name, overrides, 1);
    let estimate = v2 + (v2 - v1) / 3.0;
    let error = v1 / estimate - 1.0;
    println!(
        "{name} {overrides:?}: speed {v1} m/s, at h/2 {v2}; estimate {estimate}, error {:.2} %; strain {strain1}, {strain2}",
        100.0 * error
    );
    assert!(
        error.abs() <= 0.02,
        "{name} {overrides:?}: error at auto {:.2} %",
        100.0 * error
    );
    assert!(
        strain1 < 0.005 && strain2 <= strain1,
        "{name} {overrides:?}: strain {strain1}, {strain2}"
    );
}

/// Speed (m/s), largest strand strain and frame-filtered peak cable
/// tension (N) of scenario `name` with `overrides` at the auto substep h
/// and at h/2, one warm-up cycle (run once, at h) and `steady` steady
/// cycles.
fn half_step_runs(name: &str, overrides: &[(&str, &str)], steady: u32) -> [(f64, f64, f64); 2] {
    let s = embedded(name, overrides);
    assert!(s.substep_choice().auto, "{name}: the auto substep");
    let h = s.substep();
    let duration: f64 = cycles(name, overrides, 1 + steady).parse().unwrap();
    let model = braidworm::builder::build_batch(&[s.robot_spec().unwrap()]);
    let mut warm = braidworm::sim::Simulation::new(model, h, s.substeps_per_frame());
    warm.threads = 1;
    warm.run_for(s.shared_warmup_time().unwrap());
    let rest = duration - warm.time();
    println!("{name} {overrides:?}: h = {h:e} s");
    std::thread::scope(|scope| {
        let runs = [1, 2].map(|factor| {
            let mut sim = warm.refined(factor).expect("an open-loop CPU run");
            scope.spawn(move || {
                sim.run_for(rest);
                let summary = sim.summaries(s.solver.warmup_cycles).remove(0);
                assert!(
                    summary.failure.is_none(),
                    "{name} at h / {factor}: {:?}",
                    summary.failure
                );
                (
                    summary.speed_m_per_s,
                    summary.max_strand_strain,
                    summary.peak_cable_tension_n,
                )
            })
        });
        runs.map(|r| r.join().unwrap())
    })
}

#[test]
fn twenty_four_strands_per_family_converged_at_auto() {
    half_step_converged_at_auto("prototype", &[("geometry.strands_per_family", "24")]);
}

#[test]
fn four_segments_per_bar_converged_at_auto() {
    half_step_converged_at_auto("prototype", &[("geometry.segments_per_bar", "4")]);
}

/// One segment per bar locked before (its one-substep tension grew like
/// 1/h, issue 13), then, unlocked, still lost 3.8 % of its peak tension at
/// the 1e-4 s cap: the rigid cables, projected after the strands' solve,
/// pull strand nodes the strands no longer hold. At the cap "auto" adds one
/// strand solve and hoop projection after the hoops (`solver.strand_passes`,
/// src/cpu/repass.rs, src/substep.rs `auto_strand_passes`), and the
/// frame-filtered peak tension over three steady cycles changes by at most
/// 3 % from the auto substep to half of it. Measured 25 December 2026,
/// after a warm-up shared at h: 20.62 and 20.72 N (+0.48 %), strand strain
/// 0.11 % at h; with `solver.strand_passes = 0` 19.24 and 20.35 N over one
/// cycle (+5.75 %; over three without a shared warm-up 19.72 and 20.50 N).
/// Its speed is not within 2 % (18.63 against 19.04 mm/s at h/2): this
/// coarse, soft mesh's stick-slip gait scatters between substeps
/// (docs/physics.md "Choosing the substep").
#[test]
fn one_segment_per_bar_tension_converges_at_auto() {
    let s = embedded("prototype", &[("geometry.segments_per_bar", "1")]);
    let model = braidworm::builder::build_batch(&[s.robot_spec().unwrap()]);
    assert_eq!(
        model.robots[0].params.strand_passes, 1,
        "auto: one pass at the cap"
    );
    let [(v1, strain1, t1), (v2, strain2, t2)] =
        half_step_runs("prototype", &[("geometry.segments_per_bar", "1")], 3);
    let change = t2 / t1 - 1.0;
    println!(
        "one segment per bar, one strand pass: speed {v1} m/s, at h/2 {v2}; peak cable tension \
         {t1} N, at h/2 {t2} N ({:.2} %); strain {strain1}, {strain2}",
        100.0 * change
    );
    assert!(change.abs() <= 0.03, "tension {t1} N, {t2} N at h/2");
    assert!(strain1 < 0.002, "strain {strain1} at h");
}
