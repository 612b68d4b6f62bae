//! The paper's analytic model of peristaltic motion in a braided mesh
//! (Boxerbaum, Chiel & Quinn, section II and VI.B).
//!
//! **Four-bar cell (Fig. 3).** One rhombic cell of the mesh has a hoop
//! (circumferential) diagonal `d`, an axial diagonal `e` and rigid sides `f`;
//! `alpha` is the vertex angle at the ends of `d`, so `alpha / 2` is the angle
//! between a strand and the hoop direction. Then
//!
//! - side, by the law of sines: `f = d / (2 cos(alpha/2))`                (3)
//! - contracted hoop diagonal: `d' = d - c`, `c` the hoop contraction       (4)
//! - Pythagoras, `d'^2 + e'^2 = (2 f)^2`:
//!   `e' = sqrt((d / cos(alpha/2))^2 - (d - c)^2)`                    (2), (5)
//! - rest axial diagonal: `e = d tan(alpha/2)`                             (7)
//! - axial strain: `eps = (e' - e) / e`                               (6), (8)
//!
//! Only `c / d` matters for the strain. Eliminating the square roots'
//! difference, `eps = sqrt(1 + x) - 1` with
//! `x = u (2 - u) / tan^2(alpha/2)`, `u = c / d`, which is computed as
//! `x / (1 + sqrt(1 + x))` so that small contractions keep full precision.
//! The strain is zero at `c = 0` and, for `0 < c < d`, strictly decreasing in
//! `alpha` (Fig. 12): small start angles give the most strain.
//!
//! **Kinematics of a point (Fig. 4, Fig. 13).** A contraction wave of speed
//! `V_wave` runs along the body; the hoop actuator at the point follows
//! `c(t) = c_max w(phase(t))` with `w` a [`Waveform`](crate::cam::Waveform)
//! and `phase(t) = f t + s z / lambda` the
//! [`TravellingWave`](crate::cam::TravellingWave) phase of the point at axial
//! position `z`. With the strain-loss constant `Q >= 0` of eq. (12) (`Q = 0` is the
//! ideal, non-slipping mesh of eqs. (10), (11)):
//!
//! - position: `P(t) = V_wave * integral_0^t (eps(c(tau)) - Q) dtau`  (10), (12)
//! - velocity: `V(t) = (eps(c(t)) - Q) V_wave`                        (11), (12)
//! - mean speed: `v = V_wave (<eps> - Q)`, `<eps>` the mean over one cycle
//! - stride per cycle: `v / f = lambda (<eps> - Q)`, so that Quillin's
//!   observational model (1), `speed = stride length / cycle time`, holds.
//!
//! Positions and velocities are measured along the crawl direction, which is
//! opposite to the wave's travel: for
//! [`WaveDirection::HeadToTail`](crate::cam::WaveDirection::HeadToTail) that
//! is `+x`, for `TailToHead` it is `-x`.
//! `Q` may exceed the strain, so the velocity may dip below zero, as in the
//! paper's Fig. 13.
//!
//! **Fitting Q.** From a measured mean speed `v_meas` the closed form is
//! `Q = <eps> - v_meas / V_wave` ([`Kinematics::q_from_speed`]); from a
//! measured trajectory, [`Kinematics::fit_q`] fits `P(t)` in the least-squares
//! sense.
//!
//! Integrals use the composite Simpson rule ([`QUADRATURE_INTERVALS_PER_CYCLE`]
//! intervals per cycle, split at the kinks of a tabulated waveform); a whole
//! number of cycles is taken from the cached integral over one cycle, which
//! is exact by periodicity.
//!
//! This file holds the checks of the inputs shared by all; `analytic/` holds
//! the cell (`cell.rs`), the angle sweep (`angle_sweep.rs`), trajectory fits
//! (`fit.rs`) and the kinematics of a point (`kinematics.rs`).

use crate::error::{require_finite, Error, Result};
use std::f64::consts::PI;

mod angle_sweep;
mod cell;
mod fit;
mod kinematics;

pub use angle_sweep::{alpha_sweep, alpha_sweep_deg, AlphaSweepPoint};
pub use cell::{axial_length, quillin_speed, rest_axial_length, side_length, strain, FourBar};
pub use fit::{fit_mean_speed, QFit};
pub use kinematics::{KinematicSample, Kinematics};

/// Simpson intervals per cycle used for the time integrals (even).
pub const QUADRATURE_INTERVALS_PER_CYCLE: usize = 8192;

/// Checks that `value` (named `name`) is finite and `> 0`.
fn require_positive(name: &str, value: f64, reason: &str) -> Result<f64> {
    require_finite(name, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(Error::out_of_domain(name, value, "greater than 0", reason))
    }
}

/// Checks the hoop diagonal `d` (finite, `> 0`).
fn check_d(d: f64) -> Result<f64> {
    require_positive("d", d, "the hoop diagonal d of a mesh cell is a length")
}

/// Checks a vertex angle in radians: finite and strictly inside `(0, pi)`.
fn check_alpha(alpha: f64) -> Result<f64> {
    require_finite("alpha", alpha)?;
    if alpha > 0.0 && alpha < PI {
        Ok(alpha)
    } else {
        Err(Error::out_of_domain(
            "alpha",
            alpha,
            "strictly between 0 and pi rad",
            "at 0 the cell has no axial length, at pi no hoop length (tan(alpha/2) is 0 or infinite)",
        ))
    }
}

/// Converts a vertex angle in degrees to radians, checking that it lies
/// strictly inside `(0, 180)` degrees. Errors name the value `alpha_deg`.
pub fn alpha_from_degrees(alpha_deg: f64) -> Result<f64> {
    require_finite("alpha_deg", alpha_deg)?;
    let alpha = alpha_deg.to_radians();
    // The second test guards against rounding onto pi just below 180 degrees.
    if alpha_deg > 0.0 && alpha_deg < 180.0 && alpha > 0.0 && alpha < PI {
        Ok(alpha)
    } else {
        Err(Error::out_of_domain(
            "alpha_deg",
            alpha_deg,
            "strictly between 0 and 180 degrees",
            "at 0 the cell has no axial length, at 180 no hoop length",
        ))
    }
}

/// Replaces the name of an [`Error::OutOfDomain`] (other errors unchanged).
fn rename(error: Error, new_name: &str) -> Error {
    match error {
        Error::OutOfDomain {
            value,
            allowed,
            reason,
            ..
        } => Error::OutOfDomain {
            name: new_name.to_string(),
            value,
            allowed,
            reason,
        },
        other => other,
    }
}
