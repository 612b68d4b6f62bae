//! Predict: `v += h g; dx = h v` for every free node (the
//! positions stay at the substep's start; the stages correct `dx`).

use super::RobotView;
use crate::model::RobotInfo;

/// Explicit prediction of one substep of length `h` (s).
pub fn predict(robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    let g = robot.params.gravity;
    let dv = [h * g[0], h * g[1], h * g[2]];
    let n = view.position.len();
    // iterators over equal lengths: no bounds checks in the loop
    for ((v, d), &w) in view.velocity[..n]
        .iter_mut()
        .zip(view.displacement[..n].iter_mut())
        .zip(&inv_mass[..n])
    {
        // branch-free: a fixed node (w = 0) gets v = dx = 0
        let free = w != 0.0;
        for k in 0..3 {
            let next = v[k] + dv[k];
            v[k] = if free { next } else { 0.0 };
            d[k] = if free { h * next } else { 0.0 };
        }
    }
}
