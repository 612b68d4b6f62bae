//! The device buffers of a batch and their packing from a [`Model`].
//!
//! | binding | buffer | shape | contents |
//! |---|---|---|---|
//! | 0 | `globals` | one [`Globals`] | node count, robots, substeps, h |
//! | 1 | `nodes` | `(4 * total_nodes,)` vec4 f32 | positions xyz + inverse mass, then the substep's displacements, then the positions' rounding residuals, then velocities (robot-local) |
//! | 2 | `distance` | `(total_stretch + total_springs,)` [`DistanceConstraint`] | stretch constraints, then return springs |
//! | 3 | `bends` | `(total_bend,)` [`BendConstraint`] | strand bend constraints |
//! | 4 | `hoops` | `(total_hoops,)` [`Hoop`] | hoop actuators |
//! | 5 | `robots` | `(robots,)` [`RobotTable`] | offsets and parameters |
//! | 6 | `words` | `(total_words,)` u32 | colour ranges (start, end pairs), hoop paths, rings and volume chambers of hydrostatic robots, waveform tables and the trigonometric table (df64 as f32 bits) |
//! | 7 | `robot_frames` | `(robots,)` [`RobotFrame`] | frame reports and substep counters |
//! | 8 | `hoop_frames` | `(total_hoops,)` [`HoopFrame`] | hoop reports |
//!
//! plus two read-back buffers of `robot_frames` + `hoop_frames` (a frame
//! is read while the next one runs). An empty array is padded to one
//! element (a zero-sized binding is invalid); the padding is never read.

use super::context::GpuContext;
use super::layout::{
    df64, fixed_cycles, trig_table as trig_table_words, BendConstraint, DistanceConstraint,
    Globals, Hoop, HoopFrame, RobotFrame, RobotTable, HOOP_CLOSED, HOOP_FAILED, MAX_HOOP_PATH,
    MAX_VOLUME_RINGS, ROBOT_GROUND, ROBOT_LAG, ROBOT_PIPE, ROBOT_PUSH, ROBOT_SETAE, WAVEFORM_CAM,
    WAVEFORM_SINE, WAVEFORM_TABLE,
};
use super::GpuError;
use crate::cam::Waveform;
use crate::control::{response_lag, Control};
use crate::model::{HoopMode, Model};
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
    /// `(total_words,)`.
    pub words: Vec<u32>,
}

fn push_colours(words: &mut Vec<u32>, colours: &[Range<u32>], shift: u32) -> (u32, u32) {
    let start = words.len() as u32;
    for c in colours {
        words.push(c.start + shift);
        words.push(c.end + shift);
    }
    (start, colours.len() as u32)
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
        let stretch_count = model.stretch.len() as u32;
        let mut distance: Vec<DistanceConstraint> = model
            .stretch
            .iter()
            .chain(&model.springs)
            .map(|c| DistanceConstraint {
                a: c.a,
                b: c.b,
                rest_length: c.rest_length,
                compliance: c.compliance,
            })
            .collect();
        let mut bends: Vec<BendConstraint> = model
            .bend
            .iter()
            .map(|c| BendConstraint {
                a: c.a,
                b: c.b,
                c: c.c,
                rest_sagitta: c.rest_sagitta,
                compliance: c.compliance,
            })
            .collect();
        let mut words: Vec<u32> = Vec::new();
        let mut robots = Vec::with_capacity(model.robots.len());
        let mut tables: Vec<(usize, Vec<f64>)> = Vec::new();
        for (r, robot) in model.robots.iter().enumerate() {
            let (stretch_colours, stretch_colour_count) =
                push_colours(&mut words, &robot.stretch_colours, 0);
            let (bend_colours, bend_colour_count) =
                push_colours(&mut words, &robot.bend_colours, 0);
            let (spring_colours, spring_colour_count) =
                push_colours(&mut words, &robot.spring_colours, stretch_count);
            let params = &robot.params;
            let mut cam = [[0.0f32; 2]; 4];
            let waveform = match &params.wave.waveform {
                Waveform::Cam { arm_ratio } => {
                    let r = *arm_ratio;
                    cam = [
                        df64(1.0 + r * r),
                        df64(2.0 * r),
                        df64((1.0 + r) / (2.0 * r)),
                        df64(1.0 / (2.0 * r)),
                    ];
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
                    tables.push((r, samples.clone()));
                    WAVEFORM_TABLE
                }
            };
            let ramp_rate = if params.actuation_ramp > 0.0 {
                df64(h / params.actuation_ramp)
            } else {
                [0.0; 2]
            };
            // the CPU forms the lag from the f32 substep it steps with
            let lag = response_lag(params.hoop_response_time, h as f32 as f64);
            let mut flags = 0;
            for (on, flag) in [
                (params.ground, ROBOT_GROUND),
                (params.pipe.is_some(), ROBOT_PIPE),
                (params.friction.is_some(), ROBOT_SETAE),
                (params.hoop_mode == HoopMode::Push, ROBOT_PUSH),
                (lag < 1.0, ROBOT_LAG),
            ] {
                if on {
                    flags |= flag;
                }
            }
            // rings and chambers of a hydrostatic robot
            let chambers =
                &model.chambers[robot.chambers.start as usize..robot.chambers.end as usize];
            let (mut ring_start, mut ring_size) = (0, 0);
            let (mut chamber_start, chamber_count) = (0, chambers.len() as u32);
            let mut node_rings = 0;
            if !chambers.is_empty() {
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
                ring_start = words.len() as u32;
                ring_size = size as u32;
                for ring in &robot.rings {
                    words.extend_from_slice(ring);
                }
                node_rings = words.len() as u32;
                let mut table = vec![super::layout::NOT_ON_A_RING; robot.node_count as usize];
                for (i, ring) in robot.rings.iter().enumerate() {
                    for (j, &node) in ring.iter().enumerate() {
                        table[(node - robot.robot_node_start) as usize] =
                            (i as u32) << 8 | j as u32;
                    }
                }
                words.extend_from_slice(&table);
                chamber_start = words.len() as u32;
                for c in chambers {
                    words.extend_from_slice(&[
                        c.first_ring,
                        c.last_ring,
                        c.rest_volume.to_bits(),
                        c.compliance.to_bits(),
                    ]);
                }
            }
            let (pipe_radius, pipe_axis) =
                params.pipe.map_or((0.0, [0.0; 2]), |p| (p.radius, p.axis));
            let friction = params.friction.unwrap_or(crate::model::Friction::isotropic(
                params.mu_static,
                params.mu_kinetic,
            ));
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
                gravity: params.gravity,
                contact_radius: params.contact_radius,
                mu_static: friction.static_forward,
                mu_kinetic: friction.kinetic_forward,
                damping: params.damping,
                waveform,
                table_start: 0,
                table_len: 0,
                cycles_per_step: fixed_cycles(params.wave.frequency * h),
                cam_a: cam[0],
                cam_b: cam[1],
                cam_d: cam[2],
                cam_e: cam[3],
                ramp_rate,
                response_lag: lag,
                chamber_start,
                chamber_count,
                ring_start,
                ring_size,
                pipe_radius,
                pipe_axis,
                mu_static_backward: friction.static_backward,
                mu_static_lateral: friction.static_lateral,
                mu_kinetic_backward: friction.kinetic_backward,
                mu_kinetic_lateral: friction.kinetic_lateral,
                node_rings,
                _pad: 0,
            });
        }
        let paths_base = words.len() as u32;
        words.extend_from_slice(&model.hoop_nodes);
        for (r, samples) in tables {
            robots[r].table_start = words.len() as u32;
            robots[r].table_len = samples.len() as u32;
            for &sample in &samples {
                let [hi, lo] = df64(sample);
                words.push(hi.to_bits());
                words.push(lo.to_bits());
            }
        }
        let trig_table = words.len() as u32;
        words.extend(trig_table_words());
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
                    path_start: paths_base + hoop.path_start,
                    path_len: hoop.path_len,
                    flags: if hoop.closed { HOOP_CLOSED } else { 0 }
                        | if hoop.failed { HOOP_FAILED } else { 0 },
                    rest_perimeter: hoop.rest_perimeter,
                    max_shortening: hoop.max_shortening,
                    compliance: hoop.compliance,
                    phase_offset: fixed_cycles(offset),
                };
            }
        }
        // zero-sized bindings are invalid: pad empty arrays (never read)
        if distance.is_empty() {
            distance.push(DistanceConstraint::default());
        }
        if bends.is_empty() {
            bends.push(BendConstraint::default());
        }
        if hoops.is_empty() {
            hoops.push(Hoop::default());
        }
        if words.is_empty() {
            words.push(0);
        }
        if robots.is_empty() {
            robots.push(RobotTable::default());
        }
        Ok(PackedBatch {
            globals: Globals {
                total_nodes: total_nodes as u32,
                robot_count: model.robots.len() as u32,
                substeps,
                dispatch_width: dispatch_width.max(1),
                h: h as f32,
                trig_table,
                opaque_zero: 0,
                chunk_flags: super::layout::CHUNK_FIRST | super::layout::CHUNK_LAST,
            },
            distance,
            bends,
            hoops,
            robots,
            words,
        })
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
pub fn pack_robot_frames(robots: usize, step: u64) -> Vec<RobotFrame> {
    let frame = RobotFrame {
        step: [step as u32, (step >> 32) as u32],
        finite: 1,
        ..RobotFrame::default()
    };
    vec![frame; robots.max(1)]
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
            activation: control
                .and_then(|c| c.hoop_activation.get(k).copied())
                .unwrap_or(0.0),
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
    /// Binding 6: `(total_words,)` u32.
    pub words: wgpu::Buffer,
    /// Binding 7: `(robots,)` robot frames.
    pub robot_frames: wgpu::Buffer,
    /// Binding 8: `(total_hoops,)` hoop frames.
    pub hoop_frames: wgpu::Buffer,
    /// Two read-back buffers, each `robot_frames` then `hoop_frames`.
    pub readback: [wgpu::Buffer; 2],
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
        let words = storage_init(ctx, "words", &packed.words, wgpu::BufferUsages::empty())?;
        let robot_frames_buffer = storage_init(ctx, "robot-frames", robot_frames, copy)?;
        let hoop_frames_buffer = storage_init(ctx, "hoop-frames", hoop_frames, copy)?;
        let robot_frames_bytes = std::mem::size_of_val(robot_frames) as u64;
        let hoop_frames_bytes = std::mem::size_of_val(hoop_frames) as u64;
        let readback = [0, 1].map(|i| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(&format!("braidworm:frames-readback-{i}:buffer")),
                size: robot_frames_bytes + hoop_frames_bytes,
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
            words,
            robot_frames: robot_frames_buffer,
            hoop_frames: hoop_frames_buffer,
            readback,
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
            &self.words,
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
                entry(binding::WORDS, &self.words),
                entry(binding::ROBOT_FRAMES, &self.robot_frames),
                entry(binding::HOOP_FRAMES, &self.hoop_frames),
            ],
        })
    }
}
