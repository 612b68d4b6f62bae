//! Tests of `braidworm::cam`: waveform range and periodicity, the law of
//! cosines cam (Fig. 11), and the travelling-wave phase.

use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::Error;
use std::f64::consts::PI;

const RATIOS: [f64; 4] = [0.3, 0.6, 0.9, 0.99];

/// The cam pull normalised by its range, computed from the arm `b` and the
/// cable-exit distance `a` directly (law of cosines).
fn cam_pull(a: f64, b: f64, phase: f64) -> f64 {
    let l = (a * a + b * b - 2.0 * a * b * (2.0 * PI * phase).cos()).sqrt();
    ((a + b) - l) / (2.0 * b)
}

fn out_of_domain_name(result: Result<Waveform, Error>) -> String {
    match result {
        Err(Error::OutOfDomain { name, .. }) => name,
        other => panic!("expected an OutOfDomain error, got {other:?}"),
    }
}

fn all_waveforms() -> Vec<Waveform> {
    let mut list: Vec<Waveform> = [0.05, 0.3, 0.6, 0.9, 0.99, 0.999]
        .iter()
        .map(|&r| Waveform::cam(r).unwrap())
        .collect();
    list.push(Waveform::Sine);
    list.push(Waveform::table(vec![0.0, 1.0, 0.5, 0.25]).unwrap());
    list.push(Waveform::table(vec![1.0, 0.0]).unwrap());
    list
}

#[test]
fn waveforms_lie_in_unit_interval_and_are_periodic() {
    for waveform in all_waveforms() {
        for i in 0..=6000 {
            let phase = -3.0 + 0.001 * i as f64 + 1e-4;
            let w = waveform.shape(phase);
            assert!((0.0..=1.0).contains(&w), "{waveform:?}: w({phase}) = {w}");
            for shift in [1.0, 2.0, -1.0, 5.0] {
                let other = waveform.shape(phase + shift);
                assert!(
                    (w - other).abs() < 1e-9,
                    "{waveform:?}: w({phase}) = {w} but w({}) = {other}",
                    phase + shift
                );
            }
        }
    }
}

#[test]
fn cam_follows_the_law_of_cosines() {
    for r in RATIOS {
        let cam = Waveform::cam(r).unwrap();
        // Full contraction at phase 0, slack at half a cycle.
        assert!((cam.shape(0.0) - 1.0).abs() < 1e-12);
        assert!(cam.shape(0.5).abs() < 1e-12);
        for i in 0..100 {
            let phase = i as f64 / 100.0;
            // Only b/a matters: a = 1 and a = 3.7 give the same shape.
            let expected = cam_pull(1.0, r, phase);
            assert!((cam.shape(phase) - expected).abs() < 1e-12);
            assert!((cam_pull(3.7, 3.7 * r, phase) - expected).abs() < 1e-12);
        }
        let mean_here: f64 = (0..100_000)
            .map(|i| cam_pull(1.0, r, (i as f64 + 0.5) / 100_000.0))
            .sum::<f64>()
            / 100_000.0;
        assert!((cam.mean() - mean_here).abs() < 1e-6, "b/a = {r}");
    }
    assert!((Waveform::Sine.mean() - 0.5).abs() < 1e-12);
    assert!((Waveform::Sine.shape(0.25) - 0.5).abs() < 1e-12);
}

/// By the law of sines the steepest slope is pi per cycle for every ratio.
#[test]
fn cam_steepest_slope_is_pi() {
    for r in RATIOS {
        let cam = Waveform::cam(r).unwrap();
        let n = 400_000;
        let h = 1e-7;
        let steepest = (0..n)
            .map(|i| {
                let p = i as f64 / n as f64;
                ((cam.shape(p + h) - cam.shape(p - h)) / (2.0 * h)).abs()
            })
            .fold(0.0, f64::max);
        assert!(
            (steepest - PI).abs() < 1e-3 * PI,
            "b/a = {r}: steepest slope {steepest}, expected pi"
        );
    }
}

/// What sharpens as b/a -> 1 is the curvature at full contraction:
/// |w''(0)| = (2 pi)^2 / (2 (1 - b/a)) per cycle^2.
#[test]
fn cam_sharpens_as_ratio_approaches_one() {
    let mut last_curvature = 0.0;
    let mut last_slope = 0.0;
    for r in RATIOS {
        let cam = Waveform::cam(r).unwrap();
        let curvature = cam.peak_curvature(4096);
        let slope = cam.slope_near_peak(0.95);
        assert!(
            curvature > last_curvature,
            "b/a = {r}: {curvature} <= {last_curvature}"
        );
        assert!(slope > last_slope, "b/a = {r}: {slope} <= {last_slope}");
        assert!(slope <= PI + 1e-6);
        let expected = (2.0 * PI).powi(2) / (2.0 * (1.0 - r));
        assert!(
            (curvature - expected).abs() < 0.01 * expected,
            "b/a = {r}: peak curvature {curvature}, expected {expected}"
        );
        last_curvature = curvature;
        last_slope = slope;
    }
    // The sine's curvature is (2 pi)^2 / 2 everywhere at most.
    let sine = Waveform::Sine.peak_curvature(4096);
    assert!((sine - 2.0 * PI * PI).abs() < 1e-3);
}

#[test]
fn table_interpolates_linearly_and_periodically() {
    let table = Waveform::table(vec![0.0, 1.0, 0.5, 0.25]).unwrap();
    for (phase, expected) in [
        (0.0, 0.0),
        (0.25, 1.0),
        (0.125, 0.5),
        (0.375, 0.75),
        (0.875, 0.125),
        (1.125, 0.5),
        (-0.125, 0.125),
    ] {
        let w = table.shape(phase);
        assert!(
            (w - expected).abs() < 1e-12,
            "w({phase}) = {w}, expected {expected}"
        );
    }
    assert!((table.mean() - 0.4375).abs() < 1e-9);
}

#[test]
fn invalid_waveforms_error() {
    for r in [0.0, 1.0, -0.5, 1.5, f64::NAN, f64::INFINITY] {
        assert_eq!(
            out_of_domain_name(Waveform::cam(r)),
            "arm_ratio",
            "b/a = {r}"
        );
    }
    assert_eq!(
        out_of_domain_name(Waveform::table(vec![])),
        "waveform samples"
    );
    assert_eq!(
        out_of_domain_name(Waveform::table(vec![0.5])),
        "waveform samples"
    );
    assert_eq!(
        out_of_domain_name(Waveform::table(vec![0.0, 1.5])),
        "waveform sample[1]"
    );
    assert_eq!(
        out_of_domain_name(Waveform::table(vec![-0.1, 0.5])),
        "waveform sample[0]"
    );
    assert_eq!(
        out_of_domain_name(Waveform::table(vec![0.0, 0.2, f64::NAN])),
        "waveform sample[2]"
    );
}

/// Axial position of the crest (full contraction) in `[lo, hi]` at time `t`.
fn crest(wave: &TravellingWave, t: f64, lo: f64, hi: f64) -> f64 {
    let n = 20_000;
    (0..=n)
        .map(|i| lo + (hi - lo) * i as f64 / n as f64)
        .fold((lo, -1.0), |best, z| {
            let w = wave.activation(z, t);
            if w > best.1 {
                (z, w)
            } else {
                best
            }
        })
        .0
}

#[test]
fn crests_travel_toward_the_tail_for_head_to_tail() {
    // 2 waves on 1 m: wavelength 0.5 m, crests at z = 0, 0.5, 1 at t = 0.
    for (direction, sign) in [
        (WaveDirection::HeadToTail, -1.0),
        (WaveDirection::TailToHead, 1.0),
    ] {
        let wave =
            TravellingWave::from_frequency(Waveform::cam(0.6).unwrap(), 2.0, 1.0, 0.1, direction)
                .unwrap();
        assert!((crest(&wave, 0.0, 0.25, 0.75) - 0.5).abs() < 1e-3);
        for fraction in [0.05, 0.1, 0.2] {
            let t = fraction * wave.period();
            let z = crest(&wave, t, 0.25, 0.75);
            let expected = 0.5 + sign * fraction * wave.wavelength();
            assert!(
                (z - expected).abs() < 1e-3,
                "{direction:?}: crest at {z} after {fraction} cycle, expected {expected}"
            );
        }
        // The hoop the crest is moving toward is contracting, the one it left is expanding.
        assert!(wave.contracting(0.5 + sign * 0.05, 0.0));
        assert!(!wave.contracting(0.5 - sign * 0.05, 0.0));
    }
    assert_eq!(WaveDirection::HeadToTail.sign(), 1.0);
    assert_eq!(WaveDirection::TailToHead.sign(), -1.0);
    assert_eq!(
        WaveDirection::HeadToTail.reversed(),
        WaveDirection::TailToHead
    );
}

#[test]
fn wave_speed_sets_frequency() {
    for (v, n, l) in [(0.05, 2.0, 1.0), (0.3, 3.0, 1.5), (1e-3, 1.0, 0.2)] {
        let wave =
            TravellingWave::from_wave_speed(Waveform::Sine, n, l, v, WaveDirection::HeadToTail)
                .unwrap();
        let f = v * n / l;
        assert!(
            (wave.frequency - f).abs() < 1e-15 * f.max(1.0),
            "V = {v}, n = {n}, L = {l}"
        );
        assert!((wave.wave_speed() - v).abs() < 1e-15);
        assert!((wave.wavelength() - l / n).abs() < 1e-15);
        assert!((wave.period() - 1.0 / f).abs() < 1e-12 / f);
    }
    let make = |v: f64, n: f64, l: f64| {
        TravellingWave::from_wave_speed(Waveform::Sine, n, l, v, WaveDirection::HeadToTail)
    };
    for (result, name) in [
        (make(0.0, 2.0, 1.0), "wave_speed"),
        (make(-0.1, 2.0, 1.0), "wave_speed"),
        (make(f64::NAN, 2.0, 1.0), "wave_speed"),
        (make(0.1, 0.0, 1.0), "waves"),
        (make(0.1, 2.0, 0.0), "waves"),
    ] {
        match result {
            Err(Error::OutOfDomain { name: got, .. }) => assert_eq!(got, name),
            other => panic!("expected an error naming {name}, got {other:?}"),
        }
    }
}
