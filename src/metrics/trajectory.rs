//! Measurements of one robot's trajectory, from its frame samples: the
//! speed over sliding one-cycle windows, the time to steady speed, the
//! tracked point's forward and backward travel, and the fit of eq. (12) to
//! the tracked point (Fig. 13; docs/physics.md, "Metrics").
//!
//! Every function takes the samples of one robot from `t = 0` (the first
//! sample is one frame after the rest state) and the times that bound the
//! window it measures, so that it can be used on any run, not only a
//! reproduction's.

use super::FrameSample;
use crate::analytic::{quillin_speed, FourBar, Kinematics};
use crate::error::Result;
use crate::model::RobotInfo;

/// Steady-state speed over sliding one-cycle windows: `(x(t) - x(t - T)) / T`
/// of the centre of mass, at every frame from `t = T`; `(t, speed)` pairs,
/// s and m/s.
pub fn cycle_window_speed(samples: &[FrameSample], period: f64) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut j = 0usize;
    for s in samples {
        if s.time < period - 1e-9 {
            continue;
        }
        let t0 = s.time - period;
        while j + 1 < samples.len() && samples[j + 1].time <= t0 + 1e-12 {
            j += 1;
        }
        // x at t0 (t = 0 is the rest position: the first sample is after one frame)
        let x0 = if samples[j].time > t0 {
            samples[0].com[0]
        } else if j + 1 < samples.len() {
            let (a, b) = (&samples[j], &samples[j + 1]);
            let f = ((t0 - a.time) / (b.time - a.time)).clamp(0.0, 1.0);
            a.com[0] + f * (b.com[0] - a.com[0])
        } else {
            samples[j].com[0]
        };
        out.push((s.time, (s.com[0] - x0) / period));
    }
    out
}

/// First frame time (s) at which the one-cycle window speed
/// ([`cycle_window_speed`] with cycle time `period`, s) reaches `fraction`
/// of `steady` (m/s); the end of the run if it never does, or if `steady`
/// is not positive.
pub fn settling_time(samples: &[FrameSample], period: f64, steady: f64, fraction: f64) -> f64 {
    let end = samples.last().map_or(0.0, |s| s.time);
    if steady <= 0.0 {
        return end;
    }
    cycle_window_speed(samples, period)
        .into_iter()
        .find(|&(_, v)| v >= fraction * steady)
        .map_or(end, |(t, _)| t)
}

/// The tracked point's forward and backward travel along the crawl
/// direction per cycle over the window `[t0, t1]` (s) of `cycles` whole
/// cycles, m (frame to frame, summed separately). `sign` is +1 when the
/// robot crawls toward +x, -1 toward -x.
pub fn point_travel(
    samples: &[FrameSample],
    t0: f64,
    t1: f64,
    cycles: u32,
    sign: f64,
) -> (f64, f64) {
    let x: Vec<f64> = samples
        .iter()
        .filter(|s| s.time >= t0 - 1e-9 && s.time <= t1 + 1e-9)
        .map(|s| sign * s.tracked_position[0])
        .collect();
    let (mut forward, mut backward) = (0.0, 0.0);
    for w in x.windows(2) {
        let dx = w[1] - w[0];
        if dx > 0.0 {
            forward += dx;
        } else {
            backward -= dx;
        }
    }
    let cycles = cycles.max(1) as f64;
    (forward / cycles, backward / cycles)
}

/// Width of the centred difference that gives a point's velocity in
/// Fig. 13, s (a node's own velocity jitters with contact and vibration).
pub const VELOCITY_WINDOW: f64 = 0.1;

/// Velocity by centred differences of `positions` (m) at `times` (s) over
/// `window` s (one-sided at the ends), m/s.
pub fn smoothed_velocity(times: &[f64], positions: &[f64], window: f64) -> Vec<f64> {
    let n = times.len();
    (0..n)
        .map(|i| {
            let lo = times
                .partition_point(|&t| t < times[i] - 0.5 * window)
                .min(i);
            let hi = (times
                .partition_point(|&t| t <= times[i] + 0.5 * window)
                .max(i + 1)
                - 1)
            .min(n - 1);
            if hi > lo {
                (positions[hi] - positions[lo]) / (times[hi] - times[lo])
            } else {
                0.0
            }
        })
        .collect()
}

/// The tracked point over a window of steady cycles against eq. (12).
#[derive(Debug, Clone, PartialEq)]
pub struct PointFit {
    /// Times since the start of the window, s.
    pub time: Vec<f64>,
    /// Simulated position along the crawl direction (from its value at the
    /// window's start), m.
    pub position: Vec<f64>,
    /// Simulated velocity ([`smoothed_velocity`] over [`VELOCITY_WINDOW`]), m/s.
    pub velocity: Vec<f64>,
    /// Eq. (12) with the fitted Q, position (best offset), m.
    pub position_fit: Vec<f64>,
    /// Eq. (12) with the fitted Q, velocity, m/s.
    pub velocity_fit: Vec<f64>,
    /// Q = 0, position (best offset), m.
    pub position_ideal: Vec<f64>,
    /// Q = 0, velocity, m/s.
    pub velocity_ideal: Vec<f64>,
    /// Fitted strain loss Q (-).
    pub q: f64,
    /// RMS residual of eq. (12) with the fitted Q, m.
    pub rms_fit: f64,
    /// RMS residual of Q = 0 (best offset), m.
    pub rms_ideal: f64,
    /// Mean speed of eq. (12) with the fitted Q, m/s.
    pub eq12_speed: f64,
    /// Quillin's speed from the designed (no-slip) stride, m/s.
    pub quillin_speed: f64,
}

/// Fits eq. (12) (Q and an offset, least squares) to the tracked point of
/// `robot` over the window `[t0, t1]` (s) of its `samples`; `tracked_z` is
/// the rest axial position of the tracked node, m from the tail (the `z`
/// of its wave phase).
pub fn point_fit(
    robot: &RobotInfo,
    tracked_z: f64,
    samples: &[FrameSample],
    t0: f64,
    t1: f64,
) -> Result<PointFit> {
    let cell = FourBar::new(robot.cell.d, robot.cell.alpha)?;
    let ideal = Kinematics::new(
        cell,
        robot.params.c_max_ratio * robot.cell.d,
        robot.params.wave.clone(),
        0.0,
    )?
    .with_point(tracked_z)?;
    let sign = robot.params.wave.direction.sign();
    let window: Vec<_> = samples
        .iter()
        .filter(|s| s.time >= t0 - 1e-9 && s.time <= t1 + 1e-9)
        .collect();
    let times: Vec<f64> = window.iter().map(|s| s.time).collect();
    let x0 = window.first().map_or(0.0, |s| s.tracked_position[0]);
    let positions: Vec<f64> = window
        .iter()
        .map(|s| sign * (s.tracked_position[0] - x0))
        .collect();
    let fit = ideal.fit_q(&times, &positions)?;
    let v = ideal.wave_speed();
    let p_ideal: Vec<f64> = times
        .iter()
        .map(|&t| ideal.position(t))
        .collect::<Result<_>>()?;
    let p_fit: Vec<f64> = p_ideal
        .iter()
        .zip(&times)
        .map(|(p, t)| p - v * fit.q * t + fit.offset)
        .collect();
    // Q = 0 with its own best offset
    let mean_gap = positions
        .iter()
        .zip(&p_ideal)
        .map(|(p, i)| p - i)
        .sum::<f64>()
        / positions.len().max(1) as f64;
    let p_ideal: Vec<f64> = p_ideal.iter().map(|p| p + mean_gap).collect();
    let rms = |a: &[f64], b: &[f64]| {
        (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len().max(1) as f64).sqrt()
    };
    let velocity_ideal: Vec<f64> = times
        .iter()
        .map(|&t| ideal.velocity(t))
        .collect::<Result<_>>()?;
    let velocity = smoothed_velocity(&times, &positions, VELOCITY_WINDOW);
    Ok(PointFit {
        time: times.iter().map(|t| t - t0).collect(),
        velocity,
        velocity_fit: velocity_ideal.iter().map(|u| u - v * fit.q).collect(),
        rms_fit: rms(&positions, &p_fit),
        rms_ideal: rms(&positions, &p_ideal),
        eq12_speed: ideal.mean_speed() - v * fit.q,
        // Quillin (eq. 1): speed = stride / cycle time, the stride being the
        // mechanism's designed (no-slip) one, lambda <eps>
        quillin_speed: quillin_speed(ideal.wavelength() * ideal.mean_strain(), ideal.cycle_time())?,
        position: positions,
        position_fit: p_fit,
        position_ideal: p_ideal,
        velocity_ideal,
        q: fit.q,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sample at `time` with the centre of mass and the tracked point at `x`.
    fn sample(time: f64, x: f64) -> FrameSample {
        FrameSample {
            time,
            com: [x, 0.0, 0.0],
            tracked_position: [x, 0.0, 0.0],
            tracked_velocity: [0.0; 3],
            hoop_peak_tension: Vec::new(),
            hoop_mean_tension: Vec::new(),
            actuator_work: 0.0,
            contact_fraction: 0.0,
            max_strand_strain: 0.0,
            finite: true,
            route: None,
        }
    }

    #[test]
    fn window_speed_of_a_steady_crawl_is_its_speed() {
        let samples: Vec<_> = (1..=40)
            .map(|k| sample(0.1 * k as f64, 0.002 * k as f64))
            .collect();
        let v = cycle_window_speed(&samples, 1.0);
        assert_eq!(v.first().map(|p| p.0), Some(samples[9].time));
        // the first window starts at the rest state, taken as the first sample
        assert!((v[0].1 - 0.018).abs() < 1e-9, "{:?}", v[0]);
        for (_, s) in &v[1..] {
            assert!((s - 0.02).abs() < 1e-9, "{s}");
        }
        assert_eq!(settling_time(&samples, 1.0, 0.02, 0.95), samples[10].time);
        assert_eq!(settling_time(&samples, 1.0, 0.02, 0.8), samples[9].time);
        assert_eq!(settling_time(&samples, 1.0, 1.0, 0.9), samples[39].time);
        assert_eq!(settling_time(&samples, 1.0, 0.0, 0.9), samples[39].time);
    }

    #[test]
    fn travel_splits_forward_and_backward_motion() {
        // +3 mm, -1 mm per cycle of two frames
        let x = [0.0, 0.003, 0.002, 0.005, 0.004];
        let samples: Vec<_> = x
            .iter()
            .enumerate()
            .map(|(k, &x)| sample(0.5 * k as f64, x))
            .collect();
        let (f, b) = point_travel(&samples, 0.0, 2.0, 2, 1.0);
        assert!(
            (f - 0.003).abs() < 1e-12 && (b - 0.001).abs() < 1e-12,
            "{f} {b}"
        );
        let (f, b) = point_travel(&samples, 0.0, 2.0, 2, -1.0);
        assert!(
            (f - 0.001).abs() < 1e-12 && (b - 0.003).abs() < 1e-12,
            "{f} {b}"
        );
    }

    #[test]
    fn smoothed_velocity_of_a_line_is_its_slope() {
        let t: Vec<f64> = (0..50).map(|k| 0.01 * k as f64).collect();
        let x: Vec<f64> = t.iter().map(|t| 0.3 * t - 1.0).collect();
        for v in smoothed_velocity(&t, &x, VELOCITY_WINDOW) {
            assert!((v - 0.3).abs() < 1e-9, "{v}");
        }
        assert_eq!(smoothed_velocity(&[1.0], &[2.0], 0.1), vec![0.0]);
    }
}
