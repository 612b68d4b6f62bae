//! `braidworm reproduce --quick`: the report, the figures and claims.json
//! exist; every claim's verdict is the one its own criterion (`judge`,
//! run again here on the numbers read back from claims.json, never on a
//! string) gives; each criterion, on hand-made numbers just inside and just
//! outside it, passes and fails where it should, and its error band makes a
//! value near a bound uncertain, one clearly past it a failure and one
//! clearly within it a pass; a claims.json written before the error bands
//! still reads; bad input exits with code 2 and one line.

mod support;

use braidworm::reproduce::claims::{
    self, judge_value, Check, ClaimSpec, Comparison, Finding, HealthFailure, Verdict,
    EQ12_TOLERANCE, FRICTION_FLAT_FROM, FRICTION_FLAT_TOLERANCE, QUILLIN_OVERESTIMATE,
    Q_RISE_TOLERANCE, REVERSAL_TOLERANCE, SCALE_TOLERANCE, SETTLING_DIFFERENCE_CYCLES,
    SPEED_RELATIVE_UNCERTAINTY, TENSION_RELATIVE_UNCERTAINTY, TENSION_RISE_TOLERANCE,
    WAVES_SPEEDUP_TOLERANCE,
};
use braidworm::reproduce::Report;
use std::path::Path;
use support::cli::{braidworm, run, run_args};
use support::files::{fresh_dir, read_text, temp_dir};

/// `a` and `b` agree to a few ulps (claims.json holds shortest round-trip
/// decimals; NaN is written as null).
fn same_number(a: Option<f64>, b: Option<f64>) -> bool {
    match (a.filter(|x| !x.is_nan()), b.filter(|x| !x.is_nan())) {
        (Some(a), Some(b)) => a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs()),
        (None, None) => true,
        _ => false,
    }
}

/// The checks of a verdict judged again agree with the reported ones.
fn same_checks(id: u32, reported: &[Check], judged: &[Check]) {
    let names = |c: &[Check]| c.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(reported), names(judged), "claim {id}: check names");
    for (r, j) in reported.iter().zip(judged) {
        assert_eq!(r.passed, j.passed, "claim {id}: check {}", r.name);
        assert_eq!(r.uncertain, j.uncertain, "claim {id}: check {}", r.name);
        assert_eq!(r.comparison, j.comparison, "claim {id}: check {}", r.name);
        assert!(
            same_number(r.value, j.value)
                && same_number(r.bound, j.bound)
                && same_number(r.margin, j.margin),
            "claim {id}: check {}: reported {r:?}, judged again {j:?}",
            r.name
        );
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
    let report_json: Report =
        serde_json::from_str(&std::fs::read_to_string(out.join("claims.json")).unwrap())
            .expect("claims.json parses as a report");
    let figures = &report_json.figures;
    for required in [
        "fig11_cam_waveforms.png",
        "fig12_strain_vs_alpha.png",
        "fig13_point_kinematics.png",
        "speed_vs_friction.png",
        "waves.png",
        "speed_vs_wave_speed.png",
        "speed_vs_actuators.png",
        "speed_vs_failed.png",
        "tension_vs_alpha.png",
    ] {
        assert!(figures.iter().any(|f| f == required), "{required} missing");
    }
    for f in figures {
        assert_png(&out.join(f));
        assert!(report.contains(f.as_str()), "report.md does not link {f}");
        // the same figure as SVG, and its data as CSV beside it
        let svg = read_text(&out.join(f).with_extension("svg"));
        assert!(svg.starts_with("<svg"), "{f}: no SVG beside it");
        let csv = read_text(&out.join(f).with_extension("csv"));
        assert!(
            csv.starts_with(braidworm::plot::CHARTS_CSV_HEADER) && csv.lines().count() > 3,
            "{f}: no data CSV beside it"
        );
    }
    // no progress in a pipe; the quick run's caveat on stdout
    assert!(result.stderr.is_empty(), "{}", result.stderr);
    assert!(result.stdout.contains(braidworm::reproduce::QUICK_CAVEAT));

    let list = &report_json.claims;
    let ids: Vec<u32> = list.iter().map(|c| c.id).collect();
    assert_eq!(ids, (1..=9).collect::<Vec<u32>>());
    for c in list {
        let id = c.id;
        // the criterion, run again on the numbers as claims.json has them
        let judged = judge_value(id, &c.numbers)
            .unwrap_or_else(|e| panic!("claim {id}: numbers do not read back: {e}"));
        assert_eq!(
            c.verdict, judged.outcome,
            "claim {id}: reported {}, its numbers give {}: {}",
            c.verdict, judged.outcome, c.numbers
        );
        assert!(!judged.checks.is_empty(), "claim {id} has no checks");
        // the outcome follows from the checks: a clear failure decides, then
        // a value within its band, else it holds
        let clear_failure = judged.checks.iter().any(|k| !k.passed && !k.uncertain);
        let within_band = judged.checks.iter().any(|k| k.uncertain);
        let expected = if clear_failure {
            Finding::DoesNotHold
        } else if within_band {
            Finding::Uncertain
        } else {
            Finding::Holds
        };
        assert_eq!(judged.outcome, expected, "claim {id}: {judged:?}");
        for k in &judged.checks {
            if k.uncertain {
                let (v, b, m) = (k.value.unwrap(), k.bound.unwrap(), k.margin.unwrap());
                assert!((v - b).abs() <= m, "claim {id}: {k:?}");
            }
        }
        // every claim compares at least one number within a stated band
        assert!(
            judged.checks.iter().any(|k| k.margin.is_some()),
            "claim {id} states no error band: {judged:?}"
        );
        assert!(!c.error_band.is_empty(), "claim {id} has no error band");
        assert!(c.headline.contains('±'), "claim {id}: {}", c.headline);
        if judged.outcome == Finding::Uncertain {
            assert!(
                c.reason.contains("within the numerical error band"),
                "claim {id}: {}",
                c.reason
            );
        }
        same_checks(id, &c.checks, &judged.checks);
        // every robot's health is in the numbers, and no claim holds with a failed robot
        let failed = c.numbers["failed"].as_array().expect("failed list");
        assert!(!failed.is_empty(), "claim {id}: empty failed list");
        if failed.iter().any(|f| f != &serde_json::Value::Bool(false)) {
            assert_eq!(
                judged.outcome,
                Finding::DoesNotHold,
                "claim {id} is not refuted with a failed robot"
            );
        }
        // the table states the verdict the numbers give
        let row = report
            .lines()
            .find(|l| l.starts_with(&format!("| {id} |")))
            .unwrap_or_else(|| panic!("no table row for claim {id}"));
        let said = match judged.outcome {
            Finding::Holds => "**holds**",
            Finding::DoesNotHold => "**does not hold**",
            Finding::Uncertain => "**uncertain**",
        };
        assert!(row.ends_with(&format!("{said} |")), "claim {id} row: {row}");
        assert!(
            report.contains(&format!("- Verdict: {said} — ")),
            "claim {id}: no verdict line"
        );
        for (key, text) in [
            ("criterion", &c.criterion),
            ("method", &c.method),
            ("reason", &c.reason),
            ("headline", &c.headline),
        ] {
            assert!(!text.is_empty(), "claim {id} has no {key}");
        }
    }
    assert!(judge_value(10, &list[0].numbers).is_err());
    // the summary counts the three outcomes, in report.md and on stdout
    let count = |o: Finding| list.iter().filter(|c| c.verdict == o).count();
    let tally = format!(
        "{} hold, {} {} not hold, {} uncertain",
        count(Finding::Holds),
        count(Finding::DoesNotHold),
        if count(Finding::DoesNotHold) == 1 {
            "does"
        } else {
            "do"
        },
        count(Finding::Uncertain)
    );
    assert!(report.contains(&tally), "report.md lacks {tally:?}");
    assert!(result.stdout.contains(&tally), "stdout lacks {tally:?}");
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
    // the substep is the accuracy rule's for the scaled mesh ("auto"): bending
    // stiffness ~ E l, node mass ~ l^3 (same material), so omega halves and
    // the bound doubles (then the 1e-4 s cap)
    let bound = |s: &Scenario| s.substep_choice().bound;
    println!(
        "substep bound: base {:e} s, same material x2 {:e} s",
        bound(&base),
        bound(&same)
    );
    assert!(
        (bound(&same) / (2.0 * bound(&base)).min(braidworm::substep::MAX_AUTO_SUBSTEP) - 1.0).abs()
            < 0.01
    );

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
    // the substep follows sqrt(s) (elastic similarity: omega ~ s^-1/2 in the
    // rule) and stays a whole fraction of the frame
    println!(
        "substep bound: base {:e} s, elastic x0.04 {:e} s",
        bound(&base),
        bound(s)
    );
    assert!((bound(s) / (0.2 * bound(&base)) - 1.0).abs() < 0.01);
    assert!((s.substep() / (0.2 * base.substep()) - 1.0).abs() < 0.01);
    let per_frame = s.solver.frame_dt / s.substep();
    assert!((per_frame - per_frame.round()).abs() < 1e-9);
    assert!(small
        .scaled_keys
        .iter()
        .any(|(k, e)| k == "material.youngs_modulus" && *e == 1.0));
    assert!(scale_scenario(PROTOTYPE_TOML, "prototype", 0.0, Similarity::Elastic).is_err());
}

// ---------------------------------------------------------------------------
// Each criterion on hand-made numbers: just inside it every part passes at
// face value; just outside one part of it, that part (and only that one)
// fails. Right at a bound the error band may leave the claim uncertain,
// never decided the other way; the `*_error_band` tests pin the three
// outcomes.

/// Every check passed at face value, and the claim is not refuted (it may be
/// uncertain when a value lies within its band of a bound).
fn assert_holds(v: &Verdict) {
    assert!(v.all_passed(), "{v:?}");
    assert_ne!(v.outcome, Finding::DoesNotHold, "{v:?}");
}

/// `name` is the one check that failed at face value, and the claim does
/// not hold (or is uncertain, when the failure lies within its band).
fn assert_fails_only(v: &Verdict, name: &str) {
    assert_ne!(
        v.outcome,
        Finding::Holds,
        "holds although {name} should fail: {v:?}"
    );
    assert!(v.checks.iter().any(|c| c.name == name), "no check {name}");
    for c in &v.checks {
        assert_eq!(c.passed, c.name != name, "{name}: check {c:?} in {v:?}");
    }
}

/// The claim's outcome is `outcome`, decided by the check `name` (the only
/// one not clearly passed, unless it holds).
fn assert_outcome(v: &Verdict, outcome: Finding, name: &str) {
    assert_eq!(v.outcome, outcome, "{name}: {v:?}");
    for c in &v.checks {
        let expected = if c.name == name {
            outcome
        } else {
            Finding::Holds
        };
        assert_eq!(c.outcome(), expected, "{name}: check {c:?} in {v:?}");
    }
}

fn healthy_robots(n: usize) -> (Vec<bool>, Vec<Option<HealthFailure>>) {
    (vec![false; n], vec![None; n])
}

/// Robot `i` of `n` failed its overstretch check at 1.5 s.
fn one_failed(n: usize, i: usize) -> (Vec<bool>, Vec<Option<HealthFailure>>) {
    let (mut failed, mut failures) = healthy_robots(n);
    failed[i] = true;
    failures[i] = Some(HealthFailure {
        check: "overstretch".into(),
        time_s: 1.5,
    });
    (failed, failures)
}

fn claim1_numbers(reversed: f64) -> claims::claim1::Numbers {
    let (failed, failures) = healthy_robots(2);
    claims::claim1::Numbers {
        direction: vec!["head_to_tail".into(), "tail_to_head".into()],
        wave_travel_sign_x: vec![-1.0, 1.0],
        speed_m_per_s: vec![0.01, reversed],
        failed,
        failures,
        substep_s: 2.5e-4,
        half_substep_speed_m_per_s: 0.011,
    }
}

#[test]
fn claim1_criterion_both_ways() {
    use claims::Claim1 as C;
    let inside = claim1_numbers(-(1.0 - 0.99 * REVERSAL_TOLERANCE) * 0.01);
    assert_holds(&C::judge(&inside));
    assert_holds(&C::judge(&claim1_numbers(
        -(1.0 + 0.99 * REVERSAL_TOLERANCE) * 0.01,
    )));
    let v = C::judge(&claim1_numbers(-(1.0 - 1.01 * REVERSAL_TOLERANCE) * 0.01));
    assert_fails_only(&v, "mirror");
    assert!(C::describe(
        &claim1_numbers(-0.0089),
        &C::judge(&claim1_numbers(-0.0089))
    )
    .reason
    .contains("differs from the mirror image by 11.0 %"));
    assert_fails_only(
        &C::judge(&claim1_numbers(-(1.0 + 1.01 * REVERSAL_TOLERANCE) * 0.01)),
        "mirror",
    );
    // both robots with their waves: mirrored, but not against the wave
    let mut with_wave = claim1_numbers(0.01);
    with_wave.speed_m_per_s = vec![-0.01, 0.01];
    assert_fails_only(&C::judge(&with_wave), "opposite");
    let mut sick = inside.clone();
    (sick.failed, sick.failures) = one_failed(2, 1);
    let v = C::judge(&sick);
    assert_fails_only(&v, "healthy");
    assert_eq!(
        C::describe(&sick, &v).reason,
        "tail_to_head failed its health check (overstretch) at t = 1.50 s"
    );
}

fn claim2_numbers(flat: [f64; 4], t_flat_slowest: f64) -> claims::claim2::Numbers {
    let (failed, failures) = healthy_robots(8);
    let m = 0.014;
    claims::claim2::Numbers {
        mu_static: vec![0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.8, 1.2],
        mu_kinetic: vec![0.015, 0.04, 0.08, 0.15, 0.25, 0.4, 0.6, 1.0],
        // below FRICTION_FLAT_FROM the speed may be anything
        speed_m_per_s: [0.002, 0.01, 0.02, 0.013]
            .into_iter()
            .chain(flat.iter().map(|f| f * m))
            .collect(),
        t_steady_s: vec![2.0, 1.5, 1.2, 1.0, t_flat_slowest, 1.5, 1.2, 1.0],
        cycle_time_s: 1.0,
        friction_limited_time_at_lowest_mu_s: 0.01,
        point_forward_per_cycle_m: vec![0.04; 8],
        point_backward_per_cycle_m: vec![0.01; 8],
        failed,
        failures,
    }
}

#[test]
fn claim2_criterion_both_ways() {
    use claims::Claim2 as C;
    // the hand-made sweep has four frictions at and above the flat range's start
    const { assert!(FRICTION_FLAT_FROM > 0.2 && FRICTION_FLAT_FROM <= 0.3) };
    let t = FRICTION_FLAT_TOLERANCE;
    let (lo, hi) = (1.0 - 0.98 * t, 1.0 + 0.98 * t);
    let gap = SETTLING_DIFFERENCE_CYCLES;
    let inside = claim2_numbers([hi, lo, 1.0, 1.0], 2.0 - 1.1 * gap);
    assert_holds(&C::judge(&inside));
    let (lo, hi) = (1.0 - 1.02 * t, 1.0 + 1.02 * t);
    let v = C::judge(&claim2_numbers([hi, lo, 1.0, 1.0], 2.0 - 1.1 * gap));
    assert_fails_only(&v, "speed_flat");
    assert!((v.check("speed_flat").value.unwrap() - 1.02 * t).abs() < 1e-9);
    assert_fails_only(
        &C::judge(&claim2_numbers([-1.0, -1.0, -1.0, -1.0], 2.0 - 1.1 * gap)),
        "speed_flat",
    );
    let mut late = claim2_numbers([1.0; 4], 2.0 - 0.9 * gap);
    assert_fails_only(&C::judge(&late), "settling_depends");
    // a slower cycle asks for a larger gap
    late.cycle_time_s = 0.5;
    assert_holds(&C::judge(&late));
    let mut sick = inside;
    (sick.failed, sick.failures) = one_failed(8, 7);
    assert_fails_only(&C::judge(&sick), "healthy");
}

fn claim3_numbers(speed: [f64; 3], stride: [f64; 3]) -> claims::claim3::Numbers {
    let (failed, failures) = healthy_robots(3);
    claims::claim3::Numbers {
        waves: vec![1.0, 2.0, 3.0],
        speed_m_per_s: speed.to_vec(),
        stride_per_cycle_m: stride.to_vec(),
        fitted_q: vec![0.1, 0.12, 0.14],
        actuators_per_wave: vec![10.0, 5.0, 3.3],
        ideal_speed_m_per_s: vec![0.024; 3],
        designed_stride_m: vec![0.04, 0.02, 0.013],
        point_forward_per_cycle_m: vec![0.03, 0.016, 0.01],
        point_backward_per_cycle_m: vec![0.01, 0.006, 0.004],
        failed,
        failures,
    }
}

#[test]
fn claim3_criterion_both_ways() {
    use claims::Claim3 as C;
    let stride = [0.04, 0.02, 0.013];
    let t = WAVES_SPEEDUP_TOLERANCE;
    let inside = claim3_numbers([0.01, (1.0 + 0.98 * t) * 0.01, 0.0099], stride);
    assert_holds(&C::judge(&inside));
    let faster = claim3_numbers([0.01, (1.0 + 1.02 * t) * 0.01, 0.0099], stride);
    let v = C::judge(&faster);
    assert_fails_only(&v, "no_speedup");
    assert!(C::describe(&faster, &v)
        .reason
        .starts_with("more waves made the robot faster: 10.51 mm/s with 2 waves"));
    assert_fails_only(
        &C::judge(&claim3_numbers([0.01, 0.0101, 0.0099], [0.04, 0.04, 0.013])),
        "stride_shorter",
    );
    let mut sick = inside;
    (sick.failed, sick.failures) = one_failed(3, 0);
    assert_fails_only(&C::judge(&sick), "healthy");
}

fn claim4_numbers(by_speed: [f64; 3], by_c: [f64; 3]) -> claims::claim4::Numbers {
    let (failed, failures) = healthy_robots(5);
    claims::claim4::Numbers {
        wave_speed_m_per_s: vec![0.075, 0.15, 0.3],
        speed_vs_wave_speed_m_per_s: by_speed.to_vec(),
        ideal_vs_wave_speed_m_per_s: vec![0.012, 0.024, 0.048],
        c_max: vec![0.1, 0.15, 0.2],
        speed_vs_c_max_m_per_s: by_c.to_vec(),
        ideal_vs_c_max_m_per_s: vec![0.016, 0.024, 0.032],
        failed,
        failures,
    }
}

#[test]
fn claim4_criterion_both_ways() {
    use claims::Claim4 as C;
    let by_c = [0.009, 0.0137, 0.0179];
    assert_holds(&C::judge(&claim4_numbers([0.0066, 0.0137, 0.027], by_c)));
    // strictly: a tie is no rise
    assert_fails_only(
        &C::judge(&claim4_numbers([0.0066, 0.0137, 0.0137], by_c)),
        "grows_with_wave_speed",
    );
    assert_fails_only(
        &C::judge(&claim4_numbers(
            [0.0066, 0.0137, 0.027],
            [0.009, 0.0137, 0.0136],
        )),
        "grows_with_c_max",
    );
    let mut sick = claim4_numbers([0.0066, 0.0137, 0.027], by_c);
    (sick.failed, sick.failures) = one_failed(5, 4);
    let v = C::judge(&sick);
    assert_fails_only(&v, "healthy");
    assert!(C::describe(&sick, &v)
        .reason
        .starts_with("c_max 0.2 failed"));
}

fn claim5_numbers() -> claims::claim5::Numbers {
    let (failed, failures) = healthy_robots(5);
    claims::claim5::Numbers {
        actuators: ["4", "6", "10", "14", "every_ring"]
            .map(String::from)
            .to_vec(),
        hoops: vec![4.0, 6.0, 10.0, 14.0, 24.0],
        segmented_index: 2,
        speed_m_per_s: vec![0.010, 0.012, 0.014, 0.016, 0.020],
        ideal_speed_m_per_s: vec![0.024; 5],
        fitted_q: vec![0.15, 0.12, 0.10, 0.06, 0.03],
        wave_speed_m_per_s: vec![0.15; 5],
        failed,
        failures,
    }
}

#[test]
fn claim5_criterion_both_ways() {
    use claims::Claim5 as C;
    let base = claim5_numbers();
    assert_holds(&C::judge(&base));
    // slower than the segmented robot, though closer to its own ideal
    let mut n = base.clone();
    n.speed_m_per_s[4] = 0.0139;
    n.ideal_speed_m_per_s[4] = 0.0145;
    assert_fails_only(&C::judge(&n), "faster");
    // faster, but farther from its ideal
    let mut n = base.clone();
    n.ideal_speed_m_per_s[4] = 0.05;
    assert_fails_only(&C::judge(&n), "closer");
    // Q may rise a little from one count to the next, not more
    let mut n = base.clone();
    n.fitted_q[2] = 0.12 + 0.9 * Q_RISE_TOLERANCE;
    assert_holds(&C::judge(&n));
    n.fitted_q[2] = 0.12 + 1.1 * Q_RISE_TOLERANCE;
    assert_fails_only(&C::judge(&n), "q_falls");
    // ... and must end below where it started
    let mut n = base.clone();
    n.fitted_q = vec![0.15, 0.15, 0.15, 0.15, 0.15];
    assert_fails_only(&C::judge(&n), "q_falls");
    let mut sick = base;
    (sick.failed, sick.failures) = one_failed(5, 4);
    assert_fails_only(&C::judge(&sick), "healthy");
}

fn claim6_numbers() -> claims::claim6::Numbers {
    let (failed, failures) = healthy_robots(2);
    claims::claim6::Numbers {
        robot: vec!["segmented_2d".into(), "prototype (10 actuators)".into()],
        speed_m_per_s: vec![0.017, 0.014],
        quillin_speed_m_per_s: vec![0.024, 0.024],
        eq12_speed_m_per_s: vec![0.0172, 0.0143],
        fitted_q: vec![0.045, 0.09],
        rms_eq12_m: vec![1e-3, 2e-3],
        rms_q0_m: vec![3e-3, 4e-3],
        failed,
        failures,
    }
}

#[test]
fn claim6_criterion_both_ways() {
    use claims::Claim6 as C;
    let base = claim6_numbers();
    assert_holds(&C::judge(&base));
    let mut n = base.clone();
    n.quillin_speed_m_per_s[1] = (1.0 + 1.01 * QUILLIN_OVERESTIMATE) * 0.014;
    assert_holds(&C::judge(&n));
    n.quillin_speed_m_per_s[1] = (1.0 + 0.99 * QUILLIN_OVERESTIMATE) * 0.014;
    assert_fails_only(&C::judge(&n), "quillin_overestimates");
    let mut n = base.clone();
    n.eq12_speed_m_per_s[1] = (1.0 - 0.99 * EQ12_TOLERANCE) * 0.014;
    assert_holds(&C::judge(&n));
    n.eq12_speed_m_per_s[1] = (1.0 + 1.01 * EQ12_TOLERANCE) * 0.014;
    assert_fails_only(&C::judge(&n), "eq12_speed");
    n.eq12_speed_m_per_s[1] = (1.0 - 1.01 * EQ12_TOLERANCE) * 0.014;
    assert_fails_only(&C::judge(&n), "eq12_speed");
    let mut n = base.clone();
    n.rms_eq12_m[0] = n.rms_q0_m[0];
    assert_fails_only(&C::judge(&n), "eq12_path");
    // nothing to compare is no evidence
    let empty = claims::claim6::Numbers {
        robot: vec![],
        speed_m_per_s: vec![],
        quillin_speed_m_per_s: vec![],
        eq12_speed_m_per_s: vec![],
        fitted_q: vec![],
        rms_eq12_m: vec![],
        rms_q0_m: vec![],
        failed: vec![],
        failures: vec![],
    };
    assert_fails_only(&C::judge(&empty), "robots");
    let mut sick = base;
    (sick.failed, sick.failures) = one_failed(2, 0);
    assert_fails_only(&C::judge(&sick), "healthy");
}

fn claim7_numbers(speed: [f64; 4]) -> claims::claim7::Numbers {
    let (failed, failures) = healthy_robots(4);
    claims::claim7::Numbers {
        actuators: 10,
        failed_actuators: vec![vec![], vec![9], vec![8, 9], vec![7, 8, 9]],
        speed_m_per_s: speed.to_vec(),
        failed,
        failures,
    }
}

#[test]
fn claim7_criterion_both_ways() {
    use claims::Claim7 as C;
    let inside = claim7_numbers([0.0139, 0.0129, 0.0099, 1e-6]);
    assert_holds(&C::judge(&inside));
    assert_fails_only(
        &C::judge(&claim7_numbers([0.0139, 0.0129, 0.0099, 0.0])),
        "forward",
    );
    assert_fails_only(
        &C::judge(&claim7_numbers([0.0139, 0.0139, 0.0099, 0.0037])),
        "slower",
    );
    let mut sick = inside;
    (sick.failed, sick.failures) = one_failed(4, 3);
    assert_fails_only(&C::judge(&sick), "healthy");
}

fn claim8_numbers(small: f64, large: f64) -> claims::claim8::Numbers {
    let (failed, failures) = healthy_robots(2);
    claims::claim8::Numbers {
        diameter_m: vec![0.01, 0.25],
        scale_factor: 25.0,
        body_lengths_per_cycle: vec![small, large],
        speed_m_per_s: vec![1e-4, 2.5e-3],
        contact_fraction: vec![0.3, 0.3],
        failed,
        failures,
        same_material_body_lengths_per_cycle: 0.0,
        same_material_contact_fraction: 0.2,
        same_material_failed: false,
        same_material_failure: None,
        substep_s: vec![1e-5, 5e-5, 2.5e-4],
    }
}

#[test]
fn claim8_criterion_both_ways() {
    use claims::Claim8 as C;
    let t = SCALE_TOLERANCE;
    for ratio in [1.0 + 0.99 * t, 1.0 - 0.99 * t] {
        assert_holds(&C::judge(&claim8_numbers(ratio * 0.0075, 0.0075)));
    }
    for ratio in [1.0 + 1.01 * t, 1.0 - 1.01 * t] {
        assert_fails_only(&C::judge(&claim8_numbers(ratio * 0.0075, 0.0075)), "agree");
    }
    // the same distance backward is not crawling
    assert_fails_only(&C::judge(&claim8_numbers(-0.0075, -0.0075)), "moving");
    // the same-material copy is reported beside the claim, not judged
    let mut n = claim8_numbers(0.0075, 0.0076);
    n.same_material_failed = true;
    n.same_material_failure = Some(HealthFailure {
        check: "non-finite".into(),
        time_s: 0.5,
    });
    let v = C::judge(&n);
    assert_holds(&v);
    assert!(C::describe(&n, &v)
        .reason
        .ends_with("the same-material 25 cm copy failed its health check (non-finite)"));
    let mut sick = claim8_numbers(0.0075, 0.0076);
    (sick.failed, sick.failures) = one_failed(2, 1);
    assert_fails_only(&C::judge(&sick), "healthy");
}

fn claim9_numbers(strain: &[f64], tension: [f64; 5]) -> claims::claim9::Numbers {
    let (failed, failures) = healthy_robots(5);
    claims::claim9::Numbers {
        alpha_deg: vec![40.0, 50.0, 60.0, 70.0, 80.0],
        strain_simulated: strain.to_vec(),
        strain_eq8: vec![0.74, 0.5, 0.35, 0.25, 0.17],
        peak_tension_n: tension.to_vec(),
        failed,
        failures,
    }
}

#[test]
fn claim9_criterion_both_ways() {
    use claims::Claim9 as C;
    let strain = [0.735, 0.5, 0.35, 0.25, 0.171];
    let r = TENSION_RISE_TOLERANCE;
    let inside = claim9_numbers(&strain, [17.6, 12.0, (1.0 + 0.99 * r) * 12.0, 6.0, 4.7]);
    assert_holds(&C::judge(&inside));
    assert_fails_only(
        &C::judge(&claim9_numbers(
            &strain,
            [17.6, 12.0, (1.0 + 1.01 * r) * 12.0, 6.0, 4.7],
        )),
        "tension_falls",
    );
    // never rising too fast, but no lower at the widest angle
    assert_fails_only(
        &C::judge(&claim9_numbers(&strain, [4.7, 4.7, 4.7, 4.7, 4.7])),
        "tension_falls",
    );
    let tension = [17.6, 12.0, 8.0, 6.0, 4.7];
    assert_fails_only(
        &C::judge(&claim9_numbers(&[0.735, 0.5, 0.5, 0.25, 0.171], tension)),
        "strain_falls",
    );
    // a missing Fig. 12 point is no evidence
    assert_fails_only(
        &C::judge(&claim9_numbers(&strain[..4], tension)),
        "strain_falls",
    );
    let mut sick = inside;
    (sick.failed, sick.failures) = one_failed(5, 2);
    assert_fails_only(&C::judge(&sick), "healthy");
}

#[test]
fn hand_made_numbers_read_back_as_claims_json_stores_them() {
    // what judge_value reads is what the claim serialises
    let n = claim5_numbers();
    let value = serde_json::to_value(&n).unwrap();
    assert_eq!(
        judge_value(5, &value).unwrap(),
        <claims::Claim5 as ClaimSpec>::judge(&n)
    );
    let back: claims::claim5::Numbers = serde_json::from_value(value).unwrap();
    assert_eq!(back, n);
    // a claim whose numbers lack a field does not read back
    let mut broken = serde_json::to_value(claim7_numbers([0.01; 4])).unwrap();
    broken.as_object_mut().unwrap().remove("speed_m_per_s");
    assert!(judge_value(7, &broken).is_err());
}

// ---------------------------------------------------------------------------
// The error band: a value within its margin of a bound is uncertain; one
// past it by more than the margin fails the claim; one within it by more
// than the margin passes.

#[test]
fn a_check_is_uncertain_within_its_margin_of_its_bound() {
    let at_most = |v: f64| Check::compare("x", v, Comparison::AtMost, 1.0, 0.1);
    assert_eq!(at_most(0.85).outcome(), Finding::Holds);
    assert_eq!(at_most(0.95).outcome(), Finding::Uncertain);
    assert!(at_most(0.95).passed);
    assert_eq!(at_most(1.05).outcome(), Finding::Uncertain);
    assert!(!at_most(1.05).passed);
    assert_eq!(at_most(1.15).outcome(), Finding::DoesNotHold);
    let above = |v: f64| Check::compare("x", v, Comparison::Above, 0.0, 0.1);
    assert_eq!(above(0.2).outcome(), Finding::Holds);
    assert_eq!(above(0.0).outcome(), Finding::Uncertain);
    assert_eq!(above(-0.2).outcome(), Finding::DoesNotHold);
    // no band (NaN or zero margin): decided at face value
    let bare = Check::compare("x", 1.0, Comparison::Below, 1.0, f64::NAN);
    assert_eq!((bare.margin, bare.outcome()), (None, Finding::DoesNotHold));
    let bare = Check::compare("x", 0.99, Comparison::Below, 1.0, 0.0);
    assert_eq!((bare.margin, bare.outcome()), (None, Finding::Holds));
    // a NaN value fails clearly
    let nan = Check::compare("x", f64::NAN, Comparison::AtLeast, 1.0, 0.1);
    assert_eq!(nan.outcome(), Finding::DoesNotHold);
    // every part: the one nearest to failing speaks for all
    let parts = |values: &[f64]| Check::every("x", values.iter().map(|&v| at_most(v)).collect());
    let c = parts(&[0.5, 0.97, 0.8]);
    assert_eq!(
        (c.outcome(), c.value, c.passed),
        (Finding::Uncertain, Some(0.97), true)
    );
    let c = parts(&[0.5, 1.03, 0.98]);
    assert_eq!(
        (c.outcome(), c.value, c.passed),
        (Finding::Uncertain, Some(1.03), false)
    );
    let c = parts(&[0.95, 1.3, 0.5]);
    assert_eq!((c.outcome(), c.value), (Finding::DoesNotHold, Some(1.3)));
    let c = parts(&[0.5, 0.85]);
    assert_eq!((c.outcome(), c.value), (Finding::Holds, Some(0.85)));
    assert_eq!(parts(&[]).outcome(), Finding::Holds);
    // a clear failure outweighs a check within its band
    let v = Verdict::from_checks(vec![at_most(0.95), Check::flag("healthy", false)]);
    assert_eq!(v.outcome, Finding::DoesNotHold);
    let v = Verdict::from_checks(vec![at_most(0.95), Check::flag("healthy", true)]);
    assert_eq!(v.outcome, Finding::Uncertain);
    assert!(v
        .uncertain_reason(|x| format!("{x}"))
        .unwrap()
        .contains("x: 0.95 ± 0.1, <= 1"));
}

/// Claim 1's numbers with the forward robot at 10 mm/s, the reversed one
/// at `reversed` and the forward one at half the substep at `half`.
fn claim1_twin(reversed: f64, half: f64) -> claims::claim1::Numbers {
    claims::claim1::Numbers {
        half_substep_speed_m_per_s: half,
        ..claim1_numbers(reversed)
    }
}

#[test]
fn claim1_error_band() {
    use claims::Claim1 as C;
    // the twin within 1 %: the band is SPEED_RELATIVE_UNCERTAINTY
    let half = 0.0101;
    let bound = REVERSAL_TOLERANCE * 0.01;
    let v = C::judge(&claim1_twin(-0.01, half));
    assert_outcome(&v, Finding::Holds, "mirror");
    // the gap's margin: both speeds and the bound's share in quadrature
    let margin = v.check("mirror").margin.unwrap();
    let expected = SPEED_RELATIVE_UNCERTAINTY * (0.01f64.hypot(0.01).hypot(bound));
    assert!((margin - expected).abs() < 1e-12, "{margin} vs {expected}");
    // a gap just inside or just outside the tolerance: within the band
    for gap in [bound - 0.5 * margin, bound + 0.5 * margin] {
        let v = C::judge(&claim1_twin(-0.01 + gap, half));
        assert_outcome(&v, Finding::Uncertain, "mirror");
    }
    // past it by more than the band
    let v = C::judge(&claim1_twin(-0.01 + bound + 2.0 * margin, half));
    assert_outcome(&v, Finding::DoesNotHold, "mirror");
    // a twin that moves by 10 % widens the band to 10 %: the same gap is uncertain
    let v = C::judge(&claim1_twin(-0.01 + bound + 2.0 * margin, 0.011));
    assert_outcome(&v, Finding::Uncertain, "mirror");
    // the headline carries the band
    let n = claim1_twin(-0.01, half);
    let d = C::describe(&n, &C::judge(&n));
    assert!(d.headline.contains("10.00 ± 0.20 mm/s"), "{}", d.headline);
    assert!(d.error_band.contains("± 2.0 %"), "{}", d.error_band);
}

#[test]
fn claim2_error_band() {
    use claims::Claim2 as C;
    let t = FRICTION_FLAT_TOLERANCE;
    // a settling gap of 0.5 s against 0.1 s is clear either way
    // one speed off the mean by a, the other three by a / 3 the other way
    let flat = |a: f64| {
        let b = 1.0 - a / 3.0;
        claim2_numbers([1.0 + a, b, b, b], 1.5)
    };
    assert_outcome(&C::judge(&flat(0.4 * t)), Finding::Holds, "speed_flat");
    // the spread of four equal-ish speeds is known to about u sqrt(3/4)
    let v = C::judge(&flat(t));
    let margin = v.check("speed_flat").margin.unwrap();
    let expected = SPEED_RELATIVE_UNCERTAINTY * (1.0 + t) * (0.75f64).sqrt();
    assert!(
        (margin / expected - 1.0).abs() < 0.05,
        "{margin} vs {expected}"
    );
    for a in [t - 0.5 * margin, t + 0.5 * margin] {
        assert_outcome(&C::judge(&flat(a)), Finding::Uncertain, "speed_flat");
    }
    assert_outcome(
        &C::judge(&flat(t + 2.0 * margin)),
        Finding::DoesNotHold,
        "speed_flat",
    );
    // the settling gap: the two times' errors in quadrature
    let gap = SETTLING_DIFFERENCE_CYCLES;
    let late = |t_flat: f64| claim2_numbers([1.0; 4], t_flat);
    let v = C::judge(&late(2.0 - gap - 0.01));
    assert_outcome(&v, Finding::Uncertain, "settling_depends");
    let margin = v.check("settling_depends").margin.unwrap();
    let expected = SPEED_RELATIVE_UNCERTAINTY * 2.0f64.hypot(2.0 - gap - 0.01);
    assert!((margin - expected).abs() < 1e-12, "{margin} vs {expected}");
    assert_outcome(
        &C::judge(&late(2.0 - gap + 2.0 * margin)),
        Finding::DoesNotHold,
        "settling_depends",
    );
}

#[test]
fn claim3_error_band() {
    use claims::Claim3 as C;
    let stride = [0.04, 0.02, 0.013];
    let v0 = 0.01;
    let bound = (1.0 + WAVES_SPEEDUP_TOLERANCE) * v0;
    // the margin of v_2 - (1 + tol) v_1 at v_2 = bound
    let margin = SPEED_RELATIVE_UNCERTAINTY * bound.hypot(bound);
    let judge = |v2: f64| C::judge(&claim3_numbers([v0, v2, 0.0095], stride));
    assert_outcome(&judge(bound - 3.0 * margin), Finding::Holds, "no_speedup");
    // faster than the tolerance at face value, but within the band: uncertain
    let v = judge(bound + 0.3 * margin);
    assert_outcome(&v, Finding::Uncertain, "no_speedup");
    assert!(!v.check("no_speedup").passed);
    assert_outcome(
        &judge(bound - 0.3 * margin),
        Finding::Uncertain,
        "no_speedup",
    );
    assert_outcome(
        &judge(bound + 3.0 * margin),
        Finding::DoesNotHold,
        "no_speedup",
    );
    // a stride that shortens by less than its error
    let v = C::judge(&claim3_numbers([v0, 0.0099, 0.0095], [0.04, 0.0395, 0.013]));
    assert_outcome(&v, Finding::Uncertain, "stride_shorter");
    assert_eq!(v.check("stride_shorter").value, Some(0.0395 - 0.04));
    // ... or lengthens by more than it
    let v = C::judge(&claim3_numbers(
        [v0, 0.0099, 0.0095],
        [0.04, 0.0395, 0.0450],
    ));
    assert_outcome(&v, Finding::DoesNotHold, "stride_shorter");
}

#[test]
fn claim7_error_band() {
    use claims::Claim7 as C;
    let intact = 0.0139;
    let judge = |one: f64| C::judge(&claim7_numbers([intact, one, 0.0099, 0.0037]));
    let margin = SPEED_RELATIVE_UNCERTAINTY * intact.hypot(intact);
    assert_outcome(&judge(intact - 3.0 * margin), Finding::Holds, "slower");
    assert_outcome(&judge(intact - 0.5 * margin), Finding::Uncertain, "slower");
    assert_outcome(&judge(intact + 0.5 * margin), Finding::Uncertain, "slower");
    assert_outcome(
        &judge(intact + 3.0 * margin),
        Finding::DoesNotHold,
        "slower",
    );
    // a standstill is within the band of 0 (the fastest robot's error), a
    // slow crawl backward past it
    assert_outcome(
        &C::judge(&claim7_numbers([intact, 0.0129, 0.0099, 0.0])),
        Finding::Uncertain,
        "forward",
    );
    assert_outcome(
        &C::judge(&claim7_numbers([intact, 0.0129, 0.0099, -0.001])),
        Finding::DoesNotHold,
        "forward",
    );
    // 1 mm/s forward is clear of it
    assert_outcome(
        &C::judge(&claim7_numbers([intact, 0.0129, 0.0099, 0.001])),
        Finding::Holds,
        "forward",
    );
    assert_outcome(
        &C::judge(&claim7_numbers([intact, 0.0129, 0.0099, -0.0001])),
        Finding::Uncertain,
        "forward",
    );
    assert_outcome(
        &C::judge(&claim7_numbers([intact, 0.0129, 0.0099, -0.001])),
        Finding::DoesNotHold,
        "forward",
    );
}

#[test]
fn claim9_error_band() {
    use claims::Claim9 as C;
    let strain = [0.735, 0.5, 0.35, 0.25, 0.171];
    let judge = |t3: f64| C::judge(&claim9_numbers(&strain, [17.6, 12.0, t3, 6.0, 4.7]));
    let bound = (1.0 + TENSION_RISE_TOLERANCE) * 12.0;
    let margin = TENSION_RELATIVE_UNCERTAINTY * bound.hypot(bound);
    assert_outcome(&judge(9.0), Finding::Holds, "tension_falls");
    let v = judge(bound - 0.5 * margin);
    assert_outcome(&v, Finding::Uncertain, "tension_falls");
    assert_eq!(v.check("tension_falls").bound, Some(bound));
    assert_outcome(
        &judge(bound + 0.5 * margin),
        Finding::Uncertain,
        "tension_falls",
    );
    assert_outcome(
        &judge(bound + 3.0 * margin),
        Finding::DoesNotHold,
        "tension_falls",
    );
}

#[test]
fn claims_json_written_before_the_error_bands_still_reads_and_judges() {
    // claims.json as written before the error bands: a boolean verdict,
    // checks without comparison, margin or uncertain, claim 5 without the
    // wave speeds, no error_band
    let old = r#"{
      "mode": "quick", "device": "cpu", "wall_time_s": 31.5,
      "claims": [
        {"id": 7, "title": "t", "scenario": "prototype", "parameter": "p", "values": "v",
         "method": "m", "criterion": "c",
         "numbers": {"actuators": 10, "failed_actuators": [[], [9], [8, 9], [7, 8, 9]],
                     "speed_m_per_s": [0.0139, 0.0129, 0.0099, 0.0037],
                     "failed": [false, false, false, false],
                     "failures": [null, null, null, null]},
         "headline": "h", "verdict": true,
         "checks": [{"name": "healthy", "passed": true, "value": null, "bound": null},
                    {"name": "forward", "passed": true, "value": null, "bound": null},
                    {"name": "slower", "passed": true, "value": null, "bound": null}],
         "reason": "r", "figures": ["speed_vs_failed.png"]},
        {"id": 5, "title": "t", "scenario": "s", "parameter": "p", "values": "v",
         "method": "m", "criterion": "c",
         "numbers": {"actuators": ["4", "6", "10", "14", "every_ring"],
                     "hoops": [4.0, 6.0, 10.0, 14.0, 24.0], "segmented_index": 2,
                     "speed_m_per_s": [0.010, 0.012, 0.014, 0.016, 0.013],
                     "ideal_speed_m_per_s": [0.024, 0.024, 0.024, 0.024, 0.024],
                     "fitted_q": [0.15, 0.12, 0.10, 0.06, 0.03],
                     "failed": [false, false, false, false, false]},
         "headline": "h", "verdict": false,
         "checks": [{"name": "faster", "passed": false, "value": 0.013, "bound": 0.014}],
         "reason": "r", "figures": []}
      ],
      "figures": [], "notes": []
    }"#;
    let report: Report = serde_json::from_str(old).expect("an old claims.json reads");
    let (c7, c5) = (&report.claims[0], &report.claims[1]);
    assert_eq!(
        (c7.verdict, c5.verdict),
        (Finding::Holds, Finding::DoesNotHold)
    );
    assert!(c7.error_band.is_empty());
    let faster = &c5.checks[0];
    assert_eq!(
        (faster.margin, faster.comparison, faster.uncertain),
        (None, None, false)
    );
    assert_eq!(faster.outcome(), Finding::DoesNotHold);
    // judged again by today's criteria, with today's bands
    assert_eq!(judge_value(7, &c7.numbers).unwrap().outcome, Finding::Holds);
    let v5 = judge_value(5, &c5.numbers).unwrap();
    assert_eq!(v5.outcome, Finding::DoesNotHold);
    assert_eq!(v5.check("faster").outcome(), Finding::DoesNotHold);
    // without the wave speeds Q has no band
    assert_eq!(v5.check("q_falls").margin, None);
    // and what is written now reads back as written
    let now = serde_json::to_string(&report).unwrap();
    assert!(now.contains(r#""verdict":"holds""#) && now.contains(r#""verdict":"does_not_hold""#));
    let back: Report = serde_json::from_str(&now).unwrap();
    assert_eq!(back.claims[1].checks, c5.checks);
    assert_eq!(
        serde_json::from_str::<Finding>(r#""uncertain""#).unwrap(),
        Finding::Uncertain
    );
}

#[test]
fn claim9_strain_error_band() {
    use braidworm::reproduce::claims::STRAIN_RELATIVE_UNCERTAINTY;
    use claims::Claim9 as C;
    let tension = [17.6, 12.0, 8.0, 6.0, 4.7];
    let judge = |s3: f64| C::judge(&claim9_numbers(&[0.735, 0.5, s3, 0.25, 0.171], tension));
    // the step from 0.5 to s3, both within 2 % of their values
    let margin = STRAIN_RELATIVE_UNCERTAINTY * 0.5f64.hypot(0.5);
    assert_outcome(&judge(0.35), Finding::Holds, "strain_falls");
    assert_outcome(
        &judge(0.5 - 0.5 * margin),
        Finding::Uncertain,
        "strain_falls",
    );
    assert_outcome(
        &judge(0.5 + 0.5 * margin),
        Finding::Uncertain,
        "strain_falls",
    );
    assert_outcome(
        &judge(0.5 + 3.0 * margin),
        Finding::DoesNotHold,
        "strain_falls",
    );
}
