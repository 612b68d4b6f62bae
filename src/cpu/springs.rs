//! Return springs: the prototype's latex tubes, tension-only axial
//! springs between nodes of the same angle on rings i and i + 2.

use super::distance::project_distance;
use super::RobotView;
use crate::model::{Model, RobotInfo};

/// Projects every return spring of one robot once, in colour order.
pub fn springs(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    for colour in &robot.spring_colours {
        for c in &model.springs[colour.start as usize..colour.end as usize] {
            project_distance(
                c,
                robot.robot_node_start,
                view.position,
                view.displacement,
                inv_mass,
                h,
                true,
            );
        }
    }
}
