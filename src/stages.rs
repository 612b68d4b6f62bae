//! The solver's stage table: one [`StageDesc`] per stage of a substep, in
//! the order they run. Everything that depends on the stage sequence
//! iterates over [`SUBSTEP_STAGES`]:
//!
//! - the CPU reference's substep ([`crate::cpu::substep`]) calls each
//!   entry's [`StageDesc::cpu`];
//! - the GPU frame kernel's substep is generated from it
//!   ([`wgsl_stage_module`], the `stages` shader module that
//!   `shaders/step.wgsl` imports), and so is every stage's one-stage test
//!   entry point `<name>_stage`;
//! - the per-stage CPU/GPU parity tests (`tests/gpu_stages.rs`) run every
//!   entry both ways;
//! - the chunking cost model of software adapters
//!   ([`crate::gpu::batch::loop_iterations_per_substep`]) sums each entry's
//!   [`StageDesc::loop_cost`];
//! - the stage table of ARCHITECTURE.md is [`markdown_table`] (a test
//!   checks that the file holds it).
//!
//! A stage is one of two kinds ([`Pass`]). A **colour** stage projects
//! constraints colour by colour; on the GPU its file defines
//! `fn <name>_colours(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32)`,
//! which strides the workgroup's threads over each colour and ends every
//! colour with `colour_barrier()`. A **node** stage touches each node on
//! its own; its file defines
//! `fn <name>_at_node(robot: RobotTable, n: u32, h: f32) -> u32` (the
//! return value counts contacts). Consecutive node stages run as one pass
//! over the thread's nodes with no barrier between them, and the node
//! stages that open a substep (predict) run fused with the previous
//! substep's closing ones. `tests/gpu_shaders.rs` checks with naga that
//! every stage file defines its function with that signature.
//!
//! Before the stages, control evaluates the actuators' targets at the
//! substep's end time ([`crate::control`]); on the GPU the hoops stage
//! evaluates its own hoops' targets (the thread that projects a hoop owns
//! its target, so no barrier is needed).

use crate::cpu::{self, RobotView};
use crate::model::{Model, RobotInfo};
use std::fmt::Write;

/// What a stage function of the CPU reference sees besides the robot's
/// state: the model, the robot, its inverse masses and the substep.
#[derive(Debug, Clone, Copy)]
pub struct StageContext<'a> {
    /// The batch's model.
    pub model: &'a Model,
    /// The robot being stepped.
    pub robot: &'a RobotInfo,
    /// The robot's inverse masses, 1/kg (index 0 = its first node).
    pub inv_mass: &'a [f32],
    /// Substep, s.
    pub h: f32,
}

/// A CPU stage: corrects the robot's substep displacement in place;
/// returns the nodes it found in contact (0 for non-contact stages).
pub type CpuStage = fn(&StageContext, &mut RobotView) -> u32;

/// How a stage is parallelised on the GPU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    /// Constraints in colours, barrier after each colour
    /// (`<name>_colours`).
    Colours,
    /// Each node on its own, fused with neighbouring node stages
    /// (`<name>_at_node`).
    Nodes,
}

/// A device buffer a stage reads or writes (bindings of
/// `shaders/common.wgsl`, [`crate::gpu::kernels::binding`]; every stage also
/// reads `globals` and `robots`, and the hoops stage `df64_table` for the
/// waveform).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Buffer {
    /// Positions, displacements, residuals, velocities.
    Nodes,
    /// Stretch constraints and return springs.
    Distance,
    /// Bend constraints.
    Bends,
    /// Hoop actuators.
    Hoops,
    /// The per-robot table.
    Robots,
    /// Colour ranges.
    Colours,
    /// Hoop paths, rings and per-node ring tables.
    NodeLists,
    /// Volume chambers.
    Chambers,
    /// Per-hoop state and frame reports.
    HoopFrames,
    /// The strand-chain solve's forward sweep.
    ChainScratch,
    /// The actuators' commands.
    Commands,
    /// Per-node contact force sums and the sensor report.
    Sensors,
    /// The bend constraints' multipliers over a substep's sweeps.
    BendLambda,
}

impl Buffer {
    /// The buffer's name in the shaders.
    pub fn name(self) -> &'static str {
        match self {
            Buffer::Nodes => "nodes",
            Buffer::Distance => "distance",
            Buffer::Bends => "bends",
            Buffer::Hoops => "hoops",
            Buffer::Robots => "robots",
            Buffer::Colours => "colours",
            Buffer::NodeLists => "node_lists",
            Buffer::Chambers => "chambers",
            Buffer::HoopFrames => "hoop_frames",
            Buffer::ChainScratch => "chain_scratch",
            Buffer::Commands => "commands",
            Buffer::Sensors => "sensors",
            Buffer::BendLambda => "bend_lambda",
        }
    }
}

/// One solver stage.
#[derive(Debug, Clone, Copy)]
pub struct StageDesc {
    /// The stage's name: its CPU file `src/cpu/<name>.rs`, its shader
    /// `shaders/<name>.wgsl` and its test entry point `<name>_stage`.
    pub name: &'static str,
    /// What the stage does, one line (for the docs).
    pub summary: &'static str,
    /// GPU parallelisation.
    pub pass: Pass,
    /// The CPU reference.
    pub cpu: CpuStage,
    /// The stage's WGSL source (`shaders/<name>.wgsl`).
    pub wgsl: &'static str,
    /// Buffers read (besides `globals` and `robots`).
    pub reads: &'static [Buffer],
    /// Buffers written.
    pub writes: &'static [Buffer],
    /// Colour sets of the stage for `robot` (node stages: 1).
    pub colour_sets: fn(&Model, &RobotInfo) -> usize,
    /// An upper bound on the loop iterations the busiest thread runs in
    /// this stage per substep (the chunking cost model of llvmpipe).
    pub loop_cost: fn(&Model, &RobotInfo) -> u64,
    /// For a node stage: a WGSL condition on `robot` under which it acts,
    /// evaluated once per robot before the node pass (the stage function
    /// still checks it itself); `None`: always called.
    pub wgsl_enabled: Option<&'static str>,
}

impl StageDesc {
    /// The WGSL function the frame kernel calls for this stage.
    pub fn wgsl_function(&self) -> String {
        match self.pass {
            Pass::Colours => format!("{}_colours", self.name),
            Pass::Nodes => format!("{}_at_node", self.name),
        }
    }

    /// The one-stage test entry point (generated by [`wgsl_stage_module`]).
    pub fn entry_point(&self) -> String {
        format!("{}_stage", self.name)
    }
}

/// Threads of a workgroup.
const LANES: u64 = crate::layout::WORKGROUP_SIZE as u64;

/// Iterations of the busiest thread over `len` items strided by the workgroup.
fn per_thread(len: u64) -> u64 {
    len.div_ceil(LANES)
}

/// Loop cost of a colour list: each colour strided, plus its loop step.
fn colour_cost(colours: &[std::ops::Range<u32>]) -> u64 {
    colours
        .iter()
        .map(|r| per_thread((r.end - r.start) as u64) + 1)
        .sum()
}

/// A thread solves a chain: twice its segments (forward sweep and back
/// substitution) for each round of chains over the threads, per colour.
fn chain_cost(model: &Model, robot: &RobotInfo) -> u64 {
    robot
        .chain_colours
        .iter()
        .map(|colour| {
            let chains = &model.chains[colour.start as usize..colour.end as usize];
            let longest = chains
                .iter()
                .map(|c| (c.end - c.start) as u64)
                .max()
                .unwrap_or(0);
            per_thread(chains.len() as u64) * 2 * longest + 1
        })
        .sum()
}

fn no_cost(_: &Model, _: &RobotInfo) -> u64 {
    0
}

fn one_set(_: &Model, _: &RobotInfo) -> usize {
    1
}

fn hoop_cost(model: &Model, robot: &RobotInfo) -> u64 {
    let rings = robot.ring_hoops();
    let hoops = &model.hoops[rings.clone()];
    let longest = hoops.iter().map(|h| h.path_len as u64).max().unwrap_or(0);
    // the longitudinal cables, one thread each in turn
    let cables: u64 = model.hoops[rings.end..robot.hoops.end as usize]
        .iter()
        .map(|h| 3 * h.path_len as u64 + 32)
        .sum();
    // edges, denominator and corrections, plus the waveform's loops
    per_thread(hoops.len() as u64) * (3 * longest + 32) + cables
}

fn route_cost(_: &Model, robot: &RobotInfo) -> u64 {
    let Some(route) = &robot.params.route else {
        return 0;
    };
    let knots = match &route.profile {
        crate::route::Profile::Table(k) => k.len() as u64,
        _ => 0,
    };
    // per node: every piece (a helix's Newton steps), then the knot search
    per_thread(robot.node_count as u64) * (8 * route.piece_count() as u64 + knots + 2)
}

fn volume_cost(model: &Model, robot: &RobotInfo) -> u64 {
    let chambers = &model.chambers[robot.chambers.start as usize..robot.chambers.end as usize];
    if chambers.is_empty() {
        return 0;
    }
    let nodes = per_thread(robot.node_count as u64);
    let ring = robot.rings.first().map_or(0, |r| r.len()) as u64;
    let rings: u64 = chambers
        .iter()
        .map(|c| (c.last_ring - c.first_ring + 1) as u64)
        .sum();
    // per colour: pass 0, areas and gaps of the thread's rings; pass 1, one
    // thread's chamber sums (every chamber in the worst case); passes 2
    // and 3, the chamber search per node
    let colour = per_thread(robot.rings.len() as u64) * (2 * ring + 2)
        + rings * (ring + 2)
        + nodes * (chambers.len() as u64 + 4);
    2 * colour
}

/// The stages of a substep, in the order they run.
pub const SUBSTEP_STAGES: &[StageDesc] = &[
    StageDesc {
        name: "predict",
        summary: "v += h g; dx = h v (fixed nodes: v = dx = 0)",
        pass: Pass::Nodes,
        cpu: |c, v| {
            cpu::predict::predict(c.robot, v, c.inv_mass, c.h);
            0
        },
        wgsl: include_str!("../shaders/predict.wgsl"),
        reads: &[Buffer::Nodes],
        writes: &[Buffer::Nodes],
        colour_sets: one_set,
        loop_cost: no_cost,
        wgsl_enabled: None,
    },
    StageDesc {
        name: "stretch",
        summary: "strand stretch, C = length(x_a - x_b) - l0: a direct (tridiagonal) solve per strand chain",
        pass: Pass::Colours,
        cpu: |c, v| {
            cpu::stretch::stretch(c.model, c.robot, v, c.inv_mass, c.h);
            0
        },
        wgsl: include_str!("../shaders/stretch.wgsl"),
        reads: &[Buffer::Nodes, Buffer::Distance, Buffer::Colours],
        writes: &[Buffer::Nodes, Buffer::ChainScratch],
        colour_sets: |_, r| r.chain_colours.len(),
        loop_cost: chain_cost,
        wgsl_enabled: None,
    },
    StageDesc {
        name: "bend",
        summary: "strand and ring bending, on the sagitta of node triples",
        pass: Pass::Colours,
        cpu: |c, v| {
            cpu::bend::bend(c.model, c.robot, v, c.inv_mass, c.h);
            0
        },
        wgsl: include_str!("../shaders/bend.wgsl"),
        reads: &[Buffer::Nodes, Buffer::Bends, Buffer::Colours, Buffer::BendLambda],
        writes: &[Buffer::Nodes, Buffer::BendLambda],
        colour_sets: |_, r| r.bend_colours.len(),
        loop_cost: |_, r| colour_cost(&r.bend_colours),
        wgsl_enabled: None,
    },
    StageDesc {
        name: "springs",
        summary: "tension-only return springs and contractile bands",
        pass: Pass::Colours,
        cpu: |c, v| {
            cpu::springs::springs(c.model, c.robot, v, c.inv_mass, c.h);
            0
        },
        wgsl: include_str!("../shaders/springs.wgsl"),
        reads: &[Buffer::Nodes, Buffer::Distance, Buffer::Colours],
        writes: &[Buffer::Nodes],
        colour_sets: |_, r| r.spring_colours.len(),
        loop_cost: |_, r| colour_cost(&r.spring_colours),
        wgsl_enabled: None,
    },
    StageDesc {
        name: "hoops",
        summary: "hoop actuators: pull cables or push-mode hoops on a path's length, then the longitudinal cables (one colour each)",
        pass: Pass::Colours,
        cpu: |c, v| {
            cpu::hoops::hoops(c.model, c.robot, v, c.inv_mass, c.h);
            0
        },
        wgsl: include_str!("../shaders/hoops.wgsl"),
        reads: &[
            Buffer::Nodes,
            Buffer::Hoops,
            Buffer::NodeLists,
            Buffer::HoopFrames,
            Buffer::Commands,
        ],
        writes: &[Buffer::Nodes, Buffer::HoopFrames],
        colour_sets: one_set,
        loop_cost: hoop_cost,
        wgsl_enabled: None,
    },
    StageDesc {
        name: "repass",
        summary: "solver.strand_passes times: the strand chains again, then the hoops again (tensions summed)",
        pass: Pass::Colours,
        cpu: |c, v| {
            cpu::repass::repass(c.model, c.robot, v, c.inv_mass, c.h);
            0
        },
        wgsl: include_str!("../shaders/repass.wgsl"),
        reads: &[
            Buffer::Nodes,
            Buffer::Distance,
            Buffer::Colours,
            Buffer::Hoops,
            Buffer::NodeLists,
            Buffer::HoopFrames,
        ],
        writes: &[Buffer::Nodes, Buffer::ChainScratch, Buffer::HoopFrames],
        colour_sets: |_, r| match r.params.strand_passes as usize {
            0 => 0,
            passes => passes * (r.chain_colours.len() + Model::hoop_colour_sets(r).len()) + 1,
        },
        loop_cost: |m, r| r.params.strand_passes as u64 * (chain_cost(m, r) + hoop_cost(m, r)),
        wgsl_enabled: None,
    },
    StageDesc {
        name: "volume",
        summary: "hydrostatic chambers, C = V - V0 (even then odd chambers)",
        pass: Pass::Colours,
        cpu: |c, v| {
            cpu::volume::volume(c.model, c.robot, v, c.inv_mass, c.h);
            0
        },
        wgsl: include_str!("../shaders/volume.wgsl"),
        reads: &[Buffer::Nodes, Buffer::NodeLists, Buffer::Chambers],
        writes: &[Buffer::Nodes],
        colour_sets: |_, r| ((r.chambers.end - r.chambers.start) as usize).min(2),
        loop_cost: volume_cost,
        wgsl_enabled: None,
    },
    StageDesc {
        name: "contact",
        summary: "ground plane z = 0 with Coulomb friction (isotropic or setae)",
        pass: Pass::Nodes,
        cpu: |c, v| cpu::contact::contact(c.robot, v, c.inv_mass, c.h),
        wgsl: include_str!("../shaders/contact.wgsl"),
        reads: &[Buffer::Nodes, Buffer::Sensors],
        writes: &[Buffer::Nodes, Buffer::Sensors],
        colour_sets: one_set,
        loop_cost: no_cost,
        wgsl_enabled: Some("(robot.flags & ROBOT_GROUND) != 0u"),
    },
    StageDesc {
        name: "drag",
        summary: "viscous ground drag on touching nodes, v_t / (1 + b h)",
        pass: Pass::Nodes,
        cpu: |c, v| cpu::drag::drag(c.robot, v, c.inv_mass, c.h),
        wgsl: include_str!("../shaders/drag.wgsl"),
        reads: &[Buffer::Nodes],
        writes: &[Buffer::Nodes],
        colour_sets: one_set,
        loop_cost: no_cost,
        wgsl_enabled: Some("(robot.flags & ROBOT_GROUND) != 0u && robot.ground_drag > 0.0"),
    },
    StageDesc {
        name: "pipe",
        summary: "inside of a straight pipe along x, or of a pipe route (the local wall of the nearest centreline point), same friction rule",
        pass: Pass::Nodes,
        cpu: |c, v| cpu::pipe::pipe(c.robot, v, c.inv_mass, c.h),
        wgsl: include_str!("../shaders/pipe.wgsl"),
        reads: &[Buffer::Nodes, Buffer::Sensors],
        writes: &[Buffer::Nodes, Buffer::Sensors],
        colour_sets: one_set,
        loop_cost: route_cost,
        wgsl_enabled: Some("(robot.flags & (ROBOT_PIPE | ROBOT_ROUTE)) != 0u"),
    },
    StageDesc {
        name: "finalize",
        summary: "v = dx / h with damping; x += dx with compensated summation",
        pass: Pass::Nodes,
        cpu: |c, v| {
            cpu::finalize::finalize(c.robot, v, c.h);
            0
        },
        wgsl: include_str!("../shaders/finalize.wgsl"),
        reads: &[Buffer::Nodes],
        writes: &[Buffer::Nodes],
        colour_sets: one_set,
        loop_cost: no_cost,
        wgsl_enabled: None,
    },
];

/// The stage named `name`.
pub fn stage(name: &str) -> Option<&'static StageDesc> {
    SUBSTEP_STAGES.iter().find(|s| s.name == name)
}

/// Loop cost of the frame kernel's fused node passes per substep (the
/// closing pass over the thread's nodes, with the next substep's opening
/// node stages, and the pass's loop bookkeeping).
pub fn node_pass_cost(robot: &RobotInfo) -> u64 {
    2 * per_thread(robot.node_count as u64) + 4
}

/// The runs of the substep: node stages that open it (fused with the
/// previous substep's end), the middle (colour stages and node groups
/// between them, in order) and the node stages that close it.
struct Plan {
    head: Vec<&'static StageDesc>,
    middle: Vec<Vec<&'static StageDesc>>,
    tail: Vec<&'static StageDesc>,
}

fn plan(stages: &'static [StageDesc]) -> Plan {
    let first = stages.iter().position(|s| s.pass == Pass::Colours);
    let last = stages.iter().rposition(|s| s.pass == Pass::Colours);
    let (Some(first), Some(last)) = (first, last) else {
        // no colour stage: everything is one closing node pass
        return Plan {
            head: Vec::new(),
            middle: Vec::new(),
            tail: stages.iter().collect(),
        };
    };
    let mut middle: Vec<Vec<&StageDesc>> = Vec::new();
    for s in &stages[first..=last] {
        match (s.pass, middle.last_mut()) {
            (Pass::Nodes, Some(group)) if group[0].pass == Pass::Nodes => group.push(s),
            _ => middle.push(vec![s]),
        }
    }
    Plan {
        head: stages[..first].iter().collect(),
        middle,
        tail: stages[last + 1..].iter().collect(),
    }
}

/// The per-robot enable flags of node stages, before a node loop.
fn node_flags(out: &mut String, stages: &[&StageDesc], indent: &str) {
    for s in stages {
        if let Some(expr) = s.wgsl_enabled {
            let _ = writeln!(out, "{indent}let on_{} = {expr};", s.name);
        }
    }
}

fn node_calls(out: &mut String, stages: &[&StageDesc], indent: &str) {
    for s in stages {
        match s.wgsl_enabled {
            Some(_) => {
                let _ = writeln!(
                    out,
                    "{indent}if on_{} {{\n{indent}    count += {}(robot, n, h);\n{indent}}}",
                    s.name,
                    s.wgsl_function()
                );
            }
            None => {
                let _ = writeln!(out, "{indent}count += {}(robot, n, h);", s.wgsl_function());
            }
        }
    }
}

/// The `stages` shader module, generated from `stages`: the substep of the
/// frame kernel (`substep_open`, `substep_body`, `substep_close`, called by
/// `shaders/step.wgsl`) and each stage's test entry point `<name>_stage`.
pub fn wgsl_stage_module(stages: &'static [StageDesc]) -> String {
    let plan = plan(stages);
    let mut out = String::new();
    out.push_str(
        "// stages: generated by src/stages.rs from the stage table; do not edit.\n\
         #import common\n#import control\n",
    );
    for s in stages {
        let _ = writeln!(out, "#import {}", s.name);
    }
    let order: Vec<&str> = stages.iter().map(|s| s.name).collect();
    let _ = writeln!(out, "\n// Substep order: {}.", order.join(", "));
    // opening node stages, on their own (the frame's first substep)
    out.push_str(
        "\n/// The node stages that open a substep, over the thread's nodes.\n\
         fn substep_open(robot: RobotTable, lid: u32, h: f32) -> u32 {\n    var count = 0u;\n",
    );
    if !plan.head.is_empty() {
        node_flags(&mut out, &plan.head, "    ");
        out.push_str(
            "    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {\n        \
             let n = robot.node_start + i;\n",
        );
        node_calls(&mut out, &plan.head, "        ");
        out.push_str("    }\n");
    }
    out.push_str("    return count;\n}\n");
    // the colour stages and node groups between them
    out.push_str(
        "\n/// The substep's colour stages (and node groups between them), after\n\
         /// the opening node stages and a barrier. Returns the thread's contacts.\n\
         fn substep_body(robot: RobotTable, lid: u32, step: vec2<u32>, h: f32) -> u32 {\n    \
         var count = 0u;\n",
    );
    for group in &plan.middle {
        if group[0].pass == Pass::Colours {
            let _ = writeln!(
                out,
                "    {}(robot, lid, step, h);",
                group[0].wgsl_function()
            );
        } else {
            node_flags(&mut out, group, "    ");
            out.push_str(
                "    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {\n        \
                 let n = robot.node_start + i;\n",
            );
            node_calls(&mut out, group, "        ");
            out.push_str("    }\n    colour_barrier();\n");
        }
    }
    out.push_str("    return count;\n}\n");
    // closing node stages, fused with the next substep's opening ones
    out.push_str(
        "\n/// The node stages that close a substep and, when `open_next`, those\n\
         /// that open the next one, in one pass over the thread's nodes (each\n\
         /// touches only its own node: no barrier). Returns the thread's contacts.\n\
         fn substep_close(robot: RobotTable, lid: u32, h: f32, open_next: bool) -> u32 {\n    \
         var count = 0u;\n",
    );
    node_flags(&mut out, &plan.tail, "    ");
    node_flags(&mut out, &plan.head, "    ");
    out.push_str(
        "    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {\n        \
         let n = robot.node_start + i;\n",
    );
    node_calls(&mut out, &plan.tail, "        ");
    if !plan.head.is_empty() {
        out.push_str("        if open_next {\n");
        node_calls(&mut out, &plan.head, "            ");
        out.push_str("        }\n");
    }
    out.push_str("    }\n    return count;\n}\n");
    // test entry points
    for s in stages {
        let _ = writeln!(
            out,
            "\n/// Test entry point: the {} stage of every robot, once.\n\
             @compute @workgroup_size(WORKGROUP_SIZE)\n\
             fn {}(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {{\n    \
             let r = wg.x + wg.y * globals.dispatch_width;\n    \
             if r >= globals.robot_count {{\n        return;\n    }}\n    \
             let robot = robots[r];\n    let h = globals.h;",
            s.name,
            s.entry_point()
        );
        match s.pass {
            Pass::Colours => {
                let _ = writeln!(
                    out,
                    "    // at the robot's next substep, as the CPU's substep\n    \
                     let step = add64(robot_frames[r].step, vec2<u32>(1u, 0u));\n    \
                     {}(robot, lid, step, h);\n}}",
                    s.wgsl_function()
                );
            }
            Pass::Nodes => {
                out.push_str("    reset_contact_total(lid);\n    var count = 0u;\n");
                node_flags(&mut out, &[s], "    ");
                out.push_str(
                    "    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {\n        \
                     let n = robot.node_start + i;\n",
                );
                node_calls(&mut out, &[s], "        ");
                out.push_str(
                    "    }\n    atomicAdd(&contact_total, count);\n    workgroupBarrier();\n    \
                     if lid == 0u {\n        robot_frames[r].contact_sum = atomicLoad(&contact_total);\n    }\n}\n",
                );
            }
        }
    }
    out
}

/// The stage table as markdown (ARCHITECTURE.md holds it).
pub fn markdown_table() -> String {
    let mut out = String::from(
        "| # | stage | GPU pass | reads | writes | what it does |\n|---|---|---|---|---|---|\n",
    );
    for (i, s) in SUBSTEP_STAGES.iter().enumerate() {
        let names = |b: &[Buffer]| b.iter().map(|b| b.name()).collect::<Vec<_>>().join(", ");
        let _ = writeln!(
            out,
            "| {} | `{}` | {} `{}` | {} | {} | {} |",
            i + 1,
            s.name,
            match s.pass {
                Pass::Colours => "colours",
                Pass::Nodes => "nodes",
            },
            s.wgsl_function(),
            names(s.reads),
            names(s.writes),
            s.summary
        );
    }
    out
}
