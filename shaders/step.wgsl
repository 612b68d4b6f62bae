// step.wgsl: the frame kernel, mirrors `cpu::step_robot_frame`
// (src/cpu/mod.rs). One workgroup steps one robot by a whole frame:
// `globals.substeps` substeps of control, predict, stretch, bend, springs,
// hoops, volume, contact, pipe, finalize, then the end-of-frame re-centring
// and metrics.
//
// Barriers: every colour ends with `colour_barrier()` (inside the stage
// functions). The node-parallel stages (predict, contact, finalize) give
// each thread the same nodes (lid, lid + WG, ...), so contact, pipe,
// finalize and the next substep's predict touch only the thread's own nodes: they run
// as one pass (`end_substep`) with no barrier between them; a barrier
// follows predict (the constraints read every node) and the hoops
// (contact reads what they moved).
#import common
#import control
#import predict
#import stretch
#import bend
#import springs
#import hoops
#import volume
#import contact
#import pipe
#import finalize
#import metrics

/// Contact (ground, then pipe) and finalize of substep s, then predict of substep s + 1
/// (`predict_next`), node by node: each touches only its own node, so
/// they need no barrier between them and one pass over the thread's nodes
/// does all three (the CPU runs them as three loops; the numbers are the
/// same). Returns the thread's contact count.
fn end_substep(robot: RobotTable, lid: u32, h: f32, scale: f32, predict_next: bool) -> u32 {
    let ground = (robot.flags & ROBOT_GROUND) != 0u;
    let in_pipe = (robot.flags & ROBOT_PIPE) != 0u;
    var count = 0u;
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        let n = robot.node_start + i;
        if ground && contact_node(robot, n) {
            count += 1u;
        }
        if in_pipe && pipe_node(robot, n) {
            count += 1u;
        }
        finalize_node(n, scale);
        if predict_next {
            predict_node(n, robot.gravity, h);
        }
    }
    return count;
}

/// Advances every robot of the batch by one frame.
@compute @workgroup_size(WORKGROUP_SIZE)
fn step_frame(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let r = wg.x + wg.y * globals.dispatch_width;
    if r >= globals.robot_count {
        return;
    }
    let robot = robots[r];
    let h = globals.h;
    let scale = finalize_scale(robot, h);
    let step0 = robot_frames[r].step;
    let first_chunk = (globals.chunk_flags & CHUNK_FIRST) != 0u;
    if first_chunk {
        hoops_begin_frame(robot, lid);
    }
    var contacts = 0u;
    predict(robot, lid, h);
    for (var s = 0u; s < globals.substeps; s++) {
        // the substep's end time (s + 1) h sets the hoop targets
        let step = add64(step0, vec2<u32>(s + 1u, 0u));
        colour_barrier();
        stretch(robot, lid, h);
        bend(robot, lid, h);
        springs(robot, lid, h);
        hoops_stage_fn(robot, lid, step, h);
        volume(robot, lid, h);
        contacts += end_substep(robot, lid, h, scale, s + 1u < globals.substeps);
    }
    colour_barrier();
    let step = add64(step0, vec2<u32>(globals.substeps, 0u));
    // contacts of the frame's earlier chunks
    var carried = 0u;
    if !first_chunk {
        carried = robot_frames[r].contact_sum;
    }
    if (globals.chunk_flags & CHUNK_LAST) != 0u {
        end_frame(robot, r, lid, step, contacts, carried);
    } else {
        // the frame goes on in the next dispatch: keep its clock and contacts
        atomicAdd(&contact_total, contacts);
        workgroupBarrier();
        if lid == 0u {
            robot_frames[r].step = step;
            robot_frames[r].contact_sum = carried + atomicLoad(&contact_total);
        }
    }
}
