// sensors.wgsl: the body's sensors at the end of a frame, mirrors
// `SensorReport::measure` (src/sensors.rs) operation by operation, for a
// sensing robot (ROBOT_SENSORS). One thread per ring and per hoop sums in
// the CPU's order into the robot's entries of the sensor report (the
// `sensors` buffer after its per-node accumulators), which the host reads
// back with the frame report and finishes (`BatchSensors::from_report`):
//
// - ring i: (centroid xyz, diameter), (contact force, contact force
//   vector xyz), the centroid `(sum p + sum r) / n` over its crossings,
//   the diameter twice the mean `|(p - c) + r|`, the forces the sums of
//   `|f|` and `f` over the nodes that report to the ring, over the substeps;
// - hoop k: (stroke `P_0 - P`, 0, 0, 0).
//
// The sensor table in `node_lists` (at `robot.sensor_table`; src/gpu/buffers.rs):
// [first report entry of the rings, rings, first report entry of the
// hoops, substeps per frame (all chunks)], then per ring [crossings start, crossings, reporting nodes
// start, reporting nodes].
#import common

/// Clears this thread's nodes' contact force sums at the start of a frame
/// (the node stages give the thread the same nodes).
fn sensors_begin_frame(robot: RobotTable, lid: u32) {
    if (robot.flags & ROBOT_SENSORS) == 0u {
        return;
    }
    for (var i = lid; i < robot.node_count; i += WORKGROUP_SIZE) {
        sensors[robot.node_start + i] = vec4<f32>(0.0);
    }
}

/// Writes the robot's sensor report at the end of a frame (positions
/// re-centred and final; callers put a barrier before).
fn measure_sensors(robot: RobotTable, lid: u32) {
    if (robot.flags & ROBOT_SENSORS) == 0u {
        return;
    }
    let table = robot.sensor_table;
    let ring_entry = node_lists[table];
    let ring_count = node_lists[table + 1u];
    let hoop_entry = node_lists[table + 2u];
    let per_substep = f32(max(node_lists[table + 3u], 1u));
    for (var i = lid; i < ring_count; i += WORKGROUP_SIZE) {
        let d = table + 4u + 4u * i;
        let crossings = node_lists[d];
        let count = node_lists[d + 1u];
        var sp = vec3<f32>(0.0);
        var sr = vec3<f32>(0.0);
        for (var j = 0u; j < count; j++) {
            let n = node_lists[crossings + j];
            sp = sp + position(n);
            sr = sr + residual(n);
        }
        let size = f32(max(count, 1u));
        let c = (sp + sr) / size;
        var spread = 0.0;
        for (var j = 0u; j < count; j++) {
            let n = node_lists[crossings + j];
            spread += vec_length((position(n) - c) + residual(n));
        }
        let reporting = node_lists[d + 2u];
        var magnitude = 0.0;
        var force = vec3<f32>(0.0);
        for (var j = 0u; j < node_lists[d + 3u]; j++) {
            let f = sensors[node_lists[reporting + j]].xyz;
            magnitude += vec_length(f);
            force = force + f;
        }
        sensors[ring_entry + 2u * i] = vec4<f32>(c, 2.0 * (spread / size));
        sensors[ring_entry + 2u * i + 1u] = vec4<f32>(magnitude / per_substep, force / per_substep);
    }
    for (var j = lid; j < robot.hoop_count; j += WORKGROUP_SIZE) {
        let hoop = hoops[robot.hoop_start + j];
        let n = hoop.path_len;
        var edges = n - 1u;
        if (hoop.flags & HOOP_CLOSED) != 0u {
            edges = n;
        }
        var perimeter = 0.0;
        for (var e = 0u; e < edges; e++) {
            let a = node_lists[hoop.path_start + e];
            let b = node_lists[hoop.path_start + (e + 1u) % n];
            perimeter += vec_length(position(b) - position(a));
        }
        sensors[hoop_entry + j] = vec4<f32>(hoop.rest_perimeter - perimeter, 0.0, 0.0, 0.0);
    }
}
