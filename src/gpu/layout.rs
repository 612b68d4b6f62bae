//! `#[repr(C)]` [`bytemuck::Pod`] twins of the WGSL structs in
//! `shaders/common.wgsl`, field for field. `tests/gpu_shaders.rs` checks
//! every size and field offset against naga's layout of the shader, so a
//! change on one side that is not made on the other fails `cargo test`.
//!
//! Names match the WGSL names; units and meanings are documented there and
//! repeated here where a field is not obvious.

use bytemuck::{Pod, Zeroable};

/// Threads per workgroup (`WORKGROUP_SIZE` in common.wgsl): one workgroup
/// steps one robot.
pub const WORKGROUP_SIZE: u32 = 64;

/// The most nodes one hoop path may have (`MAX_HOOP_PATH`, the CPU's
/// [`crate::cpu::hoops::MAX_HOOP_PATH`]).
pub const MAX_HOOP_PATH: u32 = crate::cpu::hoops::MAX_HOOP_PATH as u32;

/// Chunk flag: the dispatch begins a frame (clears the frame accumulators).
pub const CHUNK_FIRST: u32 = 1;
/// Chunk flag: the dispatch ends a frame (re-centres and reports).
pub const CHUNK_LAST: u32 = 2;
/// Robot flag: the ground plane exists.
pub const ROBOT_GROUND: u32 = 1;
/// Robot flag: the robot is inside a pipe.
pub const ROBOT_PIPE: u32 = 2;
/// Robot flag: direction-dependent (setae) friction.
pub const ROBOT_SETAE: u32 = 4;
/// Robot flag: push-mode (hydraulic) hoops.
pub const ROBOT_PUSH: u32 = 8;
/// Robot flag: the actuators follow their command with a first-order lag.
pub const ROBOT_LAG: u32 = 16;
/// Per-node ring table entry of a node that is not a crossing of a ring.
pub const NOT_ON_A_RING: u32 = u32::MAX;
/// Words per volume chamber record (first ring, last ring, rest volume
/// bits, compliance bits).
pub const CHAMBER_WORDS: u32 = 4;
/// The most rings of a hydrostatic body ([`crate::cpu::volume::MAX_VOLUME_RINGS`]).
pub const MAX_VOLUME_RINGS: u32 = crate::cpu::volume::MAX_VOLUME_RINGS as u32;
/// Hoop flag: the path closes on itself.
pub const HOOP_CLOSED: u32 = 1;
/// Hoop flag: a failed actuator.
pub const HOOP_FAILED: u32 = 2;
/// Waveform kind: law-of-cosines cam.
pub const WAVEFORM_CAM: u32 = 0;
/// Waveform kind: sine.
pub const WAVEFORM_SINE: u32 = 1;
/// Waveform kind: tabulated.
pub const WAVEFORM_TABLE: u32 = 2;

/// Batch-wide constants (a uniform buffer).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct Globals {
    /// Nodes in the batch.
    pub total_nodes: u32,
    /// Robots in the batch.
    pub robot_count: u32,
    /// Substeps of this dispatch (a frame, or a chunk of one).
    pub substeps: u32,
    /// Workgroups along x of the dispatch grid.
    pub dispatch_width: u32,
    /// Substep h, s.
    pub h: f32,
    /// Word offset of the trigonometric table (256 x cos hi, cos lo, sin hi, sin lo).
    pub trig_table: u32,
    /// Always 0; the shaders read it to keep compilers from folding
    /// rounding-sensitive arithmetic (control.wgsl `opaque`).
    pub opaque_zero: u32,
    /// [`CHUNK_FIRST`] | [`CHUNK_LAST`]: which part of a frame this
    /// dispatch is (a frame may take several dispatches of `substeps` each).
    pub chunk_flags: u32,
}

/// A distance constraint (stretch or spring), global node indices.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct DistanceConstraint {
    /// First node.
    pub a: u32,
    /// Second node.
    pub b: u32,
    /// Rest length, m.
    pub rest_length: f32,
    /// Compliance, m/N.
    pub compliance: f32,
}

/// A bend (sagitta length) constraint, global node indices.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct BendConstraint {
    /// First outer node.
    pub a: u32,
    /// Middle node.
    pub b: u32,
    /// Second outer node.
    pub c: u32,
    /// Rest sagitta length, m.
    pub rest_sagitta: f32,
    /// Compliance, m/N.
    pub compliance: f32,
}

/// One hoop actuator (static part).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct Hoop {
    /// First word of the path in the words buffer.
    pub path_start: u32,
    /// Nodes on the path.
    pub path_len: u32,
    /// [`HOOP_CLOSED`] | [`HOOP_FAILED`].
    pub flags: u32,
    /// Rest path length, m.
    pub rest_perimeter: f32,
    /// Shortening at full activation, m.
    pub max_shortening: f32,
    /// XPBD compliance along the path, m/N (0 = rigid).
    pub compliance: f32,
    /// Phase offset `s z / lambda`, cycles in 64-bit fixed point (lo, hi).
    pub phase_offset: [u32; 2],
}

/// One robot's offsets and parameters.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct RobotTable {
    /// First node (global).
    pub node_start: u32,
    /// Nodes.
    pub node_count: u32,
    /// Tracked node (global).
    pub tracked_node: u32,
    /// [`ROBOT_GROUND`].
    pub flags: u32,
    /// Word offset of the stretch colour ranges (start, end pairs).
    pub stretch_colours: u32,
    /// Stretch colours.
    pub stretch_colour_count: u32,
    /// Word offset of the bend colour ranges.
    pub bend_colours: u32,
    /// Bend colours.
    pub bend_colour_count: u32,
    /// Word offset of the spring colour ranges.
    pub spring_colours: u32,
    /// Spring colours.
    pub spring_colour_count: u32,
    /// First hoop.
    pub hoop_start: u32,
    /// Hoops.
    pub hoop_count: u32,
    /// Gravity, m/s^2.
    pub gravity: [f32; 3],
    /// Contact radius, m.
    pub contact_radius: f32,
    /// Static friction coefficient.
    pub mu_static: f32,
    /// Kinetic friction coefficient.
    pub mu_kinetic: f32,
    /// Velocity damping rate, 1/s.
    pub damping: f32,
    /// [`WAVEFORM_CAM`], [`WAVEFORM_SINE`] or [`WAVEFORM_TABLE`].
    pub waveform: u32,
    /// Word offset of the table samples (df64 pairs of f32 bits).
    pub table_start: u32,
    /// Table samples.
    pub table_len: u32,
    /// Wave cycles per substep `f h`, 64-bit fixed point (lo, hi).
    pub cycles_per_step: [u32; 2],
    /// Cam constant `1 + r^2` (df64).
    pub cam_a: [f32; 2],
    /// Cam constant `2 r` (df64).
    pub cam_b: [f32; 2],
    /// Cam constant `(1 + r) / (2 r)` (df64).
    pub cam_d: [f32; 2],
    /// Cam constant `1 / (2 r)` (df64).
    pub cam_e: [f32; 2],
    /// `h / actuation ramp` (df64); 0 = no ramp.
    pub ramp_rate: [f32; 2],
    /// The actuators' lag factor `1 - e^{-h / tau}` ([`ROBOT_LAG`]).
    pub response_lag: f32,
    /// Word offset of the volume chamber records ([`CHAMBER_WORDS`] each).
    pub chamber_start: u32,
    /// Volume chambers.
    pub chamber_count: u32,
    /// Word offset of the rings' node lists (`ring_size` global indices per ring).
    pub ring_start: u32,
    /// Nodes per ring.
    pub ring_size: u32,
    /// Inner radius of the pipe, m ([`ROBOT_PIPE`]).
    pub pipe_radius: f32,
    /// The pipe axis' (y, z), m.
    pub pipe_axis: [f32; 2],
    /// Setae ([`ROBOT_SETAE`]): static coefficient toward -x.
    pub mu_static_backward: f32,
    /// Static coefficient across the body.
    pub mu_static_lateral: f32,
    /// Kinetic coefficient toward -x.
    pub mu_kinetic_backward: f32,
    /// Kinetic coefficient across the body.
    pub mu_kinetic_lateral: f32,
    /// Word offset of the per-node ring table of a hydrostatic robot: for
    /// each of its nodes `ring << 8 | j` (node j of ring `ring`), or
    /// [`NOT_ON_A_RING`].
    pub node_rings: u32,
    /// Padding.
    pub _pad: u32,
}

/// What the GPU reports per robot per frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct RobotFrame {
    /// `sum m_i p_i` over free nodes, robot-local, kg m (w unused).
    pub mass_moment: [f32; 4],
    /// `sum m_i r_i` of the positions' rounding residuals, kg m (w unused).
    pub residual_moment: [f32; 4],
    /// Tracked node position, robot-local, m (w unused).
    pub tracked_position: [f32; 4],
    /// Rounding residual of the tracked node's position, m (w unused).
    pub tracked_residual: [f32; 4],
    /// Tracked node velocity, m/s (w unused).
    pub tracked_velocity: [f32; 4],
    /// Origin shift of the frame in quanta of [`crate::state::RECENTRE_QUANTUM`].
    pub shift: [i32; 2],
    /// Substep counter after the frame (lo, hi).
    pub step: [u32; 2],
    /// Largest strand strain.
    pub max_strand_strain: f32,
    /// 1 when everything is finite.
    pub finite: u32,
    /// Node-substeps in ground contact during the frame.
    pub contact_sum: u32,
    /// Padding.
    pub _pad: u32,
}

/// What the GPU reports per hoop.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
pub struct HoopFrame {
    /// Cable tension of the last substep, N.
    pub tension: f32,
    /// Cable pulled in by the cam in the last substep while taut, m.
    pub shortening: f32,
    /// Peak tension during the frame, N.
    pub peak_tension: f32,
    /// Positive work during the frame, J.
    pub work: f32,
    /// Kahan compensation of `work`.
    pub work_compensation: f32,
    /// Target path length of the last substep, m (+inf = slack).
    pub target_length: f32,
    /// Activation of the last substep.
    pub activation: f32,
    /// Padding.
    pub _pad: f32,
}

/// `x` as double-f32 (hi, lo): `hi = x as f32`, `lo = (x - hi) as f32`,
/// the form the shaders' df64 arithmetic uses (~48 significant bits).
pub fn df64(x: f64) -> [f32; 2] {
    let hi = x as f32;
    [hi, (x - hi as f64) as f32]
}

/// Entries of the trigonometric table (multiples of 2 pi / 256).
pub const TRIG_TABLE_LEN: usize = 256;

/// The trigonometric table the shaders' `cos_cycles` reads: for
/// `i < 256`, `cos(2 pi i / 256)` and `sin(2 pi i / 256)` as df64, as f32
/// bit patterns `(cos hi, cos lo, sin hi, sin lo)`.
pub fn trig_table() -> Vec<u32> {
    let mut words = Vec::with_capacity(4 * TRIG_TABLE_LEN);
    for i in 0..TRIG_TABLE_LEN {
        let phi = std::f64::consts::TAU * i as f64 / TRIG_TABLE_LEN as f64;
        for v in [phi.cos(), phi.sin()] {
            let [hi, lo] = df64(v);
            words.push(hi.to_bits());
            words.push(lo.to_bits());
        }
    }
    words
}

/// The 64-bit fixed-point fraction of `cycles` (mod 1): `frac * 2^64`,
/// as (lo, hi) words. Used for the wave's cycles per substep and the hoop
/// phase offsets, so the GPU's phase `n * (f h) + offset` is exact modulo
/// whole cycles.
pub fn fixed_cycles(cycles: f64) -> [u32; 2] {
    let frac = cycles - cycles.floor();
    // frac in [0, 1); frac * 2^64 saturates at u64::MAX for frac -> 1.
    let fixed = if frac.is_finite() {
        (frac * 18_446_744_073_709_551_616.0) as u64
    } else {
        0
    };
    [fixed as u32, (fixed >> 32) as u32]
}
