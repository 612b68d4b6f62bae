//! Validation of `braidworm::analytic` against the paper's equations
//! (3)–(12), computed independently here.

use braidworm::analytic::{
    alpha_from_degrees, alpha_sweep, alpha_sweep_deg, axial_length, fit_mean_speed, quillin_speed,
    rest_axial_length, side_length, strain, FourBar, Kinematics,
};
use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::Error;
use std::f64::consts::PI;

/// Tolerance on the paper's reference strains (given to 4-5 digits).
const REFERENCE_TOL: f64 = 1e-4;
/// Tolerance when two quadratures of the same smooth integral are compared, m.
const QUADRATURE_TOL: f64 = 1e-9;

/// Eq. (8) exactly as printed in the paper.
fn strain_eq8(c: f64, d: f64, alpha: f64) -> f64 {
    let half = alpha / 2.0;
    (((d / half.cos()).powi(2) - (d - c).powi(2)).sqrt() - d * half.tan()) / (d * half.tan())
}

/// The name of the value an `OutOfDomain` error complains about.
fn out_of_domain_name(result: Result<impl std::fmt::Debug, Error>) -> String {
    match result {
        Err(Error::OutOfDomain { name, .. }) => name,
        other => panic!("expected an OutOfDomain error, got {other:?}"),
    }
}

fn cam_kinematics(alpha_deg: f64, c_max: f64, arm_ratio: f64, q: f64) -> Kinematics {
    let cell = FourBar::from_degrees(1.0, alpha_deg).unwrap();
    let wave = TravellingWave::from_wave_speed(
        Waveform::cam(arm_ratio).unwrap(),
        2.0,
        1.0,
        0.05,
        WaveDirection::HeadToTail,
    )
    .unwrap();
    Kinematics::new(cell, c_max, wave, q).unwrap()
}

#[test]
fn reference_strains_of_the_design() {
    for (alpha_deg, c, expected) in [
        (60.0, 0.1, 0.2530),
        (90.0, 0.2, 0.16619),
        (40.0, 0.05, 0.31757),
    ] {
        let alpha = f64::to_radians(alpha_deg);
        let eps = strain(c, 1.0, alpha).unwrap();
        assert!(
            (eps - expected).abs() < REFERENCE_TOL,
            "alpha = {alpha_deg} deg, c = {c}: eps = {eps}, expected {expected}"
        );
        // The implementation (cancellation-free form) equals eq. (8) as printed.
        assert!((eps - strain_eq8(c, 1.0, alpha)).abs() < 1e-14);
        let cell = FourBar::from_degrees(1.0, alpha_deg).unwrap();
        assert_eq!(cell.strain(c).unwrap(), eps);
    }
}

#[test]
fn cell_lengths_follow_equations_3_5_7() {
    let alpha = 60f64.to_radians();
    let f = side_length(1.0, alpha).unwrap();
    let e = rest_axial_length(1.0, alpha).unwrap();
    let e_prime = axial_length(0.1, 1.0, alpha).unwrap();
    assert!((f - 1.0 / 3f64.sqrt()).abs() < 1e-12, "f = {f}");
    assert!((e - 1.0 / 3f64.sqrt()).abs() < 1e-12, "e = {e}");
    // Eq. (2): d'^2 + e'^2 = (2f)^2.
    assert!((0.9f64.powi(2) + e_prime.powi(2) - (2.0 * f).powi(2)).abs() < 1e-12);
    assert!((e_prime - 0.723418).abs() < 1e-6, "e' = {e_prime}");
    let cell = FourBar::new(2.0, alpha).unwrap();
    assert!((cell.side() - 2.0 * f).abs() < 1e-12);
    assert!((cell.contracted_hoop_length(0.5).unwrap() - 1.5).abs() < 1e-15);
    // Only c/d matters.
    assert!((cell.strain(0.2).unwrap() - strain(0.1, 1.0, alpha).unwrap()).abs() < 1e-14);
    // No strain without contraction.
    assert_eq!(cell.strain(0.0).unwrap(), 0.0);
}

#[test]
fn strain_strictly_decreases_with_alpha_fig12() {
    for c in [0.001, 0.1, 0.5, 0.9, 0.999] {
        let mut previous = f64::INFINITY;
        // 0.1 degree steps from 0.5 to 179.5 degrees.
        for i in 0..=1790 {
            let alpha = (0.5 + 0.1 * i as f64).to_radians();
            let eps = strain(c, 1.0, alpha).unwrap();
            assert!(eps.is_finite() && eps > 0.0);
            assert!(
                eps < previous,
                "c = {c}: strain {eps} at alpha = {} deg is not below {previous}",
                alpha.to_degrees()
            );
            previous = eps;
        }
    }
}

#[test]
fn alpha_sweep_matches_strain() {
    let points = alpha_sweep_deg(0.1, 1.0, 10.0, 170.0, 161).unwrap();
    assert_eq!(points.len(), 161);
    assert_eq!(points[0].alpha_deg, 10.0);
    assert_eq!(points[160].alpha_deg, 170.0);
    let at_60 = points.iter().find(|p| p.alpha_deg == 60.0).unwrap();
    assert!((at_60.strain - 0.2530).abs() < REFERENCE_TOL);
    for p in &points {
        assert!((p.strain - strain_eq8(0.1, 1.0, p.alpha)).abs() < 1e-12);
        assert!(
            (p.strain - (p.axial_length - p.rest_axial_length) / p.rest_axial_length).abs() < 1e-12
        );
    }
    let rad = alpha_sweep(0.2, 1.0, 0.5, 3.0, 11).unwrap();
    assert_eq!(rad.len(), 11);
    assert_eq!(rad[10].alpha, 3.0);
    assert!((rad[1].alpha - 0.75).abs() < 1e-15);
    assert!(rad.windows(2).all(|w| w[1].strain < w[0].strain));
}

#[test]
fn invalid_cell_inputs_name_the_value() {
    let alpha = 1.0;
    assert_eq!(out_of_domain_name(strain(-0.01, 1.0, alpha)), "c");
    assert_eq!(out_of_domain_name(strain(1.0, 1.0, alpha)), "c");
    assert_eq!(out_of_domain_name(strain(1.5, 1.0, alpha)), "c");
    assert_eq!(out_of_domain_name(strain(f64::NAN, 1.0, alpha)), "c");
    assert_eq!(out_of_domain_name(strain(0.1, 0.0, alpha)), "d");
    assert_eq!(out_of_domain_name(strain(0.1, -1.0, alpha)), "d");
    assert_eq!(out_of_domain_name(strain(0.1, f64::INFINITY, alpha)), "d");
    assert_eq!(out_of_domain_name(strain(0.1, 1.0, 0.0)), "alpha");
    assert_eq!(out_of_domain_name(strain(0.1, 1.0, PI)), "alpha");
    assert_eq!(out_of_domain_name(strain(0.1, 1.0, -0.5)), "alpha");
    assert_eq!(out_of_domain_name(strain(0.1, 1.0, f64::NAN)), "alpha");
    assert_eq!(out_of_domain_name(axial_length(1.0, 1.0, alpha)), "c");
    assert_eq!(out_of_domain_name(side_length(1.0, 4.0)), "alpha");
    assert_eq!(
        out_of_domain_name(FourBar::from_degrees(1.0, 0.0)),
        "alpha_deg"
    );
    assert_eq!(
        out_of_domain_name(FourBar::from_degrees(1.0, 180.0)),
        "alpha_deg"
    );
    assert_eq!(
        out_of_domain_name(alpha_from_degrees(f64::NAN)),
        "alpha_deg"
    );
    assert_eq!(
        out_of_domain_name(alpha_sweep_deg(0.1, 1.0, 0.0, 90.0, 5)),
        "from_deg"
    );
    assert_eq!(
        out_of_domain_name(alpha_sweep_deg(0.1, 1.0, 10.0, 180.0, 5)),
        "to_deg"
    );
    assert_eq!(
        out_of_domain_name(alpha_sweep_deg(0.1, 1.0, 90.0, 10.0, 5)),
        "to_deg"
    );
    assert_eq!(
        out_of_domain_name(alpha_sweep_deg(0.1, 1.0, 10.0, 90.0, 1)),
        "steps"
    );
    assert_eq!(
        out_of_domain_name(alpha_sweep_deg(1.0, 1.0, 10.0, 90.0, 5)),
        "c"
    );
    assert_eq!(
        out_of_domain_name(alpha_sweep(0.1, 1.0, 0.0, 1.0, 5)),
        "alpha_from"
    );
    // The message says which value, its range and why.
    let message = strain(1.0, 1.0, alpha).unwrap_err().to_string();
    assert!(
        message.contains("c = 1") && message.contains("less than d = 1"),
        "{message}"
    );
}

#[test]
fn strain_stays_finite_at_the_edges() {
    for (c, alpha) in [
        (1.0 - 1e-12, 1e-6),
        (1e-300, PI - 1e-9),
        (0.0, 1e-9),
        (0.999, PI - 1e-5),
    ] {
        let eps = strain(c, 1.0, alpha).unwrap();
        assert!(
            eps.is_finite() && eps >= 0.0,
            "c = {c}, alpha = {alpha}: {eps}"
        );
    }
}

#[test]
fn extreme_cells_are_finite_or_refused() {
    // Tiny and huge cells: only c / d matters, nothing under- or overflows.
    let tiny = strain(1e-301, 1e-300, 3.1).unwrap();
    let unit = strain(0.1, 1.0, 3.1).unwrap();
    assert!((tiny - unit).abs() < 1e-12 * unit, "{tiny} vs {unit}");
    let e_prime = axial_length(1e299, 1e300, 1.0).unwrap();
    assert!((e_prime / 1e300 - axial_length(0.1, 1.0, 1.0).unwrap()).abs() < 1e-12);
    // Too flat a cell, or one whose lengths overflow, is refused.
    assert_eq!(out_of_domain_name(FourBar::new(1.0, 1e-200)), "alpha");
    assert_eq!(out_of_domain_name(FourBar::new(1e308, PI - 1e-12)), "d");
    // Overflowing speeds are refused too.
    let cell = FourBar::from_degrees(1.0, 60.0).unwrap();
    let fast =
        TravellingWave::from_wave_speed(Waveform::Sine, 2.0, 1.0, 1e300, WaveDirection::HeadToTail)
            .unwrap();
    assert_eq!(
        out_of_domain_name(Kinematics::new(cell, 0.1, fast.clone(), 1e10)),
        "q"
    );
    let k = Kinematics::new(cell, 0.1, fast, 0.0).unwrap();
    assert_eq!(out_of_domain_name(k.position(1e300)), "t");
}

#[test]
fn far_points_and_long_spans_do_not_hang() {
    let cell = FourBar::from_degrees(1.0, 60.0).unwrap();
    let wave = TravellingWave::from_frequency(
        Waveform::table(vec![0.0, 1.0, 0.5]).unwrap(),
        2.0,
        1.0,
        0.1,
        WaveDirection::HeadToTail,
    )
    .unwrap();
    let k = Kinematics::new(cell, 0.1, wave, 0.01).unwrap();
    let far = k.with_point(1e300).unwrap();
    assert!(far.position(12.3).unwrap().is_finite());
    // 1e12 cycles in 3 samples: whole cycles come from the mean.
    let path = k.trajectory(1e13, 3).unwrap();
    let expected = 1e13 * k.mean_speed();
    assert!((path[2].position - expected).abs() < 1e-9 * expected.abs());
}

#[test]
fn invalid_kinematics_inputs_name_the_value() {
    let cell = FourBar::from_degrees(1.0, 60.0).unwrap();
    let wave =
        TravellingWave::from_wave_speed(Waveform::Sine, 2.0, 1.0, 0.05, WaveDirection::HeadToTail)
            .unwrap();
    assert_eq!(
        out_of_domain_name(Kinematics::new(cell, 0.1, wave.clone(), -0.01)),
        "q"
    );
    assert_eq!(
        out_of_domain_name(Kinematics::new(cell, 0.1, wave.clone(), f64::NAN)),
        "q"
    );
    assert_eq!(
        out_of_domain_name(Kinematics::new(cell, 1.0, wave.clone(), 0.0)),
        "c_max"
    );
    assert_eq!(
        out_of_domain_name(Kinematics::new(cell, -0.1, wave.clone(), 0.0)),
        "c_max"
    );
    let mut broken = wave.clone();
    broken.frequency = 0.0;
    assert_eq!(
        out_of_domain_name(Kinematics::new(cell, 0.1, broken, 0.0)),
        "frequency"
    );
    let mut broken = wave.clone();
    broken.waveform = Waveform::Cam { arm_ratio: 1.0 };
    assert_eq!(
        out_of_domain_name(Kinematics::new(cell, 0.1, broken, 0.0)),
        "arm_ratio"
    );
    let k = Kinematics::new(cell, 0.1, wave, 0.0).unwrap();
    assert_eq!(out_of_domain_name(k.with_q(-1.0)), "q");
    assert_eq!(out_of_domain_name(k.position(f64::NAN)), "t");
    assert_eq!(out_of_domain_name(k.velocity(f64::INFINITY)), "t");
    assert_eq!(out_of_domain_name(k.trajectory(10.0, 1)), "samples");
    assert_eq!(out_of_domain_name(k.trajectory(0.0, 10)), "duration");
    assert_eq!(out_of_domain_name(k.q_from_speed(f64::NAN)), "mean_speed");
    assert_eq!(
        out_of_domain_name(k.fit_q(&[0.0, 1.0], &[0.0])),
        "positions"
    );
    assert_eq!(out_of_domain_name(k.fit_q(&[0.0], &[0.0])), "times");
    assert_eq!(
        out_of_domain_name(k.fit_q(&[1.0, 1.0], &[0.0, 1.0])),
        "times"
    );
    assert_eq!(
        out_of_domain_name(k.fit_q(&[0.0, 1.0], &[0.0, f64::NAN])),
        "positions[1]"
    );
    assert_eq!(
        out_of_domain_name(fit_mean_speed(&[0.0, f64::NAN], &[0.0, 1.0])),
        "times[1]"
    );
}

/// Integrates the velocity with the trapezoid rule on a grid unrelated to the
/// implementation's Simpson rule and compares with the position.
#[test]
fn time_integral_of_velocity_is_position() {
    let cell = FourBar::from_degrees(1.0, 50.0).unwrap();
    let waveforms = [
        Waveform::cam(0.6).unwrap(),
        Waveform::cam(0.95).unwrap(),
        Waveform::Sine,
        Waveform::table(vec![0.0, 0.3, 1.0, 0.8, 0.1]).unwrap(),
    ];
    for waveform in waveforms {
        for (direction, z, q) in [
            (WaveDirection::HeadToTail, 0.0, 0.04),
            (WaveDirection::TailToHead, 0.37, 0.0),
        ] {
            let wave = TravellingWave::from_frequency(waveform.clone(), 3.0, 1.2, 0.25, direction)
                .unwrap();
            let k = Kinematics::new(cell, 0.2, wave, q)
                .unwrap()
                .with_point(z)
                .unwrap();
            let t_end = 2.3 * k.cycle_time();
            let n = 300_000;
            let h = t_end / n as f64;
            let mut integral = 0.0;
            let mut previous = k.velocity(0.0).unwrap();
            assert_eq!(k.position(0.0).unwrap(), 0.0);
            for i in 1..=n {
                let t = h * i as f64;
                let v = k.velocity(t).unwrap();
                integral += 0.5 * h * (previous + v);
                previous = v;
                if i % 37_500 == 0 {
                    let p = k.position(t).unwrap();
                    assert!(
                        (p - integral).abs() < QUADRATURE_TOL,
                        "{waveform:?}, {direction:?}: P({t}) = {p}, integral of V = {integral}"
                    );
                }
            }
        }
    }
}

/// Mean speed = V_wave * mean over a cycle of (eps - Q), with the mean taken
/// here by the midpoint rule on eq. (8) as printed.
#[test]
fn mean_speed_is_wave_speed_times_mean_strain_minus_q() {
    for (arm_ratio, q) in [(0.3, 0.0), (0.6, 0.05), (0.9, 0.2), (0.99, 0.01)] {
        let k = cam_kinematics(60.0, 0.1, arm_ratio, q);
        let waveform = Waveform::cam(arm_ratio).unwrap();
        let n = 200_000;
        let mean: f64 = (0..n)
            .map(|i| {
                let phase = (i as f64 + 0.5) / n as f64;
                strain_eq8(0.1 * waveform.shape(phase), 1.0, 60f64.to_radians()) - q
            })
            .sum::<f64>()
            / n as f64;
        let expected = 0.05 * mean;
        assert!(
            (k.mean_speed() - expected).abs() < 1e-10,
            "b/a = {arm_ratio}, Q = {q}: mean speed {} vs {expected}",
            k.mean_speed()
        );
        // Whole cycles: P(k T) = k T mean speed, and the stride per cycle.
        let period = k.cycle_time();
        assert!((period - 10.0).abs() < 1e-12);
        for cycles in [1.0, 3.0, 7.0] {
            let p = k.position(cycles * period).unwrap();
            assert!((p - cycles * period * k.mean_speed()).abs() < 1e-12);
        }
        assert!((k.stride_per_cycle() - k.mean_speed() * period).abs() < 1e-15);
        let strided = k.position(period).unwrap();
        assert!((k.stride_per_cycle() - strided).abs() < 1e-12);
        assert!((k.ideal_mean_speed() - 0.05 * k.mean_strain()).abs() < 1e-15);
    }
}

#[test]
fn example_of_the_cli_kinematics() {
    // alpha = 60 deg, c = 0.1 d, 2 waves on 1 m, V_wave = 0.05 m/s, cam 0.6, Q = 0.05.
    let k = cam_kinematics(60.0, 0.1, 0.6, 0.05);
    assert!((k.frequency() - 0.1).abs() < 1e-15);
    assert!((k.wavelength() - 0.5).abs() < 1e-15);
    // Full contraction at phase 0: the reference strain.
    assert!((k.strain(0.0).unwrap() - 0.2530).abs() < REFERENCE_TOL);
    assert!((k.velocity(0.0).unwrap() - (0.2530 - 0.05) * 0.05).abs() < 1e-5);
    // Slack hoop at half a cycle: the velocity dips below zero (Fig. 13).
    assert!((k.velocity(5.0).unwrap() + 0.05 * 0.05).abs() < 1e-12);
    assert!(k.mean_speed() > 0.0 && k.mean_speed() < k.ideal_mean_speed());
    assert!((k.ideal_mean_speed() - k.mean_speed() - 0.05 * 0.05).abs() < 1e-15);
}

#[test]
fn q_larger_than_the_strain_gives_negative_speed() {
    let k = cam_kinematics(90.0, 0.1, 0.6, 0.5);
    assert!(k.mean_speed() < 0.0);
    assert!(k.position(25.0).unwrap() < 0.0);
}

#[test]
fn q_from_speed_round_trips() {
    let base = cam_kinematics(45.0, 0.15, 0.8, 0.0);
    for q in [0.0, 0.01, 0.05, 0.3, 2.0] {
        let v = base.with_q(q).unwrap().mean_speed();
        let back = base.q_from_speed(v).unwrap();
        assert!((back - q).abs() < 1e-12, "Q = {q} -> v = {v} -> Q = {back}");
    }
    // A point faster than the ideal mesh needs a negative Q.
    assert!(base.q_from_speed(2.0 * base.ideal_mean_speed()).unwrap() < 0.0);
}

#[test]
fn fit_q_recovers_q_from_a_trajectory() {
    for (z, q, offset) in [(0.0, 0.03, 0.2), (0.31, 0.1, -1.0), (0.7, 0.0, 0.0)] {
        let k = cam_kinematics(60.0, 0.1, 0.6, q).with_point(z).unwrap();
        // 1.7 cycles, not a whole number: the periodic part must be modelled.
        let times: Vec<f64> = (0..171).map(|i| 0.1 * i as f64).collect();
        let positions: Vec<f64> = times
            .iter()
            .map(|&t| offset + k.position(t).unwrap())
            .collect();
        let fit = k.with_q(0.5).unwrap().fit_q(&times, &positions).unwrap();
        assert!(
            (fit.q - q).abs() < 1e-10,
            "z = {z}: fitted Q = {}, true {q}",
            fit.q
        );
        assert!((fit.offset - offset).abs() < 1e-10);
        assert!(fit.rms_residual < 1e-10);
        // Over many whole cycles a straight line gives the mean speed too
        // (the periodic part biases the slope by about 1 / cycles).
        let whole: Vec<f64> = (0..=4000).map(|i| 0.1 * i as f64).collect();
        let p: Vec<f64> = whole.iter().map(|&t| k.position(t).unwrap()).collect();
        let v = fit_mean_speed(&whole, &p).unwrap();
        assert!(
            (v - k.mean_speed()).abs() < 0.005 * k.ideal_mean_speed(),
            "{v} vs {}",
            k.mean_speed()
        );
    }
}

#[test]
fn quillin_speed_is_stride_over_cycle_time() {
    assert!((quillin_speed(0.05, 10.0).unwrap() - 0.005).abs() < 1e-15);
    assert!((quillin_speed(1.2, 0.5).unwrap() - 2.4).abs() < 1e-15);
    let k = cam_kinematics(60.0, 0.1, 0.6, 0.05);
    let v = quillin_speed(k.stride_per_cycle(), k.cycle_time()).unwrap();
    assert!((v - k.mean_speed()).abs() < 1e-15);
    assert_eq!(out_of_domain_name(quillin_speed(0.0, 1.0)), "stride_length");
    assert_eq!(
        out_of_domain_name(quillin_speed(-1.0, 1.0)),
        "stride_length"
    );
    assert_eq!(out_of_domain_name(quillin_speed(1.0, 0.0)), "cycle_time");
    assert_eq!(
        out_of_domain_name(quillin_speed(1.0, f64::NAN)),
        "cycle_time"
    );
}

#[test]
fn trajectory_samples_are_consistent() {
    let k = cam_kinematics(60.0, 0.1, 0.6, 0.05);
    let path = k.trajectory(20.0, 401).unwrap();
    assert_eq!(path.len(), 401);
    assert_eq!(path[0].time, 0.0);
    assert_eq!(path[400].time, 20.0);
    for s in &path {
        assert!((0.0..=0.1).contains(&s.contraction));
        assert!((s.velocity - (s.strain - 0.05) * 0.05).abs() < 1e-15);
        assert!((s.position - k.position(s.time).unwrap()).abs() < 1e-12);
        assert!((s.strain - strain_eq8(s.contraction, 1.0, 60f64.to_radians())).abs() < 1e-12);
    }
}
