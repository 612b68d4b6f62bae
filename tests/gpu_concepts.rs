//! Kernel contracts of the issue-7 stages on the GPU, checked against
//! closed-form expectations rather than the CPU: the pipe kernel puts a
//! penetrating node back on the wall and applies Coulomb's law to its
//! tangential motion; the volume kernel restores a chamber's volume to
//! first order; push-mode hoops push shrunken rings out to their targets
//! with a negative (compressive) tension. Skips without an adapter (fails
//! with `BRAIDWORM_REQUIRE_GPU=1`).

mod support;

use braidworm::builder::{default_params, single_node};
use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::control::Control;
use braidworm::cpu::hoops::path_length;
use braidworm::cpu::volume::chamber_volume;
use braidworm::gpu::GpuBatch;
use braidworm::model::{Model, Pipe};
use braidworm::scenario::{HYDRAULIC_TOML, SMA_1CM_TOML};
use braidworm::state::State;
use support::gpu::gpu;
use support::scenarios::{model_of, scenario};
use support::state::{dist, perturbed_state};

const H: f64 = 1.25e-4;

/// Runs one stage on the GPU from `state`/`control`; returns the new state
/// and the hoop targets the device evaluated.
fn gpu_stage(
    model: &Model,
    state: &State,
    control: &Control,
    stage: &str,
) -> Option<(State, Control)> {
    let (ctx, kernels) = gpu()?;
    let mut batch = GpuBatch::new(ctx, kernels, model, state, H, 1).expect("batch");
    batch
        .upload_state(model, state, Some(control))
        .expect("upload");
    batch.run_stage(stage).expect("stage");
    let mut out = state.clone();
    batch.download_state(&mut out).expect("download");
    let mut device_control = control.clone();
    batch.read_control(model, &mut device_control);
    Some((out, device_control))
}

#[test]
fn pipe_kernel_puts_nodes_on_the_wall_with_coulomb_friction() {
    let wave =
        TravellingWave::from_frequency(Waveform::Sine, 1.0, 1.0, 1.0, WaveDirection::HeadToTail)
            .unwrap();
    let radius = 0.15f32;
    let mut params = default_params(wave, 0.0);
    params.ground = false;
    params.mu_static = 0.5;
    params.mu_kinetic = 0.3;
    params.pipe = Some(Pipe {
        radius,
        axis: [0.0, radius],
    });
    let limit = radius - params.contact_radius;
    // (angle around the axis, outward penetration, axial motion)
    let cases = [
        (0.3f32, 2e-4f32, 5e-5f32), // sticks: 5e-5 < 0.5 * 2e-4
        (2.0, 2e-4, 4e-4),          // slides: 4e-4 > 1e-4, shortened by 0.3 * 2e-4
        (-1.2, -1e-4, 4e-4),        // inside: untouched
    ];
    let models: Vec<Model> = cases
        .iter()
        .map(|&(a, _, _)| {
            let p = [0.0, limit * a.cos(), radius + limit * a.sin()];
            single_node(0.01, p, params.clone())
        })
        .collect();
    let model = Model::batch(&models);
    let mut state = State::at_rest(&model);
    for (i, &(a, pen, axial)) in cases.iter().enumerate() {
        state.displacement[i] = [axial, pen * a.cos(), pen * a.sin()];
    }
    let Some((out, _)) = gpu_stage(&model, &state, &Control::slack(&model), "pipe") else {
        return;
    };
    for (i, &(a, pen, axial)) in cases.iter().enumerate() {
        let p = state.position[i];
        let d = out.displacement[i];
        let rho = ((p[1] + d[1]).powi(2) + (p[2] + d[2] - radius).powi(2)).sqrt();
        println!(
            "case {i}: distance from the axis {rho:.9} (wall at {limit}), axial motion {:.3e}",
            d[0]
        );
        if pen <= 0.0 {
            assert_eq!(d, state.displacement[i], "a node inside the pipe moved");
            continue;
        }
        assert!((rho - limit).abs() < 2e-7, "case {i}: not on the wall");
        let expected_axial = if axial < 0.5 * pen {
            0.0
        } else {
            axial - 0.3 * pen
        };
        assert!(
            (d[0] - expected_axial).abs() < 1e-3 * axial,
            "case {i}: axial motion {} vs {expected_axial} (angle {a})",
            d[0]
        );
    }
}

#[test]
fn volume_kernel_restores_the_chamber_volume() {
    let model = model_of(&scenario(SMA_1CM_TOML, &[]));
    let robot = &model.robots[0];
    let chamber = model.chambers[0];
    let mut state = perturbed_state(&model, 5e-5, 0.0, H as f32);
    // squeeze the tail half radially by 2 % in this substep's motion
    let ring_count = robot.rings.len();
    for ring in &robot.rings[..ring_count / 2] {
        for &n in ring {
            let p = state.position[n as usize];
            let axis_z = 0.005 + 0.00012;
            state.displacement[n as usize] = [0.0, -0.02 * p[1], -0.02 * (p[2] - axis_z)];
        }
    }
    let range = chamber.first_ring as usize..=chamber.last_ring as usize;
    let before = chamber_volume(
        &robot.rings,
        range.clone(),
        0,
        &state.position,
        &state.displacement,
    );
    let Some((out, _)) = gpu_stage(&model, &state, &Control::slack(&model), "volume") else {
        return;
    };
    let after = chamber_volume(&robot.rings, range, 0, &out.position, &out.displacement);
    let v0 = chamber.rest_volume;
    println!(
        "volume: rest {v0:.6e}, before {before:.6e} ({:+.3} %), after {after:.6e} ({:+.5} %)",
        100.0 * (before / v0 - 1.0),
        100.0 * (after / v0 - 1.0)
    );
    assert!(
        (before / v0 - 1.0).abs() > 0.005,
        "the test did not squeeze"
    );
    assert!(
        (after - v0).abs() < 0.01 * (before - v0).abs(),
        "one step left {after} of {v0} (from {before})"
    );
}

#[test]
fn push_hoops_push_shrunken_rings_out_with_negative_tension() {
    let model = model_of(&scenario(
        HYDRAULIC_TOML,
        &[("solver.actuation_ramp_cycles", "0.0")],
    ));
    let mut state = State::at_rest(&model);
    let axis_z = 0.125 + 0.003;
    // every ring 5 % smaller than at rest: smaller than every target
    for p in state.position.iter_mut() {
        p[1] *= 0.95;
        p[2] = axis_z + 0.95 * (p[2] - axis_z);
    }
    let control = Control::at_time(&model, 0.3);
    let Some((out, gpu_control)) = gpu_stage(&model, &state, &control, "hoops") else {
        return;
    };
    let (mut pushed, mut slack) = (0, 0);
    for (k, hoop) in model.hoops.iter().enumerate() {
        let path =
            &model.hoop_nodes[hoop.path_start as usize..(hoop.path_start + hoop.path_len) as usize];
        let moved: Vec<[f32; 3]> = out
            .position
            .iter()
            .zip(&out.displacement)
            .map(|(p, d)| [p[0] + d[0], p[1] + d[1], p[2] + d[2]])
            .collect();
        let before = path_length(path, true, 0, &state.position);
        let after = path_length(path, true, 0, &moved);
        let target = gpu_control.hoop_target[k];
        if before >= target {
            // larger than its target: a push-mode hoop never pulls
            assert_eq!(out.hoop_tension[k], 0.0, "hoop {k} pulled");
            assert_eq!(after, before, "hoop {k} moved its ring");
            slack += 1;
            continue;
        }
        assert!(
            (after / target - 1.0).abs() < 1e-4,
            "hoop {k}: pushed to {after}, target {target}"
        );
        assert!(
            out.hoop_tension[k] < 0.0,
            "hoop {k}: tension {} not a push",
            out.hoop_tension[k]
        );
        pushed += 1;
    }
    println!(
        "{pushed} push-mode hoops pushed out to their targets (tensions {:.1} .. {:.1} N), {slack} left alone",
        out.hoop_tension.iter().fold(0.0f32, |a, &b| a.min(b)),
        out.hoop_tension.iter().filter(|t| **t < 0.0).fold(f32::NEG_INFINITY, |a, &b| a.max(b))
    );
    assert!(pushed >= 5 && slack >= 5, "{pushed} pushed, {slack} slack");
}

/// A frame longer than llvmpipe's loop-iteration budget (65535 per
/// invocation) is split into chunks on a software adapter and still ends
/// where the CPU reference does: 400 substeps of the 1 cm hydrostat in one
/// frame (unchunked, its loops were cut short and nodes flew off by metres).
#[test]
fn long_frames_are_chunked_and_match_the_cpu() {
    let Some((ctx, kernels)) = gpu() else {
        return;
    };
    let s = scenario(SMA_1CM_TOML, &[]);
    let model = model_of(&s);
    let h = s.substep();
    let substeps = 400;
    let state = State::at_rest(&model);
    let software = ctx.info.device_type == wgpu::DeviceType::Cpu;
    let mut batch = GpuBatch::new(ctx, kernels, &model, &state, h, substeps).expect("batch");
    batch.step_frame().expect("frame");
    let mut on_gpu = state.clone();
    batch.download_state(&mut on_gpu).expect("download");
    let mut on_cpu = state.clone();
    let mut control = Control::slack(&model);
    braidworm::cpu::step_frame(&model, &mut on_cpu, &mut control, substeps, h, 1);
    let worst = (0..model.node_count())
        .map(|i| dist(on_gpu.position[i], on_cpu.position[i]))
        .fold(0.0f32, f32::max);
    println!(
        "{substeps} substeps in {} dispatches of <= {} (estimated {} loop iterations per substep): worst node difference {worst:.3e} m",
        substeps.div_ceil(batch.chunk()),
        batch.chunk(),
        braidworm::gpu::batch::loop_iterations_per_substep(&model)
    );
    if software {
        assert!(
            batch.chunk() < substeps,
            "not chunked on a software adapter"
        );
    }
    assert!(worst < 1e-5, "nodes differ by {worst} m");
}
