//! Longitudinal cables on the GPU (docs/control.md, "Longitudinal
//! cables"): a small batch of prototypes with cables along their sides,
//! driven by the heading controller (with and without hoop sectors), the
//! cam's constant turn through a servo and the oscillator, each cable a
//! colour of its own after the hoops (shaders/hoops.wgsl). On an adapter
//! that rounds as the CPU does (lavapipe) the sensors (the cables'
//! tensions and strokes among them), commands and sensor logs are the CPU
//! reference's bits; on any adapter the centres of mass agree within
//! 1e-6 m. Short: 4 robots x 3 frames. (A cable commanded from slack to
//! full at once yanks the mesh: the robots that do so step through a
//! servo, `control.min_stroke_time`.)

mod support;

use braidworm::model::Model;
use braidworm::sim::Simulation;
use support::scenarios::{models, prototype};

const FRAMES: u64 = 3;
const SIDES: &str = "[{ from_ring = 0, to_ring = 42, side = \"left\" }, \
                     { from_ring = 0, to_ring = 42, side = \"right\" }]";
const THREE: &str = "[{ from_ring = 2, to_ring = 30, side = \"left\" }, \
                     { from_ring = 40, to_ring = 10, side = \"right\" }, \
                     { from_ring = 5, to_ring = 25, side = \"top\" }]";

fn batch() -> Model {
    // the cables of the first three robots keep the slack and stroke of
    // before the defaults changed (0.1, 0.3), so that they pull within the
    // test's three frames
    let robots: Vec<Vec<(&str, &str)>> = vec![
        vec![
            ("control.cable_slack", "0.1"),
            ("control.cable_stroke", "0.3"),
            ("control.controller", "\"heading\""),
            ("control.sectors", "2"),
            ("control.goal_heading_deg", "90"),
            ("control.max_turn", "1.0"),
            ("control.cables", SIDES),
            ("control.min_stroke_time", "0.05"),
        ],
        vec![
            ("control.cable_slack", "0.1"),
            ("control.cable_stroke", "0.3"),
            ("control.controller", "\"heading\""),
            ("control.goal_heading_deg", "-60"),
            ("control.heading_gain", "0.5"),
            ("control.cables", THREE),
        ],
        vec![
            ("control.cable_slack", "0.1"),
            ("control.turn", "-0.7"),
            ("control.min_stroke_time", "0.02"),
            ("control.cable_stroke", "0.5"),
            ("control.cables", SIDES),
        ],
        vec![
            ("control.controller", "\"oscillator\""),
            ("control.turn", "0.4"),
            ("control.cable_slack", "0.0"),
            ("control.cables", THREE),
            ("control.min_stroke_time", "0.05"),
        ],
    ];
    let scenarios: Vec<_> = robots.iter().map(|keys| prototype(keys)).collect();
    models(&scenarios)
}

#[test]
fn longitudinal_cables_run_on_the_gpu_as_on_the_cpu() {
    let Some((ctx, kernels)) = support::gpu::gpu() else {
        return;
    };
    let model = batch();
    let cables: usize = model.hoops.iter().filter(|h| h.cable).count();
    assert_eq!(cables, 10);
    let (h, substeps) = (1.25e-4, 80);
    let mut gpu = Simulation::on_gpu(model.clone(), h, substeps, ctx.clone(), kernels)
        .expect("a batch with cables on the GPU");
    assert_eq!(gpu.backend_name(), "gpu");
    let mut cpu = Simulation::new(model, h, substeps);
    cpu.try_step_frames(FRAMES).expect("CPU frames");
    gpu.try_step_frames(FRAMES).expect("GPU frames");
    let worst = support::parity::worst_com_difference(&cpu, &gpu, FRAMES as usize);
    assert!(worst < 1e-6, "{worst} m");
    // the cables pulled: some are taut, with a stroke and a tension
    let taut = (0..cpu.model.hoops.len())
        .filter(|&k| cpu.model.hoops[k].cable && cpu.sensors.actuator_tension[k] > 0.0)
        .count();
    assert!(taut >= 3, "{taut} taut cables");
    if ctx.info.device_type == wgpu::DeviceType::Cpu {
        support::parity::assert_same_control_bits(&cpu, &gpu);
    }
}
