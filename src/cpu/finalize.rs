//! Stage 7, finalize: velocities from positions, `v = (x - x_prev) / h`.

use super::RobotView;

/// Updates every node's velocity of one robot.
pub fn finalize(view: &mut RobotView, h: f32) {
    let inv_h = 1.0 / h;
    for i in 0..view.position.len() {
        let x = view.position[i];
        let p = view.prev_position[i];
        view.velocity[i] = [
            (x[0] - p[0]) * inv_h,
            (x[1] - p[1]) * inv_h,
            (x[2] - p[2]) * inv_h,
        ];
    }
}
