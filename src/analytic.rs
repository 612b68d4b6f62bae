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
//! `c(t) = c_max w(phase(t))` with `w` a [`Waveform`] and `phase(t) = f t +
//! s z / lambda` the [`TravellingWave`] phase of the point at axial position
//! `z`. With the strain-loss constant `Q >= 0` of eq. (12) (`Q = 0` is the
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

use crate::cam::{TravellingWave, Waveform};
use crate::error::{require_finite, Error, Result};
use std::f64::consts::PI;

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

/// One rhombic four-bar cell of the braided mesh (paper Fig. 3), checked on
/// construction: `d > 0` and `0 < alpha < pi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBar {
    d: f64,
    alpha: f64,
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
    fn strain_unchecked(&self, c: f64) -> f64 {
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

/// One point of the strain-vs-angle sweep of Fig. 12.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaSweepPoint {
    /// Vertex angle `alpha` in rad.
    pub alpha: f64,
    /// The same angle in degrees.
    pub alpha_deg: f64,
    /// Axial strain `eps`, eq. (8) (dimensionless).
    pub strain: f64,
    /// Axial diagonal `e'` under the contraction, eq. (5) (unit of `d`).
    pub axial_length: f64,
    /// Rest axial diagonal `e`, eq. (7) (unit of `d`).
    pub rest_axial_length: f64,
}

/// `steps` equally spaced values from `from` to `to`, both included exactly.
fn grid(from: f64, to: f64, steps: usize) -> impl Iterator<Item = f64> {
    (0..steps).map(move |i| {
        if i + 1 == steps {
            to
        } else {
            from + (to - from) * i as f64 / (steps - 1) as f64
        }
    })
}

/// Checks the order of the sweep's ends and its number of steps.
fn check_sweep(from: f64, to: f64, to_name: &str, steps: usize) -> Result<()> {
    if from >= to {
        return Err(Error::out_of_domain(
            to_name,
            to,
            format!("greater than the start of the sweep, {from}"),
            "the sweep runs from the smaller to the larger angle",
        ));
    }
    if steps < 2 {
        return Err(Error::out_of_domain(
            "steps",
            steps,
            "at least 2",
            "a sweep needs both of its end points",
        ));
    }
    Ok(())
}

/// The sweep at the given `(alpha, alpha_deg)` pairs, `c` already checked.
fn sweep_at(
    c: f64,
    d: f64,
    angles: impl Iterator<Item = (f64, f64)>,
) -> Result<Vec<AlphaSweepPoint>> {
    angles
        .map(|(alpha, alpha_deg)| {
            let cell = FourBar::new(d, alpha)?;
            Ok(AlphaSweepPoint {
                alpha,
                alpha_deg,
                strain: cell.strain(c)?,
                axial_length: cell.axial_length(c)?,
                rest_axial_length: cell.rest_axial_length(),
            })
        })
        .collect()
}

/// The paper's Fig. 12: strain against the initial angle at a fixed hoop
/// contraction `c` and diagonal `d`, on `steps >= 2` equally spaced angles
/// from `alpha_from` to `alpha_to` (rad, both strictly inside `(0, pi)`,
/// `alpha_from < alpha_to`), both ends included. Requires `0 <= c < d`
/// (`c` is fixed, so this does not depend on the angle).
pub fn alpha_sweep(
    c: f64,
    d: f64,
    alpha_from: f64,
    alpha_to: f64,
    steps: usize,
) -> Result<Vec<AlphaSweepPoint>> {
    let d = check_d(d)?;
    let from = check_alpha(alpha_from).map_err(|e| rename(e, "alpha_from"))?;
    let to = check_alpha(alpha_to).map_err(|e| rename(e, "alpha_to"))?;
    check_sweep(from, to, "alpha_to", steps)?;
    let c = FourBar::new(d, from)?.check_contraction(c)?;
    sweep_at(c, d, grid(from, to, steps).map(|a| (a, a.to_degrees())))
}

/// [`alpha_sweep`] with the angles in degrees, `0 < from_deg < to_deg <
/// 180`; the grid is laid out in degrees, so round values stay exact
/// (errors name `from_deg`, `to_deg`, `steps`, `c`, `d`).
pub fn alpha_sweep_deg(
    c: f64,
    d: f64,
    from_deg: f64,
    to_deg: f64,
    steps: usize,
) -> Result<Vec<AlphaSweepPoint>> {
    let d = check_d(d)?;
    alpha_from_degrees(from_deg).map_err(|e| rename(e, "from_deg"))?;
    alpha_from_degrees(to_deg).map_err(|e| rename(e, "to_deg"))?;
    check_sweep(from_deg, to_deg, "to_deg", steps)?;
    let c = FourBar::from_degrees(d, from_deg)?.check_contraction(c)?;
    sweep_at(
        c,
        d,
        grid(from_deg, to_deg, steps).map(|a| (a.to_radians(), a)),
    )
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

/// Checks a list of times and positions for fitting: equal lengths, at least
/// two, all finite, times not all equal.
fn check_trajectory(times: &[f64], positions: &[f64]) -> Result<()> {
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
fn fit_line(times: &[f64], values: &[f64]) -> (f64, f64, f64) {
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
/// finite samples at distinct times. Unlike [`Kinematics::fit_q`] it ignores
/// the periodic part of the motion, so use it over whole cycles.
pub fn fit_mean_speed(times: &[f64], positions: &[f64]) -> Result<f64> {
    check_trajectory(times, positions)?;
    Ok(fit_line(times, positions).1)
}

/// Result of [`Kinematics::fit_q`].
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

/// Kinematics of one point of a peristaltic body, eqs. (10)–(12): a four-bar
/// cell driven by a travelling contraction wave, with a strain loss `Q`.
/// Checked on construction, so every method returns finite numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Kinematics {
    cell: FourBar,
    c_max: f64,
    wave: TravellingWave,
    q: f64,
    point_z: f64,
    /// `<eps>`, the mean strain over one cycle.
    mean_strain: f64,
}

/// Checks `q`: finite and `>= 0`.
fn check_q(q: f64) -> Result<f64> {
    require_finite("q", q)?;
    if q >= 0.0 {
        Ok(q)
    } else {
        Err(Error::out_of_domain(
            "q",
            q,
            "at least 0",
            "Q is strain lost to slip (eq. 12); it can only slow the point down",
        ))
    }
}

/// Re-checks a waveform whose fields may have been set directly.
fn check_waveform(waveform: &Waveform) -> Result<Waveform> {
    match waveform {
        Waveform::Cam { arm_ratio } => Waveform::cam(*arm_ratio),
        Waveform::Sine => Ok(Waveform::Sine),
        Waveform::Table { samples } => Waveform::table(samples.clone()),
    }
}

/// Composite Simpson rule for `g` on `[a, b]` with `n` (even, >= 2) intervals.
fn simpson(g: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let n = (n.max(2) + 1) & !1;
    let h = (b - a) / n as f64;
    let mut sum = g(a) + g(b);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * g(a + h * i as f64);
    }
    sum * h / 3.0
}

impl Kinematics {
    /// The kinematics of the point at axial position `z = 0` of a body made
    /// of `cell`s whose hoop actuators contract by up to `c_max` (same unit
    /// as `d`, `0 <= c_max < d`) following `wave`, with strain loss `q >= 0`
    /// (`q = 0`: the ideal mesh of eqs. (10), (11)).
    pub fn new(cell: FourBar, c_max: f64, wave: TravellingWave, q: f64) -> Result<Self> {
        let cell = FourBar::new(cell.d, cell.alpha)?;
        let c_max = cell
            .check_contraction(c_max)
            .map_err(|e| rename(e, "c_max"))?;
        let q = check_q(q)?;
        let wave = TravellingWave::from_frequency(
            check_waveform(&wave.waveform)?,
            wave.waves,
            wave.body_length,
            wave.frequency,
            wave.direction,
        )?;
        let mut kinematics = Kinematics {
            cell,
            c_max,
            wave,
            q,
            point_z: 0.0,
            mean_strain: 0.0,
        };
        kinematics.mean_strain = kinematics.strain_phase_integral_within(0.0, 1.0);
        kinematics.check_speed_scale()?;
        Ok(kinematics)
    }

    /// Checks that the largest speed, `(eps(c_max) + Q) V_wave`, and the
    /// stride over a cycle are finite (extreme inputs could overflow).
    fn check_speed_scale(&self) -> Result<()> {
        let peak = self.cell.strain_unchecked(self.c_max) + self.q;
        let v = self.wave_speed();
        if !(peak * v).is_finite() || !(peak * self.wavelength()).is_finite() {
            return Err(Error::out_of_domain(
                "q",
                self.q,
                format!("small enough that (eps + Q) V_wave is finite (V_wave = {v:e} m/s)"),
                "the point's speed overflows",
            ));
        }
        Ok(())
    }

    /// The same body with another strain loss `q >= 0`.
    pub fn with_q(&self, q: f64) -> Result<Self> {
        let kinematics = Kinematics {
            q: check_q(q)?,
            ..self.clone()
        };
        kinematics.check_speed_scale()?;
        Ok(kinematics)
    }

    /// The same body, following the point at axial position `z` (m from the
    /// tail, finite): its phase is shifted by `s z / lambda`.
    pub fn with_point(&self, z: f64) -> Result<Self> {
        Ok(Kinematics {
            point_z: require_finite("z", z)?,
            ..self.clone()
        })
    }

    /// The mesh cell.
    pub fn cell(&self) -> &FourBar {
        &self.cell
    }

    /// Peak hoop contraction `c_max` (unit of `d`).
    pub fn c_max(&self) -> f64 {
        self.c_max
    }

    /// The driving wave.
    pub fn wave(&self) -> &TravellingWave {
        &self.wave
    }

    /// Strain-loss constant `Q` of eq. (12).
    pub fn q(&self) -> f64 {
        self.q
    }

    /// Axial position `z` of the followed point, m from the tail.
    pub fn point_z(&self) -> f64 {
        self.point_z
    }

    /// Wave speed `V_wave = lambda f`, m/s.
    pub fn wave_speed(&self) -> f64 {
        self.wave.wave_speed()
    }

    /// Wave frequency `f`, Hz.
    pub fn frequency(&self) -> f64 {
        self.wave.frequency
    }

    /// Cycle time `1 / f`, s.
    pub fn cycle_time(&self) -> f64 {
        self.wave.period()
    }

    /// Wavelength `lambda = L / n_w`, m.
    pub fn wavelength(&self) -> f64 {
        self.wave.wavelength()
    }

    /// Strain at the given phase (cycles) of the wave.
    fn strain_at_phase(&self, phase: f64) -> f64 {
        // c_max * w with w in [0, 1] keeps 0 <= c <= c_max < d.
        let c = self.c_max * self.wave.waveform.shape(phase);
        self.cell.strain_unchecked(c.clamp(0.0, self.c_max))
    }

    /// Strain at time `t` (s) of the followed point, without the time check.
    fn strain_at_time(&self, t: f64) -> f64 {
        self.strain_at_phase(self.wave.phase(self.point_z, t))
    }

    /// Hoop contraction `c(t) = c_max w(phase(t))` of the point at time `t`
    /// (s, finite), unit of `d`.
    pub fn contraction(&self, t: f64) -> Result<f64> {
        let t = require_finite("t", t)?;
        Ok(self.c_max * self.wave.activation(self.point_z, t))
    }

    /// Axial strain `eps(c(t))` of the point at time `t` (s, finite), eq. (8).
    pub fn strain(&self, t: f64) -> Result<f64> {
        let t = require_finite("t", t)?;
        Ok(self.strain_at_time(t))
    }

    /// Mean strain `<eps>` over one cycle (Simpson rule).
    pub fn mean_strain(&self) -> f64 {
        self.mean_strain
    }

    /// Velocity `V(t) = (eps(c(t)) - Q) V_wave` at time `t` (s, finite), m/s
    /// along the crawl direction, eqs. (11), (12).
    pub fn velocity(&self, t: f64) -> Result<f64> {
        Ok((self.strain(t)? - self.q) * self.wave_speed())
    }

    /// Integral of the strain over the phase interval `[p0, p1]` (cycles,
    /// `p0 <= p1`): whole cycles from the cached mean, the rest by
    /// [`Kinematics::strain_phase_integral_within`].
    fn strain_phase_integral(&self, p0: f64, p1: f64) -> f64 {
        let span = (p1 - p0).max(0.0);
        let whole = span.floor();
        let start = p0 - p0.floor();
        whole * self.mean_strain + self.strain_phase_integral_within(start, start + (span - whole))
    }

    /// Integral of the strain over `[a, b]`, `0 <= a <= b <= a + 1`:
    /// composite Simpson rule, split where the waveform has a kink (the
    /// samples of a table) so that each piece is smooth.
    fn strain_phase_integral_within(&self, a: f64, b: f64) -> f64 {
        let mut cuts = vec![a];
        if let Waveform::Table { samples } = &self.wave.waveform {
            let n = samples.len() as f64;
            // At most n + 1 kinks lie in an interval of at most one cycle.
            let first = (a * n).floor() + 1.0;
            for k in 0..=samples.len() {
                let kink = (first + k as f64) / n;
                if kink >= b {
                    break;
                }
                cuts.push(kink);
            }
        }
        cuts.push(b);
        cuts.windows(2)
            .map(|piece| {
                let (a, b) = (piece[0], piece[1]);
                let n = ((QUADRATURE_INTERVALS_PER_CYCLE as f64 * (b - a)).ceil() as usize).max(4);
                simpson(|p| self.strain_at_phase(p), a, b, n)
            })
            .sum()
    }

    /// Phase of the followed point at `t = 0`, reduced to `[0, 1)`.
    fn start_phase(&self) -> f64 {
        let p = self.wave.phase(self.point_z, 0.0);
        p - p.floor()
    }

    /// Integral of the strain over `[0, t]`, in s.
    fn strain_integral(&self, t: f64) -> f64 {
        let period = self.cycle_time();
        let cycles = (t / period).floor();
        let remainder = (t - cycles * period).clamp(0.0, period);
        // Periodicity: integral over [k T, k T + r] = integral over [0, r].
        let p0 = self.start_phase();
        let partial = self.strain_phase_integral(p0, p0 + self.frequency() * remainder) * period;
        cycles * self.mean_strain * period + partial
    }

    /// Position `P(t) = V_wave * integral_0^t (eps - Q) dtau` at time `t`
    /// (s, finite; `P(0) = 0`), m along the crawl direction, eqs. (10), (12).
    pub fn position(&self, t: f64) -> Result<f64> {
        let t = require_finite("t", t)?;
        let position = self.wave_speed() * (self.strain_integral(t) - self.q * t);
        if position.is_finite() {
            Ok(position)
        } else {
            Err(Error::out_of_domain(
                "t",
                t,
                "a time at which the position is a finite number",
                "the position overflows",
            ))
        }
    }

    /// Mean speed `V_wave (<eps> - Q)` over a cycle, m/s (negative when `Q`
    /// exceeds the mean strain).
    pub fn mean_speed(&self) -> f64 {
        self.wave_speed() * (self.mean_strain - self.q)
    }

    /// Mean speed of the ideal mesh (`Q = 0`), m/s.
    pub fn ideal_mean_speed(&self) -> f64 {
        self.wave_speed() * self.mean_strain
    }

    /// Distance travelled per cycle, `mean_speed / f = lambda (<eps> - Q)`, m.
    /// With [`quillin_speed`] it gives back [`Kinematics::mean_speed`].
    pub fn stride_per_cycle(&self) -> f64 {
        self.mean_speed() / self.frequency()
    }

    /// The strain loss `Q = <eps> - v / V_wave` that gives the mean speed
    /// `mean_speed` (m/s, finite) with this body and wave: the closed-form
    /// inverse of [`Kinematics::mean_speed`] (the body's own `Q` is ignored).
    /// The result is negative when `mean_speed` exceeds the ideal speed.
    pub fn q_from_speed(&self, mean_speed: f64) -> Result<f64> {
        let v = require_finite("mean_speed", mean_speed)?;
        Ok(self.mean_strain - v / self.wave_speed())
    }

    /// Least-squares fit of `Q` (and of the starting position) to a measured
    /// trajectory of the followed point: minimises
    /// `sum_i (positions[i] - p0 - V_wave (E(t_i) - Q t_i))^2` with
    /// `E(t) = integral_0^t eps`, which is linear in `p0` and `Q`. Positions
    /// in m along the crawl direction at `times` in s, measured from the same
    /// time origin as the wave's phase; at least two finite samples at
    /// distinct times. The body's own `Q` is ignored.
    pub fn fit_q(&self, times: &[f64], positions: &[f64]) -> Result<QFit> {
        check_trajectory(times, positions)?;
        let v = self.wave_speed();
        let residual: Vec<f64> = times
            .iter()
            .zip(positions)
            .map(|(&t, &p)| p - v * self.strain_integral(t))
            .collect();
        let (offset, slope, rms_residual) = fit_line(times, &residual);
        let fit = QFit {
            q: -slope / v,
            offset,
            rms_residual,
        };
        for (name, value) in [("fitted q", fit.q), ("fitted offset", fit.offset)] {
            require_finite(name, value)?;
        }
        Ok(fit)
    }

    /// Samples of the motion at `samples >= 2` equally spaced times from 0 to
    /// `duration` (s, finite, `> 0`), both included. Positions are integrated
    /// from sample to sample and agree with [`Kinematics::position`] to
    /// rounding.
    pub fn trajectory(&self, duration: f64, samples: usize) -> Result<Vec<KinematicSample>> {
        let duration =
            require_positive("duration", duration, "a trajectory spans a positive time")?;
        if samples < 2 {
            return Err(Error::out_of_domain(
                "samples",
                samples,
                "at least 2",
                "a trajectory needs its start and end",
            ));
        }
        // Positions accumulate piece by piece (cost: one cycle's quadrature
        // per cycle, however many samples).
        let period = self.cycle_time();
        let v = self.wave_speed();
        let start = self.start_phase();
        let mut position = 0.0;
        let mut previous = (0.0, start);
        let mut path = Vec::with_capacity(samples.min(1 << 20));
        for i in 0..samples {
            let t = duration * i as f64 / (samples - 1) as f64;
            let phase = start + self.frequency() * t;
            if i > 0 {
                let (t0, p0) = previous;
                let strain_time = self.strain_phase_integral(p0, phase) * period;
                position += v * (strain_time - self.q * (t - t0));
            }
            if !position.is_finite() {
                return Err(Error::out_of_domain(
                    "duration",
                    duration,
                    "a time span over which the position stays finite",
                    "the position overflows",
                ));
            }
            previous = (t, phase);
            let strain = self.strain_at_phase(phase);
            path.push(KinematicSample {
                time: t,
                phase: self.wave.phase(self.point_z, t),
                contraction: self.c_max * self.wave.waveform.shape(phase),
                strain,
                velocity: (strain - self.q) * v,
                position,
            });
        }
        Ok(path)
    }
}

/// The state of the followed point at one time, see [`Kinematics::trajectory`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KinematicSample {
    /// Time, s.
    pub time: f64,
    /// Wave phase of the point, cycles.
    pub phase: f64,
    /// Hoop contraction `c`, unit of `d`.
    pub contraction: f64,
    /// Axial strain `eps` (dimensionless).
    pub strain: f64,
    /// Velocity, m/s along the crawl direction.
    pub velocity: f64,
    /// Position, m along the crawl direction (0 at `t = 0`).
    pub position: f64,
}
