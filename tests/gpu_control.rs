//! Closed-loop control on the GPU (issue 15, docs/control.md "Backends"):
//! one batch of 64 prototypes with 2-sector hoops, each running a
//! controller with its own gains (heading controllers at 32 heading gains,
//! contact-feedback turning at 16 contact gains, oscillators at 16
//! amplitudes, over the ranges of a 256-robot batch), commanded every frame
//! from sensors the device measures.
//! On an adapter that rounds as the CPU does (lavapipe) the trajectories,
//! sensors and commands are the CPU reference's bits; on any adapter the
//! centres of mass agree within 1e-3 m. Short: 64 robots x 2 frames
//! (1.3 robot-seconds; lavapipe steps them about 20 times slower than the
//! CPU reference); `BRAIDWORM_GPU_CONTROL_ROBOTS=256` runs the whole
//! 256-robot batch (`scripts/gpu-check.sh` does, on a hardware GPU).

mod support;

use braidworm::model::Model;
use braidworm::sim::Simulation;
use support::scenarios::{models, prototype};

/// Robots of the batch: 64, or `BRAIDWORM_GPU_CONTROL_ROBOTS` (a divisor
/// of 256; `scripts/gpu-check.sh` runs the whole 256 on a hardware GPU,
/// which lavapipe takes about 305 s of CPU time for).
fn robot_count() -> usize {
    let n = std::env::var("BRAIDWORM_GPU_CONTROL_ROBOTS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .unwrap_or(64);
    assert!(
        (4..=256).contains(&n) && 256 % n == 0,
        "BRAIDWORM_GPU_CONTROL_ROBOTS = {n}: allowed a divisor of 256 from 4 to 256"
    );
    n
}
const FRAMES: u64 = 2;

fn batch() -> Model {
    let robots = robot_count();
    let scenarios: Vec<_> = (0..robots)
        .map(|i| {
            // the gains of robot 4 i of a 256-robot batch
            let g = (256 / robots * i) as f64;
            let (kind, key, value) = match i % 4 {
                0 | 1 => (
                    "\"heading\"",
                    "control.heading_gain",
                    format!("{}", 0.003 * g),
                ),
                2 => (
                    "\"contact_turning\"",
                    "control.contact_gain",
                    format!("{}", 0.01 * g),
                ),
                _ => (
                    "\"oscillator\"",
                    "control.amplitude",
                    format!("{}", 0.2 + 0.003 * g),
                ),
            };
            prototype(&[
                ("control.controller", kind),
                ("control.sectors", "2"),
                ("control.goal_heading_deg", "90"),
                ("control.max_turn", "1.0"),
                (key, value.as_str()),
            ])
        })
        .collect();
    models(&scenarios)
}

#[test]
fn a_batch_of_64_robots_with_different_gains_runs_closed_loop_on_the_gpu_as_on_the_cpu() {
    let Some((ctx, kernels)) = support::gpu::gpu() else {
        return;
    };
    let model = batch();
    let (h, substeps) = (1.25e-4, 80);
    let mut gpu = Simulation::on_gpu(model.clone(), h, substeps, ctx.clone(), kernels)
        .expect("a closed-loop batch on the GPU");
    assert_eq!(gpu.backend_name(), "gpu");
    let mut cpu = Simulation::new(model, h, substeps);
    cpu.run_for(FRAMES as f64 * h * substeps as f64);
    gpu.try_step_frames(FRAMES).expect("GPU frames");
    // only the sensor report comes back per frame: two vec4 per ring and
    // one per hoop, never the nodes
    let rings = gpu.sensor_map.total_rings();
    let report = gpu
        .gpu_batch()
        .map_or(0, |b| b.sensor_report().entries.len());
    assert_eq!(report, 2 * rings + gpu.model.hoops.len());
    assert!(16 * report < 4 * 16 * gpu.model.node_count() / 10);
    let bitwise = ctx.info.device_type == wgpu::DeviceType::Cpu;
    let worst = support::parity::worst_com_difference(&cpu, &gpu, FRAMES as usize);
    assert!(worst < 1e-3, "{worst} m");
    // the controllers saw different sensors and commanded differently
    let robots = cpu.model.robots.len();
    let commands: std::collections::BTreeSet<Vec<u32>> = (0..robots)
        .map(|r| {
            let robot = &cpu.model.robots[r];
            cpu.state.hoop_command[robot.hoops.start as usize..robot.hoops.end as usize]
                .iter()
                .flat_map(|c| [c.activation.to_bits(), c.wave_gain.to_bits()])
                .collect()
        })
        .collect();
    assert!(
        commands.len() > robots / 2,
        "{} distinct commands",
        commands.len()
    );
    if bitwise {
        // every frame's sensors and commands: the trajectories' bits (the
        // centre of mass is reduced in another order, ~1e-8 m apart)
        support::parity::assert_same_control_bits(&cpu, &gpu);
    }
}
