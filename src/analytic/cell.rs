//! The four-bar cell of the mesh, eqs. (2)–(8), and Quillin's speed, eq. (1).

use super::{alpha_from_degrees, check_alpha, check_d, require_positive};
use crate::error::{require_finite, Error, Result};

/// One rhombic four-bar cell of the braided mesh (paper Fig. 3), checked on
/// construction: `d > 0` and `0 < alpha < pi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBar {
    /// Hoop diagonal `d` (any length unit).
    pub(super) d: f64,
    /// Vertex angle, rad.
    pub(super) alpha: f64,
}

impl FourBar {
    /// A cell with hoop diagonal `d` (any length unit; only `c / d` matters
    /// for the strain) and vertex angle `alpha` in radians, `0 < alpha < pi`.
    pub fn new(d: f64, alpha: f64) -> Result<Self> {
        Self::checked(check_d(d)?, check_alpha(alpha)?)
    }

    /// Checks that every length and strain of the cell is a finite number
    /// (extreme `d` or `alpha` could overflow `d tan(alpha/2)`, `1/tan^2`).
    fn checked(d: f64, alpha: f64) -> Result<Self> {
        let half = 0.5 * alpha;
        // The largest strain is sqrt(1 + 1 / tan^2(alpha/2)) - 1 (c = d).
        if !(1.0 / (half.tan() * half.tan())).is_finite() {
            return Err(Error::out_of_domain(
                "alpha",
                alpha,
                "an angle whose tan(alpha/2)^2 is a normal number (about 1e-150 rad or more)",
                "the strain of a cell this flat overflows",
            ));
        }
        if !(d * half.tan()).is_finite() || !(d / half.cos()).is_finite() {
            return Err(Error::out_of_domain(
                "d",
                d,
                "a size whose cell lengths d tan(alpha/2) and d / cos(alpha/2) are finite",
                "the cell's lengths overflow",
            ));
        }
        Ok(FourBar { d, alpha })
    }

    /// A cell with hoop diagonal `d` and vertex angle in degrees,
    /// `0 < alpha_deg < 180` (errors name `alpha_deg`).
    pub fn from_degrees(d: f64, alpha_deg: f64) -> Result<Self> {
        let d = check_d(d)?;
        Self::checked(d, alpha_from_degrees(alpha_deg)?)
    }

    /// Hoop diagonal `d` at rest.
    pub fn d(&self) -> f64 {
        self.d
    }

    /// Vertex angle `alpha` at the ends of `d`, in rad.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Side (strand segment) length `f = d / (2 cos(alpha/2))`, eq. (3).
    pub fn side(&self) -> f64 {
        self.d / (2.0 * (0.5 * self.alpha).cos())
    }

    /// Rest axial diagonal `e = d tan(alpha/2)`, eq. (7).
    pub fn rest_axial_length(&self) -> f64 {
        self.d * (0.5 * self.alpha).tan()
    }

    /// Checks a hoop contraction `c`: finite and `0 <= c < d`.
    pub fn check_contraction(&self, c: f64) -> Result<f64> {
        require_finite("c", c)?;
        if c < 0.0 {
            return Err(Error::out_of_domain(
                "c",
                c,
                format!("at least 0 and less than d = {}", self.d),
                "c is a contraction of the hoop diagonal; a negative c would stretch the hoop beyond its rest length",
            ));
        }
        if c >= self.d {
            return Err(Error::out_of_domain(
                "c",
                c,
                format!("at least 0 and less than d = {}", self.d),
                "the contracted hoop diagonal d' = d - c must stay positive",
            ));
        }
        Ok(c)
    }

    /// Contracted hoop diagonal `d' = d - c`, eq. (4); `0 <= c < d`.
    pub fn contracted_hoop_length(&self, c: f64) -> Result<f64> {
        Ok(self.d - self.check_contraction(c)?)
    }

    /// Axial diagonal `e' = sqrt((d / cos(alpha/2))^2 - (d - c)^2)` under a
    /// hoop contraction `c`, eq. (5); `0 <= c < d`.
    pub fn axial_length(&self, c: f64) -> Result<f64> {
        let c = self.check_contraction(c)?;
        let t = (0.5 * self.alpha).tan();
        let u = c / self.d;
        // e'^2 = e^2 + c (2d - c): the same as (5), without cancellation,
        // scaled by d so that no square over- or underflows.
        Ok(self.d * (t * t + u * (2.0 - u)).sqrt())
    }

    /// Axial strain `eps = (e' - e) / e` under a hoop contraction `c`,
    /// eqs. (6), (8); `0 <= c < d`. Zero at `c = 0`, increasing in `c`.
    pub fn strain(&self, c: f64) -> Result<f64> {
        let c = self.check_contraction(c)?;
        Ok(self.strain_unchecked(c))
    }

    /// Eq. (8) for an already checked `c` (`0 <= c < d`).
    pub(super) fn strain_unchecked(&self, c: f64) -> f64 {
        let t = (0.5 * self.alpha).tan();
        let u = c / self.d;
        // x = (e'^2 - e^2) / e^2 = u (2 - u) / tan^2(alpha/2), u = c / d.
        let x = u * (2.0 - u) / (t * t);
        x / (1.0 + (1.0 + x).sqrt())
    }
}

/// Side length `f = d / (2 cos(alpha/2))`, eq. (3); `alpha` in rad.
pub fn side_length(d: f64, alpha: f64) -> Result<f64> {
    Ok(FourBar::new(d, alpha)?.side())
}

/// Rest axial diagonal `e = d tan(alpha/2)`, eq. (7); `alpha` in rad.
pub fn rest_axial_length(d: f64, alpha: f64) -> Result<f64> {
    Ok(FourBar::new(d, alpha)?.rest_axial_length())
}

/// Axial diagonal `e'` under hoop contraction `c`, eq. (5); `alpha` in rad,
/// `d > 0`, `0 <= c < d`.
pub fn axial_length(c: f64, d: f64, alpha: f64) -> Result<f64> {
    FourBar::new(d, alpha)?.axial_length(c)
}

/// Axial strain `eps = (e' - e) / e`, eqs. (6), (8); `alpha` in rad,
/// `d > 0`, `0 <= c < d`.
pub fn strain(c: f64, d: f64, alpha: f64) -> Result<f64> {
    FourBar::new(d, alpha)?.strain(c)
}

/// Quillin's observational model, eq. (1): `speed = stride length / cycle
/// time` (m/s from m and s). Both must be finite and `> 0`.
pub fn quillin_speed(stride_length: f64, cycle_time: f64) -> Result<f64> {
    let stride_length = require_positive(
        "stride_length",
        stride_length,
        "Quillin's model describes forward strides of positive length",
    )?;
    let cycle_time = require_positive("cycle_time", cycle_time, "a cycle lasts a positive time")?;
    Ok(stride_length / cycle_time)
}
