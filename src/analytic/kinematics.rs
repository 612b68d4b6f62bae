//! Kinematics of one point of the body, eqs. (10)–(12): position, velocity,
//! mean speed and the fit of `Q`.

use super::fit::{check_trajectory, fit_line};
use super::{rename, require_positive, FourBar, QFit, QUADRATURE_INTERVALS_PER_CYCLE};
use crate::cam::{TravellingWave, Waveform};
use crate::error::{require_finite, Error, Result};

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
    /// With [`quillin_speed`](super::quillin_speed) it gives back [`Kinematics::mean_speed`].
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
