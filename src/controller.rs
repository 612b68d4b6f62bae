//! Closed-loop control (docs/control.md): the actuators take a command
//! every control period, and a [`Controller`] writes the commands of every
//! robot of a batch from the sensors of every robot ([`crate::sensors`]).
//!
//! A command ([`HoopCommand`]) is the actuator's commanded activation at a
//! substep, `w_cmd = clamp(activation + wave_gain * w_wave(t), 0, 1)`,
//! where `w_wave(t)` is the robot's travelling wave (`[actuation]`,
//! [`crate::cam`]) at the actuator's phase, evaluated every substep from
//! the integer substep counter. [`HoopCommand::WAVE`] (`activation` 0,
//! `wave_gain` 1) is the open-loop cam itself, computed by the same
//! arithmetic as before closed-loop control existed (same bits,
//! `tests/control_regression.rs`). The actuator then follows `w_cmd`
//! at once, rate-limited (a servo, `control.min_stroke_time`) or through a
//! first-order lag (SMA, `actuation.response_time`): [`crate::control`].
//!
//! Controllers shipped ([`ControllerKind`]): the cam (with an optional
//! constant left/right difference `turn`), a phase oscillator with a
//! commanded frequency, amplitude and direction, a heading controller and
//! contact-feedback turning. Each is called once per control period with
//! the sensors of the whole batch and loops over its robots' arrays: no
//! per-robot host round trip.

use crate::cam::{WaveDirection, Waveform};
use crate::model::{Model, RobotInfo};
use crate::scenario::{ControllerKind, HeadingSensor};
use crate::sensors::BatchSensors;

/// The command of one actuator for a control period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoopCommand {
    /// Commanded activation added to the wave's, in [0, 1].
    pub activation: f32,
    /// Weight of the travelling wave `w_wave(t)` in the command.
    pub wave_gain: f32,
}

impl HoopCommand {
    /// Follow the travelling wave: the open-loop cam.
    pub const WAVE: HoopCommand = HoopCommand {
        activation: 0.0,
        wave_gain: 1.0,
    };

    /// A longitudinal cable's command at rest: activation 0 (its free
    /// length), no wave (a cable follows only its `activation`).
    pub const SLACK: HoopCommand = HoopCommand {
        activation: 0.0,
        wave_gain: 0.0,
    };

    /// Whether this is exactly [`HoopCommand::WAVE`] (the cam's own
    /// arithmetic then runs).
    pub fn is_wave(&self) -> bool {
        self.activation == 0.0 && self.wave_gain == 1.0
    }

    /// The commanded activation for a wave activation `wave`.
    pub fn activation_for(&self, wave: f32) -> f32 {
        (self.activation + self.wave_gain * wave).clamp(0.0, 1.0)
    }
}

/// The control parameters of one robot (`[control]`, docs/control.md).
#[derive(Debug, Clone, PartialEq)]
pub struct ControlParams {
    /// The controller.
    pub kind: ControllerKind,
    /// Frames per control period (>= 1).
    pub period_frames: u32,
    /// Sectors per hoop (1, 2 or 4).
    pub sectors: u32,
    /// Servo: least time of a full stroke, s (0 = no rate limit).
    pub min_stroke_time: f64,
    /// Constant left/right difference (cam).
    pub turn: f64,
    /// Oscillator frequency, Hz (`None`: the wave's).
    pub frequency: Option<f64>,
    /// Oscillator amplitude.
    pub amplitude: f64,
    /// Oscillator direction.
    pub direction: WaveDirection,
    /// Heading goal, rad from +x toward +y.
    pub goal_heading: f64,
    /// Which direction of the body the heading controller holds.
    pub heading_sensor: HeadingSensor,
    /// Turn per radian of heading error.
    pub heading_gain: f64,
    /// Turn per radian-second of accumulated heading error (the heading
    /// controller's integral term; 0 = proportional only).
    pub heading_integral_gain: f64,
    /// Turn per newton of lateral head contact force, 1/N.
    pub contact_gain: f64,
    /// Largest commanded turn.
    pub max_turn: f64,
    /// Largest change of the heading and contact controllers' turn per
    /// second (0 = none): a slew limit, so that the command never steps.
    pub max_turn_rate: f64,
    /// Sensors and commands into timeseries.csv.
    pub record_sensors: bool,
    /// Longitudinal cables (`control.cables`), actuators after the hoops.
    pub cables: Vec<Cable>,
    /// A cable's shortening at full activation, fraction of its rest length.
    pub cable_stroke: f64,
    /// A cable's free length at activation 0 beyond its rest length,
    /// fraction of its rest length.
    pub cable_slack: f64,
}

/// Which side of the body a longitudinal cable runs along: the azimuth of
/// the ring crossings it passes (src/builder.rs: a crossing at angle
/// `theta` sits at `y = R cos theta`, `z = R (1 + sin theta)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CableSide {
    /// +y (theta = 0): the body's left when it heads along +x.
    Left,
    /// -y (theta = pi).
    Right,
    /// The top (theta = pi / 2).
    Top,
    /// The bottom (theta = 3 pi / 2).
    Bottom,
}

impl CableSide {
    /// Every side, as `control.cables[].side` spells it.
    pub const NAMES: [&'static str; 4] = ["left", "right", "top", "bottom"];

    /// The side named `name` (`left`, `right`, `top`, `bottom`).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "left" => Some(CableSide::Left),
            "right" => Some(CableSide::Right),
            "top" => Some(CableSide::Top),
            "bottom" => Some(CableSide::Bottom),
            _ => None,
        }
    }

    /// The side's azimuth `theta` around the body axis, rad.
    pub fn azimuth(self) -> f64 {
        use std::f64::consts::PI;
        match self {
            CableSide::Left => 0.0,
            CableSide::Top => 0.5 * PI,
            CableSide::Right => PI,
            CableSide::Bottom => 1.5 * PI,
        }
    }
}

/// A longitudinal cable: from ring `from_ring` to ring `to_ring` (tail =
/// 0) through the crossings of `side` (src/builder.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cable {
    /// First ring.
    pub from_ring: usize,
    /// Last ring.
    pub to_ring: usize,
    /// The side of the body.
    pub side: CableSide,
}

/// The parameters of a default `[control]` table (the cam on whole hoops;
/// `scenario::ControlConfig`'s defaults, one definition of them).
impl Default for ControlParams {
    fn default() -> Self {
        crate::scenario::ControlConfig::default().params(1.0)
    }
}

impl ControlParams {
    /// Whether the robot runs anything but the plain open-loop cam on
    /// whole hoops (then it senses, on either backend).
    pub fn is_closed_loop(&self) -> bool {
        self.kind != ControllerKind::Cam
            || self.turn != 0.0
            || self.sectors > 1
            || self.min_stroke_time > 0.0
            || !self.cables.is_empty()
    }

    /// Whether sensors and commands go into timeseries.csv.
    pub fn records_sensors(&self) -> bool {
        self.record_sensors || self.is_closed_loop()
    }
}

/// The sign of the heading change that a positive `turn` (right sectors
/// weakened, so the left side contracts more) gives on the ground: measured,
/// `tests/control.rs` (`constant_difference_turns_on_a_circle_and_mirrors`)
/// checks it. Contracting a side's hoop sectors more lengthens that side of
/// the braided mesh, so the body curves away from it: the robot turns right
/// (clockwise seen from above, heading decreasing).
pub const HEADING_RATE_SIGN_OF_TURN: f64 = -1.0;

/// Sector gains of a robot for a turn `turn`: the right sectors' (lateral
/// < 0) wave gain is `1 - turn` for `turn > 0`, the left's (lateral > 0)
/// `1 + turn` for `turn < 0`; sectors on the centre line keep 1.
pub fn sector_gain(lateral: f32, turn: f64) -> f32 {
    if turn > 0.0 && lateral < 0.0 {
        (1.0 - turn) as f32
    } else if turn < 0.0 && lateral > 0.0 {
        (1.0 + turn) as f32
    } else {
        1.0
    }
}

/// A longitudinal cable's activation for a turn `turn`: the cable on the
/// side toward which the robot turns contracts (`turn > 0` turns right,
/// [`HEADING_RATE_SIGN_OF_TURN`]: the right cables (lateral < 0) take
/// `turn`; `turn < 0`, the left's `-turn`), shortening that side so the
/// body curves toward it; the other side's cables and those on the centre
/// line stay at 0 (slack).
pub fn cable_activation(lateral: f32, turn: f64) -> f32 {
    if (turn > 0.0 && lateral < 0.0) || (turn < 0.0 && lateral > 0.0) {
        turn.abs().min(1.0) as f32
    } else {
        0.0
    }
}

/// Writes every actuator's command of a batch, once per control period.
/// (`Send + Sync`: a batch is stepped on other threads, and the Python
/// package's `Batch` may be used from several.)
pub trait Controller: Send + Sync {
    /// The controller's name, as `control.controller` spells it.
    fn name(&self) -> &'static str;
    /// Called at the start of frame `frame` (time `t`, s) with the sensors
    /// of every robot of the batch at the end of the last frame; writes the
    /// commands of its robots' actuators into `commands` (indexed by the
    /// batch's hoops). It is called every frame and acts on a robot only
    /// when the robot's control period begins.
    fn command(&mut self, frame: u64, t: f64, sensors: &BatchSensors, commands: &mut [HoopCommand]);
}

/// The robots of one controller and what it needs of each, as arrays.
#[derive(Debug, Clone)]
struct Robots {
    index: Vec<usize>,
    hoops: Vec<std::ops::Range<usize>>,
    params: Vec<ControlParams>,
}

impl Robots {
    fn of(model: &Model, kind: ControllerKind) -> Self {
        let mut r = Robots {
            index: Vec::new(),
            hoops: Vec::new(),
            params: Vec::new(),
        };
        for (i, robot) in model.robots.iter().enumerate() {
            if robot.params.control.kind == kind {
                r.index.push(i);
                r.hoops
                    .push(robot.hoops.start as usize..robot.hoops.end as usize);
                r.params.push(robot.params.control.clone());
            }
        }
        r
    }

    /// Each robot's control period, s, in frames of `frame_dt` s.
    fn periods(&self, frame_dt: f64) -> Vec<f64> {
        self.params
            .iter()
            .map(|p| p.period_frames.max(1) as f64 * frame_dt)
            .collect()
    }

    fn due(&self, j: usize, frame: u64) -> bool {
        frame.is_multiple_of(self.params[j].period_frames.max(1) as u64)
    }
}

/// Each actuator's lateral sign (left > 0, right < 0, 0 on the centre
/// line) and whether it is a longitudinal cable.
#[derive(Debug, Clone)]
struct Sides {
    lateral: Vec<f32>,
    cable: Vec<bool>,
}

fn sides(model: &Model) -> Sides {
    Sides {
        lateral: model.hoops.iter().map(|h| h.lateral).collect(),
        cable: model.hoops.iter().map(|h| h.cable).collect(),
    }
}

/// Writes the wave command with the turn's sector gains for a robot's
/// actuators `hoops`, and its longitudinal cables' activations
/// ([`cable_activation`]).
fn steer(commands: &mut [HoopCommand], hoops: std::ops::Range<usize>, sides: &Sides, turn: f64) {
    for k in hoops {
        commands[k] = if sides.cable[k] {
            HoopCommand {
                activation: cable_activation(sides.lateral[k], turn),
                wave_gain: 0.0,
            }
        } else {
            HoopCommand {
                activation: 0.0,
                wave_gain: sector_gain(sides.lateral[k], turn),
            }
        };
    }
}

/// The cam: the open-loop travelling wave, with the constant turn.
#[derive(Debug, Clone)]
pub struct CamController {
    robots: Robots,
    lateral: Sides,
}

impl Controller for CamController {
    fn name(&self) -> &'static str {
        "cam"
    }
    fn command(&mut self, frame: u64, _t: f64, _: &BatchSensors, commands: &mut [HoopCommand]) {
        for j in 0..self.robots.index.len() {
            if self.robots.due(j, frame) {
                let turn = self.robots.params[j].turn;
                steer(commands, self.robots.hoops[j].clone(), &self.lateral, turn);
            }
        }
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = a - tau * (a / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

/// Turns the heading toward a goal direction: `turn = clamp(k_p e + k_i
/// I, max_turn)` through [`HEADING_RATE_SIGN_OF_TURN`], with the error `e
/// = goal - heading` wrapped to (-pi, pi], `k_p` = `heading_gain`, `k_i` =
/// `heading_integral_gain` and `I` the error integrated over the control
/// periods (rad s). The integral removes the steady error that a dead
/// zone of the actuators leaves (a slack cable, docs/control.md "Steering
/// with cables"); it is held while the command is saturated in the
/// error's direction and bounded by `|k_i I| <= max_turn` (anti-windup).
#[derive(Debug, Clone)]
pub struct HeadingController {
    robots: Robots,
    lateral: Sides,
    /// The control period of each robot, s.
    period: Vec<f64>,
    /// The integrated heading error of each robot, rad s.
    pub integral: Vec<f64>,
    /// The last turn commanded per robot (for the output).
    pub turn: Vec<f64>,
    /// Control periods per wave cycle of each robot (the window of
    /// `control.heading_sensor = "cycle_mean"`).
    cycle_periods: Vec<usize>,
    /// The body's heading as a unit vector at the last `cycle_periods`
    /// control periods of each robot, oldest first (`cycle_mean` only).
    recent: Vec<std::collections::VecDeque<[f64; 2]>>,
}

/// One step of the heading controller's law ([`HeadingController`]):
/// the turn and the integral after a control period of `period` s.
pub fn heading_turn(p: &ControlParams, error: f64, integral: f64, period: f64) -> (f64, f64) {
    let mut integral = integral;
    if p.heading_integral_gain > 0.0 {
        let unclamped = p.heading_gain * error + p.heading_integral_gain * integral;
        // conditional integration: not while the command is saturated and
        // the error would drive it further
        if unclamped.abs() < p.max_turn || unclamped.signum() != error.signum() {
            integral += error * period;
        }
        let bound = p.max_turn / p.heading_integral_gain;
        integral = integral.clamp(-bound, bound);
    }
    let turn = (HEADING_RATE_SIGN_OF_TURN
        * (p.heading_gain * error + p.heading_integral_gain * integral))
        .clamp(-p.max_turn, p.max_turn);
    (turn, integral)
}

/// The turn `target` slew-limited from `previous` by `max_turn_rate`
/// (per second) over a control period of `period` s; `target` itself
/// where the rate is 0 (no limit).
pub fn slew_turn(p: &ControlParams, previous: f64, target: f64, period: f64) -> f64 {
    if p.max_turn_rate > 0.0 {
        let step = p.max_turn_rate * period;
        previous + (target - previous).clamp(-step, step)
    } else {
        target
    }
}

impl Controller for HeadingController {
    fn name(&self) -> &'static str {
        "heading"
    }
    fn command(&mut self, frame: u64, _t: f64, s: &BatchSensors, commands: &mut [HoopCommand]) {
        for (j, &r) in self.robots.index.iter().enumerate() {
            if !self.robots.due(j, frame) {
                continue;
            }
            let p = &self.robots.params[j];
            let heading = match p.heading_sensor {
                HeadingSensor::Body => s.heading[r],
                // the mean direction of the body's heading over the last
                // wave cycle (of those seen, in the first one)
                HeadingSensor::CycleMean => {
                    let recent = &mut self.recent[j];
                    recent.push_back([s.heading[r].cos(), s.heading[r].sin()]);
                    if recent.len() > self.cycle_periods[j] {
                        recent.pop_front();
                    }
                    let (c, sn) = recent
                        .iter()
                        .fold((0.0, 0.0), |(c, sn), v| (c + v[0], sn + v[1]));
                    sn.atan2(c)
                }
            };
            let error = wrap_angle(p.goal_heading - heading);
            let (turn, integral) = heading_turn(p, error, self.integral[j], self.period[j]);
            let turn = slew_turn(p, self.turn[j], turn, self.period[j]);
            self.integral[j] = integral;
            self.turn[j] = turn;
            steer(commands, self.robots.hoops[j].clone(), &self.lateral, turn);
        }
    }
}

/// Contact-feedback turning (the lab's MuJoCo model): the head's contact
/// force across the body turns the robot away from the wall, `turn =
/// clamp(gain * F_left, max_turn)` through [`HEADING_RATE_SIGN_OF_TURN`]
/// (a wall on the left pushes the head to the right, `F_left < 0`: turn
/// right).
#[derive(Debug, Clone)]
pub struct ContactTurningController {
    robots: Robots,
    lateral: Sides,
    /// The control period of each robot, s.
    period: Vec<f64>,
    /// The last turn commanded per robot.
    pub turn: Vec<f64>,
}

impl Controller for ContactTurningController {
    fn name(&self) -> &'static str {
        "contact_turning"
    }
    fn command(&mut self, frame: u64, _t: f64, s: &BatchSensors, commands: &mut [HoopCommand]) {
        for (j, &r) in self.robots.index.iter().enumerate() {
            if !self.robots.due(j, frame) {
                continue;
            }
            let p = &self.robots.params[j];
            let h = s.heading[r];
            let f = s.head_contact_force[r];
            let left = -h.sin() * f[0] as f64 + h.cos() * f[1] as f64;
            let turn =
                (HEADING_RATE_SIGN_OF_TURN * p.contact_gain * left).clamp(-p.max_turn, p.max_turn);
            let turn = slew_turn(p, self.turn[j], turn, self.period[j]);
            self.turn[j] = turn;
            steer(commands, self.robots.hoops[j].clone(), &self.lateral, turn);
        }
    }
}

/// A phase oscillator: per robot a phase `phi` (cycles) advanced by
/// `f T` every control period `T`; actuator `k` is commanded
/// `amplitude * gain_k * shape(phi + s z_k / lambda)` (the robot's
/// waveform and wavelength, `s` the commanded direction), held over the
/// period.
#[derive(Debug, Clone)]
pub struct OscillatorController {
    robots: Robots,
    lateral: Sides,
    axial: Vec<f64>,
    waveform: Vec<Waveform>,
    wavelength: Vec<f64>,
    frequency: Vec<f64>,
    period: Vec<f64>,
    /// The actuation ramp of each robot, s (the cam's smoothstep).
    ramp: Vec<f64>,
    /// `(robots of this controller,)` phase, cycles.
    pub phase: Vec<f64>,
}

impl Controller for OscillatorController {
    fn name(&self) -> &'static str {
        "oscillator"
    }
    fn command(&mut self, frame: u64, t: f64, _: &BatchSensors, commands: &mut [HoopCommand]) {
        for j in 0..self.robots.index.len() {
            if !self.robots.due(j, frame) {
                continue;
            }
            let p = &self.robots.params[j];
            let phi = self.phase[j];
            let ramp = crate::control::ramp_amplitude(self.ramp[j], t);
            let s = p.direction.sign();
            for k in self.robots.hoops[j].clone() {
                let w = ramp
                    * p.amplitude
                    * self.waveform[j].shape(phi + s * self.axial[k] / self.wavelength[j]);
                commands[k] = if self.lateral.cable[k] {
                    HoopCommand {
                        activation: cable_activation(self.lateral.lateral[k], p.turn),
                        wave_gain: 0.0,
                    }
                } else {
                    HoopCommand {
                        activation: (w as f32 * sector_gain(self.lateral.lateral[k], p.turn))
                            .clamp(0.0, 1.0),
                        wave_gain: 0.0,
                    }
                };
            }
            self.phase[j] = (phi + self.frequency[j] * self.period[j]).fract();
        }
    }
}

/// The controllers of a batch: one per kind that some robot runs.
pub struct ControlSet {
    /// The controllers.
    pub controllers: Vec<Box<dyn Controller>>,
}

impl std::fmt::Debug for ControlSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<_> = self.controllers.iter().map(|c| c.name()).collect();
        f.debug_struct("ControlSet")
            .field("controllers", &names)
            .finish()
    }
}

impl ControlSet {
    /// The controllers of `model`'s robots (frame length `frame_dt`, s).
    pub fn new(model: &Model, frame_dt: f64) -> Self {
        let lateral = sides(model);
        let mut controllers: Vec<Box<dyn Controller>> = Vec::new();
        for kind in [
            ControllerKind::Cam,
            ControllerKind::Oscillator,
            ControllerKind::Heading,
            ControllerKind::ContactTurning,
        ] {
            let robots = Robots::of(model, kind);
            if robots.index.is_empty() {
                continue;
            }
            let lateral = lateral.clone();
            controllers.push(match kind {
                ControllerKind::Cam => Box::new(CamController { robots, lateral }),
                ControllerKind::Heading => {
                    let period = robots.periods(frame_dt);
                    Box::new(HeadingController {
                        turn: vec![0.0; robots.index.len()],
                        integral: vec![0.0; robots.index.len()],
                        cycle_periods: robots
                            .index
                            .iter()
                            .zip(&period)
                            .map(|(&r, period)| {
                                let cycle = 1.0 / model.robots[r].params.wave.frequency;
                                ((cycle / period).round() as usize).max(1)
                            })
                            .collect(),
                        recent: vec![std::collections::VecDeque::new(); robots.index.len()],
                        period,
                        robots,
                        lateral,
                    })
                }
                ControllerKind::ContactTurning => Box::new(ContactTurningController {
                    turn: vec![0.0; robots.index.len()],
                    period: robots.periods(frame_dt),
                    robots,
                    lateral,
                }),
                ControllerKind::Oscillator => {
                    let infos: Vec<&RobotInfo> =
                        robots.index.iter().map(|&r| &model.robots[r]).collect();
                    Box::new(OscillatorController {
                        axial: model
                            .hoops
                            .iter()
                            .map(|h| h.axial_position as f64)
                            .collect(),
                        waveform: infos
                            .iter()
                            .map(|r| r.params.wave.waveform.clone())
                            .collect(),
                        wavelength: infos.iter().map(|r| r.params.wave.wavelength()).collect(),
                        frequency: infos
                            .iter()
                            .map(|r| {
                                r.params
                                    .control
                                    .frequency
                                    .unwrap_or(r.params.wave.frequency)
                            })
                            .collect(),
                        period: infos
                            .iter()
                            .map(|r| r.params.control.period_frames.max(1) as f64 * frame_dt)
                            .collect(),
                        ramp: infos.iter().map(|r| r.params.actuation_ramp).collect(),
                        phase: vec![0.0; robots.index.len()],
                        robots,
                        lateral,
                    })
                }
            });
        }
        ControlSet { controllers }
    }

    /// Every controller's commands at the start of frame `frame` (time `t`).
    pub fn command(
        &mut self,
        frame: u64,
        t: f64,
        sensors: &BatchSensors,
        commands: &mut [HoopCommand],
    ) {
        for c in &mut self.controllers {
            c.command(frame, t, sensors, commands);
        }
    }
}
