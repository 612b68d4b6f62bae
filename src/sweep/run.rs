//! Runs the variants of a sweep in batches on one backend.
//!
//! Variants run together only when they share the substep `h`, the
//! substeps per frame and the frame count (a batch steps every robot by
//! the same frames); the pending variants are grouped by those, in id
//! order, and each group is cut into batches:
//!
//! - **GPU**: as large as the device allows. Each variant's device bytes
//!   are estimated from its model's array sizes and the GPU's struct sizes
//!   (`crate::gpu::layout`; 64 B per node for positions, displacements,
//!   residuals and velocities), and a batch grows while every storage
//!   buffer stays within the device's `max_storage_buffer_binding_size` and
//!   `max_buffer_size` and the whole within [`GPU_MEMORY_BUDGET`]. A batch
//!   the device still refuses ([`GpuError::LimitsExceeded`]) is split in
//!   two and retried.
//! - **CPU**: [`CPU_BATCH`] variants (the CPU steps robots on all cores, so
//!   a larger batch is not faster, and a smaller one loses less work when
//!   a run is stopped).
//! - Both: the frame samples kept on the host stay within
//!   [`HOST_SAMPLE_BUDGET`]; `--batch-size` caps the count.
//!
//! The GPU device and its compiled kernels are opened once and shared by
//! every batch ([`Simulation::on_gpu`]); [`Backend::Auto`] falls back to
//! the CPU as [`Simulation::with_backend`] does, and also when the only
//! adapter is a software rasterizer (Mesa's lavapipe: on 2 cores, 32
//! prototype variants of 1 s ran at 0.27 variants/s there and at 1.9 on
//! the CPU reference; `--backend gpu` still uses it). A robot computes the same
//! numbers alone or in any batch on one backend, so batching and sharding
//! do not change results.

use super::results::ResultRow;
use super::{Sweep, SweepError};
use crate::builder::build_batch;
use crate::gpu::buffers::PackedBatch;
use crate::gpu::GpuError;
use crate::metrics::{summarise, FrameSample};
use crate::model::Model;
use crate::sim::{Backend, Device, Simulation};
use std::collections::BTreeMap;

/// Default variants per batch on the CPU.
pub const CPU_BATCH: usize = 32;

/// Most variants per GPU batch.
pub const GPU_BATCH_MAX: usize = 16_384;

/// Device memory one GPU batch may use, bytes (wgpu does not report a
/// device's memory size; this keeps a batch well inside any desktop GPU
/// and inside lavapipe's host memory).
pub const GPU_MEMORY_BUDGET: u64 = 1 << 30;

/// Host memory the frame samples of one batch may use, bytes.
pub const HOST_SAMPLE_BUDGET: u64 = 1 << 30;

/// Frames stepped between progress reports.
const FRAMES_PER_REPORT: u64 = 10;

/// How to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunOptions {
    /// Most variants per batch (`None`: the backend's default).
    pub batch_size: Option<usize>,
    /// CPU worker threads (0 = all cores).
    pub threads: usize,
}

/// Told about a run as it goes.
pub trait Observer {
    /// A batch of `variants` robots starts.
    fn batch_started(&mut self, _variants: usize) {}
    /// Robot-seconds simulated since the last report.
    fn simulated(&mut self, _robot_seconds: f64) {}
    /// Robot-seconds that will not be simulated: every robot of the batch
    /// failed its health check before the end.
    fn skipped(&mut self, _robot_seconds: f64) {}
    /// A batch finished: its rows (one per variant, in id order).
    fn batch_done(&mut self, rows: Vec<ResultRow>) -> Result<(), SweepError>;
}

/// The backend a sweep runs on: a [`Device`] (opened by the one rule in
/// [`crate::sim`]) and the sweep's batching on it.
pub struct Runner {
    device: Device,
}

/// Device bytes of one variant, per storage buffer in binding order
/// (nodes, distance, bends, hoops, robots, colours, robot frames, hoop
/// frames, node lists, chambers, df64 tables, chain scratch, commands,
/// sensors, bend multipliers; the frames' two read-backs are added by
/// [`fits_device`]).
pub type BufferBytes = [u64; crate::gpu::buffers::STORAGE_BUFFER_COUNT];

/// Device bytes of `model` on the GPU, per storage buffer: the sizes of the
/// arrays [`PackedBatch::pack`] makes of it (the same packing the batch
/// uploads; each variant counts the shared trigonometric table once, a
/// few kB of overestimate). A model the GPU cannot pack counts as 0: its
/// batch then fails with the packing's own error.
pub fn device_bytes(model: &Model) -> BufferBytes {
    match PackedBatch::pack(model, 1.0, 1, 1) {
        Ok(packed) => packed.storage_bytes().map(|(_, b)| b),
        Err(_) => [0; crate::gpu::buffers::STORAGE_BUFFER_COUNT],
    }
}

/// Whether a GPU batch needing `bytes` per buffer fits a device whose
/// storage buffers may hold `per_buffer` bytes each, within `total` bytes in
/// all (the two read-back buffers each hold both frame buffers and at most
/// the whole `sensors` buffer: an overestimate by its node accumulators).
pub fn fits_device(bytes: &BufferBytes, per_buffer: u64, total: u64) -> bool {
    let readback = bytes[6] + bytes[7] + bytes[13];
    bytes.iter().all(|&b| b <= per_buffer)
        && readback <= per_buffer
        && bytes.iter().sum::<u64>() + 2 * readback <= total
}

/// Host bytes of the frame samples of one variant.
fn sample_bytes(model: &Model, frames: u64) -> u64 {
    let per_frame = std::mem::size_of::<FrameSample>() + 4 * model.hoops.len() + 16;
    frames.saturating_mul(per_frame as u64)
}

impl Runner {
    /// Opens `backend` ([`Device::open`]): the GPU device and kernels
    /// once for every batch. [`Backend::Auto`] falls back to the CPU with
    /// a warning ([`Runner::fallback_warning`]).
    pub fn open(backend: Backend) -> Result<Self, SweepError> {
        Ok(Runner {
            device: Device::open(backend)?,
        })
    }

    /// A runner on an open device.
    pub fn on(device: Device) -> Self {
        Runner { device }
    }

    /// The device the runner uses.
    pub fn device_handle(&self) -> &Device {
        &self.device
    }

    /// Why [`Backend::Auto`] fell back to the CPU, if it did.
    pub fn fallback_warning(&self) -> Option<&str> {
        self.device.fallback_warning()
    }

    /// `gpu` or `cpu`.
    pub fn backend_name(&self) -> &'static str {
        self.device.backend_name()
    }

    /// The device, in words.
    pub fn device(&self) -> String {
        self.device.describe()
    }

    /// Per-buffer and total device byte limits of one GPU batch.
    fn gpu_limits(&self) -> Option<(u64, u64)> {
        self.device.gpu_pair().map(|(ctx, _)| {
            let per_buffer = ctx
                .limits
                .max_storage_buffer_binding_size
                .min(ctx.limits.max_buffer_size);
            (per_buffer, GPU_MEMORY_BUDGET)
        })
    }

    /// A simulation of `model` on this runner's backend (sharing its device
    /// and compiled kernels).
    pub fn simulation(&self, model: Model, h: f64, substeps: u32) -> Result<Simulation, GpuError> {
        self.device.simulation(model, h, substeps)
    }

    /// Runs the variants `ids` of `sweep` (in batches; see the module
    /// docs), telling `observer` about progress and each finished batch.
    /// A variant that fails its health check gets a failed row; the others
    /// go on. Device errors stop the run (finished batches are kept by the
    /// observer).
    pub fn run(
        &self,
        sweep: &Sweep,
        ids: &[usize],
        options: &RunOptions,
        observer: &mut dyn Observer,
    ) -> Result<(), SweepError> {
        let cap = options
            .batch_size
            .unwrap_or(if self.device.gpu_pair().is_some() {
                GPU_BATCH_MAX
            } else {
                CPU_BATCH
            })
            .max(1);
        // Group by (h, substeps per frame, frames), first appearance first.
        let mut groups: BTreeMap<(u64, u32, u64), (usize, Vec<usize>)> = BTreeMap::new();
        for (order, &id) in ids.iter().enumerate() {
            let v = &sweep.variants[id];
            groups
                .entry((v.substep.to_bits(), v.substeps_per_frame, v.frames))
                .or_insert_with(|| (order, Vec::new()))
                .1
                .push(id);
        }
        let mut ordered: Vec<(usize, Vec<usize>)> = groups.into_values().collect();
        ordered.sort_by_key(|(first, _)| *first);
        for (_, mut group) in ordered {
            group.sort_unstable();
            let mut pending = group.into_iter().peekable();
            while pending.peek().is_some() {
                // Build one batch: models until a limit is reached.
                let mut chunk: Vec<(usize, Model)> = Vec::new();
                let mut bytes: BufferBytes = [0; crate::gpu::buffers::STORAGE_BUFFER_COUNT];
                let mut host = 0u64;
                while let Some(&id) = pending.peek() {
                    if chunk.len() >= cap {
                        break;
                    }
                    let v = &sweep.variants[id];
                    let model = build_batch(&[sweep.scenario(id)?.robot_spec()?]);
                    let own = device_bytes(&model);
                    let own_host = sample_bytes(&model, v.frames);
                    if !chunk.is_empty() {
                        let mut grown = bytes;
                        for (g, b) in grown.iter_mut().zip(&own) {
                            *g += b;
                        }
                        let over_device = self.gpu_limits().is_some_and(|(per_buffer, total)| {
                            !fits_device(&grown, per_buffer, total)
                        });
                        if over_device || host + own_host > HOST_SAMPLE_BUDGET {
                            break;
                        }
                    }
                    for (a, b) in bytes.iter_mut().zip(&own) {
                        *a += b;
                    }
                    host += own_host;
                    chunk.push((id, model));
                    pending.next();
                }
                self.run_chunk(sweep, chunk, options, observer)?;
            }
        }
        Ok(())
    }

    /// Runs one batch, splitting it in two when the device refuses it.
    fn run_chunk(
        &self,
        sweep: &Sweep,
        chunk: Vec<(usize, Model)>,
        options: &RunOptions,
        observer: &mut dyn Observer,
    ) -> Result<(), SweepError> {
        let Some(&(first, _)) = chunk.first() else {
            return Ok(());
        };
        let v0 = &sweep.variants[first];
        let (h, substeps, frames) = (v0.substep, v0.substeps_per_frame, v0.frames);
        let mut batch = Model::default();
        for (_, model) in &chunk {
            batch.append(model);
        }
        // with error estimates the same batch runs again at h/2
        let twin_batch = sweep.error_estimate.then(|| batch.clone());
        let mut sim = match self.simulation(batch, h, substeps) {
            Ok(sim) => sim,
            Err(GpuError::LimitsExceeded { .. }) if chunk.len() > 1 => {
                let mut first_half = chunk;
                let second_half = first_half.split_off(first_half.len() / 2);
                self.run_chunk(sweep, first_half, options, observer)?;
                return self.run_chunk(sweep, second_half, options, observer);
            }
            Err(e) => return Err(e.into()),
        };
        // The batch holds the robots now; keep only the ids.
        let chunk: Vec<usize> = chunk.into_iter().map(|(id, _)| id).collect();
        sim.threads = options.threads;
        observer.batch_started(chunk.len());
        step_observed(&mut sim, frames, chunk.len(), observer)?;
        let backend = sim.backend_name();
        let summaries = |sim: &Simulation| -> Vec<crate::metrics::Summary> {
            chunk
                .iter()
                .enumerate()
                .map(|(r, id)| {
                    let warmup = sweep.variants[*id].warmup_cycles;
                    summarise(&sim.model.robots[r], &sim.samples[r], warmup)
                })
                .collect()
        };
        let at_h = summaries(&sim);
        let twins = match twin_batch {
            Some(batch) => {
                drop(sim);
                let mut twin = self.simulation(batch, h / 2.0, 2 * substeps)?;
                twin.threads = options.threads;
                step_observed(&mut twin, frames, chunk.len(), observer)?;
                Some(summaries(&twin))
            }
            None => None,
        };
        let rows = chunk
            .iter()
            .zip(&at_h)
            .enumerate()
            .map(|(r, (id, summary))| {
                let row = ResultRow::from_summary(&sweep.variants[*id], summary, backend);
                match &twins {
                    Some(twins) => row.with_twin(summary, &twins[r]),
                    None => row,
                }
            })
            .collect();
        observer.batch_done(rows)
    }
}

/// Steps `sim` by `frames` frames in chunks, telling `observer` the
/// robot-seconds simulated (and those skipped once every robot failed).
fn step_observed(
    sim: &mut Simulation,
    frames: u64,
    robots: usize,
    observer: &mut dyn Observer,
) -> Result<(), SweepError> {
    let frame_dt = sim.h * sim.substeps_per_frame as f64;
    let mut done = 0u64;
    while done < frames {
        if sim.all_failed() {
            observer.skipped((frames - done) as f64 * frame_dt * robots as f64);
            break;
        }
        let step = FRAMES_PER_REPORT.min(frames - done);
        sim.try_step_frames(step)?;
        done += step;
        observer.simulated(step as f64 * frame_dt * robots as f64);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn device_bytes_of_the_prototype_and_batch_limits() {
        let scenario = crate::scenario::Scenario::prototype();
        let model = build_batch(&[scenario.robot_spec().unwrap()]);
        let bytes = device_bytes(&model);
        let per_variant: u64 = bytes.iter().sum::<u64>() + 2 * (bytes[6] + bytes[7]);
        let nodes = model.node_count() as u64;
        assert_eq!(bytes[0], 64 * nodes, "4 vec4 per node");
        // Every constraint kind and frame buffer counts.
        assert!(bytes.iter().all(|&b| b > 0), "{bytes:?}");
        // the packing's own sizes
        let packed = PackedBatch::pack(&model, 1.0, 1, 1).unwrap();
        assert_eq!(
            bytes[1],
            16 * (model.stretch.len() + model.springs.len()) as u64
        );
        assert_eq!(
            per_variant + std::mem::size_of::<crate::gpu::layout::Globals>() as u64,
            packed.device_bytes()
        );
        println!(
            "prototype: {nodes} nodes, {per_variant} device bytes ({:.0} per node)",
            per_variant as f64 / nodes as f64
        );
        assert!((100..1000).contains(&(per_variant / nodes)));
        // A batch fits while every buffer and the total do.
        let times = |n: u64| bytes.map(|b| b * n);
        assert!(fits_device(&times(256), 128 << 20, GPU_MEMORY_BUDGET));
        assert!(!fits_device(&times(256), bytes[0] * 255, GPU_MEMORY_BUDGET));
        // the total counts the sensor report's read-back at its most too
        let needed = bytes.iter().sum::<u64>() + 2 * (bytes[6] + bytes[7] + bytes[13]);
        assert!(!fits_device(&times(256), u64::MAX, needed * 256 - 1));
        assert!(fits_device(&times(256), u64::MAX, needed * 256));
    }
}
