//! Runs a batch: frames of substeps on a backend, frame samples collected
//! per robot, summaries at the end.
//!
//! The backend is the CPU reference ([`crate::cpu`]) or the GPU path
//! ([`crate::gpu`]); [`Simulation::with_backend`] chooses ([`Backend`]),
//! and everything else (samples, health checks, summaries) is the same for
//! both. With the GPU backend the node state stays on the device: only the
//! small per-frame reports come back, so `state` holds the substep counter,
//! origins and hoop tensions, and its positions are refreshed by
//! [`Simulation::sync_state`].

use crate::builder::build_batch;
use crate::control::Control;
use crate::controller::ControlSet;
use crate::cpu;
use crate::error::Result;
use crate::gpu::{GpuBatch, GpuContext, GpuError, GpuKernels};
use crate::metrics::{health_check, summarise, FrameSample, Summary};
use crate::model::{Model, RobotInfo};
use crate::scenario::Scenario;
use crate::sensors::{BatchSensors, SensorMap, SensorReport};
use crate::state::State;
use std::sync::Arc;

/// Frames the GPU steps between two looks at whether every robot failed
/// (a look waits for the frame in flight).
pub const GPU_FAILURE_CHECK_FRAMES: u64 = 64;

/// Which backend steps a simulation (`--backend auto|gpu|cpu`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// The GPU when an adapter exists, else the CPU (with a warning).
    #[default]
    Auto,
    /// The GPU, or an error.
    Gpu,
    /// The CPU reference.
    Cpu,
}

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "auto" => Ok(Backend::Auto),
            "gpu" => Ok(Backend::Gpu),
            "cpu" => Ok(Backend::Cpu),
            other => Err(format!("backend {other:?}: expected auto, gpu or cpu")),
        }
    }
}

/// What steps the batch.
enum Engine {
    Cpu,
    Gpu(Box<GpuBatch>),
}

/// A batch simulation on the CPU reference or the GPU.
pub struct Simulation {
    /// The batch.
    pub model: Model,
    /// Its state.
    pub state: State,
    /// Hoop targets (rewritten every substep).
    pub control: Control,
    /// Substep, s.
    pub h: f64,
    /// Substeps per frame.
    pub substeps_per_frame: u32,
    /// `samples[robot][frame]`.
    pub samples: Vec<Vec<FrameSample>>,
    /// Worker threads (0 = all cores).
    pub threads: usize,
    /// `(robots,)` true once a robot failed its health check: it is
    /// reported failed, its samples end with the frame that failed, and it
    /// is no longer stepped on the CPU (on the GPU its workgroup goes on,
    /// unrecorded); the others go on. A run stops when every robot failed.
    pub failed: Vec<bool>,
    engine: Engine,
    /// Why [`Backend::Auto`] fell back to the CPU.
    fallback: Option<String>,
    /// The first GPU error of `step_frame`/`run_for` (stepping stops there).
    gpu_error: Option<GpuError>,
    /// The batch's controllers (called before every frame; each acts on
    /// its robots at the start of their control periods).
    pub controllers: ControlSet,
    /// Which ring each node's contact force counts on.
    pub sensor_map: SensorMap,
    /// The sensors at the end of the last frame (CPU backend).
    pub sensors: BatchSensors,
    /// `sensor_log[robot][frame]`: the sensors and commands of the robots
    /// that record them (`ControlParams::records_sensors`), in the order of
    /// [`BatchSensors::names`]; empty for the others.
    pub sensor_log: Vec<Vec<Vec<f64>>>,
}

/// The backend a program runs its simulations on, opened once: the GPU
/// device with its compiled kernels (shared by every batch: compiling is
/// the slow part), or the CPU reference. This is the one place that
/// decides the backend: [`Backend::Auto`] takes a hardware GPU when one
/// opens and otherwise the CPU, keeping the reason
/// ([`Device::fallback_warning`]); a software adapter (lavapipe,
/// llvmpipe) runs the kernels several times slower than the CPU reference
/// on the same cores, so auto takes it only when `WGPU_ADAPTER_NAME` names
/// it; [`Backend::Gpu`] takes any adapter or fails.
#[derive(Clone)]
pub struct Device {
    gpu: Option<(Arc<GpuContext>, Arc<GpuKernels>)>,
    fallback: Option<String>,
}

impl std::fmt::Debug for Device {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Device")
            .field("device", &self.describe())
            .field("fallback", &self.fallback)
            .finish()
    }
}

impl Device {
    /// The CPU reference.
    pub fn cpu() -> Self {
        Device {
            gpu: None,
            fallback: None,
        }
    }

    /// An open GPU device with its compiled kernels.
    pub fn gpu(ctx: Arc<GpuContext>, kernels: Arc<GpuKernels>) -> Self {
        Device {
            gpu: Some((ctx, kernels)),
            fallback: None,
        }
    }

    /// Opens `backend` (see the type's docs for the rule).
    pub fn open(backend: Backend) -> std::result::Result<Self, GpuError> {
        if backend == Backend::Cpu {
            return Ok(Self::cpu());
        }
        let adapter = crate::gpu::context::select_adapter();
        if let (Backend::Auto, Ok(a)) = (backend, &adapter) {
            let info = a.get_info();
            if info.device_type == wgpu::DeviceType::Cpu
                && std::env::var_os("WGPU_ADAPTER_NAME").is_none()
            {
                return Ok(Device {
                    gpu: None,
                    fallback: Some(format!(
                        "the only GPU adapter is the software rasteriser {} ({:?}), slower than \
                         the CPU reference here: running on the CPU (--backend gpu runs on it)",
                        info.name, info.backend
                    )),
                });
            }
        }
        // the adapter opened, the rest of the rule is `on_context`'s
        match (adapter.and_then(GpuContext::from_adapter), backend) {
            (Ok(ctx), _) => Self::on_context(Arc::new(ctx), backend),
            (Err(e), Backend::Auto) => Ok(Device {
                gpu: None,
                fallback: Some(match e {
                    GpuError::NoAdapter { .. } => format!("{e}; running on the CPU backend"),
                    e => format!(
                        "the GPU is unusable ({e}); running on the CPU backend (a software \
                         adapter: `apt-get install mesa-vulkan-drivers`)"
                    ),
                }),
            }),
            (Err(e), _) => Err(e),
        }
    }

    /// `backend` on an already open context (a renderer's, which draws from
    /// the simulation's node buffer on the same device), by the same rule
    /// as [`Device::open`]: auto keeps a software adapter for drawing only
    /// and falls back to the CPU when the kernels do not compile.
    pub fn on_context(
        ctx: Arc<GpuContext>,
        backend: Backend,
    ) -> std::result::Result<Self, GpuError> {
        match backend {
            Backend::Cpu => Ok(Self::cpu()),
            Backend::Gpu => {
                let kernels = GpuKernels::new(&ctx)?;
                Ok(Self::gpu(ctx, Arc::new(kernels)))
            }
            Backend::Auto => {
                if ctx.info.device_type == wgpu::DeviceType::Cpu
                    && std::env::var_os("WGPU_ADAPTER_NAME").is_none()
                {
                    return Ok(Device {
                        gpu: None,
                        fallback: Some(format!(
                            "the adapter {} is a software rasteriser, slower than the CPU \
                             reference at the solver: simulating on the CPU (--backend gpu \
                             simulates on it)",
                            ctx.describe()
                        )),
                    });
                }
                match GpuKernels::new(&ctx) {
                    Ok(kernels) => Ok(Self::gpu(ctx, Arc::new(kernels))),
                    Err(e) => Ok(Device {
                        gpu: None,
                        fallback: Some(format!(
                            "the GPU kernels did not compile ({e}); simulating on the CPU"
                        )),
                    }),
                }
            }
        }
    }

    /// Why [`Backend::Auto`] fell back to the CPU, if it did.
    pub fn fallback_warning(&self) -> Option<&str> {
        self.fallback.as_deref()
    }

    /// `"gpu"` or `"cpu"`.
    pub fn backend_name(&self) -> &'static str {
        if self.gpu.is_some() {
            "gpu"
        } else {
            "cpu"
        }
    }

    /// The device, in words.
    pub fn describe(&self) -> String {
        match &self.gpu {
            Some((ctx, _)) => ctx.describe(),
            None => "CPU reference".to_string(),
        }
    }

    /// The GPU context and kernels, when this is a GPU.
    pub fn gpu_pair(&self) -> Option<&(Arc<GpuContext>, Arc<GpuKernels>)> {
        self.gpu.as_ref()
    }

    /// A simulation of `model` with substep `h` (s) and `substeps` per
    /// frame on this device (the GPU's kernels shared).
    pub fn simulation(
        &self,
        model: Model,
        h: f64,
        substeps: u32,
    ) -> std::result::Result<Simulation, GpuError> {
        let mut sim = match &self.gpu {
            Some((ctx, kernels)) => {
                Simulation::on_gpu(model, h, substeps, ctx.clone(), kernels.clone())?
            }
            None => Simulation::new(model, h, substeps),
        };
        sim.fallback = self.fallback.clone();
        Ok(sim)
    }
}

impl Simulation {
    /// A simulation of `model` from rest with substep `h` and `substeps_per_frame`.
    pub fn new(model: Model, h: f64, substeps_per_frame: u32) -> Self {
        let state = State::at_rest(&model);
        let control = Control::slack(&model);
        let n = model.robots.len();
        let controllers = ControlSet::new(&model, h * substeps_per_frame as f64);
        let sensor_map = SensorMap::new(&model);
        let sensors = BatchSensors::measure(&model, &sensor_map, &state, substeps_per_frame);
        Simulation {
            controllers,
            sensor_map,
            sensors,
            sensor_log: vec![Vec::new(); n],
            model,
            state,
            control,
            h,
            substeps_per_frame,
            samples: vec![Vec::new(); n],
            threads: 0,
            failed: vec![false; n],
            engine: Engine::Cpu,
            fallback: None,
            gpu_error: None,
        }
    }

    /// A simulation of `model` on `backend`, opened by [`Device::open`]
    /// (the one place that decides the backend); [`Backend::Auto`]'s
    /// reason for falling back to the CPU is kept in
    /// [`Simulation::fallback_warning`].
    pub fn with_backend(
        model: Model,
        h: f64,
        substeps_per_frame: u32,
        backend: Backend,
    ) -> std::result::Result<Self, GpuError> {
        Device::open(backend)?.simulation(model, h, substeps_per_frame)
    }

    /// A simulation of `model` on an open device with compiled kernels
    /// (share them between batches: compiling is the slow part).
    pub fn on_gpu(
        model: Model,
        h: f64,
        substeps_per_frame: u32,
        ctx: Arc<GpuContext>,
        kernels: Arc<GpuKernels>,
    ) -> std::result::Result<Self, GpuError> {
        let mut sim = Self::new(model, h, substeps_per_frame);
        let batch = GpuBatch::new(ctx, kernels, &sim.model, &sim.state, h, substeps_per_frame)?;
        sim.engine = Engine::Gpu(Box::new(batch));
        Ok(sim)
    }

    /// `"gpu"` or `"cpu"`.
    pub fn backend_name(&self) -> &'static str {
        match self.engine {
            Engine::Cpu => "cpu",
            Engine::Gpu(_) => "gpu",
        }
    }

    /// The device that steps the batch, in words.
    pub fn device(&self) -> String {
        match &self.engine {
            Engine::Cpu => "CPU reference".to_string(),
            Engine::Gpu(batch) => batch.context().describe(),
        }
    }

    /// The GPU batch, when the GPU steps the simulation.
    pub fn gpu_batch(&self) -> Option<&GpuBatch> {
        match &self.engine {
            Engine::Cpu => None,
            Engine::Gpu(batch) => Some(batch),
        }
    }

    /// Why [`Backend::Auto`] fell back to the CPU (one line), if it did.
    pub fn fallback_warning(&self) -> Option<&str> {
        self.fallback.as_deref()
    }

    /// The GPU error that stopped [`Simulation::step_frame`] or
    /// [`Simulation::run_for`], if any (taken).
    pub fn take_gpu_error(&mut self) -> Option<GpuError> {
        self.gpu_error.take()
    }

    /// Reads the GPU's node state into `state` (no-op on the CPU).
    pub fn sync_state(&mut self) -> std::result::Result<(), GpuError> {
        if let Engine::Gpu(batch) = &self.engine {
            batch.download_state(&mut self.state)?;
        }
        Ok(())
    }

    /// Writes `state` (and the control's last targets) to the GPU, e.g.
    /// after editing it or loading a snapshot (no-op on the CPU, which
    /// steps `state` itself).
    pub fn push_state(&mut self) -> std::result::Result<(), GpuError> {
        if let Engine::Gpu(batch) = &mut self.engine {
            batch.upload_state(&self.model, &self.state, Some(&self.control))?;
        }
        Ok(())
    }

    /// Records one frame's samples and health; a robot that failed before
    /// this frame is not recorded (its samples end where it failed, on
    /// either backend).
    fn record(samples: &mut [Vec<FrameSample>], failed: &mut [bool], frame: Vec<FrameSample>) {
        for (r, sample) in frame.into_iter().enumerate() {
            Self::record_robot(samples, failed, r, sample);
        }
    }

    fn record_robot(
        samples: &mut [Vec<FrameSample>],
        failed: &mut [bool],
        r: usize,
        sample: FrameSample,
    ) {
        if failed[r] {
            return;
        }
        if health_check(&sample).is_some() {
            failed[r] = true;
        }
        samples[r].push(sample);
    }

    /// Whether every robot of the batch failed its health check: there is
    /// nothing left to simulate ([`Simulation::try_step_frames`] stops).
    pub fn all_failed(&self) -> bool {
        !self.failed.is_empty() && self.failed.iter().all(|&f| f)
    }

    /// The controllers write the actuators' commands for the frame about
    /// to run, from the last frame's sensors (both backends).
    fn command_frame(&mut self) {
        let frame = self.state.step / self.substeps_per_frame.max(1) as u64;
        self.controllers.command(
            frame,
            self.time(),
            &self.sensors,
            &mut self.state.hoop_command,
        );
    }

    /// One frame on the CPU of the robots that have not failed (all of
    /// them through [`cpu::step_frame`] while none has).
    fn step_cpu_frame(&mut self) {
        self.command_frame();
        let recorded: Vec<usize> = self.samples.iter().map(Vec::len).collect();
        self.step_cpu_frame_robots();
        let report = SensorReport::measure(
            &self.model,
            &self.sensor_map,
            &self.state,
            self.substeps_per_frame,
        );
        // a route robot's frame-mean ring wall force, from the report as
        // the GPU batch forms it from the device's
        for (r, before) in recorded.into_iter().enumerate() {
            if self.samples[r].len() == before {
                continue;
            }
            let rings = self.sensor_map.ring_start[r]..self.sensor_map.ring_start[r + 1];
            if let Some(route) = self.samples[r].last_mut().and_then(|s| s.route.as_mut()) {
                route.peak_ring_wall_force = report.peak_ring_contact_force(rings);
            }
        }
        self.sensors = BatchSensors::from_report(
            &self.model,
            &self.sensor_map,
            &report,
            &self.state.hoop_tension,
            &self.state.hoop_activation,
            &self.state.origin,
        );
        self.log_sensors();
    }

    fn step_cpu_frame_robots(&mut self) {
        if !self.failed.contains(&true) {
            let frame = cpu::step_frame(
                &self.model,
                &mut self.state,
                &mut self.control,
                self.substeps_per_frame,
                self.h,
                self.threads,
            );
            Self::record(&mut self.samples, &mut self.failed, frame);
            return;
        }
        let (model, failed) = (&self.model, &self.failed);
        let (step0, substeps, h) = (self.state.step, self.substeps_per_frame, self.h);
        let mut views = cpu::robot_views(model, &mut self.state, &mut self.control);
        let mut active: Vec<(usize, &RobotInfo, &mut cpu::RobotView)> = model
            .robots
            .iter()
            .zip(views.iter_mut())
            .enumerate()
            .filter(|(r, _)| !failed[*r])
            .map(|(r, (robot, view))| (r, robot, view))
            .collect();
        let threads = if self.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            self.threads
        }
        .min(active.len())
        .max(1);
        let step = |(r, robot, view): &mut (usize, &RobotInfo, &mut cpu::RobotView)| {
            (
                *r,
                cpu::step_robot_frame(model, robot, view, step0, substeps, h),
            )
        };
        let results: Vec<(usize, FrameSample)> = if threads == 1 {
            active.iter_mut().map(step).collect()
        } else {
            let chunk = active.len().div_ceil(threads);
            std::thread::scope(|scope| {
                let handles: Vec<_> = active
                    .chunks_mut(chunk)
                    .map(|chunk| {
                        scope.spawn(move || chunk.iter_mut().map(step).collect::<Vec<_>>())
                    })
                    .collect();
                handles
                    .into_iter()
                    .flat_map(|h| h.join().expect("robot thread panicked"))
                    .collect()
            })
        };
        drop(active);
        drop(views);
        self.state.step += substeps as u64;
        for (r, sample) in results {
            Self::record_robot(&mut self.samples, &mut self.failed, r, sample);
        }
    }

    /// Whether the batch closes a loop or records sensors (some robot
    /// [`ControlParams::records_sensors`](crate::controller::ControlParams::records_sensors)):
    /// then every frame is commanded from the last frame's sensors, and a
    /// GPU batch steps one frame at a time (the next frame's commands wait
    /// for this frame's sensor report).
    pub fn senses(&self) -> bool {
        self.model
            .robots
            .iter()
            .any(|r| r.params.control.records_sensors())
    }

    /// One commanded frame on the GPU (docs/control.md): the controllers
    /// write the commands from the last frame's sensors, the commands go to
    /// the device when they changed, the frame runs, and its sensor report
    /// comes back with the frame report (never the nodes).
    fn step_gpu_commanded_frame(&mut self) -> std::result::Result<(), GpuError> {
        self.command_frame();
        let Engine::Gpu(batch) = &mut self.engine else {
            return Ok(());
        };
        batch.set_commands(&self.state.hoop_command)?;
        let samples = batch.step_frame()?;
        Self::record(&mut self.samples, &mut self.failed, samples);
        self.mirror_gpu();
        if let Engine::Gpu(batch) = &self.engine {
            self.sensors = BatchSensors::from_report(
                &self.model,
                &self.sensor_map,
                batch.sensor_report(),
                &self.state.hoop_tension,
                &self.state.hoop_activation,
                &self.state.origin,
            );
        }
        self.log_sensors();
        Ok(())
    }

    /// Appends the sensors and commands of the robots that record them.
    fn log_sensors(&mut self) {
        for (r, robot) in self.model.robots.iter().enumerate() {
            if robot.params.control.records_sensors() && !self.failed[r] {
                let values =
                    self.sensors
                        .values(&self.model, &self.sensor_map, r, &self.state.hoop_command);
                self.sensor_log[r].push(values);
            }
        }
    }

    /// After GPU frames: the host-side parts of the state and control.
    fn mirror_gpu(&mut self) {
        if let Engine::Gpu(batch) = &self.engine {
            self.state.step = batch.step();
            self.state.origin.copy_from_slice(batch.origins());
            for (k, report) in batch.hoop_reports().iter().enumerate() {
                self.state.hoop_tension[k] = report.tension;
                self.state.hoop_shortening[k] = report.shortening;
            }
            batch.read_control(&self.model, &mut self.control);
            batch.read_activation(&mut self.state);
        }
    }

    /// Advances `frames` frames on the simulation's backend, or fewer:
    /// stepping stops once every robot failed its health check
    /// ([`Simulation::all_failed`]; the GPU checks every
    /// [`GPU_FAILURE_CHECK_FRAMES`] frames).
    pub fn try_step_frames(&mut self, frames: u64) -> std::result::Result<(), GpuError> {
        if let Some(e) = self.gpu_error.take() {
            return Err(e);
        }
        if self.senses() && matches!(self.engine, Engine::Gpu(_)) {
            for _ in 0..frames {
                if self.all_failed() {
                    break;
                }
                self.step_gpu_commanded_frame()?;
            }
            return Ok(());
        }
        match &mut self.engine {
            Engine::Cpu => {
                for _ in 0..frames {
                    if self.all_failed() {
                        break;
                    }
                    self.step_cpu_frame();
                }
                Ok(())
            }
            Engine::Gpu(batch) => {
                let (samples, failed) = (&mut self.samples, &mut self.failed);
                let mut left = frames;
                let mut result = Ok(());
                while left > 0 && !failed.iter().all(|&f| f) {
                    let n = left.min(GPU_FAILURE_CHECK_FRAMES);
                    result = batch.step_frames(n, |frame| Self::record(samples, failed, frame));
                    if result.is_err() {
                        break;
                    }
                    left -= n;
                }
                self.mirror_gpu();
                result
            }
        }
    }

    /// Runs until `duration` (s) of simulated time have passed.
    pub fn try_run_for(&mut self, duration: f64) -> std::result::Result<(), GpuError> {
        let frames = (duration / (self.h * self.substeps_per_frame as f64)).round() as u64;
        self.try_step_frames(frames)
    }

    /// A simulation whose robots start with their local origins at
    /// `origins` (world m), e.g. the same robot at x = 0 and x = 50 m.
    pub fn with_origins(
        model: Model,
        h: f64,
        substeps_per_frame: u32,
        origins: &[[f64; 3]],
    ) -> Self {
        let mut sim = Self::new(model, h, substeps_per_frame);
        sim.state = State::at_rest_with_origins(&sim.model, origins);
        sim
    }

    /// A single-robot simulation of a scenario.
    pub fn from_scenario(scenario: &Scenario) -> Result<Self> {
        let model = build_batch(&[scenario.robot_spec()?]);
        // (the substep from this model: "auto" would build it again)
        let h = crate::substep::choose(
            &model,
            scenario.solver.frame_dt,
            scenario.solver.substep.seconds(),
        )
        .seconds;
        let substeps = crate::substep::substeps_per_frame(scenario.solver.frame_dt, h);
        Ok(Self::new(model, h, substeps))
    }

    /// This simulation continued at the substep `h / factor` from its
    /// current state: the same frame length in `factor` times the substeps,
    /// the same state (the substep counter scaled, so the time is kept), the
    /// samples and health so far. The finer runs of a convergence check that
    /// share this run's warm-up (`braidworm converge --shared-warmup`): they
    /// then differ only by the substep of what follows. `None` on the GPU,
    /// for a `factor` of 0, and where a robot closes a loop or records
    /// sensors (a controller's own state is not copied).
    pub fn refined(&self, factor: u32) -> Option<Simulation> {
        if factor == 0 || self.senses() || !matches!(self.engine, Engine::Cpu) {
            return None;
        }
        let mut sim = Simulation::new(
            self.model.clone(),
            self.h / f64::from(factor),
            self.substeps_per_frame * factor,
        );
        sim.state = self.state.clone();
        sim.state.step = self.state.step * u64::from(factor);
        sim.control = self.control.clone();
        sim.samples = self.samples.clone();
        sim.failed = self.failed.clone();
        sim.sensors = self.sensors.clone();
        sim.threads = self.threads;
        Some(sim)
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.state.time(self.h)
    }

    /// Advances one frame (on the CPU, of the robots that have not failed).
    /// On the GPU a device error stops stepping; it is kept for
    /// [`Simulation::take_gpu_error`].
    pub fn step_frame(&mut self) {
        if self.senses() && matches!(self.engine, Engine::Gpu(_)) {
            if self.gpu_error.is_none() {
                if let Err(e) = self.step_gpu_commanded_frame() {
                    self.gpu_error = Some(e);
                }
            }
            return;
        }
        if let Engine::Gpu(batch) = &mut self.engine {
            if self.gpu_error.is_none() {
                match batch.step_frame() {
                    Ok(frame) => Self::record(&mut self.samples, &mut self.failed, frame),
                    Err(e) => self.gpu_error = Some(e),
                }
                self.mirror_gpu();
            }
            return;
        }
        self.step_cpu_frame();
    }

    /// Runs until `duration` (s) of simulated time have passed. On the GPU
    /// a device error stops the run; it is kept for
    /// [`Simulation::take_gpu_error`].
    pub fn run_for(&mut self, duration: f64) {
        if let Err(e) = self.try_run_for(duration) {
            self.gpu_error = Some(e);
        }
    }

    /// The steering figures of robot `r` from its recorded sensors
    /// (`None` when it records none), fitted after `warmup` s
    /// ([`crate::metrics::steering`]).
    pub fn steering(&self, r: usize, warmup: f64) -> Option<crate::metrics::steering::Steering> {
        let log = &self.sensor_log[r];
        if log.is_empty() {
            return None;
        }
        let names = BatchSensors::names(&self.model, &self.sensor_map, r);
        let heading = names.iter().position(|n| n == "heading_rad")?;
        let samples = &self.samples[r];
        let n = log.len().min(samples.len());
        let times: Vec<f64> = samples[..n].iter().map(|s| s.time).collect();
        let headings: Vec<f64> = log[..n].iter().map(|row| row[heading]).collect();
        let com: Vec<[f64; 2]> = samples[..n].iter().map(|s| [s.com[0], s.com[1]]).collect();
        let first = times.iter().position(|&t| t >= warmup).unwrap_or(0);
        Some(crate::metrics::steering::steering(
            &times, &headings, &com, first,
        ))
    }

    /// Summaries per robot.
    pub fn summaries(&self, warmup_cycles: u32) -> Vec<Summary> {
        self.model
            .robots
            .iter()
            .zip(&self.samples)
            .map(|(robot, samples)| summarise(robot, samples, warmup_cycles))
            .collect()
    }
}
