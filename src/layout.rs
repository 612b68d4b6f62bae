//! The GPU-ready types and constants shared by the model, the CPU
//! reference and the WGSL kernels: one `#[repr(C)]` [`bytemuck::Pod`]
//! definition each, from which the WGSL struct and `const` declarations
//! are generated ([`wgsl_module`], the `layout` shader module that
//! `shaders/common.wgsl` imports). Nothing is written twice: a field added
//! here appears in the shaders, and `tests/gpu_shaders.rs` checks with
//! naga that WGSL lays every struct out at the offsets Rust does (WGSL
//! aligns `vec2` to 8 and `vec3`/`vec4` to 16 bytes; the Rust side pads
//! explicitly) and that every constant reads back with Rust's value.
//!
//! The model's constraint arrays ([`DistanceConstraint`],
//! [`BendConstraint`]) and friction coefficients ([`Friction`]) are these
//! types, so they are uploaded as they are.

use bytemuck::{Pod, Zeroable};
use std::fmt::Write;

/// A Rust field type with a WGSL twin.
pub trait WgslType {
    /// The WGSL type's name.
    const WGSL: &'static str;
}

macro_rules! wgsl_types {
    ($($t:ty => $w:expr),* $(,)?) => {
        $(impl WgslType for $t { const WGSL: &'static str = $w; })*
    };
}

wgsl_types! {
    u32 => "u32",
    i32 => "i32",
    f32 => "f32",
    [f32; 2] => "vec2<f32>",
    [f32; 3] => "vec3<f32>",
    [f32; 4] => "vec4<f32>",
    [u32; 2] => "vec2<u32>",
    [u32; 4] => "vec4<u32>",
    [i32; 2] => "vec2<i32>",
}

/// One field of a shared struct as Rust lays it out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldLayout {
    /// Field name (the same in WGSL).
    pub name: &'static str,
    /// WGSL type.
    pub wgsl_type: &'static str,
    /// Byte offset in the Rust struct.
    pub offset: usize,
}

/// A struct shared with the shaders.
pub trait SharedStruct: Pod {
    /// The struct's name (the same in WGSL).
    const NAME: &'static str;
    /// Its fields, in order, with their Rust offsets.
    fn fields() -> Vec<FieldLayout>;
    /// Its WGSL declaration (with the Rust docs as comments).
    fn wgsl() -> String;
}

macro_rules! shared_struct {
    (
        $(#[doc = $sdoc:expr])*
        pub struct $name:ident {
            $(
                $(#[doc = $fdoc:expr])*
                pub $field:ident : $ty:ty
            ),* $(,)?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[repr(C)]
        #[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable)]
        pub struct $name {
            $(
                $(#[doc = $fdoc])*
                pub $field: $ty,
            )*
        }

        impl WgslType for $name {
            const WGSL: &'static str = stringify!($name);
        }

        impl SharedStruct for $name {
            const NAME: &'static str = stringify!($name);
            fn fields() -> Vec<FieldLayout> {
                vec![$(FieldLayout {
                    name: stringify!($field),
                    wgsl_type: <$ty as WgslType>::WGSL,
                    offset: std::mem::offset_of!($name, $field),
                }),*]
            }
            fn wgsl() -> String {
                let mut out = String::new();
                $(let _ = writeln!(out, "///{}", $sdoc);)*
                let _ = writeln!(out, "struct {} {{", stringify!($name));
                $(
                    $(let _ = writeln!(out, "    ///{}", $fdoc);)*
                    let _ = writeln!(
                        out,
                        "    {}: {},",
                        stringify!($field),
                        <$ty as WgslType>::WGSL
                    );
                )*
                out.push_str("}\n");
                out
            }
        }
    };
}

/// A shared constant's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConstValue {
    /// An unsigned integer.
    U32(u32),
    /// A float.
    F32(f32),
}

macro_rules! shared_consts {
    ($(
        $(#[doc = $doc:expr])*
        $name:ident : $ty:ident = $value:expr;
    )*) => {
        $(
            $(#[doc = $doc])*
            pub const $name: $ty = $value;
        )*

        /// Every constant shared with the shaders: name, value and docs.
        pub fn shared_constants() -> Vec<(&'static str, ConstValue, &'static [&'static str])> {
            vec![$(
                (stringify!($name), shared_consts!(@value $ty $name), &[$($doc),*]),
            )*]
        }
    };
    (@value u32 $name:ident) => { ConstValue::U32($name) };
    (@value f32 $name:ident) => { ConstValue::F32($name) };
}

shared_consts! {
    /// Threads per workgroup: one workgroup steps one robot.
    WORKGROUP_SIZE: u32 = 64;
    /// The most nodes one hoop path may have.
    MAX_HOOP_PATH: u32 = 64;
    /// The most rings of a hydrostatic body.
    MAX_VOLUME_RINGS: u32 = 128;
    /// Origin shifts are whole multiples of this, m: 2^-6 (src/state.rs).
    RECENTRE_QUANTUM: f32 = 0.015625;
    /// Re-centre when the mean node is farther than this from the origin, m.
    RECENTRE_DISTANCE: f32 = 0.125;
    /// Chunk flag: the dispatch begins a frame (clears the frame accumulators).
    CHUNK_FIRST: u32 = 1;
    /// Chunk flag: the dispatch ends a frame (re-centres and reports).
    CHUNK_LAST: u32 = 2;
    /// Robot flag: the ground plane z = 0 exists.
    ROBOT_GROUND: u32 = 1;
    /// Robot flag: the robot is inside a pipe along x.
    ROBOT_PIPE: u32 = 2;
    /// Robot flag: direction-dependent (setae) friction.
    ROBOT_SETAE: u32 = 4;
    /// Robot flag: push-mode (hydraulic) hoops, `C >= 0`.
    ROBOT_PUSH: u32 = 8;
    /// Robot flag: the actuators follow their command with a first-order lag.
    ROBOT_LAG: u32 = 16;
    /// Robot flag: the hoops are split into sectors that share their end
    /// crossings (two hoop colours: even, then odd sectors).
    ROBOT_SECTORS: u32 = 32;
    /// Robot flag: the robot's sensors are measured at the end of every
    /// frame into the `sensors` buffer (shaders/sensors.wgsl).
    ROBOT_SENSORS: u32 = 64;
    /// Robot flag: the robot is inside a pipe route (RouteBlock).
    ROBOT_ROUTE: u32 = 128;
    /// Route piece kind: a straight line (src/route.rs).
    ROUTE_LINE: u32 = 0;
    /// Route piece kind: a circular arc.
    ROUTE_ARC: u32 = 1;
    /// Route piece kind: a helical turn.
    ROUTE_HELIX: u32 = 2;
    /// Entries (vec2 f32) of one route piece in `df64_table`.
    ROUTE_PIECE_ENTRIES: u32 = 12;
    /// Route radius profile: constant.
    PROFILE_CONSTANT: u32 = 0;
    /// Route radius profile: a table of (s, R) knots.
    PROFILE_TABLE: u32 = 1;
    /// Route radius profile: an hourglass (raised cosine).
    PROFILE_HOURGLASS: u32 = 2;
    /// Samples of an hourglass's waist within reach of a node before
    /// Newton's method refines its nearest point (src/route.rs
    /// `Profile::wall`, shaders/pipe.wgsl `route_hourglass_wall`).
    HOURGLASS_SAMPLES: u32 = 8;
    /// Newton steps on the nearest point of an hourglass's waist.
    HOURGLASS_NEWTON: u32 = 4;
    /// Per-node ring table entry of a node that is on no ring.
    NOT_ON_A_RING: u32 = u32::MAX;
    /// Hoop flag: the path closes on itself.
    HOOP_CLOSED: u32 = 1;
    /// Hoop flag: a failed actuator, always slack.
    HOOP_FAILED: u32 = 2;
    /// Hoop flag: a longitudinal cable (`control.cables`): it follows its
    /// commanded activation only, and pulls also on a push-mode robot.
    HOOP_CABLE: u32 = 4;
    /// Waveform kind: law-of-cosines cam.
    WAVEFORM_CAM: u32 = 0;
    /// Waveform kind: sine.
    WAVEFORM_SINE: u32 = 1;
    /// Waveform kind: tabulated.
    WAVEFORM_TABLE: u32 = 2;
}

shared_struct! {
    /// Batch-wide constants (a uniform buffer).
    pub struct Globals {
        /// Nodes in the batch: `nodes` holds positions at [0, n),
        /// displacements at [n, 2n), residuals at [2n, 3n), velocities at [3n, 4n).
        pub total_nodes: u32,
        /// Robots in the batch (workgroups past it return at once).
        pub robot_count: u32,
        /// Substeps of this dispatch (a frame, or a chunk of one).
        pub substeps: u32,
        /// Workgroups along x of the dispatch grid (robot = x + y * width).
        pub dispatch_width: u32,
        /// Substep h, s.
        pub h: f32,
        /// Index in `df64_table` of the trigonometric table: 256 entries of
        /// (cos, sin) at 2 pi i / 256, two df64 each.
        pub trig_table: u32,
        /// Always 0, read at run time so that compilers cannot fold
        /// rounding-sensitive arithmetic (control.wgsl `opaque`).
        pub opaque_zero: u32,
        /// CHUNK_FIRST | CHUNK_LAST: which part of a frame this dispatch is.
        pub chunk_flags: u32,
    }
}

shared_struct! {
    /// A two-node distance constraint (strand stretch, return spring),
    /// global node indices: `C = |x_a - x_b| - l0`.
    pub struct DistanceConstraint {
        /// Global index of the first node.
        pub a: u32,
        /// Global index of the second node.
        pub b: u32,
        /// Rest distance `l0`, m.
        pub rest_length: f32,
        /// XPBD compliance, m/N (inverse stiffness; 0 = rigid).
        pub compliance: f32,
    }
}

shared_struct! {
    /// A bend constraint on the sagitta length of the node triple a, b, c
    /// (along a strand, or around a ring), global node indices.
    pub struct BendConstraint {
        /// Global index of the first outer node.
        pub a: u32,
        /// Global index of the middle node.
        pub b: u32,
        /// Global index of the second outer node.
        pub c: u32,
        /// Rest sagitta length `|x_b - (x_a + x_c) / 2|`, m.
        pub rest_sagitta: f32,
        /// XPBD compliance, m/N.
        pub compliance: f32,
    }
}

shared_struct! {
    /// One hoop actuator (static part).
    pub struct Hoop {
        /// First entry of the path in `node_lists` (global node indices).
        pub path_start: u32,
        /// Nodes on the path.
        pub path_len: u32,
        /// HOOP_CLOSED | HOOP_FAILED | HOOP_CABLE.
        pub flags: u32,
        /// Rest path length P_0, m.
        pub rest_perimeter: f32,
        /// Shortening at full activation, m.
        pub max_shortening: f32,
        /// XPBD compliance along the path, m/N (0 = rigid cable).
        pub compliance: f32,
        /// Phase offset `s z / lambda` of the hoop, fraction of a cycle in
        /// 64-bit fixed point (lo, hi): cycles * 2^64 mod 2^64.
        pub phase_offset: [u32; 2],
    }
}

shared_struct! {
    /// A volume chamber: the tube through rings `first_ring..=last_ring`
    /// of a robot holds an incompressible fluid (`C = V - V0`).
    pub struct VolumeChamber {
        /// First ring of the chamber (tail side), an index into the robot's rings.
        pub first_ring: u32,
        /// Last ring (head side); neighbouring chambers share it.
        pub last_ring: u32,
        /// Enclosed volume at rest, m^3 (computed with the stage's arithmetic).
        pub rest_volume: f32,
        /// XPBD compliance `V_0 / K`, m^5/N (K the fluid's bulk modulus,
        /// Pa); the stage's `lambda / h^2` is the gauge pressure, Pa.
        pub compliance: f32,
    }
}

shared_struct! {
    /// Coulomb coefficients in the body's frame (an earthworm's setae):
    /// forward is the robot's +x (toward the head), lateral anything across
    /// it. Equal coefficients are isotropic Coulomb friction.
    pub struct Friction {
        /// Static coefficient for motion toward +x.
        pub static_forward: f32,
        /// Static coefficient for motion toward -x.
        pub static_backward: f32,
        /// Static coefficient across the body.
        pub static_lateral: f32,
        /// Kinetic coefficient for motion toward +x.
        pub kinetic_forward: f32,
        /// Kinetic coefficient for motion toward -x.
        pub kinetic_backward: f32,
        /// Kinetic coefficient across the body.
        pub kinetic_lateral: f32,
    }
}

impl Friction {
    /// The same coefficients in every direction.
    pub fn isotropic(mu_static: f32, mu_kinetic: f32) -> Self {
        Friction {
            static_forward: mu_static,
            static_backward: mu_static,
            static_lateral: mu_static,
            kinetic_forward: mu_kinetic,
            kinetic_backward: mu_kinetic,
            kinetic_lateral: mu_kinetic,
        }
    }

    /// Whether some direction differs from another.
    pub fn is_anisotropic(&self) -> bool {
        let s = self.static_forward;
        let k = self.kinetic_forward;
        self.static_backward != s
            || self.static_lateral != s
            || self.kinetic_backward != k
            || self.kinetic_lateral != k
    }
}

shared_struct! {
    /// The pipe block of a robot's table (ROBOT_PIPE).
    pub struct PipeBlock {
        /// Inner radius of the pipe wall, m.
        pub radius: f32,
        /// Padding (WGSL aligns the axis to 8 bytes).
        pub _pad: f32,
        /// The pipe axis' (y, z), m.
        pub axis: [f32; 2],
    }
}

shared_struct! {
    /// The route block of a robot's table (ROBOT_ROUTE): where its pieces
    /// and radius knots lie in `df64_table` (src/gpu/buffers.rs,
    /// `pack_route`) and its radius profile.
    pub struct RouteBlock {
        /// First entry of the route's pieces in `df64_table`
        /// (ROUTE_PIECE_ENTRIES each, the unbounded end runs first and last).
        pub first_piece: u32,
        /// Pieces.
        pub pieces: u32,
        /// PROFILE_CONSTANT, PROFILE_TABLE or PROFILE_HOURGLASS.
        pub profile: u32,
        /// Knots of a PROFILE_TABLE (s, R), after the pieces.
        pub knots: u32,
        /// Constant: (R, 0, 0, 0); hourglass: (R, throat, centre, length), m.
        pub profile_params: [f32; 4],
        /// The robot's index in the batch (its `robot_frames` entry holds
        /// `route_quanta`).
        pub robot: u32,
        /// Padding.
        pub _pad1: u32,
        /// Padding (WGSL rounds the struct up to 16 bytes).
        pub _pad2: [u32; 2],
    }
}

shared_struct! {
    /// The actuation block of a robot's table: the travelling wave's
    /// constants, evaluated on the device from the integer substep counter.
    pub struct ActuationBlock {
        /// WAVEFORM_CAM, WAVEFORM_SINE or WAVEFORM_TABLE.
        pub waveform: u32,
        /// ROBOT_LAG: the actuators' lag factor `1 - e^{-h / tau}`.
        pub response_lag: f32,
        /// Wave cycles per substep `f h`, 64-bit fixed point (lo, hi).
        pub cycles_per_step: [u32; 2],
        /// Cam constant `1 + r^2` (df64) for the arm ratio r.
        pub cam_a: [f32; 2],
        /// Cam constant `2 r` (df64).
        pub cam_b: [f32; 2],
        /// Cam constant `(1 + r) / (2 r)` (df64).
        pub cam_d: [f32; 2],
        /// Cam constant `1 / (2 r)` (df64).
        pub cam_e: [f32; 2],
        /// `h / actuation ramp` (df64); 0 = no ramp.
        pub ramp_rate: [f32; 2],
        /// First sample of the waveform table in `df64_table`.
        pub table_start: u32,
        /// Samples of the waveform table.
        pub table_len: u32,
    }
}

shared_struct! {
    /// One robot's offsets into the batch arrays, then its parameter
    /// blocks (friction, pipe, actuation).
    pub struct RobotTable {
        /// First node (global).
        pub node_start: u32,
        /// Nodes.
        pub node_count: u32,
        /// Tracked node (global).
        pub tracked_node: u32,
        /// ROBOT_GROUND | ROBOT_PIPE | ROBOT_SETAE | ROBOT_PUSH | ROBOT_LAG |
        /// ROBOT_SECTORS | ROBOT_SENSORS.
        pub flags: u32,
        /// First stretch colour in `colours`: (start, end) indices into `distance`.
        pub stretch_colours: u32,
        /// Stretch colours.
        pub stretch_colour_count: u32,
        /// First bend colour in `colours` (indices into `bends`).
        pub bend_colours: u32,
        /// Bend colours.
        pub bend_colour_count: u32,
        /// First spring colour in `colours` (indices into `distance`).
        pub spring_colours: u32,
        /// Spring colours.
        pub spring_colour_count: u32,
        /// First hoop in `hoops`.
        pub hoop_start: u32,
        /// Hoops.
        pub hoop_count: u32,
        /// First volume chamber in `chambers`.
        pub chamber_start: u32,
        /// Volume chambers.
        pub chamber_count: u32,
        /// First entry in `node_lists` of the rings' node lists (global
        /// node indices, `ring_size` per ring, tail to head).
        pub ring_start: u32,
        /// Nodes per ring.
        pub ring_size: u32,
        /// First entry in `node_lists` of the per-node ring table of a
        /// hydrostatic robot: per node `ring << 8 | j`, or NOT_ON_A_RING.
        pub node_rings: u32,
        /// Viscous drag rate of the ground on a touching node, 1/s.
        pub ground_drag: f32,
        /// Gauss-Seidel sweeps of the bend colours per substep (>= 1).
        pub bend_iterations: u32,
        /// First entry in `node_lists` of the robot's sensor table
        /// (ROBOT_SENSORS; src/gpu/buffers.rs `sensor_table`; also keeps
        /// gravity 16-byte aligned in WGSL).
        pub sensor_table: u32,
        /// Gravity, m/s^2.
        pub gravity: [f32; 3],
        /// Contact radius of every node, m.
        pub contact_radius: f32,
        /// A servo's largest activation step per substep, `h /
        /// min_stroke_time` (0 = no rate limit; src/control.rs
        /// `stroke_step`; also keeps `friction` at its offset).
        pub stroke_step: f32,
        /// Ground and pipe wall friction (forward coefficients also for an
        /// isotropic robot).
        pub friction: Friction,
        /// Velocity of a node per metre of substep displacement, 1/s:
        /// `max(1 - damping h, 0) / h` for the batch's substep, in f32 as the
        /// CPU's finalize forms it (also pads the pipe block to 8 bytes).
        pub velocity_scale: f32,
        /// The pipe.
        pub pipe: PipeBlock,
        /// The travelling wave.
        pub actuation: ActuationBlock,
        /// The pipe route (ROBOT_ROUTE).
        pub route: RouteBlock,
        /// Longitudinal cables (`control.cables`): the last `cable_count`
        /// of the robot's `hoop_count` actuators, each projected as a
        /// colour of its own after the hoops (shaders/hoops.wgsl).
        pub cable_count: u32,
        /// Strand solves and hoop projections again after the hoops, per
        /// substep (`solver.strand_passes`; shaders/repass.wgsl).
        pub strand_passes: u32,
        /// Padding (WGSL rounds the struct up to 16 bytes).
        pub _pad_cables2: [u32; 2],
    }
}

shared_struct! {
    /// What a robot reports per frame (and its substep counter), as the
    /// kernel's `end_frame` and the CPU's `metrics::reduce` write it.
    pub struct RobotFrame {
        /// Sum of m_i p_i over free nodes, robot-local, after re-centring, kg m (w unused).
        pub mass_moment: [f32; 4],
        /// Sum of m_i r_i of the positions' rounding residuals, kg m (w unused).
        pub residual_moment: [f32; 4],
        /// Tracked node position, robot-local, m (w unused).
        pub tracked_position: [f32; 4],
        /// Rounding residual of the tracked node's position, m (w unused).
        pub tracked_residual: [f32; 4],
        /// Tracked node velocity, m/s (w unused).
        pub tracked_velocity: [f32; 4],
        /// Origin shift of this frame, in quanta of RECENTRE_QUANTUM (x, y).
        pub shift: [i32; 2],
        /// Substeps taken by this robot (lo, hi): the time counter.
        pub step: [u32; 2],
        /// Largest strand strain at the end of the frame.
        pub max_strand_strain: f32,
        /// 1 when every position, velocity and strain is finite.
        pub finite: u32,
        /// Node-substeps in contact during the frame.
        pub contact_sum: u32,
        /// A route robot (ROBOT_ROUTE): the largest wall normal force on a
        /// node during the frame, N (`m p / h^2`, src/cpu/pipe.rs `route`;
        /// shaders/pipe.wgsl `route_node`); 0 otherwise, and 0 from the
        /// CPU's `metrics::reduce::robot_frame` (the CPU's route progress is
        /// `cpu::route_progress`, src/cpu/mod.rs).
        pub peak_wall_force: f32,
        /// The origin's offset from the route's build frame,
        /// `origin - frame_origin` in quanta of RECENTRE_QUANTUM (x, y):
        /// kept on the device from frame to frame for route contact.
        pub route_quanta: [i32; 2],
        /// A route robot: the arclength of the nearest centreline point of
        /// its hindmost and foremost free node (tail, head) at the frame's
        /// end, m (src/cpu/mod.rs `route_progress`); 0 otherwise.
        pub route_s: [f32; 2],
    }
}

shared_struct! {
    /// What a hoop reports (its last substep and the frame's accumulators).
    pub struct HoopFrame {
        /// Cable tension of the last substep, N.
        pub tension: f32,
        /// Cable pulled in by the cam in the last substep while taut, m
        /// (negative while paid out; 0 when slack).
        pub shortening: f32,
        /// Peak tension during the frame (largest magnitude, signed), N.
        pub peak_tension: f32,
        /// Positive cable work during the frame, J (Kahan sum over substeps).
        pub work: f32,
        /// Kahan compensation of `work`.
        pub work_compensation: f32,
        /// Target path length of the last substep, m; +inf before the
        /// first; the next substep's previous target.
        pub target_length: f32,
        /// Activation w of the last substep.
        pub activation: f32,
        /// Sum of the frame's substep tensions, N (in substep order): over
        /// the frame's substeps, the frame-mean tension.
        pub tension_sum: f32,
    }
}

/// The WGSL text of a constant's value, exact (f32 printed with enough
/// digits to read back the same bits).
fn wgsl_value(value: ConstValue) -> String {
    match value {
        ConstValue::U32(v) => format!("{v}u"),
        ConstValue::F32(v) => format!("{v:?}"),
    }
}

/// The `layout` shader module: every shared constant and struct.
pub fn wgsl_module() -> String {
    let mut out =
        String::from("// layout: generated by src/layout.rs from the Rust types; do not edit.\n\n");
    for (name, value, docs) in shared_constants() {
        for d in docs {
            let _ = writeln!(out, "///{d}");
        }
        let ty = match value {
            ConstValue::U32(_) => "u32",
            ConstValue::F32(_) => "f32",
        };
        let _ = writeln!(out, "const {name}: {ty} = {};", wgsl_value(value));
    }
    for s in [
        Globals::wgsl(),
        DistanceConstraint::wgsl(),
        BendConstraint::wgsl(),
        Hoop::wgsl(),
        VolumeChamber::wgsl(),
        Friction::wgsl(),
        PipeBlock::wgsl(),
        RouteBlock::wgsl(),
        ActuationBlock::wgsl(),
        RobotTable::wgsl(),
        RobotFrame::wgsl(),
        HoopFrame::wgsl(),
    ] {
        out.push('\n');
        out.push_str(&s);
    }
    out
}

/// The name, size and Rust field layout of every shared struct.
pub fn shared_structs() -> Vec<(&'static str, usize, Vec<FieldLayout>)> {
    fn entry<T: SharedStruct>() -> (&'static str, usize, Vec<FieldLayout>) {
        (T::NAME, std::mem::size_of::<T>(), T::fields())
    }
    vec![
        entry::<Globals>(),
        entry::<DistanceConstraint>(),
        entry::<BendConstraint>(),
        entry::<Hoop>(),
        entry::<VolumeChamber>(),
        entry::<Friction>(),
        entry::<PipeBlock>(),
        entry::<RouteBlock>(),
        entry::<ActuationBlock>(),
        entry::<RobotTable>(),
        entry::<RobotFrame>(),
        entry::<HoopFrame>(),
    ]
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
/// `i < 256`, `cos(2 pi i / 256)` then `sin(2 pi i / 256)`, as df64.
pub fn trig_table() -> Vec<[f32; 2]> {
    let mut entries = Vec::with_capacity(2 * TRIG_TABLE_LEN);
    for i in 0..TRIG_TABLE_LEN {
        let phi = std::f64::consts::TAU * i as f64 / TRIG_TABLE_LEN as f64;
        entries.push(df64(phi.cos()));
        entries.push(df64(phi.sin()));
    }
    entries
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
