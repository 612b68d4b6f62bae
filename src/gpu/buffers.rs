//! The device buffers of a batch and their packing from a [`Model`].
//!
//! | binding | buffer | shape | contents |
//! |---|---|---|---|
//! | 0 | `globals` | one [`Globals`] | node count, robots, substeps, h |
//! | 1 | `nodes` | `(4 * total_nodes,)` vec4 f32 | positions xyz + inverse mass, then the substep's displacements, then the positions' rounding residuals, then velocities (robot-local) |
//! | 2 | `distance` | `(total_stretch + total_springs,)` [`DistanceConstraint`] | the model's stretch constraints, then its return springs, as they are |
//! | 3 | `bends` | `(total_bend,)` [`BendConstraint`] | the model's bend constraints, as they are |
//! | 4 | `hoops` | `(total_hoops,)` [`Hoop`] | hoop actuators |
//! | 5 | `robots` | `(robots,)` [`RobotTable`] | offsets, then friction, pipe and actuation blocks |
//! | 6 | `colours` | `(total_colours,)` vec2 u32 | colour ranges (start, end), each robot's stretch (chain) colours and their chains, bend and spring colours |
//! | 7 | `robot_frames` | `(robots,)` [`RobotFrame`] | frame reports and substep counters |
//! | 8 | `hoop_frames` | `(total_hoops,)` [`HoopFrame`] | hoop state and reports |
//! | 9 | `node_lists` | `(total_listed,)` u32 | hoop paths, then the rings and per-node ring tables of hydrostatic robots |
//! | 10 | `chambers` | `(total_chambers,)` [`VolumeChamber`] | the model's volume chambers, as they are |
//! | 11 | `df64_table` | `(total_df64,)` vec2 f32 | waveform table samples and the pipe routes' pieces and knots (f32 pairs, src/route.rs `gpu_entries`), then the trigonometric table |
//! | 12 | `chain_scratch` | `(2 * total_stretch,)` vec4 f32 | the strand-chain solve's forward sweep (n, c'), (d', 0, 0, 0) per stretch constraint |
//! | 13 | `commands` | `(total_hoops,)` vec2 f32 | every actuator's command `(activation, wave_gain)` ([`crate::controller::HoopCommand`]), written by the host each control period |
//! | 14 | `sensors` | `(total_nodes + 2 * total_rings + total_hoops,)` vec4 f32 | per node its contact force summed over the frame's substeps (device only), then the sensor report ([`crate::sensors::SensorReport`]: two vec4 per ring, one per hoop) |
//! | 15 | `bend_lambda` | `(total_bend,)` f32 | each bend constraint's XPBD multiplier over the bend sweeps of a substep |
//!
//! plus two read-back buffers of `robot_frames` + `hoop_frames` + the
//! sensor report (a frame is read while the next one runs; the report
//! only for a batch with sensing robots, ROBOT_SENSORS). A sensing robot's
//! sensor table in `node_lists` (at `RobotTable::sensor_table`) is
//! `[first report entry of its rings, rings, first report entry of its
//! hoops, substeps per frame]`, then per ring `[crossings start, crossings, reporting nodes
//! start, reporting nodes]` (entries of `node_lists`), then those lists. An empty array is padded to one
//! element (a zero-sized binding is invalid); the padding is never read.

use super::context::GpuContext;
use super::layout::{
    df64, fixed_cycles, trig_table, ActuationBlock, BendConstraint, DistanceConstraint, Friction,
    Globals, Hoop, HoopFrame, PipeBlock, RobotFrame, RobotTable, RouteBlock, VolumeChamber,
    HOOP_CABLE, HOOP_CLOSED, HOOP_FAILED, MAX_HOOP_PATH, MAX_VOLUME_RINGS, NOT_ON_A_RING,
    PROFILE_CONSTANT, PROFILE_HOURGLASS, PROFILE_TABLE, RECENTRE_QUANTUM, ROBOT_GROUND, ROBOT_LAG,
    ROBOT_PIPE, ROBOT_PUSH, ROBOT_ROUTE, ROBOT_SECTORS, ROBOT_SENSORS, ROBOT_SETAE, WAVEFORM_CAM,
    WAVEFORM_SINE, WAVEFORM_TABLE,
};
use super::GpuError;
use crate::cam::Waveform;
use crate::control::{response_lag, stroke_step, Control};
use crate::controller::HoopCommand;
use crate::model::{HoopMode, Model};
use crate::route::Profile;
use crate::sensors::SensorMap;
use crate::state::State;
use bytemuck::Pod;
use std::ops::Range;
use wgpu::util::DeviceExt;

/// The host-side arrays of a batch, as the shaders read them.
#[derive(Debug, Clone, PartialEq)]
pub struct PackedBatch {
    /// Batch constants.
    pub globals: Globals,
    /// `(total_stretch + total_springs,)`.
    pub distance: Vec<DistanceConstraint>,
    /// `(total_bend,)`.
    pub bends: Vec<BendConstraint>,
    /// `(total_hoops,)`.
    pub hoops: Vec<Hoop>,
    /// `(robots,)`.
    pub robots: Vec<RobotTable>,
    /// `(total_colours,)` (start, end) ranges.
    pub colours: Vec<[u32; 2]>,
    /// `(total_listed,)` global node indices.
    pub node_lists: Vec<u32>,
    /// `(total_chambers,)`.
    pub chambers: Vec<VolumeChamber>,
    /// `(total_df64,)` (hi, lo) pairs.
    pub df64_table: Vec<[f32; 2]>,
    /// Stretch constraints (the first entries of `distance`).
    pub total_stretch: u32,
    /// Entries of the sensor report (`2 * total_rings + total_hoops`
    /// vec4; 0 when no robot senses: nothing is read back).
    pub sensor_report_entries: u32,
}

fn push_colours(colours: &mut Vec<[u32; 2]>, ranges: &[Range<u32>], shift: u32) -> (u32, u32) {
    let start = colours.len() as u32;
    colours.extend(ranges.iter().map(|c| [c.start + shift, c.end + shift]));
    (start, ranges.len() as u32)
}

/// Storage buffers of a batch (bindings 1..=15).
pub const STORAGE_BUFFER_COUNT: usize = super::kernels::binding::STORAGE_BUFFERS as usize;

/// `v`, or one default element when it is empty (zero-sized bindings are invalid).
fn padded<T: Default>(mut v: Vec<T>) -> Vec<T> {
    if v.is_empty() {
        v.push(T::default());
    }
    v
}

impl PackedBatch {
    /// Packs `model` for substep `h` (s), `substeps` per frame and a
    /// dispatch grid `dispatch_width` workgroups wide.
    pub fn pack(
        model: &Model,
        h: f64,
        substeps: u32,
        dispatch_width: u32,
    ) -> Result<Self, GpuError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(GpuError::Mismatch(format!(
                "substep h = {h} s: must be a positive finite number"
            )));
        }
        let total_nodes = model.node_count();
        if total_nodes as u64 * 4 >= u32::MAX as u64 {
            return Err(GpuError::LimitsExceeded {
                what: "nodes in one batch (u32 indices of 4 node arrays)".into(),
                needed: total_nodes as u64,
                available: (u32::MAX / 4) as u64,
            });
        }
        // constraints of one colour are projected in parallel: they must not
        // share a node (e.g. two hoops on one ring would race)
        model
            .check_colouring()
            .map_err(|e| GpuError::Mismatch(e.to_string()))?;
        let stretch_count = model.stretch.len() as u32;
        let mut distance = Vec::with_capacity(model.stretch.len() + model.springs.len());
        distance.extend_from_slice(&model.stretch);
        distance.extend_from_slice(&model.springs);
        let mut colours: Vec<[u32; 2]> = Vec::new();
        // hoop paths first: a hoop's path_start is its model index
        let mut node_lists: Vec<u32> = model.hoop_nodes.clone();
        let mut df64_table: Vec<[f32; 2]> = Vec::new();
        let mut robots = Vec::with_capacity(model.robots.len());
        let sensor_map = SensorMap::new(model);
        let total_rings = sensor_map.total_rings() as u32;
        let sensing = model.robots.iter().any(|r| r.params.measures_sensors());
        for (r, robot) in model.robots.iter().enumerate() {
            // a stretch colour's entry is the range of its chains' entries,
            // which follow the colour entries; a chain's entry is its range
            // of stretch constraints
            let stretch_colours = colours.len() as u32;
            let stretch_colour_count = robot.chain_colours.len() as u32;
            let chain_entries = stretch_colours + stretch_colour_count;
            let first_chain = robot.chain_colours.first().map_or(0, |c| c.start);
            colours.extend(robot.chain_colours.iter().map(|c| {
                [
                    chain_entries + c.start - first_chain,
                    chain_entries + c.end - first_chain,
                ]
            }));
            let last_chain = robot.chain_colours.last().map_or(0, |c| c.end);
            colours.extend(
                model.chains[first_chain as usize..last_chain as usize]
                    .iter()
                    .map(|c| [c.start, c.end]),
            );
            let (bend_colours, bend_colour_count) =
                push_colours(&mut colours, &robot.bend_colours, 0);
            let (spring_colours, spring_colour_count) =
                push_colours(&mut colours, &robot.spring_colours, stretch_count);
            let params = &robot.params;
            let mut actuation = ActuationBlock {
                cycles_per_step: fixed_cycles(params.wave.frequency * h),
                ..ActuationBlock::default()
            };
            actuation.waveform = match &params.wave.waveform {
                Waveform::Cam { arm_ratio } => {
                    let r = *arm_ratio;
                    actuation.cam_a = df64(1.0 + r * r);
                    actuation.cam_b = df64(2.0 * r);
                    actuation.cam_d = df64((1.0 + r) / (2.0 * r));
                    actuation.cam_e = df64(1.0 / (2.0 * r));
                    WAVEFORM_CAM
                }
                Waveform::Sine => WAVEFORM_SINE,
                Waveform::Table { samples } => {
                    if samples.len() < 2 {
                        return Err(GpuError::Mismatch(format!(
                            "robot {r}: a waveform table needs at least 2 samples, it has {}",
                            samples.len()
                        )));
                    }
                    actuation.table_start = df64_table.len() as u32;
                    actuation.table_len = samples.len() as u32;
                    df64_table.extend(samples.iter().map(|&x| df64(x)));
                    WAVEFORM_TABLE
                }
            };
            if params.actuation_ramp > 0.0 {
                actuation.ramp_rate = df64(h / params.actuation_ramp);
            }
            // the CPU forms the lag from the f32 substep it steps with
            actuation.response_lag = response_lag(params.hoop_response_time, h as f32 as f64);
            let mut flags = 0;
            for (on, flag) in [
                (params.ground, ROBOT_GROUND),
                (params.pipe.is_some(), ROBOT_PIPE),
                (params.friction.is_some(), ROBOT_SETAE),
                (params.hoop_mode == HoopMode::Push, ROBOT_PUSH),
                (actuation.response_lag < 1.0, ROBOT_LAG),
                (params.route.is_some(), ROBOT_ROUTE),
                (params.control.sectors > 1, ROBOT_SECTORS),
                (params.measures_sensors(), ROBOT_SENSORS),
            ] {
                if on {
                    flags |= flag;
                }
            }
            // rings and per-node ring table of a hydrostatic robot
            let chamber_count = robot.chambers.end - robot.chambers.start;
            let (mut ring_start, mut ring_size, mut node_rings) = (0, 0, 0);
            if chamber_count > 0 {
                let size = robot.rings.first().map_or(0, |r| r.len());
                if robot.rings.iter().any(|ring| ring.len() != size) || size < 3 {
                    return Err(GpuError::Mismatch(format!(
                        "robot {r}: a volume needs rings of one size (>= 3 nodes)"
                    )));
                }
                if robot.rings.len() > MAX_VOLUME_RINGS as usize || size > MAX_HOOP_PATH as usize {
                    return Err(GpuError::LimitsExceeded {
                        what: format!("rings x nodes per ring of hydrostatic robot {r}"),
                        needed: (robot.rings.len() * size) as u64,
                        available: (MAX_VOLUME_RINGS * MAX_HOOP_PATH) as u64,
                    });
                }
                ring_start = node_lists.len() as u32;
                ring_size = size as u32;
                for ring in &robot.rings {
                    node_lists.extend_from_slice(ring);
                }
                node_rings = node_lists.len() as u32;
                let mut table = vec![NOT_ON_A_RING; robot.node_count as usize];
                for (i, ring) in robot.rings.iter().enumerate() {
                    for (j, &node) in ring.iter().enumerate() {
                        table[(node - robot.robot_node_start) as usize] =
                            (i as u32) << 8 | j as u32;
                    }
                }
                node_lists.extend_from_slice(&table);
            }
            // the sensor table (module docs)
            let mut sensor_table = 0;
            if params.measures_sensors() {
                sensor_table = node_lists.len() as u32;
                let first = sensor_map.ring_start[r];
                let rings = sensor_map.ring_start[r + 1] - first;
                node_lists.extend([
                    total_nodes as u32 + 2 * first as u32,
                    rings as u32,
                    total_nodes as u32 + 2 * total_rings + robot.hoops.start,
                    substeps,
                ]);
                let descriptors = node_lists.len();
                node_lists.extend(std::iter::repeat_n(0, 4 * rings));
                for i in 0..rings {
                    let crossings = &robot.rings[i];
                    let reporting = &sensor_map.ring_nodes[first + i];
                    let start = node_lists.len() as u32;
                    node_lists.extend_from_slice(crossings);
                    node_lists.extend_from_slice(reporting);
                    node_lists[descriptors + 4 * i..descriptors + 4 * i + 4].copy_from_slice(&[
                        start,
                        crossings.len() as u32,
                        start + crossings.len() as u32,
                        reporting.len() as u32,
                    ]);
                }
            }
            let pipe = params.pipe.map_or(PipeBlock::default(), |p| PipeBlock {
                radius: p.radius,
                _pad: 0.0,
                axis: p.axis,
            });
            // the route's pieces and knots (src/route.rs `gpu_entries`)
            let route = params
                .route
                .as_ref()
                .map_or(RouteBlock::default(), |route| {
                    let first_piece = df64_table.len() as u32;
                    df64_table.extend(route.gpu_entries());
                    let (profile, knots, profile_params) = match &route.profile {
                        Profile::Constant(r) => (PROFILE_CONSTANT, 0, [*r as f32, 0.0, 0.0, 0.0]),
                        Profile::Table(k) => (PROFILE_TABLE, k.len() as u32, [0.0; 4]),
                        Profile::Hourglass {
                            radius,
                            throat,
                            centre,
                            length,
                        } => (
                            PROFILE_HOURGLASS,
                            0,
                            [*radius, *throat, *centre, *length].map(|x| x as f32),
                        ),
                    };
                    RouteBlock {
                        first_piece,
                        pieces: route.piece_count() as u32,
                        profile,
                        knots,
                        profile_params,
                        robot: r as u32,
                        ..RouteBlock::default()
                    }
                });
            let friction = params
                .friction
                .unwrap_or(Friction::isotropic(params.mu_static, params.mu_kinetic));
            robots.push(RobotTable {
                node_start: robot.robot_node_start,
                node_count: robot.node_count,
                tracked_node: robot.tracked_node,
                flags,
                stretch_colours,
                stretch_colour_count,
                bend_colours,
                bend_colour_count,
                spring_colours,
                spring_colour_count,
                hoop_start: robot.hoops.start,
                hoop_count: robot.hoops.end - robot.hoops.start,
                chamber_start: robot.chambers.start,
                chamber_count,
                ring_start,
                ring_size,
                node_rings,
                gravity: params.gravity,
                contact_radius: params.contact_radius,
                bend_iterations: params.bend_iterations.max(1),
                ground_drag: params.ground_drag,
                // cpu::finalize's expression, in f32
                velocity_scale: (1.0f32 - params.damping * h as f32).max(0.0) / h as f32,
                friction,
                pipe,
                actuation,
                route,
                sensor_table,
                // the CPU forms the step from the f32 substep it steps with
                stroke_step: stroke_step(params.control.min_stroke_time, h as f32 as f64),
                cable_count: robot.cable_count() as u32,
                strand_passes: params.strand_passes,
                _pad_cables2: [0; 2],
            });
        }
        let trig = df64_table.len() as u32;
        df64_table.extend(trig_table());
        let mut hoops = vec![Hoop::default(); model.hoops.len()];
        for robot in &model.robots {
            let wave = &robot.params.wave;
            for k in robot.hoops.start as usize..robot.hoops.end as usize {
                let hoop = &model.hoops[k];
                if hoop.path_len > MAX_HOOP_PATH {
                    return Err(GpuError::LimitsExceeded {
                        what: format!("nodes on the path of hoop {k}"),
                        needed: hoop.path_len as u64,
                        available: MAX_HOOP_PATH as u64,
                    });
                }
                if hoop.path_len < 2 {
                    return Err(GpuError::Mismatch(format!(
                        "hoop {k}: a cable path needs at least 2 nodes, it has {}",
                        hoop.path_len
                    )));
                }
                // cam::TravellingWave::phase: s z / lambda, as the CPU evaluates it.
                let offset = wave.direction.sign() * hoop.axial_position as f64 / wave.wavelength();
                hoops[k] = Hoop {
                    path_start: hoop.path_start,
                    path_len: hoop.path_len,
                    flags: if hoop.closed { HOOP_CLOSED } else { 0 }
                        | if hoop.failed { HOOP_FAILED } else { 0 }
                        | if hoop.cable { HOOP_CABLE } else { 0 },
                    rest_perimeter: hoop.rest_perimeter,
                    max_shortening: hoop.max_shortening,
                    compliance: hoop.compliance,
                    phase_offset: fixed_cycles(offset),
                };
            }
        }
        Ok(PackedBatch {
            globals: Globals {
                total_nodes: total_nodes as u32,
                robot_count: model.robots.len() as u32,
                substeps,
                dispatch_width: dispatch_width.max(1),
                h: h as f32,
                trig_table: trig,
                opaque_zero: 0,
                chunk_flags: super::layout::CHUNK_FIRST | super::layout::CHUNK_LAST,
            },
            distance: padded(distance),
            bends: padded(model.bend.clone()),
            hoops: padded(hoops),
            robots: padded(robots),
            colours: padded(colours),
            node_lists: padded(node_lists),
            chambers: padded(model.chambers.clone()),
            df64_table,
            total_stretch: stretch_count,
            sensor_report_entries: if sensing {
                2 * total_rings + model.hoops.len() as u32
            } else {
                0
            },
        })
    }

    /// Bytes of every storage buffer of this batch, in binding order
    /// (`nodes` .. `bend_lambda`; the frame reports without their read-backs).
    pub fn storage_bytes(&self) -> [(&'static str, u64); STORAGE_BUFFER_COUNT] {
        use std::mem::size_of_val;
        let nodes = 4 * 16 * self.globals.total_nodes.max(1) as u64;
        let robots = self.globals.robot_count.max(1) as u64;
        let hoops = size_of_val(self.hoops.as_slice()) as u64;
        [
            ("nodes", nodes),
            ("distance", size_of_val(self.distance.as_slice()) as u64),
            ("bends", size_of_val(self.bends.as_slice()) as u64),
            ("hoops", hoops),
            ("robots", size_of_val(self.robots.as_slice()) as u64),
            ("colours", size_of_val(self.colours.as_slice()) as u64),
            (
                "robot-frames",
                robots * std::mem::size_of::<RobotFrame>() as u64,
            ),
            (
                "hoop-frames",
                (self.hoops.len() * std::mem::size_of::<HoopFrame>()) as u64,
            ),
            ("node-lists", size_of_val(self.node_lists.as_slice()) as u64),
            ("chambers", size_of_val(self.chambers.as_slice()) as u64),
            ("df64-table", size_of_val(self.df64_table.as_slice()) as u64),
            ("chain-scratch", self.chain_scratch_bytes()),
            ("commands", 8 * self.hoops.len() as u64),
            ("sensors", self.sensors_bytes()),
            ("bend-lambda", 4 * self.bends.len() as u64),
        ]
    }

    /// Bytes of `sensors`: the per-node accumulators and the report (one
    /// vec4 when no robot senses).
    pub fn sensors_bytes(&self) -> u64 {
        if self.sensor_report_entries == 0 {
            16
        } else {
            16 * (self.globals.total_nodes as u64 + self.sensor_report_entries as u64)
        }
    }

    /// Bytes of the sensor report, read back with every frame (0 when no
    /// robot senses).
    pub fn sensor_report_bytes(&self) -> u64 {
        16 * self.sensor_report_entries as u64
    }

    /// Bytes of `chain_scratch`: two vec4 per stretch constraint (at least one).
    pub fn chain_scratch_bytes(&self) -> u64 {
        2 * 16 * (self.total_stretch as u64).max(1)
    }

    /// Device bytes the batch holds: every buffer, the uniform and the two
    /// read-backs of the frame reports included (what [`GpuBuffers::new`]
    /// allocates).
    pub fn device_bytes(&self) -> u64 {
        let storage = self.storage_bytes();
        let reports = storage[6].1 + storage[7].1 + self.sensor_report_bytes();
        storage.iter().map(|(_, b)| b).sum::<u64>()
            + std::mem::size_of::<Globals>() as u64
            + 2 * reports
    }
}

/// `(4 * total_nodes,)` vec4: positions + inverse mass, displacements,
/// position residuals, velocities, from a host state.
pub fn pack_nodes(model: &Model, state: &State) -> Vec<[f32; 4]> {
    let n = model.node_count();
    let mut nodes = Vec::with_capacity(4 * n.max(1));
    nodes.extend(
        state
            .position
            .iter()
            .zip(&model.inv_mass)
            .map(|(p, &w)| [p[0], p[1], p[2], w]),
    );
    for field in [
        &state.displacement,
        &state.position_residual,
        &state.velocity,
    ] {
        nodes.extend(field.iter().map(|v| [v[0], v[1], v[2], 0.0]));
    }
    if nodes.is_empty() {
        nodes.push([0.0; 4]);
    }
    nodes
}

/// `(robots,)` robot frames carrying the substep counter `step`.
pub fn pack_robot_frames(state: &State) -> Vec<RobotFrame> {
    let step = state.step;
    let frame = RobotFrame {
        step: [step as u32, (step >> 32) as u32],
        finite: 1,
        ..RobotFrame::default()
    };
    let mut frames = vec![frame; state.origin.len().max(1)];
    // each origin's offset from its build frame, in whole quanta (the
    // re-centring moves it by whole quanta only, src/cpu/mod.rs `recentre`)
    for (f, (o, o0)) in frames
        .iter_mut()
        .zip(state.origin.iter().zip(&state.frame_origin))
    {
        for axis in 0..2 {
            f.route_quanta[axis] = ((o[axis] - o0[axis]) / RECENTRE_QUANTUM as f64).round() as i32;
        }
    }
    frames
}

/// `(total_hoops,)` hoop frames with the state's last tensions and the
/// control's targets (they are the next substep's previous targets;
/// `None`: slack, as `Control::slack`).
pub fn pack_hoop_frames(state: &State, control: Option<&Control>) -> Vec<HoopFrame> {
    let mut frames: Vec<HoopFrame> = state
        .hoop_tension
        .iter()
        .zip(&state.hoop_shortening)
        .enumerate()
        .map(|(k, (&tension, &shortening))| HoopFrame {
            tension,
            shortening,
            target_length: control
                .and_then(|c| c.hoop_target.get(k).copied())
                .unwrap_or(f32::INFINITY),
            activation: state.hoop_activation.get(k).copied().unwrap_or(0.0),
            ..HoopFrame::default()
        })
        .collect();
    if frames.is_empty() {
        frames.push(HoopFrame::default());
    }
    frames
}

/// The device buffers of one batch.
#[derive(Debug)]
pub struct GpuBuffers {
    /// Binding 0: one [`Globals`].
    pub globals: wgpu::Buffer,
    /// Binding 1: `(4 * total_nodes,)` vec4 f32.
    pub nodes: wgpu::Buffer,
    /// Binding 2: `(total_stretch + total_springs,)` distance constraints.
    pub distance: wgpu::Buffer,
    /// Binding 3: `(total_bend,)` bend constraints.
    pub bends: wgpu::Buffer,
    /// Binding 4: `(total_hoops,)` hoops.
    pub hoops: wgpu::Buffer,
    /// Binding 5: `(robots,)` robot tables.
    pub robots: wgpu::Buffer,
    /// Binding 6: `(total_colours,)` colour ranges.
    pub colours: wgpu::Buffer,
    /// Binding 7: `(robots,)` robot frames.
    pub robot_frames: wgpu::Buffer,
    /// Binding 8: `(total_hoops,)` hoop frames.
    pub hoop_frames: wgpu::Buffer,
    /// Binding 9: `(total_listed,)` node lists.
    pub node_lists: wgpu::Buffer,
    /// Binding 10: `(total_chambers,)` volume chambers.
    pub chambers: wgpu::Buffer,
    /// Binding 11: `(total_df64,)` df64 tables.
    pub df64_table: wgpu::Buffer,
    /// Binding 12: `(2 * total_stretch,)` strand-chain scratch.
    pub chain_scratch: wgpu::Buffer,
    /// Binding 13: `(total_hoops,)` actuator commands.
    pub commands: wgpu::Buffer,
    /// Binding 14: per-node contact force accumulators, then the sensor report.
    pub sensors: wgpu::Buffer,
    /// Binding 15: `(total_bend,)` bend multipliers.
    pub bend_lambda: wgpu::Buffer,
    /// Two read-back buffers, each `robot_frames`, `hoop_frames`, then
    /// the sensor report.
    pub readback: [wgpu::Buffer; 2],
    /// Byte offset of the sensor report in `sensors`.
    pub sensor_report_offset: u64,
    /// Bytes of the sensor report (0: nothing to read back).
    pub sensor_report_bytes: u64,
    /// Bytes of `robot_frames`.
    pub robot_frames_bytes: u64,
    /// Bytes of `hoop_frames`.
    pub hoop_frames_bytes: u64,
}

fn storage_init<T: Pod>(
    ctx: &GpuContext,
    name: &str,
    data: &[T],
    extra: wgpu::BufferUsages,
) -> Result<wgpu::Buffer, GpuError> {
    let bytes = std::mem::size_of_val(data) as u64;
    GpuContext::check_limit(
        &format!("storage buffer binding size of `{name}` (bytes)"),
        bytes,
        ctx.limits.max_storage_buffer_binding_size,
    )?;
    GpuContext::check_limit(
        &format!("buffer size of `{name}` (bytes)"),
        bytes,
        ctx.limits.max_buffer_size,
    )?;
    Ok(ctx
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&format!("braidworm:{name}:buffer")),
            contents: bytemuck::cast_slice(data),
            usage: wgpu::BufferUsages::STORAGE | extra,
        }))
}

impl GpuBuffers {
    /// Creates and fills every buffer of a batch.
    pub fn new(
        ctx: &GpuContext,
        packed: &PackedBatch,
        nodes: &[[f32; 4]],
        robot_frames: &[RobotFrame],
        hoop_frames: &[HoopFrame],
    ) -> Result<Self, GpuError> {
        let copy = wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
        let globals = ctx
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("braidworm:globals:buffer"),
                contents: bytemuck::bytes_of(&packed.globals),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
        let nodes = storage_init(ctx, "nodes", nodes, copy)?;
        let distance = storage_init(
            ctx,
            "distance",
            &packed.distance,
            wgpu::BufferUsages::empty(),
        )?;
        let bends = storage_init(ctx, "bends", &packed.bends, wgpu::BufferUsages::empty())?;
        let hoops = storage_init(ctx, "hoops", &packed.hoops, wgpu::BufferUsages::empty())?;
        let robots = storage_init(ctx, "robots", &packed.robots, wgpu::BufferUsages::empty())?;
        let none = wgpu::BufferUsages::empty();
        let colours = storage_init(ctx, "colours", &packed.colours, none)?;
        let node_lists = storage_init(ctx, "node-lists", &packed.node_lists, none)?;
        let chambers = storage_init(ctx, "chambers", &packed.chambers, none)?;
        let df64_table = storage_init(ctx, "df64-table", &packed.df64_table, none)?;
        let scratch = vec![[0.0f32; 4]; (packed.chain_scratch_bytes() / 16) as usize];
        let chain_scratch = storage_init(ctx, "chain-scratch", &scratch, none)?;
        let robot_frames_buffer = storage_init(ctx, "robot-frames", robot_frames, copy)?;
        let hoop_frames_buffer = storage_init(ctx, "hoop-frames", hoop_frames, copy)?;
        let wave =
            vec![[HoopCommand::WAVE.activation, HoopCommand::WAVE.wave_gain]; packed.hoops.len()];
        let commands = storage_init(ctx, "commands", &wave, copy)?;
        let sensors = storage_init(
            ctx,
            "sensors",
            &vec![[0.0f32; 4]; (packed.sensors_bytes() / 16) as usize],
            copy,
        )?;
        let bend_lambda =
            storage_init(ctx, "bend-lambda", &vec![0.0f32; packed.bends.len()], none)?;
        let robot_frames_bytes = std::mem::size_of_val(robot_frames) as u64;
        let hoop_frames_bytes = std::mem::size_of_val(hoop_frames) as u64;
        let sensor_report_bytes = packed.sensor_report_bytes();
        let readback = [0, 1].map(|i| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("braidworm:frames-readback-{i}:buffer")),
                size: robot_frames_bytes + hoop_frames_bytes + sensor_report_bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        Ok(GpuBuffers {
            globals,
            nodes,
            distance,
            bends,
            hoops,
            robots,
            colours,
            node_lists,
            chambers,
            df64_table,
            chain_scratch,
            commands,
            sensors,
            bend_lambda,
            robot_frames: robot_frames_buffer,
            hoop_frames: hoop_frames_buffer,
            readback,
            sensor_report_offset: 16 * packed.globals.total_nodes as u64,
            sensor_report_bytes,
            robot_frames_bytes,
            hoop_frames_bytes,
        })
    }

    /// Bytes of device memory held by the batch (every buffer, read-back included).
    pub fn device_bytes(&self) -> u64 {
        [
            &self.globals,
            &self.nodes,
            &self.distance,
            &self.bends,
            &self.hoops,
            &self.robots,
            &self.colours,
            &self.node_lists,
            &self.chambers,
            &self.df64_table,
            &self.chain_scratch,
            &self.commands,
            &self.sensors,
            &self.bend_lambda,
            &self.robot_frames,
            &self.hoop_frames,
            &self.readback[0],
            &self.readback[1],
        ]
        .iter()
        .map(|b| b.size())
        .sum()
    }

    /// The bind group of every kernel.
    pub fn bind_group(&self, ctx: &GpuContext, layout: &wgpu::BindGroupLayout) -> wgpu::BindGroup {
        use super::kernels::binding;
        fn entry(binding: u32, buffer: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
            wgpu::BindGroupEntry {
                binding,
                resource: buffer.as_entire_binding(),
            }
        }
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("braidworm:batch:bind-group"),
            layout,
            entries: &[
                entry(binding::GLOBALS, &self.globals),
                entry(binding::NODES, &self.nodes),
                entry(binding::DISTANCE, &self.distance),
                entry(binding::BENDS, &self.bends),
                entry(binding::HOOPS, &self.hoops),
                entry(binding::ROBOTS, &self.robots),
                entry(binding::COLOURS, &self.colours),
                entry(binding::NODE_LISTS, &self.node_lists),
                entry(binding::CHAMBERS, &self.chambers),
                entry(binding::DF64_TABLE, &self.df64_table),
                entry(binding::CHAIN_SCRATCH, &self.chain_scratch),
                entry(binding::COMMANDS, &self.commands),
                entry(binding::SENSORS, &self.sensors),
                entry(binding::BEND_LAMBDA, &self.bend_lambda),
                entry(binding::ROBOT_FRAMES, &self.robot_frames),
                entry(binding::HOOP_FRAMES, &self.hoop_frames),
            ],
        })
    }
}
