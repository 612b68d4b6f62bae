//! Batching on the GPU: robots of different topology side by side in one
//! dispatch compute exactly what each computes alone, and a robot that
//! fails (non-finite state, overstretched strands) is flagged while the
//! others go on unaffected.

mod support;

use braidworm::builder::build_batch;
use braidworm::gpu::GpuBatch;
use braidworm::metrics::FrameSample;
use braidworm::model::Model;
use braidworm::scenario::Scenario;
use braidworm::sim::Simulation;
use braidworm::state::State;
use support::gpu::{gpu, GpuPair};
use support::scenarios::{model_of, prototype};

/// Frames and substeps per frame of the batch tests (short: 64 robots).
const FRAMES: u64 = 3;
const SUBSTEPS: u32 = 20;
const H: f64 = 1.25e-4;

/// Variant `i` of 64: alpha 40..80 deg, N 8..16, 5..8 actuators (as many
/// as the body's bays allow) or every ring, on a short body.
fn variant(i: usize) -> Scenario {
    let alpha = 40.0 + 40.0 * (i % 8) as f64 / 7.0;
    let strands = 8 + (i / 8) % 9;
    let geometry = [
        ("geometry.alpha_deg", format!("{alpha}")),
        ("geometry.strands_per_family", format!("{strands}")),
        ("geometry.length", "0.15".to_string()),
    ];
    let geometry: Vec<(&str, &str)> = geometry.iter().map(|(k, v)| (*k, v.as_str())).collect();
    // 5..8 evenly spread actuators where the short body has the bays for
    // them (at most rings - 1), or one on every ring
    let mut probe = geometry.clone();
    probe.push(("actuation.actuators", "\"every_ring\""));
    let rings = prototype(&probe).ring_count();
    let actuators = if i % 5 == 4 {
        "\"every_ring\"".to_string()
    } else {
        format!("{}", (5 + i % 4).min(rings - 1))
    };
    prototype(&[
        geometry[0],
        geometry[1],
        geometry[2],
        ("actuation.actuators", &actuators),
        (
            "actuation.wave_speed",
            &format!("{}", 0.1 + 0.01 * i as f64),
        ),
    ])
}

fn run_alone(model: &Model, ctx_kernels: &GpuPair) -> (Vec<Vec<FrameSample>>, State) {
    let (ctx, kernels) = ctx_kernels;
    let state = State::at_rest(model);
    let mut batch = match GpuBatch::new(ctx.clone(), kernels.clone(), model, &state, H, SUBSTEPS) {
        Ok(b) => b,
        Err(e) => panic!("GpuBatch::new: {e}"),
    };
    let mut samples = vec![Vec::new(); model.robots.len()];
    let result = batch.step_frames(FRAMES, |frame| {
        for (r, s) in frame.into_iter().enumerate() {
            samples[r].push(s);
        }
    });
    if let Err(e) = result {
        panic!("step: {e}");
    }
    let mut out = state.clone();
    if let Err(e) = batch.download_state(&mut out) {
        panic!("download: {e}");
    }
    (samples, out)
}

#[test]
fn batch_of_64_topologies_equals_each_alone() {
    let Some(gpu) = gpu() else {
        return;
    };
    let specs: Vec<_> = (0..64)
        .map(|i| match variant(i).robot_spec() {
            Ok(s) => s,
            Err(e) => panic!("variant {i}: {e}"),
        })
        .collect();
    let alone: Vec<Model> = specs
        .iter()
        .map(|s| build_batch(std::slice::from_ref(s)))
        .collect();
    let batch = Model::batch(&alone);
    let nodes: Vec<usize> = alone.iter().map(|m| m.node_count()).collect();
    let hoops: Vec<usize> = alone.iter().map(|m| m.hoops.len()).collect();
    eprintln!(
        "64 variants: {} nodes ({}..{} per robot), {}..{} hoops",
        batch.node_count(),
        nodes.iter().min().unwrap_or(&0),
        nodes.iter().max().unwrap_or(&0),
        hoops.iter().min().unwrap_or(&0),
        hoops.iter().max().unwrap_or(&0)
    );
    assert!(
        nodes.iter().min() != nodes.iter().max(),
        "topologies differ"
    );
    let (batch_samples, batch_state) = run_alone(&batch, &gpu);
    for (r, model) in alone.iter().enumerate() {
        let (samples, state) = run_alone(model, &gpu);
        assert_eq!(
            samples[0], batch_samples[r],
            "variant {r}: frame samples differ between the batch and the robot alone"
        );
        let range = batch.robots[r].nodes();
        assert!(
            state.position == batch_state.position[range.clone()]
                && state.velocity == batch_state.velocity[range],
            "variant {r}: node state differs between the batch and the robot alone"
        );
        assert!(
            samples[0].iter().all(|s| s.finite),
            "variant {r} is healthy"
        );
    }
}

#[test]
fn a_failing_variant_is_flagged_and_the_others_go_on() {
    let Some((ctx, kernels)) = gpu() else {
        return;
    };
    let healthy = model_of(&prototype(&[("geometry.length", "0.15")]));
    // full contraction at once: the strands overstretch in the first frame
    let overstretched = model_of(&prototype(&[
        ("geometry.length", "0.15"),
        ("actuation.waveform", "\"table\""),
        ("actuation.waveform_table", "[1.0, 1.0]"),
        ("actuation.c_max", "0.5"),
        ("solver.actuation_ramp_cycles", "0"),
    ]));
    let model = Model::batch(&[healthy.clone(), overstretched, healthy.clone()]);
    let mut sim = match Simulation::on_gpu(model.clone(), H, SUBSTEPS, ctx.clone(), kernels.clone())
    {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    // and a non-finite node in the last robot, from the start
    let poisoned = model.robots[2].robot_node_start as usize + 5;
    sim.state.position[poisoned][0] = f32::NAN;
    if let Err(e) = sim.push_state() {
        panic!("{e}");
    }
    if let Err(e) = sim.try_step_frames(FRAMES) {
        panic!("{e}");
    }
    assert_eq!(sim.failed, vec![false, true, true]);
    let summaries = sim.summaries(0);
    let f1 = summaries[1].failure.as_ref().map(|f| f.check.as_str());
    let f2 = summaries[2].failure.as_ref().map(|f| f.check.as_str());
    assert_eq!(
        f1,
        Some("overstretch"),
        "robot 1: {:?}",
        summaries[1].failure
    );
    assert_eq!(
        f2,
        Some("non-finite"),
        "robot 2: {:?}",
        summaries[2].failure
    );
    assert!(summaries[0].failure.is_none());
    // the healthy robot computed what it computes alone
    let mut alone = match Simulation::on_gpu(healthy, H, SUBSTEPS, ctx, kernels) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    if let Err(e) = alone.try_step_frames(FRAMES) {
        panic!("{e}");
    }
    assert_eq!(alone.samples[0], sim.samples[0]);
}

/// The frame kernel keeps each robot's substep displacements in workgroup
/// memory where the batch's largest robot fits the adapter's
/// `max_compute_workgroup_storage_size` (issue 18, item 3; asked for
/// explicitly: a software adapter's `auto` keeps them in device memory), and computes
/// what it computes with them in device memory: the same bits on a
/// software adapter (positions, displacements, residuals, velocities after
/// three frames of a prototype beside a short variant), within 1e-6 m on
/// hardware. A robot too big for workgroup memory runs with them in device
/// memory.
#[test]
fn workgroup_displacements_compute_what_device_memory_does() {
    use braidworm::gpu::kernels::{
        workgroup_bytes, DisplacementPreference, DisplacementStore, WORKGROUP_DISPLACEMENT_QUANTUM,
    };
    let Some((ctx, kernels)) = gpu() else {
        return;
    };
    let model = support::scenarios::models(&[prototype(&[]), variant(3)]);
    let state = State::at_rest(&model);
    let run = |preference| {
        let mut batch = GpuBatch::with_displacements(
            ctx.clone(),
            kernels.clone(),
            &model,
            &state,
            H,
            SUBSTEPS,
            preference,
        )
        .expect("a batch");
        let store = batch.displacements();
        batch.step_frames(FRAMES, |_| {}).expect("frames");
        let mut out = state.clone();
        batch.download_state(&mut out).expect("download");
        (store, out)
    };
    let (store, workgroup) = run(DisplacementPreference::Workgroup);
    let (nodes_store, nodes) = run(DisplacementPreference::Nodes);
    assert_eq!(nodes_store, DisplacementStore::Nodes);
    // the prototype's 2080 nodes, rounded up to the quantum
    let largest = model.robots.iter().map(|r| r.node_count).max().unwrap();
    assert_eq!(largest, 2080);
    let room = largest.div_ceil(WORKGROUP_DISPLACEMENT_QUANTUM) * WORKGROUP_DISPLACEMENT_QUANTUM;
    let limit = ctx.limits.max_compute_workgroup_storage_size as u64;
    if workgroup_bytes(room) <= limit {
        assert_eq!(store, DisplacementStore::Workgroup { nodes: room });
    } else {
        assert_eq!(store, DisplacementStore::Nodes);
        println!("this adapter's workgroup memory ({limit} B) is too small for {largest} nodes");
    }
    println!("displacements: {}", store.name());
    let software = ctx.info.device_type == wgpu::DeviceType::Cpu;
    let fields = |s: &State| {
        [
            s.position.clone(),
            s.displacement.clone(),
            s.position_residual.clone(),
            s.velocity.clone(),
        ]
    };
    let mut worst = 0.0f32;
    for (a, b) in fields(&workgroup).iter().zip(fields(&nodes).iter()) {
        for (p, q) in a.iter().zip(b.iter()) {
            for k in 0..3 {
                if software {
                    assert_eq!(p[k].to_bits(), q[k].to_bits(), "{p:?} vs {q:?}");
                }
                worst = worst.max((p[k] - q[k]).abs());
            }
        }
    }
    assert!(worst <= 1e-6, "{worst}");
    if software {
        assert_eq!(workgroup.hoop_tension, nodes.hoop_tension);
    }
    // too big for any adapter's workgroup memory: device memory
    let big = DisplacementStore::choose(&ctx, 1 << 20, DisplacementPreference::Workgroup);
    assert_eq!(big, DisplacementStore::Nodes);
}
