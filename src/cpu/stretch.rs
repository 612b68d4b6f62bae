//! Strand stretch: nearly inextensible segments between strand
//! nodes, projected colour by colour (see [`super::distance`]).

use super::distance::project_distance;
use super::RobotView;
use crate::model::{Model, RobotInfo};

/// Projects every stretch constraint of one robot once, in colour order.
pub fn stretch(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    for colour in &robot.stretch_colours {
        for c in &model.stretch[colour.start as usize..colour.end as usize] {
            project_distance(
                c,
                robot.robot_node_start,
                view.position,
                view.displacement,
                inv_mass,
                h,
                false,
            );
        }
    }
}
