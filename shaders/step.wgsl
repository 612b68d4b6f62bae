// step.wgsl: the frame kernel, mirrors `cpu::step_robot_frame`
// (src/cpu/mod.rs). One workgroup steps one robot by a whole frame:
// `globals.substeps` substeps of the stage table's stages (src/stages.rs;
// `substep_open`, `substep_body` and `substep_close` are generated from it
// into the `stages` module), then the end-of-frame re-centring and metrics.
//
// Barriers: every colour ends with `colour_barrier()` (inside the colour
// stages; `displacement_barrier()`, a workgroup barrier alone, in the
// stages that hand each other only displacements when those live in
// workgroup memory, shaders/common.wgsl). The node stages give each thread the same nodes (lid, lid + WG,
// ...), so the node stages that close a substep (contact, pipe, finalize)
// and those that open the next (predict) touch only the thread's own
// nodes: they run as one pass (`substep_close`) with no barrier between
// them; a barrier follows the opening node stages (the constraints read
// every node). This file does not change when a stage is added.
//
// A sensing robot (ROBOT_SENSORS) clears its nodes' contact force sums
// when a frame begins and writes its sensor report after the frame's
// report (sensors.wgsl), behind a barrier: it reads every node.
#import common
#import control
#import stages
#import metrics
#import sensors

/// Advances every robot of the batch by one frame.
@compute @workgroup_size(WORKGROUP_SIZE)
fn step_frame(@builtin(workgroup_id) wg: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let r = wg.x + wg.y * globals.dispatch_width;
    if r >= globals.robot_count {
        return;
    }
    reset_frame_counters(lid);
    let robot = robots[r];
    displacement_base = robot.node_start;
    let h = globals.h;
    let step0 = robot_frames[r].step;
    let first_chunk = (globals.chunk_flags & CHUNK_FIRST) != 0u;
    // the frame's peak wall force so far (pipe.wgsl `wall_peak`): the
    // earlier chunks' maximum, carried in robot_frames
    wall_peak = 0.0;
    if first_chunk {
        hoops_begin_frame(robot, lid);
        sensors_begin_frame(robot, lid);
    } else {
        wall_peak = robot_frames[r].peak_wall_force;
    }
    var contacts = 0u;
    contacts += substep_open(robot, lid, h);
    for (var s = 0u; s < globals.substeps; s++) {
        // the substep's end time (s + 1) h sets the hoop targets
        let step = add64(step0, vec2<u32>(s + 1u, 0u));
        colour_barrier();
        contacts += substep_body(robot, lid, step, h);
        contacts += substep_close(robot, lid, h, s + 1u < globals.substeps);
    }
    colour_barrier();
    store_workgroup_displacements(robot, lid);
    let step = add64(step0, vec2<u32>(globals.substeps, 0u));
    // contacts of the frame's earlier chunks
    var carried = 0u;
    if !first_chunk {
        carried = robot_frames[r].contact_sum;
    }
    if (globals.chunk_flags & CHUNK_LAST) != 0u {
        end_frame(robot, r, lid, step, contacts, carried);
        colour_barrier();
        measure_sensors(robot, lid);
    } else {
        // the frame goes on in the next dispatch: keep its clock, contacts
        // and peak wall force
        atomicAdd(&contact_total, contacts);
        let peak = reduce_wall_peak(lid);
        if lid == 0u {
            robot_frames[r].step = step;
            robot_frames[r].contact_sum = carried + atomicLoad(&contact_total);
            robot_frames[r].peak_wall_force = peak;
        }
    }
}
