//! Per-stage parity: each solver stage run once on the GPU (its test entry
//! point) and on the CPU reference (`braidworm::cpu::<stage>`) from the same
//! perturbed, non-rest state of a two-robot batch of different topology
//! agrees within named tolerances. Skips loudly without an adapter (fails
//! with `BRAIDWORM_REQUIRE_GPU=1`).

mod support;

use braidworm::control::Control;
use braidworm::cpu::{self, robot_views};
use braidworm::gpu::layout::HoopFrame;
use braidworm::gpu::{GpuBatch, METRICS_STAGE};
use braidworm::metrics::FrameSample;
use braidworm::model::Model;
use braidworm::stages::{StageContext, SUBSTEP_STAGES};
use braidworm::state::State;
use support::gpu::gpu;
use support::scenarios::{continuous, model_of, prototype};
use support::state::{dist, norm, perturbed_state};

/// Positions agree to this fraction of their magnitude (floored at
/// [`POSITION_FLOOR`]): f32 rounding of the same arithmetic, differently
/// fused or ordered by the shader compiler.
const POSITION_RTOL: f32 = 1e-5;
/// Magnitude floor for the relative position tolerance, m.
const POSITION_FLOOR: f32 = 0.01;
/// Velocities agree to this fraction of their magnitude, floored at the
/// position tolerance divided by h (velocity = displacement / h).
const VELOCITY_RTOL: f32 = 1e-5;
/// Cable tensions agree to this fraction of the largest tension (the
/// tension is a position violation divided by h^2).
const TENSION_RTOL: f32 = 1e-3;
/// Frame metrics (centre of mass, tracked point), m.
const METRIC_ATOL: f64 = 1e-6;
/// Strand strain, absolute.
const STRAIN_ATOL: f32 = 1e-6;

/// Hoop targets agree to this many f32 ulps (the GPU evaluates the
/// waveform in double-f32 and rounds once, as the CPU does from f64).
const TARGET_ULPS: u32 = 1;
/// At most this fraction of hoop targets may differ at all (by one ulp,
/// when the exact value lies within ~1e-14 of a rounding boundary).
const TARGET_MISMATCH_FRACTION: f64 = 0.01;

const H: f64 = 1.25e-4;

/// Distance of two finite f32 of one sign in units in the last place.
fn ulps(a: f32, b: f32) -> u32 {
    if a == b {
        return 0;
    }
    if !(a.is_finite() && b.is_finite()) || a.is_sign_negative() != b.is_sign_negative() {
        return u32::MAX;
    }
    a.to_bits().abs_diff(b.to_bits())
}
/// Substep counter of the test state (a phase well into the wave).
const STEP: u64 = 5_000;

fn batch_model() -> Model {
    // Two robots of different topology: the prototype and a smaller,
    // steeper, continuously actuated mesh with a sine wave, damping and
    // viscous ground drag.
    let a = model_of(&prototype(&[]));
    let b = model_of(&continuous(&[
        ("geometry.strands_per_family", "10"),
        ("geometry.alpha_deg", "50.0"),
        ("geometry.length", "0.3"),
        ("actuation.waveform", "\"sine\""),
        ("actuation.direction", "\"tail_to_head\""),
        ("solver.damping", "2.0"),
        ("ground.viscous_drag", "40.0"),
    ]));
    Model::batch(&[a, b])
}

/// The perturbed state and a control whose targets are those of the
/// substep before `STEP + 1` (so the hoops' pulled-in length is finite).
fn start(model: &Model, shift_x: f32) -> (State, Control) {
    let mut state = perturbed_state(model, 2e-3, 0.05, H as f32);
    for p in state.position.iter_mut() {
        p[0] += shift_x;
    }
    state.step = STEP;
    state.origin = (0..model.robots.len())
        .map(|r| [3.0 + r as f64, -1.0, 0.0])
        .collect();
    let (control, activation) = Control::with_activation_at_time(model, STEP as f64 * H);
    state.hoop_activation = activation;
    (state, control)
}

/// The CPU side of one stage on every robot; returns the metrics samples
/// for [`METRICS_STAGE`].
fn cpu_stage(
    model: &Model,
    state: &mut State,
    control: &mut Control,
    stage: &str,
) -> Vec<FrameSample> {
    let h = H as f32;
    let step = state.step;
    let mut samples = Vec::new();
    let mut views = robot_views(model, state, control);
    for (robot, view) in model.robots.iter().zip(views.iter_mut()) {
        if stage == METRICS_STAGE {
            let hoops = vec![HoopFrame::default(); view.hoop_tension.len()];
            samples.push(cpu::end_frame(model, robot, view, &hoops, step, 0, 1, H));
            continue;
        }
        let Some(desc) = SUBSTEP_STAGES.iter().find(|s| s.name == stage) else {
            panic!("no stage `{stage}` in the stage table");
        };
        if stage == "hoops" {
            // control runs before the stages (cpu::substep) and, on the GPU,
            // inside the hoops stage: previous targets, then the targets at
            // the substep's end
            cpu::control(model, robot, view, (step + 1) as f64 * H, h);
        }
        let ctx = StageContext {
            model,
            robot,
            inv_mass: &model.inv_mass[robot.nodes()],
            h,
        };
        (desc.cpu)(&ctx, view);
    }
    samples
}

fn check_nodes(stage: &str, model: &Model, gpu: &State, cpu: &State) {
    let mut worst = (0.0f32, 0usize, "");
    let mut differing = 0usize;
    let small = POSITION_RTOL * POSITION_FLOOR;
    for i in 0..model.node_count() {
        for (what, g, c, rtol, floor) in [
            (
                "position",
                gpu.position[i],
                cpu.position[i],
                POSITION_RTOL,
                POSITION_FLOOR,
            ),
            // displacements and residuals are parts of positions: the same
            // absolute bound as a position near the floor
            (
                "displacement",
                gpu.displacement[i],
                cpu.displacement[i],
                0.0,
                small,
            ),
            (
                "residual",
                gpu.position_residual[i],
                cpu.position_residual[i],
                0.0,
                small,
            ),
            (
                "velocity",
                gpu.velocity[i],
                cpu.velocity[i],
                VELOCITY_RTOL,
                small / H as f32 / VELOCITY_RTOL,
            ),
        ] {
            // the volume stage parks its corrections in the velocity slots,
            // which are dead between predict and finalize (volume.wgsl)
            if stage == "volume" && what == "velocity" {
                continue;
            }
            let allowed = if rtol > 0.0 {
                rtol * norm(c).max(floor)
            } else {
                floor
            };
            let err = dist(g, c);
            assert!(
                err <= allowed,
                "{}: node {i} {what}: gpu {g:?} cpu {c:?} (|diff| {err:e} > {allowed:e})",
                stage
            );
            if g != c {
                differing += 1;
            }
            if err / allowed > worst.0 {
                worst = (err / allowed, i, what);
            }
        }
    }
    if differing == 0 {
        eprintln!("{}: every node bitwise equal to the CPU", stage);
    } else {
        eprintln!(
            "{}: {differing} node fields differ; worst {:.3} of the tolerance (node {}, {})",
            stage, worst.0, worst.1, worst.2
        );
    }
}

/// The robots of the paper's other concepts (issue 7), of different
/// topology: the prototype in a pipe with setae friction and lagging (SMA)
/// actuators, and a small continuous hydrostat in three chambers with
/// push-mode (hydraulic) hoops against contractile bands, on setae ground.
fn concepts_model() -> Model {
    let a = model_of(&prototype(&[
        ("pipe.radius", "0.13"),
        ("ground.enabled", "false"),
        ("ground.mu_static_backward", "2.0"),
        ("ground.mu_kinetic_backward", "1.5"),
        ("ground.mu_static_lateral", "0.4"),
        ("ground.mu_kinetic_lateral", "0.3"),
        ("actuation.response_time", "0.2"),
        // the strand passes after the hoops (src/cpu/repass.rs): one here,
        // two on the push-mode hydrostat
        ("solver.strand_passes", "1"),
    ]));
    let b = model_of(&continuous(&[
        ("geometry.strands_per_family", "10"),
        ("geometry.alpha_deg", "80.0"),
        ("geometry.length", "0.3"),
        ("volume.chambers", "3"),
        ("volume.bulk_modulus", "1e6"),
        ("actuation.hoop_mode", "\"push\""),
        ("material.ring_spring_stiffness", "50.0"),
        ("ground.mu_static_backward", "1.6"),
        ("ground.mu_kinetic_backward", "1.2"),
        ("solver.strand_passes", "2"),
    ]));
    Model::batch(&[a, b])
}

fn run(stage: &str, shift_x: f32) {
    run_on(batch_model(), stage, shift_x)
}

fn run_on(model: Model, stage: &str, shift_x: f32) {
    if let Some(changed) = compare(model, stage, shift_x) {
        assert!(changed, "{stage}: the stage changed nothing");
    }
}

/// Runs the stage both ways where it acts on `model`; whether it did.
fn run_if_it_acts(model: Model, stage: &str) -> bool {
    compare(model, stage, 0.0).unwrap_or(true)
}

/// Runs `stage` on the GPU and the CPU from the same state and checks
/// that they agree; returns whether the stage changed the state (`None`
/// without a GPU).
fn compare(model: Model, stage: &str, shift_x: f32) -> Option<bool> {
    let (ctx, kernels) = gpu()?;
    let (state0, control0) = start(&model, shift_x);
    let mut batch = match GpuBatch::new(ctx, kernels, &model, &state0, H, 1) {
        Ok(b) => b,
        Err(e) => panic!("GpuBatch::new: {e}"),
    };
    if let Err(e) = batch.upload_state(&model, &state0, Some(&control0)) {
        panic!("upload: {e}");
    }
    let gpu_samples = match batch.run_stage(stage) {
        Ok(s) => s,
        Err(e) => panic!("{}: {e}", stage),
    };
    let mut gpu_state = state0.clone();
    if let Err(e) = batch.download_state(&mut gpu_state) {
        panic!("download: {e}");
    }
    let mut cpu_state = state0.clone();
    let mut cpu_control = control0.clone();
    let cpu_samples = cpu_stage(&model, &mut cpu_state, &mut cpu_control, stage);
    let changed = cpu_state != state0;
    check_nodes(stage, &model, &gpu_state, &cpu_state);
    if stage == "hoops" {
        let peak = cpu_state
            .hoop_tension
            .iter()
            .fold(0.0f32, |a, &b| a.max(b.abs()));
        assert!(peak > 0.0, "no hoop pulled or pushed");
        for k in 0..model.hoops.len() {
            let (g, c) = (gpu_state.hoop_tension[k], cpu_state.hoop_tension[k]);
            assert!(
                (g - c).abs() <= TENSION_RTOL * peak,
                "hoop {k}: tension gpu {g} cpu {c}"
            );
            let (g, c) = (gpu_state.hoop_shortening[k], cpu_state.hoop_shortening[k]);
            assert!(
                (g - c).abs() <= 1e-6,
                "hoop {k}: pulled-in length gpu {g} cpu {c}"
            );
        }
        let mut gpu_control = control0.clone();
        batch.read_control(&model, &mut gpu_control);
        for k in 0..model.hoops.len() {
            let (g, c) = (gpu_control.hoop_target[k], cpu_control.hoop_target[k]);
            assert!(
                ulps(g, c) <= TARGET_ULPS,
                "hoop {k}: target gpu {g} cpu {c}"
            );
            let (g, c) = (gpu_state.hoop_activation[k], cpu_state.hoop_activation[k]);
            assert!(
                (g - c).abs() <= 1e-5,
                "hoop {k}: activation gpu {g} cpu {c}"
            );
        }
    }
    if stage == METRICS_STAGE {
        assert_eq!(gpu_state.origin, cpu_state.origin, "re-centred origins");
        assert_ne!(cpu_state.origin, state0.origin, "the test state re-centres");
        for (r, (g, c)) in gpu_samples.iter().zip(&cpu_samples).enumerate() {
            for k in 0..3 {
                // the CPU reduces in the kernel's order (metrics::reduce)
                assert!(
                    g.com[k] == c.com[k],
                    "robot {r}: com gpu {:?} cpu {:?}",
                    g.com,
                    c.com
                );
                assert!(
                    (g.tracked_position[k] - c.tracked_position[k]).abs() <= METRIC_ATOL,
                    "robot {r}: tracked gpu {:?} cpu {:?}",
                    g.tracked_position,
                    c.tracked_position
                );
                assert!(
                    (g.tracked_velocity[k] - c.tracked_velocity[k]).abs() <= 1e-6,
                    "robot {r}: tracked velocity"
                );
            }
            assert!(
                (g.max_strand_strain - c.max_strand_strain).abs() <= STRAIN_ATOL,
                "robot {r}: strain gpu {} cpu {}",
                g.max_strand_strain,
                c.max_strand_strain
            );
            assert_eq!(g.finite, c.finite);
            assert_eq!(g.time, c.time);
        }
    }
    Some(changed)
}

/// Every stage of the stage table, on both kinds of batch: a stage added
/// to the table is tested here without another line (stages with nothing
/// to do on one batch, such as the pipe on the ground robots, are skipped
/// there by the "changed nothing" rule only where the other batch uses them).
#[test]
fn every_stage_of_the_table_matches_cpu() {
    for stage in SUBSTEP_STAGES {
        let mut changed = false;
        for model in [batch_model(), concepts_model()] {
            changed |= run_if_it_acts(model, stage.name);
        }
        assert!(
            changed,
            "{}: the stage changed nothing on either batch",
            stage.name
        );
    }
}

#[test]
fn drag_matches_cpu() {
    run("drag", 0.0);
}

#[test]
fn predict_matches_cpu() {
    run("predict", 0.0);
}

#[test]
fn stretch_matches_cpu() {
    run("stretch", 0.0);
}

#[test]
fn bend_matches_cpu() {
    run("bend", 0.0);
}

#[test]
fn springs_matches_cpu() {
    run("springs", 0.0);
}

#[test]
fn hoops_match_cpu() {
    run("hoops", 0.0);
}

#[test]
fn contact_matches_cpu() {
    run("contact", 0.0);
}

#[test]
fn volume_matches_cpu() {
    run_on(concepts_model(), "volume", 0.0);
}

#[test]
fn pipe_matches_cpu() {
    run_on(concepts_model(), "pipe", 0.0);
}

#[test]
fn setae_contact_matches_cpu() {
    run_on(concepts_model(), "contact", 0.0);
}

#[test]
fn push_and_lagging_hoops_match_cpu() {
    run_on(concepts_model(), "hoops", 0.0);
}

#[test]
fn pipe_robot_recentres_along_x_only() {
    run_on(concepts_model(), METRICS_STAGE, 0.4);
}

#[test]
fn finalize_matches_cpu() {
    run("finalize", 0.0);
}

#[test]
fn metrics_and_recentring_match_cpu() {
    // shifted past RECENTRE_DISTANCE so the origin moves
    run(METRICS_STAGE, 0.4);
}

/// The GPU's hoop targets (df64 waveform, fixed-point phase) follow the
/// CPU's (f64) substep by substep for every waveform, through the
/// actuation ramp and a whole wave cycle.
#[test]
fn hoop_targets_match_cpu_for_every_waveform() {
    let Some((ctx, kernels)) = gpu() else {
        return;
    };
    // 16 Hz on the 0.3 m wavelength: 500 substeps are one cycle
    let base = [
        ("geometry.strands_per_family", "8"),
        ("geometry.length", "0.2"),
        // the short body has 8 rings: 7 bays for evenly spread hoops
        ("actuation.actuators", "7"),
        ("actuation.wave_speed", "4.8"),
    ];
    let waveforms: [&[(&str, &str)]; 3] = [
        &[
            ("actuation.waveform", "\"cam\""),
            ("actuation.cam_arm_ratio", "0.9"),
        ],
        &[
            ("actuation.waveform", "\"sine\""),
            ("actuation.direction", "\"tail_to_head\""),
        ],
        &[
            ("actuation.waveform", "\"table\""),
            ("actuation.waveform_table", "[0.0, 0.3, 1.0, 0.7, 0.1]"),
        ],
    ];
    for overrides in waveforms {
        let all: Vec<(&str, &str)> = base.iter().chain(overrides.iter()).copied().collect();
        let model = model_of(&prototype(&all));
        let state = State::at_rest(&model);
        let mut batch = match GpuBatch::new(ctx.clone(), kernels.clone(), &model, &state, H, 1) {
            Ok(b) => b,
            Err(e) => panic!("{e}"),
        };
        let mut gpu_control = Control::slack(&model);
        let (mut evaluated, mut differing) = (0usize, 0usize);
        for n in 1..=600u64 {
            if let Err(e) = batch.step_frame() {
                panic!("{e}");
            }
            batch.read_control(&model, &mut gpu_control);
            let cpu = Control::at_time(&model, n as f64 * H);
            for k in 0..model.hoops.len() {
                let (g, c) = (gpu_control.hoop_target[k], cpu.hoop_target[k]);
                assert!(
                    ulps(g, c) <= TARGET_ULPS,
                    "{overrides:?}: substep {n} hoop {k}: target gpu {g} cpu {c}"
                );
                evaluated += 1;
                differing += usize::from(g != c);
            }
        }
        eprintln!("{overrides:?}: {differing} of {evaluated} hoop targets differ by an ulp");
        assert!(
            differing as f64 <= TARGET_MISMATCH_FRACTION * evaluated as f64,
            "{overrides:?}: {differing} of {evaluated} targets differ"
        );
    }
}
