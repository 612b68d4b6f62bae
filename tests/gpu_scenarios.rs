//! Whole-scenario parity of the GPU path: `prototype.toml`,
//! `continuous.toml`, `water_main.toml` (pipe), `hydraulic.toml` (push-mode
//! hoops) and `sma_1cm.toml` (hydrostat) on the GPU and the CPU reference
//! give the same health outcome and, by the adapter's type
//! ([`Tolerance::of`]), centre-of-mass trajectories within [`COM_ATOL`]
//! at every frame and steady speeds within [`SPEED_RTOL`] on a software
//! adapter (lavapipe rounds as the CPU does), steady speeds within
//! [`HARDWARE_SPEED_RTOL`] on a hardware one. (Two GPU runs of one input
//! give the same bits on any adapter: tests/gpu_parity.rs.)
//!
//! The wave runs fast so a short run holds whole cycles: on a hardware
//! adapter at 0.6 m/s (a 0.5045 s cycle) for 2 s (one warm-up cycle and two
//! steady ones, for the steady speed that converges whatever the rounding);
//! on a software one, compared frame by frame, at 1.2 m/s for 0.26 s (one
//! 0.2523 s cycle, no warm-up: lavapipe steps the prototype 15-20 times
//! slower than the CPU reference, and a longer run adds no kernel). On a
//! software adapter the prototype and the continuous robot are not run
//! here: tests/gpu_parity.rs runs both at this wave for this time and
//! compares every byte of their time series.

mod support;

use braidworm::metrics::{summarise, FrameSample};
use braidworm::scenario::Scenario;
use braidworm::sim::Simulation;
use support::gpu::gpu;
use support::scenarios::{continuous, model_of, prototype, scenario};

/// Centre-of-mass trajectories agree to this on a software adapter, m.
const COM_ATOL: f64 = 1e-3;
/// Steady speeds agree to this fraction on a software adapter.
const SPEED_RTOL: f64 = 0.01;
/// Steady speeds agree to this fraction on a hardware adapter.
const HARDWARE_SPEED_RTOL: f64 = 0.005;

/// What the GPU must reproduce of the CPU reference on one adapter.
///
/// A hardware GPU may fuse `a + b * c` into one rounding and use its own
/// division and square root (naga marks no operation exact), and under
/// stick-slip friction a 1-ulp difference grows to millimetres within a
/// second (shaders/control.wgsl): there the trajectories are not compared,
/// only what converges (the steady speed over whole cycles) and the health
/// outcome. lavapipe and llvmpipe round as the CPU does.
#[derive(Debug, Clone, Copy)]
struct Tolerance {
    /// Centre-of-mass agreement at every frame, m (None: not compared).
    com_atol: Option<f64>,
    /// Steady-speed agreement, a fraction of the CPU's.
    speed_rtol: f64,
}

impl Tolerance {
    fn of(device_type: wgpu::DeviceType) -> Tolerance {
        if device_type == wgpu::DeviceType::Cpu {
            Tolerance {
                com_atol: Some(COM_ATOL),
                speed_rtol: SPEED_RTOL,
            }
        } else {
            Tolerance {
                com_atol: None,
                speed_rtol: HARDWARE_SPEED_RTOL,
            }
        }
    }
}
/// Simulated time on a hardware adapter, s.
const DURATION: f64 = 2.0;
/// Simulated time on a software adapter, s.
const SOFTWARE_DURATION: f64 = 0.26;

/// Whether the adapter is a software one (it rounds as the CPU does).
fn software() -> bool {
    gpu().is_some_and(|(ctx, _)| ctx.info.device_type == wgpu::DeviceType::Cpu)
}

/// The simulated time on this adapter.
fn duration() -> f64 {
    if software() {
        SOFTWARE_DURATION
    } else {
        DURATION
    }
}

/// The wave at 0.6 m/s with one warm-up cycle on a hardware adapter, at
/// 1.2 m/s with none on a software one.
fn fast_wave() -> [(&'static str, &'static str); 2] {
    [
        (
            "actuation.wave_speed",
            if software() { "1.2" } else { "0.6" },
        ),
        ("solver.warmup_cycles", if software() { "0" } else { "1" }),
    ]
}

/// The frames of a run of [`duration`] and whether the robot failed its health check.
fn run_checked(s: &Scenario, gpu_backend: bool) -> (Vec<FrameSample>, bool) {
    let model = model_of(s);
    let mut sim = if gpu_backend {
        let Some((ctx, kernels)) = gpu() else {
            return (Vec::new(), false);
        };
        match Simulation::on_gpu(model, s.substep(), s.substeps_per_frame(), ctx, kernels) {
            Ok(sim) => sim,
            Err(e) => panic!("GPU simulation: {e}"),
        }
    } else {
        Simulation::new(model, s.substep(), s.substeps_per_frame())
    };
    if let Err(e) = sim.try_run_for(duration()) {
        panic!("run: {e}");
    }
    let failed = sim.failed[0];
    (sim.samples.swap_remove(0), failed)
}

fn compare(name: &str, s: Scenario) {
    let Some((ctx, _)) = gpu() else {
        return;
    };
    let tolerance = Tolerance::of(ctx.info.device_type);
    let started = std::time::Instant::now();
    let (gpu_samples, gpu_failed) = run_checked(&s, true);
    let gpu_wall = started.elapsed().as_secs_f64();
    let started = std::time::Instant::now();
    let (cpu_samples, cpu_failed) = run_checked(&s, false);
    let cpu_wall = started.elapsed().as_secs_f64();
    assert_eq!(
        gpu_failed, cpu_failed,
        "{name}: health outcome gpu failed = {gpu_failed}, cpu failed = {cpu_failed}"
    );
    assert!(!cpu_failed, "{name} failed its health check on the CPU");
    assert_eq!(gpu_samples.len(), cpu_samples.len());
    let mut worst = 0.0f64;
    for (g, c) in gpu_samples.iter().zip(&cpu_samples) {
        assert_eq!(g.time, c.time);
        for k in 0..3 {
            let d = (g.com[k] - c.com[k]).abs();
            worst = worst.max(d);
            assert!(
                tolerance.com_atol.is_none_or(|atol| d <= atol),
                "{name}: t = {:.3} s: com gpu {:?} cpu {:?}",
                g.time,
                g.com,
                c.com
            );
        }
    }
    let model = model_of(&s);
    let robot = &model.robots[0];
    let gs = summarise(robot, &gpu_samples, s.solver.warmup_cycles);
    let cs = summarise(robot, &cpu_samples, s.solver.warmup_cycles);
    assert_eq!(
        gs.failure.as_ref().map(|f| &f.check),
        cs.failure.as_ref().map(|f| &f.check),
        "{name}: health"
    );
    eprintln!(
        "{name} on {}: {tolerance:?}; worst com difference {worst:.3e} m; steady speed gpu {:.6} cpu {:.6} m/s \
         over {} cycles; peak tension gpu {:.2} cpu {:.2} N; work gpu {:.4} cpu {:.4} J; \
         wall gpu {gpu_wall:.1} s cpu {cpu_wall:.1} s",
        ctx.describe(),
        gs.speed_m_per_s,
        cs.speed_m_per_s,
        cs.steady_cycles,
        gs.peak_cable_tension_n,
        cs.peak_cable_tension_n,
        gs.actuator_work_j,
        cs.actuator_work_j,
    );
    assert!(
        cs.steady_cycles >= 1,
        "{name}: no steady cycle in {} s",
        duration()
    );
    assert!(
        cs.speed_m_per_s.abs() > 1e-3,
        "{name}: the robot does not crawl ({} m/s)",
        cs.speed_m_per_s
    );
    assert!(
        (gs.speed_m_per_s - cs.speed_m_per_s).abs()
            <= tolerance.speed_rtol * cs.speed_m_per_s.abs(),
        "{name}: steady speed gpu {} cpu {} (tolerance {tolerance:?})",
        gs.speed_m_per_s,
        cs.speed_m_per_s
    );
}

#[test]
fn prototype_matches_cpu() {
    if software() {
        return; // tests/gpu_parity.rs: every byte
    }
    compare("prototype", prototype(&fast_wave()));
}

#[test]
fn continuous_matches_cpu() {
    if software() {
        return; // tests/gpu_parity.rs: every byte
    }
    compare("continuous", continuous(&fast_wave()));
}

#[test]
fn water_main_matches_cpu() {
    compare(
        "water_main",
        scenario(braidworm::scenario::WATER_MAIN_TOML, &fast_wave()),
    );
}

#[test]
fn hydraulic_matches_cpu() {
    compare(
        "hydraulic",
        scenario(braidworm::scenario::HYDRAULIC_TOML, &fast_wave()),
    );
}

/// Simulated time of the 1 cm hydrostat, s.
const SMA_DURATION: f64 = 0.25;

/// The 1 cm hydrostat (volume chamber, lagging SMA hoops with a spring
/// stiffness) for [`SMA_DURATION`] of its ramp-in (its speed is too small
/// for the steady-speed comparison; its hoops pull from the first frames;
/// 0.5 s took six minutes of lavapipe on a shared 2-core machine; at
/// 0.15 s the hoops' tension is still 1.7e-5 N and the backends' peaks
/// differ by 2.5 %): the
/// GPU's centre of mass follows the CPU's. Its 400-substep frames run as
/// chunks on llvmpipe (src/gpu/batch.rs).
#[test]
fn sma_1cm_matches_cpu_over_its_ramp_in() {
    if gpu().is_none() {
        return;
    }
    let s = scenario(braidworm::scenario::SMA_1CM_TOML, &[]);
    let model = model_of(&s);
    let (ctx, kernels) = gpu().unwrap();
    let mut on_gpu = Simulation::on_gpu(
        model.clone(),
        s.substep(),
        s.substeps_per_frame(),
        ctx,
        kernels,
    )
    .expect("GPU simulation");
    let mut on_cpu = Simulation::new(model, s.substep(), s.substeps_per_frame());
    on_gpu.try_run_for(SMA_DURATION).expect("GPU run");
    on_cpu.run_for(SMA_DURATION);
    let mut worst = [0.0f64; 3];
    for (g, c) in on_gpu.samples[0].iter().zip(&on_cpu.samples[0]) {
        for (k, w) in worst.iter_mut().enumerate() {
            *w = w.max((g.com[k] - c.com[k]).abs());
        }
    }
    eprintln!(
        "final com gpu {:?} cpu {:?}",
        on_gpu.samples[0].last().unwrap().com,
        on_cpu.samples[0].last().unwrap().com
    );
    // the frame-filtered tension (the one-substep peak is a spike of the
    // multiplier that differs by ~1 % between the backends; docs/physics.md,
    // "Cable tension")
    let peak = |sim: &Simulation| {
        sim.samples[0]
            .iter()
            .flat_map(|f| f.hoop_mean_tension.iter())
            .fold(0.0f32, |a, &b| a.max(b))
    };
    eprintln!(
        "sma_1cm: worst com difference {worst:?} m (x, y, z) over {SMA_DURATION} s; peak hoop tension gpu {:.3e} cpu {:.3e} N",
        peak(&on_gpu),
        peak(&on_cpu)
    );
    assert!(!on_gpu.failed[0] && !on_cpu.failed[0]);
    assert!(peak(&on_cpu) > 0.0, "the SMA hoops never pulled");
    // The worm rolls sideways a little (1-2 mm in 0.5 s, seen before the run was shortened), a neutrally
    // stable mode whose direction ulp-level differences of the volume stage
    // decide (seen: CPU +0.9 mm, GPU -1.5 mm, while x and z agree to
    // 1.2e-5 m). So x and z must agree within 2 % of its 2.4 cm body (a
    // run whose loops were cut short, llvmpipe's iteration limit before
    // frames were chunked, was off by metres), and the roll must stay
    // small on both: within 10 % of the body.
    assert!(
        worst[0] < 5e-4 && worst[2] < 5e-4,
        "centre of mass differs by {worst:?} m"
    );
    for (backend, sim) in [("gpu", &on_gpu), ("cpu", &on_cpu)] {
        let roll = sim.samples[0]
            .iter()
            .map(|f| f.com[1].abs())
            .fold(0.0, f64::max);
        assert!(
            roll < 2.4e-3,
            "{backend}: the worm rolled {roll} m sideways"
        );
    }
    // (rolling the other way, the two see slightly different hoop loads:
    // 1.1 % apart when they did)
    let (pg, pc) = (peak(&on_gpu), peak(&on_cpu));
    assert!(
        (pg / pc - 1.0).abs() < 0.02,
        "peak tension gpu {pg} cpu {pc}"
    );
}
