//! Steering figures of a run (docs/control.md): the heading at the end,
//! how far it turned, and the turning radius of the centre of mass's path
//! in the ground plane (the circular arc through its first and last
//! points that turns the heading as much as the robot turned).

use serde::Serialize;

/// The steering figures of one robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Steering {
    /// Heading at the end of the run, rad from +x toward +y.
    pub final_heading_rad: f64,
    /// Heading change over the run (unwrapped), rad.
    pub heading_change_rad: f64,
    /// Mean turning rate over the fitted part, rad/s.
    pub turning_rate_rad_per_s: f64,
    /// Radius of the arc of the centre of mass's path, m (infinite for a
    /// straight path).
    pub turning_radius_m: f64,
    /// Signed curvature `1 / R`, 1/m: positive for a left turn (heading
    /// increasing), 0 for a straight path.
    pub curvature_per_m: f64,
}

/// The radius of the circular arc that turns the heading by `turned` (rad)
/// between two points a `chord` (m) apart: `chord / (2 |sin(turned / 2)|)`
/// (infinite for no turn). Insensitive to the stride's back-and-forth
/// and sideways wobble, which a circle fitted to every frame is not.
pub fn arc_radius(chord: f64, turned: f64) -> f64 {
    let s = (0.5 * turned).sin().abs();
    if s < 1e-9 {
        f64::INFINITY
    } else {
        chord / (2.0 * s)
    }
}

/// Unwraps a sequence of angles (rad) so that neighbours differ by less
/// than pi.
pub fn unwrap(angles: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(angles.len());
    let mut offset = 0.0f64;
    for (i, &a) in angles.iter().enumerate() {
        if i > 0 {
            let d: f64 = a + offset - out[i - 1];
            offset -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
        }
        out.push(a + offset);
    }
    out
}

/// The steering figures from per-frame times, headings and centre-of-mass
/// positions, fitted from frame `first` on.
pub fn steering(times: &[f64], headings: &[f64], com: &[[f64; 2]], first: usize) -> Steering {
    let headings = unwrap(headings);
    let first = first.min(headings.len().saturating_sub(1));
    let change = match (headings.first(), headings.last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    let span = times.last().copied().unwrap_or(0.0) - times.get(first).copied().unwrap_or(0.0);
    let turned =
        headings.last().copied().unwrap_or(0.0) - headings.get(first).copied().unwrap_or(0.0);
    let rate = if span > 0.0 { turned / span } else { 0.0 };
    let radius = match (com.get(first), com.last()) {
        (Some(a), Some(b)) => arc_radius(
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt(),
            turned,
        ),
        _ => f64::INFINITY,
    };
    Steering {
        final_heading_rad: headings.last().copied().unwrap_or(0.0),
        heading_change_rad: change,
        turning_rate_rad_per_s: rate,
        turning_radius_m: radius,
        curvature_per_m: if radius.is_finite() && radius > 0.0 {
            turned.signum() / radius
        } else {
            0.0
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_arc_gives_its_radius_and_a_line_none() {
        // a quarter circle of radius 3: chord 3 sqrt 2
        let r = arc_radius(3.0 * 2f64.sqrt(), std::f64::consts::FRAC_PI_2);
        assert!((r - 3.0).abs() < 1e-12, "{r}");
        assert!(arc_radius(1.0, 0.0).is_infinite());
    }

    #[test]
    fn unwrapping_removes_the_jumps_of_atan2() {
        let u = unwrap(&[3.0, -3.0, -2.9]);
        assert!((u[1] - (-3.0 + std::f64::consts::TAU)).abs() < 1e-12);
        assert!((u[2] - (-2.9 + std::f64::consts::TAU)).abs() < 1e-12);
    }
}
