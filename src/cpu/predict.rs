//! Predict: `v += h g; dx = h v` for every free node (the
//! positions stay at the substep's start; the stages correct `dx`).

use super::RobotView;
use crate::model::RobotInfo;

/// Explicit prediction of one substep of length `h` (s).
pub fn predict(robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    let g = robot.params.gravity;
    for i in 0..view.position.len() {
        if inv_mass[i] == 0.0 {
            view.velocity[i] = [0.0; 3];
            view.displacement[i] = [0.0; 3];
            continue;
        }
        let v = &mut view.velocity[i];
        for k in 0..3 {
            v[k] += h * g[k];
            view.displacement[i][k] = h * v[k];
        }
    }
}
