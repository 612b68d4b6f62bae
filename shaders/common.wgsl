// common.wgsl: structs, bindings and helpers shared by every stage.
//
// The structs and constants come from the generated `layout` module
// (src/layout.rs: one Rust definition each; tests/gpu_shaders.rs checks
// naga's offsets against Rust's).
//
// A batch is flat arrays with a per-robot offset table (src/model.rs). One
// workgroup steps one robot: its threads stride over the robot's nodes, or
// over the constraints of one colour, and barriers separate colours and
// stages (src/gpu/mod.rs explains the barrier plan). Node indices inside
// constraints and hoop paths are global (into the batch's node arrays).

#import layout

const TAU: f32 = 6.283185307179586;

// Entry points find their robot as `wg.x + wg.y * globals.dispatch_width`
// (a 2-D grid for batches wider than one row), written out in each entry
// point so the index stays uniform for naga's uniformity analysis.
@group(0) @binding(0) var<uniform> globals: Globals;
/// (4 * total_nodes,) vec4: positions xyz + inverse mass (robot-local, m,
/// at the substep's start), then the substep's displacements, then the
/// positions' rounding residuals (compensated summation), then velocities
/// (m/s); w = 0 in the last three. See src/state.rs.
/// Threads hand displacements to each other through it at every colour, so
/// it is `@coherent` (SPIR-V's Coherent decoration: a write is visible to
/// the workgroup's other threads after the barrier, by guarantee rather
/// than by a driver's cache behaviour); src/gpu/shaders.rs drops the
/// attribute on an adapter without wgpu's MEMORY_DECORATION_COHERENT.
@coherent @group(0) @binding(1) var<storage, read_write> nodes: array<vec4<f32>>;
/// (total_stretch + total_springs,) stretch constraints, then springs.
@group(0) @binding(2) var<storage, read> distance: array<DistanceConstraint>;
/// (total_bend,) bend constraints.
@group(0) @binding(3) var<storage, read> bends: array<BendConstraint>;
/// (total_hoops,) hoop actuators.
@group(0) @binding(4) var<storage, read> hoops: array<Hoop>;
/// (robots,) per-robot offset table and parameter blocks.
@group(0) @binding(5) var<storage, read> robots: array<RobotTable>;
/// (total_colours,) colour ranges: (start, end) indices into `distance`
/// or `bends`, every robot's stretch, bend and spring colours in order; a
/// stretch colour is the range of its strand chains' entries here, each
/// chain entry its range of stretch constraints in `distance`.
@group(0) @binding(6) var<storage, read> colours: array<vec2<u32>>;
/// (robots,) frame reports and substep counters.
@group(0) @binding(7) var<storage, read_write> robot_frames: array<RobotFrame>;
/// (total_hoops,) hoop reports.
@group(0) @binding(8) var<storage, read_write> hoop_frames: array<HoopFrame>;
/// (total_hoop_path_nodes + ring nodes + ring tables,) global node
/// indices: hoop paths, the rings of hydrostatic robots, and their per-node
/// ring tables (`ring << 8 | j`, or NOT_ON_A_RING).
@group(0) @binding(9) var<storage, read> node_lists: array<u32>;
/// (total_chambers,) hydrostatic volume chambers.
@group(0) @binding(10) var<storage, read> chambers: array<VolumeChamber>;
/// df64 values (hi, lo): waveform table samples, then the trigonometric
/// table (cos and sin at 2 pi i / 256).
@group(0) @binding(11) var<storage, read> df64_table: array<vec2<f32>>;
/// (2 * total_stretch,) the strand-chain solve's forward sweep, two vec4
/// per stretch constraint: (n, c') and (d', 0, 0, 0) (stretch.wgsl).
@group(0) @binding(12) var<storage, read_write> chain_scratch: array<vec4<f32>>;
/// (total_hoops,) every actuator's command of the control period,
/// (activation, wave_gain) (src/controller.rs `HoopCommand`), written by
/// the host.
@group(0) @binding(13) var<storage, read> commands: array<vec2<f32>>;
/// Sensing robots (ROBOT_SENSORS) only: (total_nodes,) each node's contact
/// force summed over the frame's substeps (xyz, N), then the sensor report
/// (sensors.wgsl, src/sensors.rs `SensorReport`).
@group(0) @binding(14) var<storage, read_write> sensors: array<vec4<f32>>;
/// (total_bend,) each bend constraint's XPBD multiplier, accumulated over
/// the bend sweeps of one substep (bend.wgsl); only the thread that
/// projects a constraint touches its entry.
@group(0) @binding(15) var<storage, read_write> bend_lambda: array<f32>;

/// Adds a substep's contact force `f` (N) to node `n`'s frame sum, for a
/// sensing robot (`cpu::contact`, `cpu::pipe`: `State::contact_force`).
fn add_contact_force(robot: RobotTable, n: u32, f: vec3<f32>) {
    if (robot.flags & ROBOT_SENSORS) != 0u {
        sensors[n] = vec4<f32>(sensors[n].xyz + f, 0.0);
    }
}

/// Ground contacts of the workgroup's robot during a frame (integer:
/// exact in any order of addition).
var<workgroup> contact_total: atomic<u32>;

/// Clears `contact_total` before the workgroup adds to it: explicitly, not
/// by relying on the zero-initialisation of workgroup memory.
fn reset_contact_total(lid: u32) {
    if lid == 0u {
        atomicStore(&contact_total, 0u);
    }
    workgroupBarrier();
}

fn position(i: u32) -> vec3<f32> {
    return nodes[i].xyz;
}

fn inv_mass(i: u32) -> f32 {
    return nodes[i].w;
}

fn set_position(i: u32, x: vec3<f32>) {
    nodes[i] = vec4<f32>(x, nodes[i].w);
}

/// Where the frame kernel keeps the substep's displacements, the array the
/// constraints of every colour read and write (src/gpu/kernels.rs
/// `DisplacementStore`): in `nodes` (false), or, in the module that
/// src/gpu/shaders.rs `with_workgroup_displacements` makes for robots of
/// at most `WORKGROUP_DISPLACEMENT_FLOATS / 3` nodes, in the workgroup's
/// own memory (true), three f32 per node of the workgroup's robot, loaded
/// by nothing (the opening node stage, predict, writes every node's first)
/// and written back to `nodes` at the end of each dispatch
/// (`store_workgroup_displacements`). Only the frame kernel `step_frame`
/// of that module runs with it; the one-stage test entry points run from
/// the module with the displacements in `nodes`.
const DISPLACEMENTS_IN_WORKGROUP: bool = false;
/// Floats of `workgroup_displacement` (3 per node; 3 where unused).
const WORKGROUP_DISPLACEMENT_FLOATS: u32 = 3u;
var<workgroup> workgroup_displacement: array<f32, WORKGROUP_DISPLACEMENT_FLOATS>;
/// The workgroup's robot's first node (`robot.node_start`), set by the
/// frame kernel before its first stage, for `workgroup_displacement`'s
/// robot-local index.
var<private> displacement_base: u32;

fn displacement(i: u32) -> vec3<f32> {
    if DISPLACEMENTS_IN_WORKGROUP {
        let k = 3u * (i - displacement_base);
        return vec3<f32>(
            workgroup_displacement[k],
            workgroup_displacement[k + 1u],
            workgroup_displacement[k + 2u]
        );
    }
    return nodes[globals.total_nodes + i].xyz;
}

fn set_displacement(i: u32, d: vec3<f32>) {
    if DISPLACEMENTS_IN_WORKGROUP {
        let k = 3u * (i - displacement_base);
        workgroup_displacement[k] = d.x;
        workgroup_displacement[k + 1u] = d.y;
        workgroup_displacement[k + 2u] = d.z;
        return;
    }
    nodes[globals.total_nodes + i] = vec4<f32>(d, 0.0);
}

/// Writes the workgroup's displacements back to `nodes` (the thread's own
/// nodes), so that the state read back holds the last substep's
/// displacements as the CPU's does; nothing where they live in `nodes`.
/// Call after a barrier.
fn store_workgroup_displacements(robot: RobotTable, lid: u32) {
    if DISPLACEMENTS_IN_WORKGROUP {
        for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
            let n = robot.node_start + i;
            nodes[globals.total_nodes + n] = vec4<f32>(displacement(n), 0.0);
        }
    }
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

/// a . b as glam computes it: (a.x b.x + a.y b.y) + a.z b.z.
fn vec_dot(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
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

/// Separates the colours of a stage whose threads hand each other nothing
/// but displacements (stretch, bend, springs: their other arrays, the
/// chain solve's scratch and the bend multipliers, are touched only by the
/// thread that owns the chain or the constraint): with the displacements
/// in workgroup memory one workgroup barrier is enough, else
/// [`colour_barrier`].
fn displacement_barrier() {
    if DISPLACEMENTS_IN_WORKGROUP {
        workgroupBarrier();
    } else {
        colour_barrier();
    }
}
