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
//! f32 on the activation kept in [`Control::hoop_activation`], and the
//! target is `P_0 - n_cells c_max w_n`.

use crate::model::{Model, RobotInfo};

/// Hoop targets of a batch at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct Control {
    /// `(total_hoops,)` target path length in m; `f32::INFINITY` = slack.
    pub hoop_target: Vec<f32>,
    /// `(total_hoops,)` activation `w` in [0, 1] (for rendering and reports).
    pub hoop_activation: Vec<f32>,
    /// `(total_hoops,)` target of the previous substep, m (for the cam's work).
    pub hoop_prev_target: Vec<f32>,
}

impl Control {
    /// All hoops slack.
    pub fn slack(model: &Model) -> Self {
        Control {
            hoop_target: vec![f32::INFINITY; model.hoops.len()],
            hoop_activation: vec![0.0; model.hoops.len()],
            hoop_prev_target: vec![f32::INFINITY; model.hoops.len()],
        }
    }

    /// Evaluates every hoop's commanded target at time `t` (s). (Actuators
    /// with a response time are taken as settled on the command: their lag
    /// needs the history, which [`Control::update`] steps through.)
    pub fn at_time(model: &Model, t: f64) -> Self {
        let mut control = Self::slack(model);
        control.update(model, t, f64::INFINITY);
        control
    }

    /// Re-evaluates the targets at time `t` in place (no allocation), `h`
    /// (s) after the last update.
    pub fn update(&mut self, model: &Model, t: f64, h: f64) {
        for robot in &model.robots {
            let hoops = robot.hoops.start as usize..robot.hoops.end as usize;
            self.hoop_prev_target[hoops.clone()].copy_from_slice(&self.hoop_target[hoops.clone()]);
            robot_hoop_targets(
                model,
                robot,
                t,
                h,
                &mut self.hoop_target[hoops.clone()],
                &mut self.hoop_activation[hoops],
            );
        }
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
