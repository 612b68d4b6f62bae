//! More strand solves after the hoops (`solver.strand_passes`,
//! docs/physics.md "Choosing the substep"): the hoops' cables are rigid
//! and projected after the strands' own solve, so what they pull in moves
//! strand nodes the strands then no longer hold, and that stroke is missing
//! from the cables' pull. Each pass solves the strand chains again
//! ([`super::stretch`]) and projects the hoops again against the same
//! targets ([`super::hoops::hoops_again`]), their tensions summed with the
//! first pass's. 0 passes (the default) is the substep as before.

use super::RobotView;
use crate::model::{Model, RobotInfo};

/// `robot.params.strand_passes` times: the strands, then the hoops again.
pub fn repass(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    for _ in 0..robot.params.strand_passes {
        super::stretch::stretch(model, robot, view, inv_mass, h);
        super::hoops::hoops_again(model, robot, view, inv_mass, h);
    }
}
