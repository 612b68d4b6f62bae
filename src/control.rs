//! Per-step control of a batch (Warp's `Control`): the target path length of
//! every hoop actuator at time t, from the cam module's travelling wave.
//!
//! Hoop `k` at axial position `z_k` has activation `w_k(t) = shape(phase(z_k, t))`
//! and target perimeter `P_k(t) = P_0 - n_cells c_max w_k(t)` (eq. 4 summed
//! over the cells of the ring). A failed hoop has no target (it stays slack).
//! At the start of a run the amplitude ramps in over `actuation_ramp`
//! seconds (smoothstep), so the mesh is not yanked from rest.
//!
//! Actuators with a response time `tau` (SMA coils heat and cool in under a
//! second) follow the command through a first-order lag, exactly
//! discretised: `w_n = w_{n-1} + (w_cmd - w_{n-1}) (1 - e^{-h / tau})`, in
//! f32 on the activation kept in [`crate::state::State::hoop_activation`]
//! (the actuator's state, as MuJoCo's `act`), and the target is
//! `P_0 - n_cells c_max w_n`.
//!
//! **Commands** ([`crate::controller`], docs/control.md). Every actuator
//! follows its command of the control period, `w_cmd = clamp(activation
//! + wave_gain w_wave(t), 0, 1)`; the cam's command
//! ([`HoopCommand::WAVE`]) takes the arithmetic above unchanged (f64 wave,
//! target rounded to f32 once). A **servo** (`control.min_stroke_time` T)
//! moves its activation toward `w_cmd` by `h / T` per substep and lands on
//! it from within one and a half steps (so the f32 rounding of the steps'
//! sum cannot add or drop a substep; a stroke that is not a whole number
//! of steps ends with one step of up to 1.5): a full stroke takes exactly
//! `T / h` substeps.

use crate::controller::HoopCommand;
use crate::model::{Model, RobotInfo};

/// The actuator commands of a batch at one substep (Warp's `Control`):
/// the target path length of every hoop. The actuators' own state (their
/// activation and previous target) is in [`crate::state::State`].
#[derive(Debug, Clone, PartialEq)]
pub struct Control {
    /// `(total_hoops,)` target path length in m; `f32::INFINITY` = slack.
    pub hoop_target: Vec<f32>,
}

impl Control {
    /// All hoops slack.
    pub fn slack(model: &Model) -> Self {
        Control {
            hoop_target: vec![f32::INFINITY; model.hoops.len()],
        }
    }

    /// Every hoop's commanded target at time `t` (s). (Actuators with a
    /// response time are taken as settled on the command: their lag needs
    /// the history, which the solver steps through.)
    pub fn at_time(model: &Model, t: f64) -> Self {
        Self::with_activation_at_time(model, t).0
    }

    /// The commanded targets at time `t` (s) and the activations they come
    /// from (settled, as [`Control::at_time`]).
    pub fn with_activation_at_time(model: &Model, t: f64) -> (Self, Vec<f32>) {
        let mut control = Self::slack(model);
        let mut activation = vec![0.0; model.hoops.len()];
        let commands = vec![HoopCommand::WAVE; model.hoops.len()];
        for robot in &model.robots {
            let hoops = robot.hoops.start as usize..robot.hoops.end as usize;
            robot_hoop_targets(
                model,
                robot,
                t,
                f64::INFINITY,
                &commands[hoops.clone()],
                &mut control.hoop_target[hoops.clone()],
                &mut activation[hoops],
            );
        }
        (control, activation)
    }
}

/// The lag factor `1 - e^{-h / tau}` of an actuator with response time
/// `tau` over a step `h` (1 = no lag), rounded to f32 once.
pub fn response_lag(tau: f64, h: f64) -> f32 {
    if tau > 0.0 {
        (1.0 - (-h / tau).exp()) as f32
    } else {
        1.0
    }
}

/// The amplitude at time `t` (s) of an actuation ramp over `ramp` s:
/// smoothstep from 0 to 1 (1 for no ramp).
pub fn ramp_amplitude(ramp: f64, t: f64) -> f64 {
    if ramp > 0.0 && t < ramp {
        let u = (t / ramp).clamp(0.0, 1.0);
        u * u * (3.0 - 2.0 * u)
    } else {
        1.0
    }
}

/// A servo's largest activation step per substep `h` for a full stroke in
/// `min_stroke_time` (s), in f32; 0 = no rate limit.
pub fn stroke_step(min_stroke_time: f64, h: f64) -> f32 {
    if min_stroke_time > 0.0 && h.is_finite() {
        (h / min_stroke_time) as f32
    } else {
        0.0
    }
}

/// One substep of a servo from activation `previous` toward `command`:
/// one `step`, or onto the command once it is within one and a half steps.
pub fn servo(previous: f32, command: f32, step: f32) -> f32 {
    let d = command - previous;
    if d.abs() <= 1.5 * step {
        command
    } else {
        previous + step.copysign(d)
    }
}

/// Writes the targets and activations of `robot`'s hoops at time `t`, a
/// step `h` after the last ones, under `command`, into slices indexed from
/// the robot's first hoop; `activation` holds the previous activations on
/// entry (read by actuators with a response time and by servos).
pub fn robot_hoop_targets(
    model: &Model,
    robot: &RobotInfo,
    t: f64,
    h: f64,
    command: &[HoopCommand],
    target: &mut [f32],
    activation: &mut [f32],
) {
    let lag = response_lag(robot.params.hoop_response_time, h);
    let step = stroke_step(robot.params.control.min_stroke_time, h);
    let amplitude = ramp_amplitude(robot.params.actuation_ramp, t);
    for (local, k) in (robot.hoops.start as usize..robot.hoops.end as usize).enumerate() {
        let hoop = &model.hoops[k];
        if hoop.failed {
            target[local] = f32::INFINITY;
            activation[local] = 0.0;
            continue;
        }
        let w = amplitude * robot.params.wave.activation(hoop.axial_position as f64, t);
        let c = command[local];
        if hoop.cable || !c.is_wave() || step > 0.0 {
            // a longitudinal cable follows its commanded activation only
            let w_cmd = if hoop.cable {
                c.activation.clamp(0.0, 1.0)
            } else if c.is_wave() {
                w as f32
            } else {
                c.activation_for(w as f32)
            };
            let previous = activation[local];
            let w = if lag < 1.0 {
                previous + (w_cmd - previous) * lag
            } else if step > 0.0 {
                servo(previous, w_cmd, step)
            } else {
                w_cmd
            };
            activation[local] = w;
            target[local] = hoop.rest_perimeter - hoop.max_shortening * w;
        } else if lag < 1.0 {
            let previous = activation[local];
            let w = previous + (w as f32 - previous) * lag;
            activation[local] = w;
            target[local] = hoop.rest_perimeter - hoop.max_shortening * w;
        } else {
            activation[local] = w as f32;
            target[local] = (hoop.rest_perimeter as f64 - hoop.max_shortening as f64 * w) as f32;
        }
    }
}
