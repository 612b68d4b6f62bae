//! The viscous ground drag stage (src/cpu/drag.rs) against closed-form
//! answers: a point mass sliding on frictionless ground with drag rate b
//! keeps `v_n = v_0 (1 + b h)^-n` (the implicit step, exactly, to f32
//! rounding), which tends to `v_0 e^{-b t}` as h shrinks; the stopping
//! distance tends to `v_0 / b`. A node off the ground feels no drag, and
//! the GPU kernel computes the CPU's numbers.

mod support;

use braidworm::builder::{default_params, single_node};
use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::model::Model;
use braidworm::sim::Simulation;

const V0: f32 = 0.2;
const B: f32 = 5.0;

/// A point mass resting on frictionless ground with velocity `V0` along
/// +x, drag rate `b`; `height` above its contact level (0 = touching).
fn sliding_node(b: f32, height: f32) -> Model {
    let wave =
        TravellingWave::from_frequency(Waveform::Sine, 1.0, 1.0, 1.0, WaveDirection::HeadToTail)
            .unwrap();
    let mut params = default_params(wave, 0.0);
    params.mu_static = 0.0;
    params.mu_kinetic = 0.0;
    params.ground_drag = b;
    let z = params.contact_radius + height;
    if height > 0.0 {
        params.gravity = [0.0; 3];
    }
    single_node(0.01, [0.0, 0.0, z], params)
}

fn slide(model: Model, h: f64, frames: u64, substeps: u32) -> Simulation {
    let mut sim = Simulation::new(model, h, substeps);
    sim.state.velocity[0] = [V0, 0.0, 0.0];
    for _ in 0..frames {
        sim.step_frame();
    }
    sim
}

#[test]
fn a_sliding_node_decays_as_the_implicit_step_and_the_exponential() {
    let h = 1e-3;
    let substeps = 10;
    let frames = 40; // 0.4 s = 2 / b
    let sim = slide(sliding_node(B, 0.0), h, frames, substeps);
    let n = (frames * substeps as u64) as i32;
    let t = n as f64 * h;
    let v = sim.state.velocity[0][0] as f64;
    // the stage's own factor, rounded to f32 once
    let keep = braidworm::cpu::drag::drag_keep(B, h as f32) as f64;
    let discrete = V0 as f64 * keep.powi(n);
    let continuous = V0 as f64 * (-(B as f64) * t).exp();
    println!("v({t} s) = {v:.6e}; (1 + b h)^-n: {discrete:.6e}; e^-bt: {continuous:.6e}");
    assert!((v - discrete).abs() <= 1e-5 * discrete, "implicit step");
    // first order in h: e^{-bt} against (1 + bh)^{-t/h}, ~ b^2 t h / 2 relative
    assert!(
        (v - continuous).abs() <= 0.01 * continuous,
        "continuous limit"
    );
    // it stayed on the ground and moved only along x
    assert!(sim.state.velocity[0][1] == 0.0);
    assert!(sim.state.velocity[0][2].abs() < 1e-6);
    // distance: h v0 sum q^k, q = 1 / (1 + b h)
    let q = 1.0 / (1.0 + B as f64 * h);
    let expected = h * V0 as f64 * q * (1.0 - q.powi(n)) / (1.0 - q);
    let x = sim.state.position[0][0] as f64 + sim.state.origin[0][0];
    assert!(
        (x - expected).abs() <= 1e-4 * expected,
        "distance {x} vs {expected}"
    );
}

/// The implicit step's stopping distance `h v0 sum_k q^k = h v0 q / (1 - q)`
/// is `v0 / b` for every h (the continuous answer), and the velocity at a
/// fixed time converges to `v0 e^{-b t}` at first order in h.
#[test]
fn the_stopping_distance_is_v0_over_b_and_the_decay_converges_at_first_order() {
    let exact = V0 as f64 / B as f64;
    let t = 0.4;
    let mut errors = Vec::new();
    for h in [2e-3f64, 1e-3, 5e-4] {
        // 4 s = 20 / b: stopped to 2e-9 of v0
        let substeps = (1e-2 / h).round() as u32;
        let sim = slide(sliding_node(B, 0.0), h, 400, substeps);
        let x = sim.state.position[0][0] as f64 + sim.state.origin[0][0];
        println!("h = {h}: stopping distance {x:.7} (v0 / b = {exact})");
        assert!((x - exact).abs() <= 2e-5 * exact, "h = {h}: {x} vs {exact}");
        let sim = slide(sliding_node(B, 0.0), h, (t / 1e-2) as u64, substeps);
        let v = sim.state.velocity[0][0] as f64;
        errors.push((v - V0 as f64 * (-(B as f64) * t).exp()).abs());
    }
    println!("velocity errors at t = {t} s: {errors:?}");
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (1.8..2.2).contains(&ratio),
            "first order: error ratio {ratio}"
        );
    }
}

#[test]
fn a_node_off_the_ground_and_a_robot_without_drag_keep_their_speed() {
    let sim = slide(sliding_node(B, 0.01), 1e-3, 10, 10);
    assert_eq!(sim.state.velocity[0][0], V0, "off the ground");
    let sim = slide(sliding_node(0.0, 0.0), 1e-3, 10, 10);
    assert_eq!(sim.state.velocity[0][0], V0, "no drag, no friction");
}

#[test]
fn the_drag_kernel_computes_the_cpu_numbers() {
    let Some((ctx, kernels)) = support::gpu::gpu() else {
        return;
    };
    let model = Model::batch(&[
        sliding_node(B, 0.0),
        sliding_node(B, 0.01),
        sliding_node(2.0 * B, 0.0),
    ]);
    let mut cpu = Simulation::new(model.clone(), 1e-3, 10);
    for v in cpu.state.velocity.iter_mut() {
        *v = [V0, 0.5 * V0, 0.0];
    }
    let mut gpu = Simulation::on_gpu(model, 1e-3, 10, ctx, kernels).expect("GPU batch");
    gpu.state.velocity = cpu.state.velocity.clone();
    gpu.push_state().expect("upload");
    for _ in 0..20 {
        cpu.step_frame();
        gpu.step_frame();
    }
    gpu.sync_state().expect("download");
    for i in 0..3 {
        let (c, g) = (cpu.state.velocity[i], gpu.state.velocity[i]);
        for k in 0..3 {
            assert!(
                (c[k] - g[k]).abs() <= 1e-6 * V0,
                "node {i}: cpu {c:?} gpu {g:?}"
            );
        }
    }
    assert!(
        cpu.state.velocity[0][0] < 0.5 * V0,
        "the touching node slowed"
    );
    assert_eq!(cpu.state.velocity[1][0], V0, "the floating node did not");
}
