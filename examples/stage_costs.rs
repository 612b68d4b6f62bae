//! The CPU reference's cost per stage: the bench's prototype
//! (`braidworm::gpu::bench::bench_model(1)`, at its auto substep) stepped
//! on one thread, each stage of the stage table timed on its own over
//! every substep of `FRAMES` frames, after `WARMUP` frames of crawling.
//! Prints, per stage, the median over `REPEATS` of the mean time per call
//! (microseconds) and its share of the substep.
//!
//! `cargo run --release --example stage_costs -- [FRAMES] [WARMUP] [REPEATS]`

use braidworm::cpu;
use braidworm::cpu::lanes::Width;
use braidworm::gpu::bench::bench_model;
use braidworm::sim::Simulation;
use braidworm::stages::{StageContext, SUBSTEP_STAGES};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arg = |i: usize, default: u64| -> Result<u64, Box<dyn std::error::Error>> {
        Ok(match std::env::args().nth(i) {
            Some(a) => a.parse()?,
            None => default,
        })
    };
    let (frames, warmup, repeats) = (arg(1, 4)?, arg(2, 50)?, arg(3, 5)?);
    let (model, h, substeps, _) = bench_model(1)?;
    let mut sim = Simulation::new(model, h, substeps);
    sim.run_for(warmup as f64 * sim.h * substeps as f64);
    let model = sim.model.clone();
    let robot = &model.robots[0];
    let mut per_stage: Vec<Vec<f64>> = vec![Vec::new(); SUBSTEP_STAGES.len() + 1];
    for _ in 0..repeats {
        let mut sums = vec![0.0f64; SUBSTEP_STAGES.len() + 1];
        let mut views = cpu::robot_views(&model, &mut sim.state, &mut sim.control);
        let view = &mut views[0];
        let step0 = 0u64;
        // as cpu::step_robot_frame does: the packings held over the frames
        let _lanes = cpu::bend::FrameLanes::hold(&model, robot);
        let _chains = cpu::stretch::FrameChains::hold(&model, robot);
        let _springs = cpu::springs::FrameSprings::hold(&model, robot);
        let calls = frames * substeps as u64;
        for s in 0..calls {
            let t_end = (step0 + s + 1) as f64 * h;
            let start = Instant::now();
            cpu::control(&model, robot, view, t_end, h as f32);
            sums[0] += start.elapsed().as_secs_f64();
            let ctx = StageContext {
                model: &model,
                robot,
                inv_mass: &model.inv_mass[robot.nodes()],
                h: h as f32,
            };
            for (k, stage) in SUBSTEP_STAGES.iter().enumerate() {
                let start = Instant::now();
                (stage.cpu)(&ctx, view);
                sums[k + 1] += start.elapsed().as_secs_f64();
            }
        }
        for (k, s) in sums.iter().enumerate() {
            per_stage[k].push(s / calls as f64 * 1e6);
        }
    }
    // the bend stage at every vector width the CPU has, alternately, on
    // the same substep state
    let widths: Vec<Width> = [Width::Avx512, Width::Avx2, Width::Scalar]
        .into_iter()
        .filter(|w| w.at_most_widest() == *w)
        .collect();
    let mut times_of: Vec<Vec<f64>> = vec![Vec::new(); widths.len()];
    {
        let mut views = cpu::robot_views(&model, &mut sim.state, &mut sim.control);
        let view = &mut views[0];
        let saved = view.displacement.to_vec();
        let _lanes = cpu::bend::FrameLanes::hold(&model, robot);
        let inv_mass = &model.inv_mass[robot.nodes()];
        for _ in 0..repeats {
            for (&width, times) in widths.iter().zip(times_of.iter_mut()) {
                let start = Instant::now();
                for _ in 0..substeps {
                    view.displacement.copy_from_slice(&saved);
                    cpu::bend::bend_with(&model, robot, view, inv_mass, h as f32, width);
                }
                times.push(start.elapsed().as_secs_f64() / substeps as f64 * 1e6);
            }
        }
    }
    // the vector bend stage with one sweep and with the model's sweeps: the
    // cost of a later sweep, and of what the stage does once per substep
    // (the padded copies, and the first sweep's position terms)
    let sweeps = robot.params.bend_iterations.max(1);
    let mut one_sweep = Vec::new();
    {
        let mut one = model.clone();
        one.robots[0].params.bend_iterations = 1;
        let robot = &one.robots[0];
        let mut views = cpu::robot_views(&one, &mut sim.state, &mut sim.control);
        let view = &mut views[0];
        let saved = view.displacement.to_vec();
        let _lanes = cpu::bend::FrameLanes::hold(&one, robot);
        let inv_mass = &one.inv_mass[robot.nodes()];
        for _ in 0..repeats {
            let start = Instant::now();
            for _ in 0..substeps {
                view.displacement.copy_from_slice(&saved);
                cpu::bend::bend_with(&one, robot, view, inv_mass, h as f32, Width::widest());
            }
            one_sweep.push(start.elapsed().as_secs_f64() / substeps as f64 * 1e6);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let medians: Vec<f64> = per_stage.iter_mut().map(median).collect();
    let total: f64 = medians.iter().sum();
    println!(
        "prototype, {} nodes, substep {:.4e} s, {} frames x {} substeps, median of {}",
        robot.node_count, h, frames, substeps, repeats
    );
    let names = std::iter::once("control").chain(SUBSTEP_STAGES.iter().map(|s| s.name));
    for (name, m) in names.zip(&medians) {
        println!("{name:>10} {m:9.2} us {:6.1} %", 100.0 * m / total);
    }
    println!(
        "{:>10} {total:9.2} us  -> {:.3} robot-s per wall-s",
        "substep",
        h / (total * 1e-6)
    );
    let alone: Vec<f64> = times_of.iter_mut().map(median).collect();
    let listed: Vec<String> = widths
        .iter()
        .zip(&alone)
        .map(|(w, t)| format!("{t:.2} us {w:?}"))
        .collect();
    println!("bend alone: {}", listed.join(", "));
    let (with, one) = (alone[0], median(&mut one_sweep));
    if sweeps > 1 {
        let per_sweep = (with - one) / (sweeps - 1) as f64;
        println!(
            "vector bend: {per_sweep:.2} us per later sweep, {:.2} us once per substep \
             (padded copies, the first sweep's position terms)",
            one - per_sweep
        );
    }
    Ok(())
}
