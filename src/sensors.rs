//! The body's sensors (docs/control.md), measured at the end of every
//! frame into small per-batch arrays that the controllers read
//! ([`crate::controller`]) and `timeseries.csv` records:
//!
//! - per actuator: its cable tension (N, the last substep's), its stroke
//!   (`P_0 - P`, m: the path pulled in from its rest length) and its
//!   activation;
//! - per ring: its contact normal force (ground and pipe wall summed, N,
//!   the frame's mean; each node's force counts on the ring nearest it
//!   along the body at rest, so the rings' forces sum to the whole body's),
//!   its diameter (twice the mean distance of its nodes from their
//!   centroid, m) and its segment length (the distance from its centroid to
//!   the next ring's, m: the stretch sensor; the head ring has none);
//! - per robot: the head's contact force (the vector sum over the head
//!   ring's nodes, N), the heading (the direction of the tail-to-head
//!   centroid line in the ground plane, rad from +x toward +y) and the world
//!   positions of the head and tail ring centroids (m).
//!
//! The contact force of a node is the normal correction of the ground and
//! pipe stages over `h^2` times the node's mass, summed over the frame's
//! substeps (`State::contact_force`) and divided by their count.

use crate::model::Model;
use crate::state::State;

/// Which ring every node reports its contact force to.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorMap {
    /// `(total_nodes,)` global ring index (into the batch's rings, robot
    /// by robot) of the ring nearest each node at rest; `u32::MAX` for the
    /// nodes of a robot without rings.
    pub node_ring: Vec<u32>,
    /// `(robots + 1,)` first global ring of each robot.
    pub ring_start: Vec<usize>,
}

impl SensorMap {
    /// The map of `model` from its rest positions.
    pub fn new(model: &Model) -> Self {
        let mut node_ring = vec![u32::MAX; model.node_count()];
        let mut ring_start = vec![0usize];
        for robot in &model.robots {
            let first = *ring_start.last().unwrap_or(&0);
            let centres: Vec<f32> = robot
                .rings
                .iter()
                .map(|ring| {
                    ring.iter()
                        .map(|&n| model.rest_position[n as usize][0])
                        .sum::<f32>()
                        / ring.len().max(1) as f32
                })
                .collect();
            for n in robot.nodes().filter(|_| !centres.is_empty()) {
                let x = model.rest_position[n][0];
                let nearest = centres
                    .iter()
                    .enumerate()
                    .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))
                    .map_or(0, |(i, _)| i);
                node_ring[n] = (first + nearest) as u32;
            }
            ring_start.push(first + robot.rings.len());
        }
        SensorMap {
            node_ring,
            ring_start,
        }
    }
}

/// The sensors of every robot of a batch at the end of a frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchSensors {
    /// `(total_hoops,)` cable tension, N.
    pub actuator_tension: Vec<f32>,
    /// `(total_hoops,)` stroke `P_0 - P`, m.
    pub actuator_stroke: Vec<f32>,
    /// `(total_hoops,)` activation w.
    pub actuator_activation: Vec<f32>,
    /// `(total_rings,)` contact normal force, N.
    pub ring_contact_force: Vec<f32>,
    /// `(total_rings,)` diameter, m.
    pub ring_diameter: Vec<f32>,
    /// `(total_rings,)` centroid distance to the next ring, m (NaN for a
    /// robot's head ring).
    pub ring_segment: Vec<f32>,
    /// `(robots,)` head contact force vector, N.
    pub head_contact_force: Vec<[f32; 3]>,
    /// `(robots,)` heading, rad.
    pub heading: Vec<f64>,
    /// `(robots,)` head ring centroid, world m.
    pub head_position: Vec<[f64; 3]>,
    /// `(robots,)` tail ring centroid, world m.
    pub tail_position: Vec<[f64; 3]>,
}

fn centroid(ring: &[u32], state: &State) -> [f64; 3] {
    let mut c = [0.0f64; 3];
    for &n in ring {
        let p = state.position[n as usize];
        let r = state.position_residual[n as usize];
        for a in 0..3 {
            c[a] += p[a] as f64 + r[a] as f64;
        }
    }
    let k = ring.len().max(1) as f64;
    c.map(|v| v / k)
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl BatchSensors {
    /// Measures every sensor of `model`'s robots in `state` after a frame
    /// of `substeps` substeps.
    pub fn measure(model: &Model, map: &SensorMap, state: &State, substeps: u32) -> Self {
        let rings = *map.ring_start.last().unwrap_or(&0);
        let robots = model.robots.len();
        let mut s = BatchSensors {
            actuator_tension: state.hoop_tension.clone(),
            actuator_stroke: Vec::with_capacity(model.hoops.len()),
            actuator_activation: state.hoop_activation.clone(),
            ring_contact_force: vec![0.0; rings],
            ring_diameter: vec![0.0; rings],
            ring_segment: vec![f32::NAN; rings],
            head_contact_force: vec![[0.0; 3]; robots],
            heading: vec![0.0; robots],
            head_position: vec![[0.0; 3]; robots],
            tail_position: vec![[0.0; 3]; robots],
        };
        for hoop in &model.hoops {
            let path = &model.hoop_nodes
                [hoop.path_start as usize..(hoop.path_start + hoop.path_len) as usize];
            let length = crate::cpu::hoops::path_length(path, hoop.closed, 0, &state.position);
            s.actuator_stroke.push(hoop.rest_perimeter - length);
        }
        let per_substep = 1.0 / substeps.max(1) as f64;
        let mut ring_force = vec![0.0f64; rings];
        for (n, f) in state.contact_force.iter().enumerate() {
            let magnitude =
                ((f[0] as f64).powi(2) + (f[1] as f64).powi(2) + (f[2] as f64).powi(2)).sqrt();
            if let Some(ring) = ring_force.get_mut(map.node_ring[n] as usize) {
                *ring += magnitude * per_substep;
            }
        }
        for (r, robot) in model.robots.iter().enumerate() {
            let first = map.ring_start[r];
            let centres: Vec<[f64; 3]> = robot
                .rings
                .iter()
                .map(|ring| centroid(ring, state))
                .collect();
            for (i, ring) in robot.rings.iter().enumerate() {
                let c = centres[i];
                let mean = ring
                    .iter()
                    .map(|&n| {
                        let p = state.position[n as usize];
                        let q = state.position_residual[n as usize];
                        distance(
                            c,
                            [
                                p[0] as f64 + q[0] as f64,
                                p[1] as f64 + q[1] as f64,
                                p[2] as f64 + q[2] as f64,
                            ],
                        )
                    })
                    .sum::<f64>()
                    / ring.len().max(1) as f64;
                s.ring_diameter[first + i] = (2.0 * mean) as f32;
                if i + 1 < centres.len() {
                    s.ring_segment[first + i] = distance(c, centres[i + 1]) as f32;
                }
                s.ring_contact_force[first + i] = ring_force[first + i] as f32;
            }
            let head_ring = (first + robot.rings.len()).saturating_sub(1);
            let mut head = [0.0f64; 3];
            for n in robot.nodes() {
                if map.node_ring[n] as usize == head_ring {
                    let f = state.contact_force[n];
                    for a in 0..3 {
                        head[a] += f[a] as f64 * per_substep;
                    }
                }
            }
            s.head_contact_force[r] = head.map(|v| v as f32);
            let o = state.origin[r];
            let world = |c: [f64; 3]| [c[0] + o[0], c[1] + o[1], c[2] + o[2]];
            if let (Some(&tail), Some(&head)) = (centres.first(), centres.last()) {
                s.tail_position[r] = world(tail);
                s.head_position[r] = world(head);
                s.heading[r] = (head[1] - tail[1]).atan2(head[0] - tail[0]);
            }
        }
        s
    }

    /// The names of robot `r`'s sensors, in the order of [`BatchSensors::values`].
    pub fn names(model: &Model, map: &SensorMap, r: usize) -> Vec<String> {
        let robot = &model.robots[r];
        let hoops = (robot.hoops.end - robot.hoops.start) as usize;
        let rings = map.ring_start[r + 1] - map.ring_start[r];
        let mut names = Vec::new();
        for k in 0..hoops {
            names.push(format!("actuator{k}_tension_n"));
            names.push(format!("actuator{k}_stroke_m"));
            names.push(format!("actuator{k}_activation"));
            names.push(format!("actuator{k}_command_gain"));
            names.push(format!("actuator{k}_command_activation"));
        }
        for i in 0..rings {
            names.push(format!("ring{i}_contact_force_n"));
            names.push(format!("ring{i}_diameter_m"));
            if i + 1 < rings {
                names.push(format!("ring{i}_segment_m"));
            }
        }
        for n in [
            "head_contact_fx_n",
            "head_contact_fy_n",
            "head_contact_fz_n",
            "heading_rad",
            "head_x_m",
            "head_y_m",
            "head_z_m",
            "tail_x_m",
            "tail_y_m",
            "tail_z_m",
        ] {
            names.push(n.to_string());
        }
        names
    }

    /// Robot `r`'s sensor values with its actuators' commands, in the
    /// order of [`BatchSensors::names`].
    pub fn values(
        &self,
        model: &Model,
        map: &SensorMap,
        r: usize,
        commands: &[crate::controller::HoopCommand],
    ) -> Vec<f64> {
        let robot = &model.robots[r];
        let mut v = Vec::new();
        for k in robot.hoops.start as usize..robot.hoops.end as usize {
            v.push(self.actuator_tension[k] as f64);
            v.push(self.actuator_stroke[k] as f64);
            v.push(self.actuator_activation[k] as f64);
            v.push(commands[k].wave_gain as f64);
            v.push(commands[k].activation as f64);
        }
        let (a, b) = (map.ring_start[r], map.ring_start[r + 1]);
        for i in a..b {
            v.push(self.ring_contact_force[i] as f64);
            v.push(self.ring_diameter[i] as f64);
            if i + 1 < b {
                v.push(self.ring_segment[i] as f64);
            }
        }
        let f = self.head_contact_force[r];
        v.extend([f[0] as f64, f[1] as f64, f[2] as f64, self.heading[r]]);
        v.extend(self.head_position[r]);
        v.extend(self.tail_position[r]);
        v
    }
}
