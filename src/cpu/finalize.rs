//! Finalize: velocities from the substep's displacement,
//! `v = dx / h`, times the damping factor `max(0, 1 - damping h)`
//! (`damping` in 1/s; 0 in the shipped scenarios). Then the position
//! advances by `dx` with compensated (Kahan) summation: `y = dx + r`,
//! `p' = p + y`, `r' = y - (p' - p)`, so what rounding drops from `p` is
//! carried in the residual `r` and never lost.

use super::RobotView;
use crate::model::RobotInfo;

/// Updates every node's velocity and position of one robot.
pub fn finalize(robot: &RobotInfo, view: &mut RobotView, h: f32) {
    let scale = (1.0 - robot.params.damping * h).max(0.0) / h;
    for i in 0..view.position.len() {
        let d = view.displacement[i];
        let p = &mut view.position[i];
        let r = &mut view.position_residual[i];
        for k in 0..3 {
            view.velocity[i][k] = d[k] * scale;
            let y = d[k] + r[k];
            let next = p[k] + y;
            r[k] = y - (next - p[k]);
            p[k] = next;
        }
    }
}
