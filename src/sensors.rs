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
//!
//! **Two halves.** The per-ring and per-actuator sums over nodes
//! ([`SensorReport`]) are f32 arithmetic in a fixed order that
//! `shaders/sensors.wgsl` repeats on the device at the end of every frame
//! into the batch's small sensor buffer (one workgroup thread per ring and
//! per hoop: the same bits on an adapter that rounds as the CPU does); the
//! rest ([`BatchSensors::from_report`]: segment lengths, the heading, world
//! positions) is formed on the host in f64 from that report, the same code
//! for both backends. So a controller sees the same sensors on either
//! backend, and a GPU batch reads back a few vec4 per ring, never the nodes.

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
    /// `(total_rings,)` the nodes that report to each ring, in node order.
    pub ring_nodes: Vec<Vec<u32>>,
}

impl SensorMap {
    /// The map of `model` from its rest positions.
    pub fn new(model: &Model) -> Self {
        let mut node_ring = vec![u32::MAX; model.node_count()];
        let mut ring_start = vec![0usize];
        let mut ring_nodes = Vec::new();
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
            ring_nodes.extend(std::iter::repeat_n(Vec::new(), centres.len()));
            for n in robot.nodes().filter(|_| !centres.is_empty()) {
                let x = model.rest_position[n][0];
                let nearest = centres
                    .iter()
                    .enumerate()
                    .min_by(|a, b| (a.1 - x).abs().total_cmp(&(b.1 - x).abs()))
                    .map_or(0, |(i, _)| i);
                node_ring[n] = (first + nearest) as u32;
                ring_nodes[first + nearest].push(n as u32);
            }
            ring_start.push(first + robot.rings.len());
        }
        SensorMap {
            node_ring,
            ring_start,
            ring_nodes,
        }
    }

    /// Rings of the batch.
    pub fn total_rings(&self) -> usize {
        *self.ring_start.last().unwrap_or(&0)
    }
}

/// The node sums of the sensors at the end of a frame, as the device
/// writes them (`shaders/sensors.wgsl`): per global ring two vec4,
/// `(centroid xyz, diameter)` and `(contact force, head-style contact
/// force vector xyz)`, then per hoop `(stroke, 0, 0, 0)`. Robot-local
/// positions; f32 in a fixed order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensorReport {
    /// `(2 * total_rings + total_hoops,)` vec4.
    pub entries: Vec<[f32; 4]>,
}

/// `|v|` as glam computes it: sqrt of `(x x + y y) + z z`.
fn length(v: [f32; 3]) -> f32 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn add(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

impl SensorReport {
    /// The report of `model`'s robots in `state` after a frame of
    /// `substeps` substeps (the CPU's twin of `shaders/sensors.wgsl`).
    pub fn measure(model: &Model, map: &SensorMap, state: &State, substeps: u32) -> Self {
        let rings = map.total_rings();
        let mut entries = vec![[0.0f32; 4]; 2 * rings + model.hoops.len()];
        let per_substep = substeps.max(1) as f32;
        let mut g = 0;
        for robot in &model.robots {
            for ring in &robot.rings {
                let mut sp = [0.0f32; 3];
                let mut sr = [0.0f32; 3];
                for &n in ring {
                    sp = add(sp, state.position[n as usize]);
                    sr = add(sr, state.position_residual[n as usize]);
                }
                let count = ring.len().max(1) as f32;
                let s = add(sp, sr);
                let c = [s[0] / count, s[1] / count, s[2] / count];
                let mut spread = 0.0f32;
                for &n in ring {
                    let q = add(
                        sub(state.position[n as usize], c),
                        state.position_residual[n as usize],
                    );
                    spread += length(q);
                }
                let mut magnitude = 0.0f32;
                let mut force = [0.0f32; 3];
                for &n in &map.ring_nodes[g] {
                    let f = state.contact_force[n as usize];
                    magnitude += length(f);
                    force = add(force, f);
                }
                entries[2 * g] = [c[0], c[1], c[2], 2.0 * (spread / count)];
                entries[2 * g + 1] = [
                    magnitude / per_substep,
                    force[0] / per_substep,
                    force[1] / per_substep,
                    force[2] / per_substep,
                ];
                g += 1;
            }
        }
        for (k, hoop) in model.hoops.iter().enumerate() {
            let path = &model.hoop_nodes
                [hoop.path_start as usize..(hoop.path_start + hoop.path_len) as usize];
            let n = path.len();
            let edges = if hoop.closed { n } else { n.saturating_sub(1) };
            let mut perimeter = 0.0f32;
            for e in 0..edges {
                let a = state.position[path[e] as usize];
                let b = state.position[path[(e + 1) % n] as usize];
                perimeter += length(sub(b, a));
            }
            entries[2 * rings + k] = [hoop.rest_perimeter - perimeter, 0.0, 0.0, 0.0];
        }
        SensorReport { entries }
    }

    /// The largest contact force of the rings `rings` (global ring
    /// indices, one robot's: `SensorMap::ring_start[r]..ring_start[r + 1]`),
    /// N: each ring's frame-mean contact force (the report's
    /// `ring{i}_contact_force_n`), their maximum; 0 for no rings, NaN for a
    /// report without them (no robot of the batch senses). For a robot in
    /// a pipe route this is the frame's peak ring wall force
    /// ([`crate::metrics::RouteSample::peak_ring_wall_force`]): the same
    /// host code for the CPU's report and the device's.
    pub fn peak_ring_contact_force(&self, rings: std::ops::Range<usize>) -> f32 {
        if self.entries.len() < 2 * rings.end {
            return f32::NAN;
        }
        rings.fold(0.0f32, |peak, g| peak.max(self.entries[2 * g + 1][0]))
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
    /// `(robots,)` heading, rad: the tail-to-head centroid line's.
    pub heading: Vec<f64>,
    /// `(robots,)` the head's heading, rad: the line from the centroid of
    /// the ring three quarters along the body ([`front_quarter_ring`]) to
    /// the head ring's.
    pub head_heading: Vec<f64>,
    /// `(robots,)` head ring centroid, world m.
    pub head_position: Vec<[f64; 3]>,
    /// `(robots,)` tail ring centroid, world m.
    pub tail_position: Vec<[f64; 3]>,
}

/// The ring (tail = 0) from which the head's heading is measured on a
/// robot of `rings` rings: three quarters along the body, rounded down, so
/// that the line to the head ring spans the front quarter.
pub fn front_quarter_ring(rings: usize) -> usize {
    3 * rings.saturating_sub(1) / 4
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl BatchSensors {
    /// Measures every sensor of `model`'s robots in `state` after a frame
    /// of `substeps` substeps (on the CPU: [`SensorReport::measure`], then
    /// [`BatchSensors::from_report`]).
    pub fn measure(model: &Model, map: &SensorMap, state: &State, substeps: u32) -> Self {
        let report = SensorReport::measure(model, map, state, substeps);
        Self::from_report(
            model,
            map,
            &report,
            &state.hoop_tension,
            &state.hoop_activation,
            &state.origin,
        )
    }

    /// The sensors from a frame's [`SensorReport`] (the CPU's or the
    /// device's), the hoops' last tensions and activations and the robots'
    /// world origins.
    pub fn from_report(
        model: &Model,
        map: &SensorMap,
        report: &SensorReport,
        tension: &[f32],
        activation: &[f32],
        origin: &[[f64; 3]],
    ) -> Self {
        let rings = map.total_rings();
        let robots = model.robots.len();
        let e = &report.entries;
        let mut s = BatchSensors {
            actuator_tension: tension.to_vec(),
            actuator_stroke: (0..model.hoops.len())
                .map(|k| e[2 * rings + k][0])
                .collect(),
            actuator_activation: activation.to_vec(),
            ring_contact_force: (0..rings).map(|g| e[2 * g + 1][0]).collect(),
            ring_diameter: (0..rings).map(|g| e[2 * g][3]).collect(),
            ring_segment: vec![f32::NAN; rings],
            head_contact_force: vec![[0.0; 3]; robots],
            heading: vec![0.0; robots],
            head_heading: vec![0.0; robots],
            head_position: vec![[0.0; 3]; robots],
            tail_position: vec![[0.0; 3]; robots],
        };
        let centroid = |g: usize| [e[2 * g][0] as f64, e[2 * g][1] as f64, e[2 * g][2] as f64];
        for r in 0..robots {
            let (first, end) = (map.ring_start[r], map.ring_start[r + 1]);
            if first == end {
                continue;
            }
            for g in first..end - 1 {
                s.ring_segment[g] = distance(centroid(g), centroid(g + 1)) as f32;
            }
            let head_ring = end - 1;
            let f = e[2 * head_ring + 1];
            s.head_contact_force[r] = [f[1], f[2], f[3]];
            let o = origin[r];
            let world = |c: [f64; 3]| [c[0] + o[0], c[1] + o[1], c[2] + o[2]];
            let (tail, head) = (centroid(first), centroid(head_ring));
            s.tail_position[r] = world(tail);
            s.head_position[r] = world(head);
            s.heading[r] = (head[1] - tail[1]).atan2(head[0] - tail[0]);
            let front = centroid(first + front_quarter_ring(end - first));
            s.head_heading[r] = (head[1] - front[1]).atan2(head[0] - front[0]);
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
            "head_heading_rad",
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
        v.push(self.head_heading[r]);
        v.extend(self.head_position[r]);
        v.extend(self.tail_position[r]);
        v
    }
}
