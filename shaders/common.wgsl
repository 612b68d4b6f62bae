// common.wgsl: structs, bindings and helpers shared by every stage.
//
// Mirrors src/gpu/layout.rs (the `#[repr(C)]` Pod twins of these structs;
// tests/gpu_shaders.rs checks sizes and offsets against naga's layouter).
//
// A batch is flat arrays with a per-robot offset table (src/model.rs). One
// workgroup steps one robot: its threads stride over the robot's nodes, or
// over the constraints of one colour, and barriers separate colours and
// stages (src/gpu/mod.rs explains the barrier plan). Node indices inside
// constraints and hoop paths are global (into the batch's node arrays).

/// Threads per workgroup (one workgroup per robot).
const WORKGROUP_SIZE: u32 = 64u;
/// The most nodes one hoop path may have (src/cpu/hoops.rs MAX_HOOP_PATH).
const MAX_HOOP_PATH: u32 = 64u;
/// Origin shifts are whole multiples of this (m): 2^-6 (src/state.rs).
const RECENTRE_QUANTUM: f32 = 0.015625;
/// Re-centre when the mean node is farther than this from the origin (m).
const RECENTRE_DISTANCE: f32 = 0.125;

/// Chunk flags: the dispatch begins / ends a frame (src/gpu/batch.rs:
/// a frame may take several dispatches on drivers that bound the loop
/// iterations of one invocation, as llvmpipe does at 65535).
const CHUNK_FIRST: u32 = 1u;
const CHUNK_LAST: u32 = 2u;
/// Robot flag: the ground plane z = 0 exists.
const ROBOT_GROUND: u32 = 1u;
/// Robot flag: the robot is inside a pipe along x.
const ROBOT_PIPE: u32 = 2u;
/// Robot flag: direction-dependent (setae) friction.
const ROBOT_SETAE: u32 = 4u;
/// Robot flag: push-mode (hydraulic) hoops, `C >= 0`.
const ROBOT_PUSH: u32 = 8u;
/// Robot flag: the actuators follow their command with a first-order lag.
const ROBOT_LAG: u32 = 16u;
/// Words per volume chamber record: first ring, last ring, rest volume
/// (f32 bits), compliance (f32 bits).
const CHAMBER_WORDS: u32 = 4u;
/// Per-node ring table entry of a node that is on no ring.
const NOT_ON_A_RING: u32 = 0xffffffffu;
/// The most rings of a hydrostatic body (src/cpu/volume.rs MAX_VOLUME_RINGS).
const MAX_VOLUME_RINGS: u32 = 128u;
/// Hoop flag: the path closes on itself.
const HOOP_CLOSED: u32 = 1u;
/// Hoop flag: a failed actuator, always slack.
const HOOP_FAILED: u32 = 2u;
/// Waveform kinds (src/cam.rs Waveform).
const WAVEFORM_CAM: u32 = 0u;
const WAVEFORM_SINE: u32 = 1u;
const WAVEFORM_TABLE: u32 = 2u;

const TAU: f32 = 6.283185307179586;

/// Batch-wide constants.
struct Globals {
    /// Nodes in the batch: `nodes` holds positions at [0, n),
    /// displacements at [n, 2n), residuals at [2n, 3n), velocities at [3n, 4n).
    total_nodes: u32,
    /// Robots in the batch (workgroups past it return at once).
    robot_count: u32,
    /// Substeps per frame (one dispatch = one frame).
    substeps: u32,
    /// Workgroups along x of the dispatch grid (robot = x + y * width).
    dispatch_width: u32,
    /// Substep h, s.
    h: f32,
    /// Word offset in `words` of the trigonometric table: 256 entries of
    /// (cos hi, cos lo, sin hi, sin lo) at 2 pi i / 256, df64 f32 bits.
    trig_table: u32,
    /// 0, read at run time so that compilers cannot fold it (control.wgsl `opaque`).
    opaque_zero: u32,
    /// CHUNK_FIRST | CHUNK_LAST: which part of a frame this dispatch is.
    chunk_flags: u32,
}

/// A two-node distance constraint (strand stretch, return spring).
struct DistanceConstraint {
    a: u32,
    b: u32,
    rest_length: f32,
    compliance: f32,
}

/// A bend (sagitta length) constraint on the node triple a, b, c (along a
/// strand, or around a ring).
struct BendConstraint {
    a: u32,
    b: u32,
    c: u32,
    rest_sagitta: f32,
    compliance: f32,
}

/// One hoop actuator (static).
struct Hoop {
    /// First word of the path in `words` (global node indices).
    path_start: u32,
    path_len: u32,
    /// HOOP_CLOSED | HOOP_FAILED.
    flags: u32,
    /// Rest path length P_0, m.
    rest_perimeter: f32,
    /// Shortening at full activation, m.
    max_shortening: f32,
    /// XPBD compliance along the path, m/N (0 = rigid cable).
    compliance: f32,
    /// Phase offset `s z / lambda` of the hoop, fraction of a cycle in
    /// 64-bit fixed point (lo, hi): cycles * 2^64 mod 2^64.
    phase_offset: vec2<u32>,
}

/// One robot's entries in the batch arrays and its parameters.
struct RobotTable {
    node_start: u32,
    node_count: u32,
    tracked_node: u32,
    /// ROBOT_GROUND.
    flags: u32,
    /// Word offset in `words` of the stretch colours: one (start, end)
    /// pair of indices into `distance` per colour, in projection order.
    stretch_colours: u32,
    stretch_colour_count: u32,
    /// Word offset of the bend colour pairs (indices into `bends`).
    bend_colours: u32,
    bend_colour_count: u32,
    /// Word offset of the spring colour pairs (indices into `distance`).
    spring_colours: u32,
    spring_colour_count: u32,
    /// This robot's hoops in `hoops`: [hoop_start, hoop_start + hoop_count).
    hoop_start: u32,
    hoop_count: u32,
    /// Gravity, m/s^2.
    gravity: vec3<f32>,
    /// Contact radius, m.
    contact_radius: f32,
    mu_static: f32,
    mu_kinetic: f32,
    /// Velocity damping rate, 1/s.
    damping: f32,
    /// WAVEFORM_CAM, WAVEFORM_SINE or WAVEFORM_TABLE.
    waveform: u32,
    /// Word offset and length of the table samples (df64: two f32 bit
    /// patterns each) in `words`.
    table_start: u32,
    table_len: u32,
    /// Wave cycles per substep `f h`, 64-bit fixed point (lo, hi).
    cycles_per_step: vec2<u32>,
    /// Cam constants (df64) for the arm ratio r: 1 + r^2 and 2 r ...
    cam_a: vec2<f32>,
    cam_b: vec2<f32>,
    /// ... (1 + r) / (2 r) and 1 / (2 r).
    cam_d: vec2<f32>,
    cam_e: vec2<f32>,
    /// h / actuation ramp (df64); 0 = no ramp.
    ramp_rate: vec2<f32>,
    /// ROBOT_LAG: the actuators' lag factor 1 - exp(-h / tau).
    response_lag: f32,
    /// Word offset in `words` of the volume chamber records
    /// (CHAMBER_WORDS each) and their count.
    chamber_start: u32,
    chamber_count: u32,
    /// Word offset of the rings' node lists (global node indices,
    /// `ring_size` per ring, tail to head) and the nodes per ring.
    ring_start: u32,
    ring_size: u32,
    /// ROBOT_PIPE: inner radius (m) and the axis' (y, z) (m).
    pipe_radius: f32,
    pipe_axis: vec2<f32>,
    /// ROBOT_SETAE: coefficients toward -x and across the body (forward
    /// ones are mu_static, mu_kinetic).
    mu_static_backward: f32,
    mu_static_lateral: f32,
    mu_kinetic_backward: f32,
    mu_kinetic_lateral: f32,
    /// Word offset of the per-node ring table (hydrostatic robots): per
    /// node `ring << 8 | j`, or NOT_ON_A_RING.
    node_rings: u32,
    _pad: u32,
}

/// What the GPU reports per robot per frame (and the substep counter).
struct RobotFrame {
    /// Sum of m_i p_i over free nodes, robot-local, after re-centring (kg m).
    mass_moment: vec4<f32>,
    /// Sum of m_i r_i of the positions' rounding residuals (kg m).
    residual_moment: vec4<f32>,
    /// Tracked node: robot-local position and its residual (m), velocity (m/s).
    tracked_position: vec4<f32>,
    tracked_residual: vec4<f32>,
    tracked_velocity: vec4<f32>,
    /// Origin shift of this frame, in quanta of RECENTRE_QUANTUM (x, y).
    shift: vec2<i32>,
    /// Substeps taken by this robot (lo, hi): the time counter.
    step: vec2<u32>,
    /// Largest strand strain at the end of the frame.
    max_strand_strain: f32,
    /// 1 when every position, velocity and strain is finite.
    finite: u32,
    /// Node-substeps in ground contact during the frame.
    contact_sum: u32,
    _pad: u32,
}

/// What the GPU reports per hoop (last substep and frame accumulators).
struct HoopFrame {
    /// Cable tension of the last substep, N.
    tension: f32,
    /// Cable pulled in by the cam in the last substep while taut, m
    /// (negative while paid out; 0 when slack).
    shortening: f32,
    /// Peak tension during the frame, N.
    peak_tension: f32,
    /// Positive cable work during the frame, J (Kahan sum over substeps).
    work: f32,
    /// Kahan compensation of `work`.
    work_compensation: f32,
    /// Target path length of the last substep, m; +inf before the first
    /// (the CPU's slack `Control`); the next substep's previous target.
    target_length: f32,
    /// Activation w of the last substep.
    activation: f32,
    _pad: f32,
}

// Entry points find their robot as `wg.x + wg.y * globals.dispatch_width`
// (a 2-D grid for batches wider than one row), written out in each entry
// point so the index stays uniform for naga's uniformity analysis.
@group(0) @binding(0) var<uniform> globals: Globals;
/// (4 * total_nodes,) vec4: positions xyz + inverse mass (robot-local, m,
/// at the substep's start), then the substep's displacements, then the
/// positions' rounding residuals (compensated summation), then velocities
/// (m/s); w = 0 in the last three. See src/state.rs.
@group(0) @binding(1) var<storage, read_write> nodes: array<vec4<f32>>;
/// (total_stretch + total_springs,) stretch constraints, then springs.
@group(0) @binding(2) var<storage, read> distance: array<DistanceConstraint>;
/// (total_bend,) bend constraints.
@group(0) @binding(3) var<storage, read> bends: array<BendConstraint>;
/// (total_hoops,) hoop actuators.
@group(0) @binding(4) var<storage, read> hoops: array<Hoop>;
/// (robots,) per-robot offset table and parameters.
@group(0) @binding(5) var<storage, read> robots: array<RobotTable>;
/// (total_words,) colour ranges, hoop paths, waveform tables (f32 bits).
@group(0) @binding(6) var<storage, read> words: array<u32>;
/// (robots,) frame reports and substep counters.
@group(0) @binding(7) var<storage, read_write> robot_frames: array<RobotFrame>;
/// (total_hoops,) hoop reports.
@group(0) @binding(8) var<storage, read_write> hoop_frames: array<HoopFrame>;

/// Ground contacts of the workgroup's robot during a frame (integer:
/// exact in any order of addition).
var<workgroup> contact_total: atomic<u32>;

fn position(i: u32) -> vec3<f32> {
    return nodes[i].xyz;
}

fn inv_mass(i: u32) -> f32 {
    return nodes[i].w;
}

fn set_position(i: u32, x: vec3<f32>) {
    nodes[i] = vec4<f32>(x, nodes[i].w);
}

fn displacement(i: u32) -> vec3<f32> {
    return nodes[globals.total_nodes + i].xyz;
}

fn set_displacement(i: u32, d: vec3<f32>) {
    nodes[globals.total_nodes + i] = vec4<f32>(d, 0.0);
}

fn residual(i: u32) -> vec3<f32> {
    return nodes[2u * globals.total_nodes + i].xyz;
}

fn set_residual(i: u32, r: vec3<f32>) {
    nodes[2u * globals.total_nodes + i] = vec4<f32>(r, 0.0);
}

fn velocity(i: u32) -> vec3<f32> {
    return nodes[3u * globals.total_nodes + i].xyz;
}

fn set_velocity(i: u32, v: vec3<f32>) {
    nodes[3u * globals.total_nodes + i] = vec4<f32>(v, 0.0);
}

/// Node `a` minus node `b` during a substep, `(p_a - p_b) + (dx_a - dx_b)`:
/// differences first, so the small displacements keep their precision
/// (`cpu::relative`).
fn relative(a: u32, b: u32) -> vec3<f32> {
    return (position(a) - position(b)) + (displacement(a) - displacement(b));
}

/// `x` unchanged, but opaque to the shader compiler. Compensated sums and
/// error-free transforms rely on rounding, and a compiler that treats
/// floats as reals (Mesa's NIR does unless an instruction is marked exact,
/// which WGSL cannot say) folds `(a + b) - a` to `b` and their error terms
/// to 0. `globals.opaque_zero` is 0 at run time, which no compiler can know.
fn opaque(x: f32) -> f32 {
    return bitcast<f32>(bitcast<u32>(x) | globals.opaque_zero);
}

fn opaque3(x: vec3<f32>) -> vec3<f32> {
    return bitcast<vec3<f32>>(bitcast<vec3<u32>>(x) | vec3<u32>(globals.opaque_zero));
}

/// |x|^2 as glam computes it: (x x + y y) + z z.
fn length_squared(v: vec3<f32>) -> f32 {
    return v.x * v.x + v.y * v.y + v.z * v.z;
}

/// |x| as glam computes it: sqrt of `length_squared`.
fn vec_length(v: vec3<f32>) -> f32 {
    return sqrt(length_squared(v));
}

/// True for a finite f32 (neither NaN nor infinite), by its bits: WGSL has
/// no isnan and a compiler may assume comparisons see no NaN.
fn is_finite_f32(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) < 0x7f800000u;
}

fn is_finite_vec3(v: vec3<f32>) -> bool {
    return is_finite_f32(v.x) && is_finite_f32(v.y) && is_finite_f32(v.z);
}

/// Separates the colours or stages of one robot: every thread's storage
/// writes are visible to every other thread of the workgroup afterwards.
/// (storageBarrier is a control barrier with storage memory semantics;
/// workgroupBarrier adds the workgroup address space.)
fn colour_barrier() {
    storageBarrier();
    workgroupBarrier();
}
