//! The GPU compute path (docs/physics.md, "Solver", GPU shape): WGSL kernels
//! step every robot of a batch in one dispatch per frame, mirroring the CPU
//! reference in `src/cpu/` stage by stage.
//!
//! - [`context`]: adapter and device choice (`WGPU_BACKEND`,
//!   `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF`), limits, typed errors.
//! - [`shaders`]: the WGSL files of `shaders/` and their `#import` step.
//! - [`layout`]: `#[repr(C)]` Pod twins of the WGSL structs.
//! - [`buffers`]: the batch's device buffers, packed from a [`Model`](crate::model::Model).
//! - [`kernels`]: the pipelines (one frame kernel, one entry point per
//!   stage for the parity tests) and their bind group layout.
//! - [`bench`](mod@bench): throughput of both backends (`braidworm bench`, `cargo bench`).
//! - [`batch`]: [`GpuBatch`], which steps frames and turns the small
//!   per-frame read-back into [`FrameSample`](crate::metrics::FrameSample)s.
//!
//! **Shape.** One workgroup of [`layout::WORKGROUP_SIZE`] threads steps one
//! robot by a whole frame: it loops over the frame's substeps inside the
//! kernel; per substep, threads stride over the robot's nodes (predict,
//! contact, finalize) or over the constraints of one colour (stretch, bend,
//! springs; hoops are one colour, a thread per hoop). Heterogeneous robots
//! sit side by side through the per-robot offset table (node range, colour
//! ranges, hoop range, parameters). A batch of thousands of variants is
//! thousands of workgroups; wider than the adapter's
//! `max_compute_workgroups_per_dimension`, the grid becomes 2-D.
//!
//! **Barriers.** Within a colour no two constraints share a node
//! ([`Model::check_colouring`](crate::model::Model::check_colouring), run
//! when a scenario is validated and again when a batch is packed), so the
//! threads write disjoint nodes; `storageBarrier()` + `workgroupBarrier()`
//! after each colour make the writes visible before the next colour reads
//! them. The `nodes` buffer is declared `@coherent` (SPIR-V's Coherent
//! decoration; wgpu's `MEMORY_DECORATION_COHERENT`, requested where the
//! adapter has it, [`GpuContext::coherent_storage`]): under the GLSL450
//! memory model naga emits, a non-coherent write need not be visible to
//! another invocation of the same dispatch even after the barrier (it works
//! on lavapipe and NVIDIA by driver behaviour, not by guarantee). Where the
//! feature is missing the attribute is dropped ([`shaders::without_coherent`]);
//! the alternative that needs no decoration at all is to keep a robot's
//! displacements in workgroup memory, which is coherent within the
//! workgroup by definition (issue 18, item 3). The workgroup counters
//! (`contact_total`, `non_finite_threads`) are cleared explicitly at the
//! start of every dispatch, not left to zero-initialisation. The node-parallel stages give every thread the same nodes, so
//! contact, finalize and the next substep's predict run without barriers
//! between them. Reductions (centre, mass moment, strain) are fixed-order
//! trees in workgroup memory, integer counts use workgroup atomics: no
//! float atomics, no scatter-add, so a run is bitwise reproducible and a
//! robot computes the same bits alone or in any batch.
//!
//! **Buffers** (bind group 0, 15 storage buffers of the shared types of
//! [`crate::layout`], within the adapters' limits: lavapipe 32, llvmpipe
//! 16, hardware far more; plus one uniform): `globals` (uniform), `nodes`
//! `(4 * total_nodes,)` vec4 (positions + inverse mass, the substep's
//! displacements, the positions' rounding residuals, velocities: the CPU's
//! [`State`](crate::state::State)), `distance` (the model's stretch
//! constraints then springs), `bends`, `hoops`, `robots` (offsets and
//! friction, pipe and actuation blocks), `colours`, `robot_frames`,
//! `hoop_frames`, `node_lists` (hoop paths, rings), `chambers` and
//! `df64_table` (waveform samples, the trigonometric table),
//! `chain_scratch` (the strand-chain solve's forward sweep), `commands`
//! (the actuators' commands, docs/control.md), `sensors` (per-node
//! contact force sums, then the sensor report) and `bend_lambda` (the bend
//! constraints' multipliers over a substep's sweeps); see [`buffers`]. A frame
//! reads back only the two frame buffers and, with sensing robots, the
//! sensor report.
//!
//! **Displacements in workgroup memory** (issue 18, item 3;
//! [`kernels::DisplacementStore`]). The substep's displacements are the
//! array every constraint of every colour reads and writes (about 260 of
//! the 610 bytes a node moves per substep). Where the batch's largest
//! robot fits the adapter's `max_compute_workgroup_storage_size` (12
//! bytes a node, rounded up to 256 nodes, beside the kernel's other
//! 2.6 KB: the prototype's 2080 nodes take 27.6 KB of lavapipe's 32 KB),
//! the frame kernel keeps them in the workgroup's own memory
//! (`DISPLACEMENTS_IN_WORKGROUP` in shaders/common.wgsl, a module
//! assembled per array size): predict writes every node's displacement
//! before anything reads it, and each dispatch ends by writing them back
//! to `nodes`, so the state read back is the same. The arithmetic is the
//! same, so the bits are (`tests/gpu_batch.rs`; every GPU test passes on
//! lavapipe with `BRAIDWORM_GPU_DISPLACEMENTS=workgroup`, the bitwise ones
//! bitwise, and `scripts/test-all` runs the scenario, route and cable
//! parity tests so a second time). `auto`, the default,
//! does so on a hardware adapter; on a software one the kernel ran slower
//! with it (lavapipe, 16 prototypes: 1.4e6 to 2.3e6 against 2.6e6 to 2.7e6
//! node-substeps/s with them in `nodes`, `braidworm bench --backend gpu
//! --displacements workgroup,nodes`), so it keeps them in `nodes` there;
//! `BRAIDWORM_GPU_DISPLACEMENTS` (`auto`, `workgroup`, `nodes`) and the
//! bench's `--displacements` choose. With the displacements in workgroup
//! memory, the colours of stretch, bend and springs (whose threads hand
//! each other nothing else) end with one workgroup barrier instead of a
//! storage and a workgroup barrier (`displacement_barrier`): for the
//! prototype 24 barriers per substep (2 chain colours, 2 sweeps of 10
//! bend colours, 2 spring colours); hoops and volume chambers,
//! and the barriers between substeps (positions are storage), keep both.
//!
//! **Precision and time.** f32 as on the CPU, with the CPU's displacement
//! form (constraints correct the substep's displacement, positions advance
//! by compensated summation); positions relative to a per-robot origin
//! that the GPU re-centres in exact 2^-6 m quanta and reports as a count of
//! quanta, the host keeping the origin in f64. The wave's phase comes from
//! the integer substep counter in 64-bit fixed point, never from an
//! accumulated float, and the waveform is evaluated in double-f32 and
//! rounded once, so hoop targets are the CPU's f64 targets rounded to f32.
//!
//! **Parity.** Every stage performs the CPU's f32 operations in the CPU's
//! order (glam's dot and cross term by term, differences before sums), and
//! rounding-sensitive sums (Kahan, error-free transforms) pass through
//! `opaque()` so a shader compiler cannot fold them. On Mesa's lavapipe the
//! GPU then computes the CPU's bits: every stage, and whole scenarios, are
//! bitwise equal to the reference (the frame metrics differ by ~1e-8 m,
//! reduced in a different order). Other drivers may fuse or approximate
//! operations; the tests allow for that with named tolerances by adapter
//! type (`tests/gpu_scenarios.rs`, `tests/gpu_parity.rs`: on a hardware
//! adapter the steady speed within 0.5 % and the same health outcome), and
//! two runs on one adapter are bitwise identical on any of them.

pub mod batch;
pub mod bench;
pub mod buffers;
pub mod context;
pub mod kernels;
pub mod layout;
pub mod shaders;

pub use batch::GpuBatch;
pub use context::{AdapterReport, GpuContext};
pub use kernels::{stage_names, GpuKernels, METRICS_STAGE};

use thiserror::Error;

/// Errors of the GPU path.
#[derive(Debug, Error)]
pub enum GpuError {
    /// No adapter could be found at all.
    #[error(
        "no GPU adapter found (backends {backends}); for a software adapter install Mesa's \
         lavapipe: `apt-get install mesa-vulkan-drivers`"
    )]
    NoAdapter {
        /// The backends searched (`WGPU_BACKEND` narrows them).
        backends: String,
    },
    /// `WGPU_ADAPTER_NAME` names no adapter.
    #[error("WGPU_ADAPTER_NAME={wanted}: no adapter's name contains it; found: {found}")]
    AdapterNotFound {
        /// The requested name (case-insensitive substring).
        wanted: String,
        /// The adapters that exist.
        found: String,
    },
    /// The adapter refused a device.
    #[error("requesting a device from {adapter}: {source}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// The batch needs more than the device allows.
    #[error("the batch needs {what} = {needed}, but the device allows at most {available}")]
    LimitsExceeded {
        /// Which limit.
        what: String,
        /// What the batch needs.
        needed: u64,
        /// What the device offers.
        available: u64,
    },
    /// A shader failed to assemble or to compile.
    #[error("shader: {0}")]
    Shader(String),
    /// A wgpu validation or out-of-memory error.
    #[error("GPU error: {0}")]
    Device(String),
    /// Mapping a read-back buffer failed.
    #[error("reading back {what}: {reason}")]
    ReadBack {
        /// Which buffer.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// The state or model handed to the batch does not match it.
    #[error("{0}")]
    Mismatch(String),
    /// The model holds something the kernels do not simulate.
    #[error("{0}")]
    Unsupported(String),
}
