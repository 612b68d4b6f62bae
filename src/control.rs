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
        for robot in &model.robots {
            let hoops = robot.hoops.start as usize..robot.hoops.end as usize;
            robot_hoop_targets(
                model,
                robot,
                t,
                f64::INFINITY,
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

/// Writes the targets and activations of `robot`'s hoops at time `t`, a
/// step `h` after the last ones, into slices indexed from the robot's first
/// hoop; `activation` holds the previous activations on entry (read only
/// by actuators with a response time).
pub fn robot_hoop_targets(
    model: &Model,
    robot: &RobotInfo,
    t: f64,
    h: f64,
    target: &mut [f32],
    activation: &mut [f32],
) {
    let lag = response_lag(robot.params.hoop_response_time, h);
    let ramp = robot.params.actuation_ramp;
    let amplitude = if ramp > 0.0 && t < ramp {
        let u = (t / ramp).clamp(0.0, 1.0);
        u * u * (3.0 - 2.0 * u)
    } else {
        1.0
    };
    for (local, k) in (robot.hoops.start as usize..robot.hoops.end as usize).enumerate() {
        let hoop = &model.hoops[k];
        if hoop.failed {
            target[local] = f32::INFINITY;
            activation[local] = 0.0;
            continue;
        }
        let w = amplitude * robot.params.wave.activation(hoop.axial_position as f64, t);
        if lag < 1.0 {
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
