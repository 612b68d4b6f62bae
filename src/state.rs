//! Mutable simulation state of a batch (MuJoCo's `mjData`, Warp's `State`).
//!
//! Positions are stored in f32 **relative to a per-robot origin** kept in
//! f64. The origin is moved in steps of [`RECENTRE_QUANTUM`] (a power of two,
//! so the f32 shift is exact) whenever the robot's centre drifts away from
//! it, so a robot at x = 50 m computes with the same f32 spacing as one at
//! x = 0 (DESIGN.md section 4, "Precision"). Time is `step * h` from an
//! integer substep counter, never an accumulated float.

use crate::model::Model;

/// Origin shifts are whole multiples of this (m): 2^-6 m.
pub const RECENTRE_QUANTUM: f64 = 1.0 / 64.0;

/// The robot is re-centred when its centre is farther than this (m) from
/// its origin horizontally.
pub const RECENTRE_DISTANCE: f64 = 0.125;

/// State of every node and hoop of a batch.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// `(total_nodes,)` positions in m, relative to the robot's origin.
    pub position: Vec<[f32; 3]>,
    /// `(total_nodes,)` positions at the start of the current substep.
    pub prev_position: Vec<[f32; 3]>,
    /// `(total_nodes,)` velocities in m/s.
    pub velocity: Vec<[f32; 3]>,
    /// `(robots,)` world position of each robot's local origin, m (f64).
    pub origin: Vec<[f64; 3]>,
    /// `(total_hoops,)` cable tension of the last substep, N (pull > 0).
    pub hoop_tension: Vec<f32>,
    /// `(total_hoops,)` perimeter shortening done by the cable in the last
    /// substep, m (for actuator work).
    pub hoop_shortening: Vec<f32>,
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
            prev_position: model.rest_position.clone(),
            velocity: vec![[0.0; 3]; n],
            origin: origins.to_vec(),
            hoop_tension: vec![0.0; model.hoops.len()],
            hoop_shortening: vec![0.0; model.hoops.len()],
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
        [o[0] + p[0] as f64, o[1] + p[1] as f64, o[2] + p[2] as f64]
    }

    /// True when every position and velocity is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.velocity)
            .all(|p| p.iter().all(|v| v.is_finite()))
    }
}
