//! Actuator waveforms and the travelling-wave phase of each hoop actuator.
//!
//! **Cam (law of cosines, paper Figs. 10–11).** A cam head on an arm of length
//! `b` turns about an axis; the cable leaves its sheath at distance `a > b`
//! from that axis. With the cam angle `phi` the free cable length is
//! `l(phi) = sqrt(a^2 + b^2 - 2 a b cos phi)` and the pull on the cable is
//! `p(phi) = (a + b) - l(phi)`, which lies in `[0, 2b]`. The normalised shape
//! is `w = p / (2b)` in `[0, 1]` (1 = fully contracted hoop, at `phi = 0`),
//! and the hoop contraction is `c(t) = c_max * w`. Only the arm ratio
//! `r = b / a` in `(0, 1)` sets the shape.
//!
//! By the law of sines `dl/dphi = a b sin(phi) / l <= b`, so the steepest
//! slope of `w` is exactly `pi` per cycle for every `r`: what grows as
//! `r -> 1` is the *curvature* at the lower transition (`phi = 0`), which
//! sharpens into the near-singularity of the paper's Fig. 11 (at `r = 1` the
//! shape is `1 - |sin(phi/2)|`, a kink). [`Waveform::peak_curvature`] and
//! [`Waveform::slope_near_peak`] measure that sharpening.
//!
//! **Phase.** Actuator `k` at axial position `z_k` on a body of length `L`
//! carrying `n_w` waves (wavelength `lambda = L / n_w`) at frequency `f`
//! (wave speed `V_wave = lambda f`) has phase, in cycles,
//! `phase_k(t) = f t + s z_k / lambda`, `s = +1` (wave runs head to tail,
//! robot crawls toward the head, +x) or `s = -1`.

use crate::error::{require_finite, Error, Result};
use std::f64::consts::PI;

/// Normalised actuator waveform: `shape(phase)` in `[0, 1]`, period 1 in phase
/// (cycles). 1 means full contraction `c_max`, 0 means the hoop is slack.
#[derive(Debug, Clone, PartialEq)]
pub enum Waveform {
    /// The prototype's cam, set by the arm ratio `b / a` in `(0, 1)`.
    Cam {
        /// Cam arm length over cable-exit distance, `b / a`, in `(0, 1)`.
        arm_ratio: f64,
    },
    /// `w = (1 + cos(2 pi phase)) / 2`: full contraction at phase 0, like the cam.
    Sine,
    /// A tabulated shape over one cycle, sampled at equal phase steps
    /// (`samples[i]` at phase `i / n`), interpolated linearly and periodically.
    Table {
        /// Samples in `[0, 1]`, at least two.
        samples: Vec<f64>,
    },
}

impl Waveform {
    /// The cam waveform with arm ratio `b / a`, checked to lie in `(0, 1)`.
    pub fn cam(arm_ratio: f64) -> Result<Self> {
        require_finite("arm_ratio", arm_ratio)?;
        if !(arm_ratio > 0.0 && arm_ratio < 1.0) {
            return Err(Error::out_of_domain(
                "arm_ratio",
                arm_ratio,
                "0 < b/a < 1",
                "the cam arm b must be shorter than the distance a to the cable exit, and positive",
            ));
        }
        Ok(Waveform::Cam { arm_ratio })
    }

    /// A tabulated waveform, checked: at least two finite samples in `[0, 1]`.
    pub fn table(samples: Vec<f64>) -> Result<Self> {
        if samples.len() < 2 {
            return Err(Error::out_of_domain(
                "waveform samples",
                samples.len(),
                "at least 2 samples",
                "a periodic table needs two points to interpolate",
            ));
        }
        for (i, &s) in samples.iter().enumerate() {
            let name = format!("waveform sample[{i}]");
            require_finite(&name, s)?;
            if !(0.0..=1.0).contains(&s) {
                return Err(Error::out_of_domain(
                    name,
                    s,
                    "0 <= w <= 1",
                    "the waveform is a fraction of the maximum contraction c_max",
                ));
            }
        }
        Ok(Waveform::Table { samples })
    }

    /// The shape `w(phase)` in `[0, 1]`; `phase` in cycles, any real value.
    pub fn shape(&self, phase: f64) -> f64 {
        let u = phase - phase.floor(); // in [0, 1)
        match self {
            Waveform::Cam { arm_ratio } => {
                let r = *arm_ratio;
                let phi = 2.0 * PI * u;
                let l = (1.0 + r * r - 2.0 * r * phi.cos()).max(0.0).sqrt();
                (((1.0 + r) - l) / (2.0 * r)).clamp(0.0, 1.0)
            }
            Waveform::Sine => 0.5 * (1.0 + (2.0 * PI * u).cos()),
            Waveform::Table { samples } => {
                let n = samples.len();
                let x = u * n as f64;
                let i = (x.floor() as usize).min(n - 1);
                let frac = x - i as f64;
                let a = samples[i];
                let b = samples[(i + 1) % n];
                a + (b - a) * frac
            }
        }
    }

    /// Mean of the shape over one cycle (midpoint rule on 4096 points).
    pub fn mean(&self) -> f64 {
        let n = 4096;
        (0..n)
            .map(|i| self.shape((i as f64 + 0.5) / n as f64))
            .sum::<f64>()
            / n as f64
    }

    /// Largest |w''| over a cycle (per cycle^2), by central differences on
    /// `samples` points: the sharpness of the lower transition.
    pub fn peak_curvature(&self, samples: usize) -> f64 {
        let n = samples.max(8);
        let h = 1.0 / n as f64;
        (0..n)
            .map(|i| {
                let p = i as f64 * h;
                ((self.shape(p + h) - 2.0 * self.shape(p) + self.shape(p - h)) / (h * h)).abs()
            })
            .fold(0.0, f64::max)
    }

    /// Slope |dw/dphase| where the shape first falls to `level` after full
    /// contraction (phase 0): near 0 for a rounded peak, near the steepest
    /// slope for a sharp one.
    pub fn slope_near_peak(&self, level: f64) -> f64 {
        let n = 100_000;
        let h = 1.0 / n as f64;
        for i in 0..n / 2 {
            let p = i as f64 * h;
            if self.shape(p) <= level {
                return ((self.shape(p + h) - self.shape(p - h)) / (2.0 * h)).abs();
            }
        }
        0.0
    }
}

/// Direction in which the contraction wave travels along the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WaveDirection {
    /// From the head (+x end) to the tail: the robot crawls forward, toward +x.
    HeadToTail,
    /// From the tail to the head: the robot crawls backward.
    TailToHead,
}

impl WaveDirection {
    /// The sign `s` of the phase law.
    pub fn sign(self) -> f64 {
        match self {
            WaveDirection::HeadToTail => 1.0,
            WaveDirection::TailToHead => -1.0,
        }
    }

    /// The other direction.
    pub fn reversed(self) -> Self {
        match self {
            WaveDirection::HeadToTail => WaveDirection::TailToHead,
            WaveDirection::TailToHead => WaveDirection::HeadToTail,
        }
    }
}

/// The travelling wave that drives all actuators of one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct TravellingWave {
    /// Normalised shape.
    pub waveform: Waveform,
    /// Number of waves on the body, `n_w` (> 0).
    pub waves: f64,
    /// Body length `L` in m over which the waves are spread (> 0).
    pub body_length: f64,
    /// Frequency `f` in Hz (> 0).
    pub frequency: f64,
    /// Travel direction.
    pub direction: WaveDirection,
}

impl TravellingWave {
    /// A wave given by its frequency in Hz.
    pub fn from_frequency(
        waveform: Waveform,
        waves: f64,
        body_length: f64,
        frequency: f64,
        direction: WaveDirection,
    ) -> Result<Self> {
        for (name, v) in [
            ("waves", waves),
            ("body_length", body_length),
            ("frequency", frequency),
        ] {
            require_finite(name, v)?;
            if v <= 0.0 {
                return Err(Error::out_of_domain(
                    name,
                    v,
                    "> 0",
                    "a travelling wave needs a positive count, length and frequency",
                ));
            }
        }
        Ok(TravellingWave {
            waveform,
            waves,
            body_length,
            frequency,
            direction,
        })
    }

    /// A wave given by its speed `V_wave` in m/s: `f = V_wave / lambda`.
    pub fn from_wave_speed(
        waveform: Waveform,
        waves: f64,
        body_length: f64,
        wave_speed: f64,
        direction: WaveDirection,
    ) -> Result<Self> {
        require_finite("wave_speed", wave_speed)?;
        if wave_speed <= 0.0 {
            return Err(Error::out_of_domain(
                "wave_speed",
                wave_speed,
                "> 0 m/s",
                "the direction is set separately; the speed is a magnitude",
            ));
        }
        if !(waves > 0.0 && body_length > 0.0) {
            return Err(Error::out_of_domain(
                "waves",
                waves,
                "> 0 (with body_length > 0)",
                "the wavelength L / n_w must be positive",
            ));
        }
        let frequency = wave_speed * waves / body_length;
        Self::from_frequency(waveform, waves, body_length, frequency, direction)
    }

    /// Wavelength `lambda = L / n_w` in m.
    pub fn wavelength(&self) -> f64 {
        self.body_length / self.waves
    }

    /// Wave speed `V_wave = lambda f` in m/s.
    pub fn wave_speed(&self) -> f64 {
        self.wavelength() * self.frequency
    }

    /// Cycle time `1 / f` in s.
    pub fn period(&self) -> f64 {
        1.0 / self.frequency
    }

    /// Phase (cycles) of an actuator at axial position `z` (m from the tail) at time `t`.
    pub fn phase(&self, z: f64, t: f64) -> f64 {
        self.frequency * t + self.direction.sign() * z / self.wavelength()
    }

    /// Normalised activation `w` in `[0, 1]` of an actuator at `z` at time `t`.
    pub fn activation(&self, z: f64, t: f64) -> f64 {
        self.waveform.shape(self.phase(z, t))
    }

    /// Sign of the rate of change of the activation (+1 contracting, -1
    /// expanding, 0 at rest): the paper's dark red vs orange arrows in Fig. 5.
    pub fn contracting(&self, z: f64, t: f64) -> bool {
        let dt = 1e-4 * self.period();
        self.activation(z, t + dt) > self.activation(z, t - dt)
    }
}
