//! Per-step control of a batch (Warp's `Control`): the target path length of
//! every hoop actuator at time t, from the cam module's travelling wave.
//!
//! Hoop `k` at axial position `z_k` has activation `w_k(t) = shape(phase(z_k, t))`
//! and target perimeter `P_k(t) = P_0 - n_cells c_max w_k(t)` (eq. 4 summed
//! over the cells of the ring). A failed hoop has no target (it stays slack).
//! At the start of a run the amplitude ramps in over `actuation_ramp`
//! seconds (smoothstep), so the mesh is not yanked from rest.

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

    /// Evaluates every hoop's target at time `t` (s).
    pub fn at_time(model: &Model, t: f64) -> Self {
        let mut control = Self::slack(model);
        control.update(model, t);
        control
    }

    /// Re-evaluates the targets at time `t` in place (no allocation).
    pub fn update(&mut self, model: &Model, t: f64) {
        for robot in &model.robots {
            let hoops = robot.hoops.start as usize..robot.hoops.end as usize;
            self.hoop_prev_target[hoops.clone()].copy_from_slice(&self.hoop_target[hoops.clone()]);
            robot_hoop_targets(
                model,
                robot,
                t,
                &mut self.hoop_target[hoops.clone()],
                &mut self.hoop_activation[hoops],
            );
        }
    }
}

/// Writes the targets and activations of `robot`'s hoops at time `t` into
/// slices indexed from the robot's first hoop.
pub fn robot_hoop_targets(
    model: &Model,
    robot: &RobotInfo,
    t: f64,
    target: &mut [f32],
    activation: &mut [f32],
) {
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
        activation[local] = w as f32;
        target[local] = (hoop.rest_perimeter as f64 - hoop.max_shortening as f64 * w) as f32;
    }
}
