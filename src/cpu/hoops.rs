//! Hoop actuators: a cable through a path of nodes, sliding through
//! guides so its tension is uniform. One constraint per hoop on the path
//! length, `C = sum_j |x_{j+1} - x_j| - P_target <= 0` (a cable pulls, never
//! pushes: projected only when `C > 0`).
//!
//! `grad_j C = u_{j-1,j} - u_{j,j+1}` with `u_{a,b}` the unit vector from
//! node a to node b (open paths drop the missing edge). All gradients are
//! computed from one set of positions before any node moves, so the
//! corrections sum to zero and the hoop exerts no net force on the robot.
//! `dlambda = -C / (sum_j w_j |grad_j C|^2 + compliance / h^2)` (compliance 0:
//! a rigid cable; an SMA coil is a spring); the cable tension
//! is `-dlambda / h^2` (N, positive when pulling). While the cable is taut
//! the cam pulls it in by the change of its target, `P(t - h) - P(t)`; the
//! actuator work is the tension times that (positive while the cam pulls,
//! negative while the springs pull the cable back out).
//!
//! **Push mode** (hydraulic hoops, [`HoopMode::Push`]): the mirror
//! inequality, `C >= 0`, projected only when the path is *shorter* than its
//! target: the hoop pushes the mesh out against its contractile bands. The
//! same formula then gives `dlambda > 0` and a negative tension: the hoop's
//! force is a compressive push of `|tension|` N. Its work is positive while
//! the target grows (the hoop inflates) and it pushes.

//!
//! **Longitudinal cables** (`control.cables`, docs/control.md): open
//! paths along a side of the body through one crossing per ring,
//! projected by the same pull-only rule after the hoops, one cable per
//! colour (they cross the hoops' rings). A push-mode robot's cables still
//! pull.

use super::{relative, RobotView};
use crate::model::{HoopMode, Model, RobotInfo};
use glam::Vec3;

/// The most nodes one hoop path may have.
pub const MAX_HOOP_PATH: usize = crate::model::MAX_HOOP_PATH as usize;

/// Path length of a hoop and the unit vectors of its edges, with the nodes
/// at `position + displacement`.
fn edges(
    path: &[u32],
    closed: bool,
    base: u32,
    position: &[[f32; 3]],
    displacement: &[[f32; 3]],
    unit: &mut [Vec3; MAX_HOOP_PATH],
) -> (f32, usize) {
    let n = path.len();
    let edge_count = if closed { n } else { n - 1 };
    let mut perimeter = 0.0f32;
    for e in 0..edge_count {
        let a = (path[e] - base) as usize;
        let b = (path[(e + 1) % n] - base) as usize;
        let d = relative(position, displacement, b, a);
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
    let zero = vec![[0.0f32; 3]; position.len()];
    edges(path, closed, base, position, &zero, &mut unit).0
}

/// Path length of `points` (closed or open) and its gradient at every point
/// (a convenience for tests and tools; the stage itself works in place).
pub fn path_gradient(points: &[Vec3], closed: bool) -> (f32, Vec<Vec3>) {
    let n = points.len();
    let position: Vec<[f32; 3]> = points.iter().map(|p| p.to_array()).collect();
    let path: Vec<u32> = (0..n as u32).collect();
    let mut unit = [Vec3::ZERO; MAX_HOOP_PATH];
    let zero = vec![[0.0f32; 3]; n];
    let (length, _) = edges(&path, closed, 0, &position, &zero, &mut unit);
    let grads = (0..n).map(|j| gradient(j, n, closed, &unit)).collect();
    (length, grads)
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
    project(model, robot, view, inv_mass, h, false);
}

/// [`hoops`] again, after another strand solve (`solver.strand_passes`,
/// [`super::repass`]): a taut hoop's tension this pass is added to the
/// substep's (`t_first + t_again`); the shortening (the cam's pull, for the
/// work) stays what the first pass recorded.
pub fn hoops_again(
    model: &Model,
    robot: &RobotInfo,
    view: &mut RobotView,
    inv_mass: &[f32],
    h: f32,
) {
    project(model, robot, view, inv_mass, h, true);
}

fn project(
    model: &Model,
    robot: &RobotInfo,
    view: &mut RobotView,
    inv_mass: &[f32],
    h: f32,
    again: bool,
) {
    let base = robot.robot_node_start;
    let push = robot.params.hoop_mode == HoopMode::Push;
    let mut unit = [Vec3::ZERO; MAX_HOOP_PATH];
    // Sectored hoops (`control.sectors` > 1) share their end crossings with
    // their neighbours: even sectors first, then odd (two colours); whole
    // hoops share no node and run in order.
    // Longitudinal cables (the last `cable_count` actuators) cross the
    // hoops' rings: each is a colour of its own, after the hoops
    // (Model::hoop_colour_sets).
    let count = (robot.hoops.end - robot.hoops.start) as usize;
    let rings = count - robot.cable_count().min(count);
    let colours = Model::hoop_colours(robot);
    let order = (0..colours)
        .flat_map(|c| (c..rings).step_by(colours))
        .chain(rings..count);
    for local in order {
        let k = robot.hoops.start as usize + local;
        if !again {
            view.hoop_tension[local] = 0.0;
            view.hoop_shortening[local] = 0.0;
        }
        let hoop = &model.hoops[k];
        let path =
            &model.hoop_nodes[hoop.path_start as usize..(hoop.path_start + hoop.path_len) as usize];
        let n = path.len();
        let (perimeter, _) = edges(
            path,
            hoop.closed,
            base,
            view.position,
            view.displacement,
            &mut unit,
        );
        let violation = perimeter - view.hoop_target[local];
        let active = if push && !hoop.cable {
            violation < 0.0
        } else {
            violation > 0.0
        };
        if !active || !violation.is_finite() {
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
        let alpha = hoop.compliance / (h * h);
        let dlambda = -violation / (denominator + alpha);
        for (j, &node) in path.iter().enumerate() {
            let i = (node - base) as usize;
            let g = gradient(j, n, hoop.closed, &unit);
            let d = Vec3::from_array(view.displacement[i]) + g * (inv_mass[i] * dlambda);
            view.displacement[i] = d.to_array();
        }
        let tension = -dlambda / (h * h);
        view.hoop_tension[local] = if again {
            view.hoop_tension[local] + tension
        } else {
            tension
        };
        // The cam pulls the cable in by the change of its target; the
        // tension does work only then (not on the substep's own jitter).
        if !again {
            let pulled = view.hoop_prev_target[local] - view.hoop_target[local];
            view.hoop_shortening[local] = if pulled.is_finite() { pulled } else { 0.0 };
        }
    }
}
