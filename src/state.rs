//! Mutable simulation state of a batch (MuJoCo's `mjData`, Warp's `State`).
//!
//! Positions are stored in f32 **relative to a per-robot origin** kept in
//! f64. The origin is moved in steps of [`RECENTRE_QUANTUM`] (a power of two,
//! so the f32 shift is exact) whenever the robot's centre drifts away from
//! it, so a robot at x = 50 m computes with the same f32 spacing as one at
//! x = 0 (docs/physics.md, "Solver", precision).
//!
//! **Displacements are accumulated separately.** A worm moves ~1e-6 m per
//! substep and `g h^2` is ~1e-7 m, while the f32 spacing of a coordinate
//! near 0.3 m is 3e-8 m: forming `x + dx` every substep, and the velocity
//! from `(x - x_prev) / h`, would round away a large part of gravity, of
//! friction's correction and of the motion itself. So during a substep the
//! solver works on the substep's displacement `dx` (small numbers with full
//! relative precision): a constraint sees `x_a - x_b = (p_a - p_b) +
//! (dx_a - dx_b)`, the velocity is `dx / h`, and at the end the position is
//! advanced with compensated (Kahan) summation, `position_residual` keeping
//! what rounding left out. Time is `step * h` from an integer substep
//! counter, never an accumulated float.

use crate::model::Model;

/// Origin shifts are whole multiples of this (m): 2^-6 m.
pub const RECENTRE_QUANTUM: f64 = crate::layout::RECENTRE_QUANTUM as f64;

/// The robot is re-centred when its centre is farther than this (m) from
/// its origin horizontally.
pub const RECENTRE_DISTANCE: f64 = crate::layout::RECENTRE_DISTANCE as f64;

/// State of every node and hoop of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// `(total_nodes,)` positions in m, relative to the robot's origin, at
    /// the end of the last substep (the start of the next: the "previous
    /// positions" of XPBD while a substep runs).
    pub position: Vec<[f32; 3]>,
    /// `(total_nodes,)` displacement of the current (last) substep, m.
    pub displacement: Vec<[f32; 3]>,
    /// `(total_nodes,)` rounding residual of `position` (compensated
    /// summation): the exact position is `position + position_residual`.
    pub position_residual: Vec<[f32; 3]>,
    /// `(total_nodes,)` velocities in m/s.
    pub velocity: Vec<[f32; 3]>,
    /// `(robots,)` world position of each robot's local origin, m (f64).
    pub origin: Vec<[f64; 3]>,
    /// `(robots,)` the origin at rest: where the robot's build frame (its
    /// rest positions' frame, that of a pipe route) lies in the world, m.
    pub frame_origin: Vec<[f64; 3]>,
    /// `(robots,)` the largest normal force of a pipe route's wall on one
    /// node during the last frame, N (0 without a route; on the GPU the
    /// last frame report's, `RobotFrame::peak_wall_force`, read back with
    /// the state).
    pub wall_peak_force: Vec<f32>,
    /// `(total_hoops,)` cable tension of the last substep, N (pull > 0).
    pub hoop_tension: Vec<f32>,
    /// `(total_hoops,)` cable pulled in by the cam in the last substep while
    /// taut, m (negative while paid out); tension x this = actuator work.
    pub hoop_shortening: Vec<f32>,
    /// `(total_hoops,)` actuator activation `w` in [0, 1] after the last
    /// substep: the actuator's own state (MuJoCo's `act`), which an
    /// actuator with a response time carries from substep to substep.
    pub hoop_activation: Vec<f32>,
    /// `(total_hoops,)` target path length of the substep before the last,
    /// m (`f32::INFINITY` = slack): the cam's pull-in is its change.
    pub hoop_prev_target: Vec<f32>,
    /// `(total_hoops,)` the actuators' commands of this control period
    /// ([`crate::controller`]; the cam's by default).
    pub hoop_command: Vec<crate::controller::HoopCommand>,
    /// `(total_nodes,)` normal contact force on each node (ground and pipe
    /// wall), N, summed over the substeps of the last frame
    /// ([`crate::sensors`]).
    pub contact_force: Vec<[f32; 3]>,
    /// Substeps taken.
    pub step: u64,
}

impl State {
    /// The rest state of `model`, robot `r` placed with its origin at `origins[r]`.
    pub fn at_rest(model: &Model) -> Self {
        Self::at_rest_with_origins(model, &vec![[0.0; 3]; model.robots.len()])
    }

    /// The rest state with given world origins per robot.
    pub fn at_rest_with_origins(model: &Model, origins: &[[f64; 3]]) -> Self {
        let n = model.node_count();
        State {
            position: model.rest_position.clone(),
            displacement: vec![[0.0; 3]; n],
            position_residual: vec![[0.0; 3]; n],
            velocity: vec![[0.0; 3]; n],
            origin: origins.to_vec(),
            frame_origin: origins.to_vec(),
            wall_peak_force: vec![0.0; model.robots.len()],
            hoop_tension: vec![0.0; model.hoops.len()],
            hoop_shortening: vec![0.0; model.hoops.len()],
            hoop_activation: vec![0.0; model.hoops.len()],
            hoop_prev_target: vec![f32::INFINITY; model.hoops.len()],
            hoop_command: model
                .hoops
                .iter()
                .map(|h| {
                    if h.cable {
                        crate::controller::HoopCommand::SLACK
                    } else {
                        crate::controller::HoopCommand::WAVE
                    }
                })
                .collect(),
            contact_force: vec![[0.0; 3]; n],
            step: 0,
        }
    }

    /// Simulated time `step * h` in s.
    pub fn time(&self, h: f64) -> f64 {
        self.step as f64 * h
    }

    /// World position of node `i` of robot `robot`, m.
    pub fn world_position(&self, robot: usize, i: usize) -> [f64; 3] {
        let o = self.origin[robot];
        let p = self.position[i];
        let r = self.position_residual[i];
        [
            o[0] + p[0] as f64 + r[0] as f64,
            o[1] + p[1] as f64 + r[1] as f64,
            o[2] + p[2] as f64 + r[2] as f64,
        ]
    }

    /// True when every position and velocity is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .all(|p| p.iter().all(|v| v.is_finite()))
    }
}
