//! Least-squares fits of a measured trajectory.

use crate::error::{require_finite, Error, Result};

/// Checks a list of times and positions for fitting: equal lengths, at least
/// two, all finite, times not all equal.
pub(super) fn check_trajectory(times: &[f64], positions: &[f64]) -> Result<()> {
    if times.len() != positions.len() {
        return Err(Error::out_of_domain(
            "positions",
            format!("{} values", positions.len()),
            format!("as many values as times ({})", times.len()),
            "each position is measured at one time",
        ));
    }
    if times.len() < 2 {
        return Err(Error::out_of_domain(
            "times",
            format!("{} values", times.len()),
            "at least 2 samples",
            "a speed needs two points in time",
        ));
    }
    for (i, (&t, &p)) in times.iter().zip(positions).enumerate() {
        require_finite(&format!("times[{i}]"), t)?;
        require_finite(&format!("positions[{i}]"), p)?;
    }
    let first = times[0];
    if times.iter().all(|&t| t == first) {
        return Err(Error::out_of_domain(
            "times",
            format!("all equal to {first}"),
            "at least two distinct times",
            "a speed needs a time span",
        ));
    }
    Ok(())
}

/// Least-squares straight line `y = a + b t`: returns `(a, b, rms residual)`.
/// The inputs are checked by [`check_trajectory`].
pub(super) fn fit_line(times: &[f64], values: &[f64]) -> (f64, f64, f64) {
    let n = times.len() as f64;
    let t_mean = times.iter().sum::<f64>() / n;
    let y_mean = values.iter().sum::<f64>() / n;
    let (mut stt, mut sty) = (0.0, 0.0);
    for (&t, &y) in times.iter().zip(values) {
        stt += (t - t_mean) * (t - t_mean);
        sty += (t - t_mean) * (y - y_mean);
    }
    let slope = sty / stt;
    let intercept = y_mean - slope * t_mean;
    let rss: f64 = times
        .iter()
        .zip(values)
        .map(|(&t, &y)| (y - intercept - slope * t).powi(2))
        .sum();
    (intercept, slope, (rss / n).sqrt())
}

/// Mean speed of a measured trajectory: the slope of the least-squares line
/// through `(times[i], positions[i])` (m/s from s and m). Needs at least two
/// finite samples at distinct times. Unlike [`Kinematics::fit_q`](super::Kinematics::fit_q) it ignores
/// the periodic part of the motion, so use it over whole cycles.
pub fn fit_mean_speed(times: &[f64], positions: &[f64]) -> Result<f64> {
    check_trajectory(times, positions)?;
    Ok(fit_line(times, positions).1)
}

/// Result of [`Kinematics::fit_q`](super::Kinematics::fit_q).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QFit {
    /// Fitted strain-loss constant `Q` of eq. (12) (dimensionless). Negative
    /// when the measured point outran the ideal mesh.
    pub q: f64,
    /// Fitted position at `t = 0`, m.
    pub offset: f64,
    /// Root-mean-square residual of the fit, m.
    pub rms_residual: f64,
}
