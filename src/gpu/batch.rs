//! [`GpuBatch`]: a batch of robots on the GPU, stepped a frame per dispatch.
//!
//! A frame is one command buffer: the frame kernel, then copies of the
//! small `robot_frames` and `hoop_frames` buffers (and, for a batch with
//! sensing robots, the sensor report: a few vec4 per ring and hoop) into
//! one of two read-back buffers. [`GpuBatch::step_frames`] keeps one frame in flight: it
//! submits frame k + 1 before it reads frame k back, so the device never
//! waits on the host. Nothing in that path creates a buffer, pipeline or
//! bind group. Node positions stay on the device; [`GpuBatch::download_state`]
//! reads them only for snapshots, rendering or tests.
//!
//! **Chunks.** llvmpipe (lavapipe) ends every loop of a shader invocation
//! once the invocation has run 65535 loop iterations in all (gallivm's
//! `LP_MAX_TGSI_LOOP_ITERATIONS`, shared by every loop of the shader), so a
//! long frame of a big or hydrostatic robot would silently stop its loops
//! mid-frame. On a software adapter a frame is therefore split into
//! chunks of at most [`chunk_substeps`] substeps, one dispatch each
//! (`Globals::chunk_flags` tell the kernel which one begins and which one
//! ends the frame, so frame accumulators, the contact count and the report
//! still cover the whole frame). Hardware adapters run a frame in one dispatch.
//!
//! The host keeps each robot's world origin in f64 and adds the whole
//! quanta of [`RECENTRE_QUANTUM`] that the GPU reports after re-centring,
//! exactly as `cpu::recentre` moves it.

use super::buffers::{pack_hoop_frames, pack_nodes, pack_robot_frames, GpuBuffers, PackedBatch};
use super::context::GpuContext;
use super::kernels::{DisplacementPreference, DisplacementStore, GpuKernels};
use super::layout::{Globals, HoopFrame, RobotFrame, CHUNK_FIRST, CHUNK_LAST};
use super::GpuError;
use crate::control::Control;
use crate::controller::HoopCommand;
use crate::metrics::{FrameSample, RouteSample};
use crate::model::{Model, RobotInfo};
use crate::sensors::SensorReport;
use crate::state::{State, RECENTRE_QUANTUM};
use std::sync::{Arc, Mutex};

type MapSlot = Arc<Mutex<Option<Result<(), wgpu::BufferAsyncError>>>>;

/// A batch of robots stepped on the GPU.
pub struct GpuBatch {
    ctx: Arc<GpuContext>,
    kernels: Arc<GpuKernels>,
    buffers: GpuBuffers,
    bind_group: wgpu::BindGroup,
    /// Workgroups of the dispatch grid (x, y).
    dispatch: [u32; 2],
    /// The batch's robots (for frame samples).
    robots: Vec<RobotInfo>,
    /// `(robots,)` mass of each robot's free nodes, kg (as `FrameSample::finish` sums it).
    mass: Vec<f64>,
    /// `(robots,)` world origin of each robot, m (f64).
    origin: Vec<[f64; 3]>,
    /// `(robots,)` the world point of each robot's route build frame, m
    /// (`State::frame_origin`: a route's centreline is relative to it).
    frame_origin: Vec<[f64; 3]>,
    /// Substeps taken.
    step: u64,
    substeps: u32,
    /// Substeps per dispatch (a frame is `substeps.div_ceil(chunk)` dispatches).
    chunk: u32,
    /// The uniform constants as uploaded (rewritten per chunk).
    globals: Globals,
    h: f64,
    total_nodes: usize,
    total_hoops: usize,
    /// The last frame reports read back.
    robot_reports: Vec<RobotFrame>,
    hoop_reports: Vec<HoopFrame>,
    /// The last sensor report read back (empty when no robot senses).
    sensor_report: SensorReport,
    /// `(robots + 1,)` each robot's first global ring (`SensorMap::ring_start`).
    ring_start: Vec<usize>,
    /// The commands on the device.
    commands: Vec<HoopCommand>,
    map_slots: [MapSlot; 2],
    /// Where the frame kernel keeps the substep's displacements.
    displacements: DisplacementStore,
    /// The frame kernel for it.
    frame_kernel: wgpu::ComputePipeline,
}

impl std::fmt::Debug for GpuBatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuBatch")
            .field("robots", &self.robots.len())
            .field("nodes", &self.total_nodes)
            .field("step", &self.step)
            .finish_non_exhaustive()
    }
}

impl GpuBatch {
    /// Uploads `model` in `state` to the device, for substep `h` (s) and
    /// `substeps` substeps per frame (one dispatch); the displacements where
    /// `BRAIDWORM_GPU_DISPLACEMENTS` puts them ([`DisplacementPreference`];
    /// unset: `auto`, workgroup memory on a hardware adapter where the
    /// robots fit).
    pub fn new(
        ctx: Arc<GpuContext>,
        kernels: Arc<GpuKernels>,
        model: &Model,
        state: &State,
        h: f64,
        substeps: u32,
    ) -> Result<Self, GpuError> {
        let preference = DisplacementPreference::from_env()?;
        Self::with_displacements(ctx, kernels, model, state, h, substeps, preference)
    }

    /// [`Self::new`] with the displacements' store chosen by `preference`
    /// ([`DisplacementStore::choose`]).
    pub fn with_displacements(
        ctx: Arc<GpuContext>,
        kernels: Arc<GpuKernels>,
        model: &Model,
        state: &State,
        h: f64,
        substeps: u32,
        preference: DisplacementPreference,
    ) -> Result<Self, GpuError> {
        check_state(model, state)?;
        let largest = model.robots.iter().map(|r| r.node_count).max().unwrap_or(0);
        let displacements = DisplacementStore::choose(&ctx, largest, preference);
        let frame_kernel = kernels.frame_for(&ctx, displacements)?;
        let robots = model.robots.len();
        let per_dim = ctx.limits.max_compute_workgroups_per_dimension.max(1);
        GpuContext::check_limit(
            "robots in one dispatch (workgroups)",
            robots as u64,
            per_dim as u64 * per_dim as u64,
        )?;
        let width = (robots as u32).clamp(1, per_dim);
        let height = (robots as u32).div_ceil(width).max(1);
        let packed = PackedBatch::pack(model, h, substeps, width)?;
        let buffers = GpuBuffers::new(
            &ctx,
            &packed,
            &pack_nodes(model, state),
            &pack_robot_frames(state),
            &pack_hoop_frames(state, None),
        )?;
        let bind_group = buffers.bind_group(&ctx, &kernels.bind_group_layout);
        ctx.take_error()?;
        let mass = model
            .robots
            .iter()
            .map(|robot| crate::metrics::reduce::free_mass(&model.inv_mass[robot.nodes()]))
            .collect();
        let chunk = if ctx.info.device_type == wgpu::DeviceType::Cpu {
            chunk_substeps(model).min(substeps).max(1)
        } else {
            substeps.max(1)
        };
        Ok(GpuBatch {
            ctx,
            kernels,
            buffers,
            bind_group,
            dispatch: [width, if robots == 0 { 0 } else { height }],
            robots: model.robots.clone(),
            mass,
            origin: state.origin.clone(),
            frame_origin: state.frame_origin.clone(),
            step: state.step,
            substeps,
            chunk,
            globals: packed.globals,
            h,
            total_nodes: model.node_count(),
            total_hoops: model.hoops.len(),
            robot_reports: vec![RobotFrame::default(); robots],
            hoop_reports: vec![HoopFrame::default(); model.hoops.len()],
            sensor_report: SensorReport {
                entries: vec![[0.0; 4]; (packed.sensor_report_bytes() / 16) as usize],
            },
            ring_start: crate::sensors::SensorMap::new(model).ring_start,
            commands: vec![HoopCommand::WAVE; model.hoops.len()],
            map_slots: [Arc::new(Mutex::new(None)), Arc::new(Mutex::new(None))],
            displacements,
            frame_kernel,
        })
    }

    /// Where the frame kernel keeps the substep's displacements.
    pub fn displacements(&self) -> DisplacementStore {
        self.displacements
    }

    /// The device context.
    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
    }

    /// The batch's `nodes` storage buffer, `(4 * total_nodes,)` vec4 f32:
    /// its first `total_nodes` entries are the robot-local positions xyz
    /// (+ inverse mass in w), as [`super::buffers`] lays it out. The renderer
    /// binds it directly (no copy of the mesh to the host).
    pub fn node_buffer(&self) -> &wgpu::Buffer {
        &self.buffers.nodes
    }

    /// Substeps taken.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// `(robots,)` world origins, m.
    pub fn origins(&self) -> &[[f64; 3]] {
        &self.origin
    }

    /// Device memory held by the batch, bytes (every buffer).
    pub fn device_bytes(&self) -> u64 {
        self.buffers.device_bytes()
    }

    /// The dispatch grid (workgroups along x and y).
    pub fn dispatch_grid(&self) -> [u32; 2] {
        self.dispatch
    }

    /// The last robot reports read back.
    pub fn robot_reports(&self) -> &[RobotFrame] {
        &self.robot_reports
    }

    /// The last hoop reports read back.
    pub fn hoop_reports(&self) -> &[HoopFrame] {
        &self.hoop_reports
    }

    /// The last sensor report read back with a frame (sensing robots'
    /// entries; empty when no robot of the batch senses).
    pub fn sensor_report(&self) -> &SensorReport {
        &self.sensor_report
    }

    /// Writes the actuators' commands for the next frames (`(total_hoops,)`;
    /// only when they changed: a few bytes per hoop, no node data).
    pub fn set_commands(&mut self, commands: &[HoopCommand]) -> Result<(), GpuError> {
        if commands.len() != self.total_hoops {
            return Err(GpuError::Mismatch(format!(
                "set_commands: {} commands for {} hoops",
                commands.len(),
                self.total_hoops
            )));
        }
        if commands == self.commands.as_slice() || commands.is_empty() {
            return Ok(());
        }
        let packed: Vec<[f32; 2]> = commands
            .iter()
            .map(|c| [c.activation, c.wave_gain])
            .collect();
        self.ctx
            .queue
            .write_buffer(&self.buffers.commands, 0, bytemuck::cast_slice(&packed));
        self.commands.copy_from_slice(commands);
        Ok(())
    }

    /// Replaces the device state (positions, displacements, residuals,
    /// velocities, hoop tensions, substep counter) and origins by `state`,
    /// and the hoops' last targets by `control`'s (`None`: slack).
    pub fn upload_state(
        &mut self,
        model: &Model,
        state: &State,
        control: Option<&Control>,
    ) -> Result<(), GpuError> {
        check_state(model, state)?;
        if model.node_count() != self.total_nodes || model.robots.len() != self.robots.len() {
            return Err(GpuError::Mismatch(
                "upload_state: the model is not the batch's model".into(),
            ));
        }
        let queue = &self.ctx.queue;
        queue.write_buffer(
            &self.buffers.nodes,
            0,
            bytemuck::cast_slice(&pack_nodes(model, state)),
        );
        queue.write_buffer(
            &self.buffers.robot_frames,
            0,
            bytemuck::cast_slice(&pack_robot_frames(state)),
        );
        queue.write_buffer(
            &self.buffers.hoop_frames,
            0,
            bytemuck::cast_slice(&pack_hoop_frames(state, control)),
        );
        queue.submit([]);
        self.origin = state.origin.clone();
        self.frame_origin = state.frame_origin.clone();
        self.step = state.step;
        self.ctx.take_error()
    }

    /// Reads the device state back into `state` (positions, displacements,
    /// residuals, velocities, origins, hoop tensions, substep counter).
    pub fn download_state(&self, state: &mut State) -> Result<(), GpuError> {
        let n = self.total_nodes;
        let bytes = self.buffers.nodes.size();
        let staging = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("braidworm:nodes-readback:buffer"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut encoder = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("braidworm:download:encoder"),
            });
        encoder.copy_buffer_to_buffer(&self.buffers.nodes, 0, &staging, 0, bytes);
        encoder.copy_buffer_to_buffer(
            &self.buffers.hoop_frames,
            0,
            &self.buffers.readback[0],
            self.buffers.robot_frames_bytes,
            self.buffers.hoop_frames_bytes,
        );
        let index = self.ctx.queue.submit([encoder.finish()]);
        let mut nodes = vec![[0.0f32; 4]; (bytes / 16) as usize];
        self.map_and_copy(
            &staging,
            index.clone(),
            bytemuck::cast_slice_mut(&mut nodes),
            0,
        )?;
        let mut hoops = vec![HoopFrame::default(); self.total_hoops.max(1)];
        self.map_and_copy(
            &self.buffers.readback[0],
            index,
            bytemuck::cast_slice_mut(&mut hoops),
            self.buffers.robot_frames_bytes,
        )?;
        let fields = [
            &mut state.position,
            &mut state.displacement,
            &mut state.position_residual,
            &mut state.velocity,
        ];
        for (f, field) in fields.into_iter().enumerate() {
            field.clear();
            field.extend(
                nodes[f * n..(f + 1) * n]
                    .iter()
                    .map(|&[x, y, z, _]| [x, y, z]),
            );
        }
        state.hoop_tension = hoops[..self.total_hoops]
            .iter()
            .map(|h| h.tension)
            .collect();
        state.hoop_shortening = hoops[..self.total_hoops]
            .iter()
            .map(|h| h.shortening)
            .collect();
        state.hoop_activation = hoops[..self.total_hoops]
            .iter()
            .map(|h| h.activation)
            .collect();
        state.origin = self.origin.clone();
        state.wall_peak_force = self.robot_reports[..self.robots.len()]
            .iter()
            .map(|r| r.peak_wall_force)
            .collect();
        state.step = self.step;
        Ok(())
    }

    /// Writes the last substep's hoop targets into `control` (a failed
    /// hoop's target is `f32::INFINITY`, as on the CPU).
    pub fn read_control(&self, model: &Model, control: &mut Control) {
        control.hoop_target.resize(self.total_hoops, f32::INFINITY);
        for (k, report) in self.hoop_reports.iter().take(self.total_hoops).enumerate() {
            let failed = model.hoops.get(k).is_some_and(|h| h.failed);
            control.hoop_target[k] = if failed {
                f32::INFINITY
            } else {
                report.target_length
            };
        }
    }

    /// Writes the actuators' activations after the last substep into
    /// `state` (from the frame's hoop reports: no node read-back).
    pub fn read_activation(&self, state: &mut State) {
        state.hoop_activation.clear();
        state.hoop_activation.extend(
            self.hoop_reports
                .iter()
                .take(self.total_hoops)
                .map(|h| h.activation),
        );
    }

    fn encode_frame(&self, encoder: &mut wgpu::CommandEncoder, pipeline: &wgpu::ComputePipeline) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("braidworm:frame:pass"),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        if self.dispatch[1] > 0 {
            pass.dispatch_workgroups(self.dispatch[0], self.dispatch[1], 1);
        }
    }

    fn encode_readback(&self, encoder: &mut wgpu::CommandEncoder, slot: usize) {
        let b = &self.buffers;
        encoder.copy_buffer_to_buffer(
            &b.robot_frames,
            0,
            &b.readback[slot],
            0,
            b.robot_frames_bytes,
        );
        encoder.copy_buffer_to_buffer(
            &b.hoop_frames,
            0,
            &b.readback[slot],
            b.robot_frames_bytes,
            b.hoop_frames_bytes,
        );
        if b.sensor_report_bytes > 0 {
            encoder.copy_buffer_to_buffer(
                &b.sensors,
                b.sensor_report_offset,
                &b.readback[slot],
                b.robot_frames_bytes + b.hoop_frames_bytes,
                b.sensor_report_bytes,
            );
        }
    }

    /// Submits one frame whose reports go to read-back buffer `slot`, and
    /// asks for that buffer to be mapped once the frame is done. A frame of
    /// several chunks is one submission per chunk, each after its own
    /// constants are written (writes and submissions run in order).
    fn submit_frame(&self, slot: usize) -> wgpu::SubmissionIndex {
        let chunk = self.chunk.max(1);
        let mut done = 0u32;
        loop {
            let count = chunk.min(self.substeps - done);
            let last = done + count >= self.substeps;
            if chunk < self.substeps {
                let globals = Globals {
                    substeps: count,
                    chunk_flags: if done == 0 { CHUNK_FIRST } else { 0 }
                        | if last { CHUNK_LAST } else { 0 },
                    ..self.globals
                };
                self.ctx
                    .queue
                    .write_buffer(&self.buffers.globals, 0, bytemuck::bytes_of(&globals));
            }
            let mut encoder =
                self.ctx
                    .device
                    .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                        label: Some("braidworm:frame:encoder"),
                    });
            self.encode_frame(&mut encoder, &self.frame_kernel);
            if last {
                self.encode_readback(&mut encoder, slot);
                let index = self.ctx.queue.submit([encoder.finish()]);
                self.request_map(slot);
                return index;
            }
            self.ctx.queue.submit([encoder.finish()]);
            done += count;
        }
    }

    /// Substeps per dispatch (a frame takes `substeps / chunk` dispatches,
    /// rounded up; see the module documentation).
    pub fn chunk(&self) -> u32 {
        self.chunk
    }

    fn request_map(&self, slot: usize) {
        let done = self.map_slots[slot].clone();
        if let Ok(mut d) = done.lock() {
            *d = None;
        }
        self.buffers.readback[slot].map_async(wgpu::MapMode::Read, .., move |result| {
            if let Ok(mut d) = done.lock() {
                *d = Some(result);
            }
        });
    }

    /// Waits for submission `index`, then copies the mapped read-back
    /// buffer `slot` into the host reports and unmaps it.
    fn finish_frame(&mut self, slot: usize, index: wgpu::SubmissionIndex) -> Result<(), GpuError> {
        self.wait_for_map(slot, index)?;
        let b = &self.buffers;
        {
            let view = b.readback[slot]
                .get_mapped_range(..)
                .map_err(|e| GpuError::ReadBack {
                    what: "frame reports",
                    reason: e.to_string(),
                })?;
            let split = b.robot_frames_bytes as usize;
            let robot_bytes: &mut [u8] = bytemuck::cast_slice_mut(&mut self.robot_reports);
            let r = robot_bytes.len();
            robot_bytes.copy_from_slice(&view[..r]);
            let hoop_bytes: &mut [u8] = bytemuck::cast_slice_mut(&mut self.hoop_reports);
            let k = hoop_bytes.len();
            hoop_bytes.copy_from_slice(&view[split..split + k]);
            let sensor_start = split + b.hoop_frames_bytes as usize;
            let sensor_bytes: &mut [u8] = bytemuck::cast_slice_mut(&mut self.sensor_report.entries);
            let s = sensor_bytes.len();
            sensor_bytes.copy_from_slice(&view[sensor_start..sensor_start + s]);
        }
        b.readback[slot].unmap();
        self.ctx.take_error()
    }

    fn wait_for_map(&self, slot: usize, index: wgpu::SubmissionIndex) -> Result<(), GpuError> {
        let poll_error = |e: wgpu::PollError| GpuError::ReadBack {
            what: "frame reports",
            reason: e.to_string(),
        };
        self.ctx
            .device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(poll_error)?;
        let result = super::context::await_callback(&self.ctx.device, &self.map_slots[slot])
            .map_err(poll_error)?;
        match result {
            Some(Ok(())) => Ok(()),
            Some(Err(e)) => Err(GpuError::ReadBack {
                what: "frame reports",
                reason: e.to_string(),
            }),
            None => Err(GpuError::ReadBack {
                what: "frame reports",
                reason: "the mapping never completed".into(),
            }),
        }
    }

    /// Maps `buffer` (after submission `index`) and copies its bytes from
    /// `offset` into `out`.
    fn map_and_copy(
        &self,
        buffer: &wgpu::Buffer,
        index: wgpu::SubmissionIndex,
        out: &mut [u8],
        offset: u64,
    ) -> Result<(), GpuError> {
        self.ctx.map_read_blocking(buffer, index, "device buffer")?;
        {
            let view = buffer
                .get_mapped_range(..)
                .map_err(|e| GpuError::ReadBack {
                    what: "device buffer",
                    reason: e.to_string(),
                })?;
            let start = offset as usize;
            out.copy_from_slice(&view[start..start + out.len()]);
        }
        buffer.unmap();
        self.ctx.take_error()
    }

    /// Turns the last reports into one [`FrameSample`] per robot, moving
    /// each origin by the reported re-centring (as `cpu::recentre` does)
    /// and reducing as `FrameSample::finish` does; a route robot's sample
    /// gets its progress along the route (shaders/metrics.wgsl
    /// `route_span`, the centre of mass' arclength here in f64 as
    /// `cpu::route_progress`).
    fn samples_from_reports(&mut self, substeps: u32) -> Vec<FrameSample> {
        let mut samples = Vec::with_capacity(self.robots.len());
        for (r, robot) in self.robots.iter().enumerate() {
            let report = &self.robot_reports[r];
            let origin = &mut self.origin[r];
            for axis in 0..2 {
                origin[axis] += report.shift[axis] as f64 * RECENTRE_QUANTUM;
            }
            let hoops = robot.hoops.start as usize..robot.hoops.end as usize;
            let mut sample = FrameSample::from_report(
                robot,
                *origin,
                self.mass[r],
                report,
                &self.hoop_reports[hoops],
                substeps,
                self.h,
            );
            if let Some(route) = &robot.params.route {
                let frame = glam::DVec3::from_array(self.frame_origin[r]);
                sample.route = Some(RouteSample {
                    tail_s: report.route_s[0] as f64,
                    com_s: route.nearest(glam::DVec3::from_array(sample.com) - frame).s,
                    head_s: report.route_s[1] as f64,
                    peak_wall_force: report.peak_wall_force,
                    // the device measures a route robot's sensors
                    // (ROBOT_SENSORS) into the report read back with the frame
                    peak_ring_wall_force: self
                        .sensor_report
                        .peak_ring_contact_force(self.ring_start[r]..self.ring_start[r + 1]),
                });
            }
            samples.push(sample);
        }
        samples
    }

    /// Advances the batch by one frame; returns one sample per robot.
    pub fn step_frame(&mut self) -> Result<Vec<FrameSample>, GpuError> {
        let mut out = Vec::new();
        self.step_frames(1, |samples| out = samples)?;
        Ok(out)
    }

    /// Advances the batch by `frames` frames, handing each frame's samples
    /// to `on_frame` in order. One frame is kept in flight.
    pub fn step_frames(
        &mut self,
        frames: u64,
        mut on_frame: impl FnMut(Vec<FrameSample>),
    ) -> Result<(), GpuError> {
        let mut in_flight: Option<(usize, wgpu::SubmissionIndex)> = None;
        for f in 0..frames {
            let slot = (f % 2) as usize;
            let index = self.submit_frame(slot);
            if let Some((prev_slot, prev_index)) = in_flight.take() {
                self.finish_frame(prev_slot, prev_index)?;
                self.step += self.substeps as u64;
                on_frame(self.samples_from_reports(self.substeps));
            }
            in_flight = Some((slot, index));
        }
        if let Some((slot, index)) = in_flight {
            self.finish_frame(slot, index)?;
            self.step += self.substeps as u64;
            on_frame(self.samples_from_reports(self.substeps));
        }
        Ok(())
    }

    /// Runs one stage's test entry point once over every robot and reads
    /// the reports back (for the per-stage parity tests). The hoops stage
    /// evaluates targets at the next substep's end time, as
    /// `cpu::substep` does; the metrics stage re-centres and reduces and
    /// its samples are returned (the substep counter is not advanced).
    pub fn run_stage(&mut self, stage: &str) -> Result<Vec<FrameSample>, GpuError> {
        let pipeline = self.kernels.stage(&self.ctx, stage)?.clone();
        let mut encoder = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("braidworm:stage:encoder"),
            });
        self.encode_frame(&mut encoder, &pipeline);
        self.encode_readback(&mut encoder, 0);
        let index = self.ctx.queue.submit([encoder.finish()]);
        self.request_map(0);
        self.finish_frame(0, index)?;
        if stage == super::kernels::METRICS_STAGE {
            Ok(self.samples_from_reports(1))
        } else {
            Ok(Vec::new())
        }
    }
}

/// Loop iterations one invocation may run per dispatch on llvmpipe
/// before its loops are ended (65535), less a margin for the end-of-frame
/// reductions and for loops [`loop_iterations_per_substep`] does not count.
pub const LOOP_ITERATION_BUDGET: u64 = 30_000;

/// An upper bound on the loop iterations the busiest invocation of the
/// frame kernel runs per substep for `model`: colour loops, hoop paths,
/// node loops, and the volume stage's serial chamber sums and per-node
/// gradients (see shaders/*.wgsl).
pub fn loop_iterations_per_substep(model: &Model) -> u64 {
    model
        .robots
        .iter()
        .map(|robot| {
            crate::stages::SUBSTEP_STAGES
                .iter()
                .map(|stage| (stage.loop_cost)(model, robot))
                .sum::<u64>()
                + crate::stages::node_pass_cost(robot)
        })
        .max()
        .unwrap_or(1)
        .max(1)
}

/// Substeps per dispatch that keep every invocation within
/// [`LOOP_ITERATION_BUDGET`] on llvmpipe.
pub fn chunk_substeps(model: &Model) -> u32 {
    (LOOP_ITERATION_BUDGET / loop_iterations_per_substep(model)).clamp(1, u32::MAX as u64) as u32
}

fn check_state(model: &Model, state: &State) -> Result<(), GpuError> {
    let n = model.node_count();
    let ok = state.position.len() == n
        && state.displacement.len() == n
        && state.position_residual.len() == n
        && state.velocity.len() == n
        && model.inv_mass.len() == n
        && state.origin.len() == model.robots.len()
        && state.hoop_tension.len() == model.hoops.len()
        && state.hoop_shortening.len() == model.hoops.len();
    if ok {
        Ok(())
    } else {
        Err(GpuError::Mismatch(format!(
            "the state does not fit the model: {} nodes, {} robots, {} hoops in the model; \
             {} positions, {} origins, {} hoop tensions in the state",
            n,
            model.robots.len(),
            model.hoops.len(),
            state.position.len(),
            state.origin.len(),
            state.hoop_tension.len()
        )))
    }
}
