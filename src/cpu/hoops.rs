//! Stage 5, hoop actuators: a cable through a path of nodes, sliding through
//! guides so its tension is uniform. One constraint per hoop on the path
//! length, `C = sum_j |x_{j+1} - x_j| - P_target <= 0` (a cable pulls, never
//! pushes: projected only when `C > 0`).
//!
//! `grad_j C = u_{j-1,j} - u_{j,j+1}` with `u_{a,b}` the unit vector from
//! node a to node b (open paths drop the missing edge). All gradients are
//! computed from one set of positions before any node moves, so the
//! corrections sum to zero and the hoop exerts no net force on the robot.
//! `dlambda = -C / sum_j w_j |grad_j C|^2` (a rigid cable); the cable tension
//! is `-dlambda / h^2` (N, positive when pulling) and the path shortening
//! this substep is `C` (m), from which the actuator work follows.

use super::RobotView;
use crate::model::{Model, RobotInfo};
use glam::Vec3;

/// The most nodes one hoop path may have.
pub const MAX_HOOP_PATH: usize = 64;

/// Path length of a hoop and the unit vectors of its edges.
fn edges(
    path: &[u32],
    closed: bool,
    base: u32,
    position: &[[f32; 3]],
    unit: &mut [Vec3; MAX_HOOP_PATH],
) -> (f32, usize) {
    let n = path.len();
    let edge_count = if closed { n } else { n - 1 };
    let mut perimeter = 0.0f32;
    for e in 0..edge_count {
        let a = Vec3::from_array(position[(path[e] - base) as usize]);
        let b = Vec3::from_array(position[(path[(e + 1) % n] - base) as usize]);
        let d = b - a;
        let l = d.length();
        perimeter += l;
        unit[e] = if l > 1e-12 { d / l } else { Vec3::ZERO };
    }
    (perimeter, edge_count)
}

/// Length of a hoop path (`base` = first global node of `position`), with
/// the same arithmetic as the projection.
pub fn path_length(path: &[u32], closed: bool, base: u32, position: &[[f32; 3]]) -> f32 {
    let mut unit = [Vec3::ZERO; MAX_HOOP_PATH];
    edges(path, closed, base, position, &mut unit).0
}

/// Gradient of the path length at path node `j`.
#[inline]
fn gradient(j: usize, n: usize, closed: bool, unit: &[Vec3; MAX_HOOP_PATH]) -> Vec3 {
    let incoming = if j > 0 {
        unit[j - 1]
    } else if closed {
        unit[n - 1]
    } else {
        Vec3::ZERO
    };
    let outgoing = if closed || j + 1 < n {
        unit[j]
    } else {
        Vec3::ZERO
    };
    incoming - outgoing
}

/// Projects every hoop of one robot once against the targets in
/// `view.hoop_target`, recording tension and shortening in the view.
pub fn hoops(model: &Model, robot: &RobotInfo, view: &mut RobotView, inv_mass: &[f32], h: f32) {
    let base = robot.robot_node_start;
    let mut unit = [Vec3::ZERO; MAX_HOOP_PATH];
    for k in robot.hoops.start as usize..robot.hoops.end as usize {
        let local = k - robot.hoops.start as usize;
        view.hoop_tension[local] = 0.0;
        view.hoop_shortening[local] = 0.0;
        let hoop = &model.hoops[k];
        let path =
            &model.hoop_nodes[hoop.path_start as usize..(hoop.path_start + hoop.path_len) as usize];
        let n = path.len();
        let (perimeter, _) = edges(path, hoop.closed, base, view.position, &mut unit);
        let violation = perimeter - view.hoop_target[local];
        if violation <= 0.0 || !violation.is_finite() {
            continue;
        }
        let mut denominator = 0.0f32;
        for (j, &node) in path.iter().enumerate() {
            let g = gradient(j, n, hoop.closed, &unit);
            denominator += inv_mass[(node - base) as usize] * g.length_squared();
        }
        if denominator <= 0.0 {
            continue;
        }
        let dlambda = -violation / denominator;
        for (j, &node) in path.iter().enumerate() {
            let i = (node - base) as usize;
            let g = gradient(j, n, hoop.closed, &unit);
            let x = Vec3::from_array(view.position[i]) + g * (inv_mass[i] * dlambda);
            view.position[i] = x.to_array();
        }
        view.hoop_tension[local] = -dlambda / (h * h);
        view.hoop_shortening[local] = violation;
    }
}
