//! The CPU stages' vector paths against their scalar arithmetic: the same
//! bits, on a crawling prototype's substep.
//!
//! - The bend stage's sweeps (src/cpu/bend.rs: 8 constraints of a colour
//!   at a time in AVX2 vectors, 16 in AVX-512 ones where the CPU has them)
//!   against projecting every constraint on its own, with a lane whose
//!   sagitta is exactly zero (skipped) and a lane with every node fixed
//!   and no compliance (skipped), whether the packing is made by the stage
//!   itself or held for a frame.
//! - The strand-chain solve (src/cpu/stretch.rs: 8 chains in the lanes of
//!   AVX2 vectors) against solving each chain on its own, with a
//!   zero-length segment and a segment whose nodes are fixed; the stretch
//!   stage (16 or 8 chains per vector, a block it cannot pack by the
//!   scalar lockstep) against every chain on its own.
//! - The return springs in AVX-512 vectors, and predict in AVX2 vectors,
//!   against the scalar code.
//!
//! A test of a width the CPU lacks says so on stderr and compares nothing
//! for it.

use braidworm::cpu::lanes::Width;
use braidworm::cpu::stretch::{solve_chains, ChainScratch};
use braidworm::cpu::{self, bend};
use braidworm::gpu::bench::bench_model;
use braidworm::model::Model;
use braidworm::sim::Simulation;
use braidworm::stages::{StageContext, SUBSTEP_STAGES};

/// The displacements after the bend stage of one substep, with or without
/// the vector sweeps, from the state of `sim` after predict and stretch.
fn bend_once(sim: &Simulation, model: &Model, width: Width, held: bool) -> Vec<[f32; 3]> {
    let mut state = sim.state.clone();
    let mut control = sim.control.clone();
    let robot = &model.robots[0];
    let mut views = cpu::robot_views(model, &mut state, &mut control);
    let view = &mut views[0];
    let h = sim.h as f32;
    let ctx = StageContext {
        model,
        robot,
        inv_mass: &model.inv_mass[robot.nodes()],
        h,
    };
    for stage in SUBSTEP_STAGES.iter().take_while(|s| s.name != "bend") {
        (stage.cpu)(&ctx, view);
    }
    let _lanes = held.then(|| bend::FrameLanes::hold(model, robot));
    bend::bend_with(model, robot, view, ctx.inv_mass, h, width);
    view.displacement.to_vec()
}

fn bits(d: &[[f32; 3]]) -> Vec<[u32; 3]> {
    d.iter().map(|v| v.map(f32::to_bits)).collect()
}

#[test]
fn the_vector_bend_sweeps_give_the_bits_of_the_scalar_projection() {
    #[cfg(target_arch = "x86_64")]
    assert!(
        std::arch::is_x86_feature_detected!("avx2"),
        "this test exercises the AVX2 sweeps; the CPU has no AVX2"
    );
    let (model, h, substeps, _) = bench_model(1).expect("bench model");
    let mut sim = Simulation::new(model, h, substeps);
    // crawling: a contraction wave under way, nodes in ground contact
    sim.run_for(0.3);
    let mut model = sim.model.clone();
    let robot = model.robots[0].clone();
    let base = robot.robot_node_start as usize;
    // in the middle of a chunk of the fifth colour: one triple made exactly
    // straight with a rest sagitta of 0 (|s| = 0, skipped), and one with
    // every node fixed and no compliance (denominator 0, skipped)
    let colour = robot.bend_colours[4].clone();
    assert!(colour.end - colour.start >= 24);
    let straight = model.bend[colour.start as usize + 3];
    let fixed = colour.start as usize + 13;
    {
        let p = &mut sim.state.position;
        let (a, b, c) = (
            straight.a as usize - base,
            straight.b as usize - base,
            straight.c as usize - base,
        );
        let u = [0.01f32, -0.02, 0.005];
        p[a] = [p[b][0] - u[0], p[b][1] - u[1], p[b][2] - u[2]];
        p[c] = [p[b][0] + u[0], p[b][1] + u[1], p[b][2] + u[2]];
        for i in [a, b, c] {
            sim.state.displacement[i] = [0.0; 3];
            sim.state.velocity[i] = [0.0; 3];
        }
        model.bend[colour.start as usize + 3].rest_sagitta = 0.0;
        let f = model.bend[fixed];
        for i in [f.a, f.b, f.c] {
            model.inv_mass[i as usize] = 0.0;
        }
        model.bend[fixed].compliance = 0.0;
    }
    let scalar = bend_once(&sim, &model, Width::Scalar, false);
    let vector = bend_once(&sim, &model, Width::Avx2, false);
    let held = bend_once(&sim, &model, Width::Avx2, true);
    let before = {
        let mut state = sim.state.clone();
        let mut control = sim.control.clone();
        let mut views = cpu::robot_views(&model, &mut state, &mut control);
        let view = &mut views[0];
        let ctx = StageContext {
            model: &model,
            robot: &robot,
            inv_mass: &model.inv_mass[robot.nodes()],
            h: sim.h as f32,
        };
        for stage in SUBSTEP_STAGES.iter().take_while(|s| s.name != "bend") {
            (stage.cpu)(&ctx, view);
        }
        view.displacement.to_vec()
    };
    // the stage moved nodes (so equality is not the trivial one) ...
    let moved = before.iter().zip(&scalar).filter(|(a, b)| a != b).count();
    assert!(moved > 1000, "the bend stage moved only {moved} nodes");
    // ... but not the fixed triple's
    let f = model.bend[fixed];
    for i in [f.a, f.b, f.c] {
        let i = i as usize - base;
        assert_eq!(scalar[i], before[i], "fixed node {i} moved");
    }
    assert_eq!(
        bits(&vector),
        bits(&scalar),
        "vector sweeps (packed by the stage)"
    );
    assert_eq!(
        bits(&held),
        bits(&scalar),
        "vector sweeps (packing held for a frame)"
    );
    // 16 lanes (both skipped triples in the colour's first chunk of 16),
    // where the CPU has AVX-512
    if Width::widest() == Width::Avx512 {
        for held in [false, true] {
            let wide = bend_once(&sim, &model, Width::Avx512, held);
            assert_eq!(bits(&wide), bits(&scalar), "16-wide sweeps, held = {held}");
        }
    } else {
        eprintln!("no AVX-512 on this CPU: the 16-wide sweeps are not tested here");
    }
}

#[test]
fn a_frame_steps_the_same_bits_with_the_packing_held() {
    // cpu::step_robot_frame holds the packing for its substeps; stepping
    // a frame substep by substep through the stage table (the stage packing
    // afresh each time) must give the same state
    let (model, h, substeps, _) = bench_model(1).expect("bench model");
    let mut framed = Simulation::new(model, h, substeps);
    framed.run_for(0.05);
    let mut by_stage = Simulation::new(framed.model.clone(), h, substeps);
    by_stage.state = framed.state.clone();
    by_stage.control = framed.control.clone();
    framed.step_frame();
    {
        let model = by_stage.model.clone();
        let robot = &model.robots[0];
        let step0 = by_stage.state.step;
        let mut views = cpu::robot_views(&model, &mut by_stage.state, &mut by_stage.control);
        let view = &mut views[0];
        for s in 0..substeps {
            let t_end = (step0 + s as u64 + 1) as f64 * h;
            cpu::substep(&model, robot, view, t_end, h as f32);
        }
    }
    // velocities are not re-centred at the frame's end
    let bits =
        |v: &[[f32; 3]]| -> Vec<[u32; 3]> { v.iter().map(|x| x.map(f32::to_bits)).collect() };
    assert_eq!(bits(&framed.state.velocity), bits(&by_stage.state.velocity));
    assert_ne!(
        framed.state.velocity,
        vec![[0.0; 3]; framed.state.velocity.len()]
    );
}

#[test]
fn the_vector_chain_solve_gives_the_bits_of_one_chain_at_a_time() {
    #[cfg(target_arch = "x86_64")]
    assert!(std::arch::is_x86_feature_detected!("avx2"));
    let (model, h, substeps, _) = bench_model(1).expect("bench model");
    let mut sim = Simulation::new(model, h, substeps);
    sim.run_for(0.3);
    let mut model = sim.model.clone();
    let robot = model.robots[0].clone();
    let base = robot.robot_node_start;
    // a substep's displacements: predict's
    let mut state = sim.state.clone();
    let mut control = sim.control.clone();
    {
        let mut views = cpu::robot_views(&model, &mut state, &mut control);
        let ctx = StageContext {
            model: &model,
            robot: &robot,
            inv_mass: &model.inv_mass[robot.nodes()],
            h: h as f32,
        };
        (SUBSTEP_STAGES[0].cpu)(&ctx, &mut views[0]);
    }
    let colour = robot.chain_colours[0].clone();
    let chains: Vec<_> = model.chains[colour.start as usize..colour.start as usize + 8].to_vec();
    // chain 2: segment 10 of zero length (its nodes made coincident);
    // chain 5: segment 20's nodes fixed and rigid (pivot 0)
    let zero = model.stretch[chains[2].start as usize + 10];
    let fixed = chains[5].start as usize + 20;
    let (za, zb) = ((zero.a - base) as usize, (zero.b - base) as usize);
    state.position[zb] = state.position[za];
    state.displacement[zb] = state.displacement[za];
    let f = model.stretch[fixed];
    model.inv_mass[f.a as usize] = 0.0;
    model.inv_mass[f.b as usize] = 0.0;
    model.stretch[fixed].compliance = 0.0;
    let inv_mass = &model.inv_mass[robot.nodes()];
    let segments: Vec<&[braidworm::model::DistanceConstraint]> = chains
        .iter()
        .map(|c| &model.stretch[c.start as usize..c.end as usize])
        .collect();
    assert!(segments
        .iter()
        .all(|s| s.len() == segments[0].len() && s.len() > 20));
    let solve = |groups: &[&[&[braidworm::model::DistanceConstraint]]]| {
        let mut displacement = state.displacement.clone();
        let mut scratch = ChainScratch::default();
        for group in groups {
            solve_chains(
                group,
                base,
                &state.position,
                &mut displacement,
                inv_mass,
                h as f32,
                &mut scratch,
            );
        }
        displacement
    };
    let together = solve(&[&segments[..]]);
    let singles: Vec<&[&[braidworm::model::DistanceConstraint]]> = segments.chunks(1).collect();
    let one_by_one = solve(&singles);
    let moved = together
        .iter()
        .zip(&state.displacement)
        .filter(|(a, b)| a != b)
        .count();
    assert!(moved > 8 * 80, "the solve moved only {moved} nodes");
    for i in [f.a, f.b] {
        let i = (i - base) as usize;
        assert_eq!(together[i], state.displacement[i], "fixed node {i} moved");
    }
    assert_eq!(bits(&together), bits(&one_by_one));
}

#[test]
fn the_stretch_stage_gives_the_bits_of_one_chain_at_a_time() {
    // the stage solves blocks of 16 (AVX-512) or 8 (AVX2) chains in vectors
    // on a padded copy of the displacements (packed by the stage, or held
    // for a frame), and a
    // block it cannot pack (here: one chain made discontinuous) by the
    // scalar lockstep on the same padded copy; every chain solved on its
    // own, colour by colour, on the plain displacements, must give the
    // same bits
    #[cfg(target_arch = "x86_64")]
    assert!(std::arch::is_x86_feature_detected!("avx2"));
    let (model, h, substeps, _) = bench_model(1).expect("bench model");
    let mut sim = Simulation::new(model, h, substeps);
    sim.run_for(0.3);
    let mut model = sim.model.clone();
    let robot = model.robots[0].clone();
    let base = robot.robot_node_start;
    assert!(robot.chain_colours.len() >= 2);
    let colour = robot.chain_colours[1].clone();
    let chain = model.chains[colour.start as usize + 3].clone();
    let k = chain.start as usize + 30;
    model.stretch[k].a = model.stretch[k - 1].a;
    let mut state = sim.state.clone();
    let mut control = sim.control.clone();
    let h = h as f32;
    let stage = |state: &mut braidworm::state::State,
                 control: &mut braidworm::control::Control,
                 width: Width,
                 held: bool| {
        let mut views = cpu::robot_views(&model, state, control);
        let view = &mut views[0];
        let inv_mass = &model.inv_mass[robot.nodes()];
        let _chains = held.then(|| cpu::stretch::FrameChains::hold(&model, &robot));
        cpu::stretch::stretch_with(&model, &robot, view, inv_mass, h, width);
        view.displacement.to_vec()
    };
    {
        let mut views = cpu::robot_views(&model, &mut state, &mut control);
        let ctx = StageContext {
            model: &model,
            robot: &robot,
            inv_mass: &model.inv_mass[robot.nodes()],
            h,
        };
        (SUBSTEP_STAGES[0].cpu)(&ctx, &mut views[0]);
    }
    let before = state.displacement.clone();
    let mut reference = before.clone();
    let mut scratch = ChainScratch::default();
    let inv_mass = &model.inv_mass[robot.nodes()];
    for colour in &robot.chain_colours {
        for c in &model.chains[colour.start as usize..colour.end as usize] {
            solve_chains(
                &[&model.stretch[c.start as usize..c.end as usize]],
                base,
                &state.position,
                &mut reference,
                inv_mass,
                h,
                &mut scratch,
            );
        }
    }
    let moved = before
        .iter()
        .zip(&reference)
        .filter(|(a, b)| a != b)
        .count();
    assert!(moved > 1000, "the solve moved only {moved} nodes");
    // (the held packing is for the widest vectors: held and asked for
    // the widest, the stage uses it; asked for narrower, it repacks)
    let mut widths = vec![Width::Scalar, Width::Avx2];
    if Width::widest() == Width::Avx512 {
        widths.push(Width::Avx512);
    } else {
        eprintln!("no AVX-512 on this CPU: the 16-wide solve is not tested here");
    }
    for width in widths {
        for held in [false, true] {
            let (mut s, mut c) = (state.clone(), control.clone());
            let staged = stage(&mut s, &mut c, width, held);
            assert_eq!(bits(&staged), bits(&reference), "{width:?}, held = {held}");
        }
    }
}

#[test]
fn predict_gives_the_bits_of_the_scalar_formula() {
    // predict runs 8 nodes per AVX2 vector with the free mask spread over
    // the components; against `v += h g; dx = h v` node by node, a fixed
    // node (w = 0) getting v = dx = +0, on a crawling prototype with every
    // seventh node fixed
    let (model, h, substeps, _) = bench_model(1).expect("bench model");
    let mut sim = Simulation::new(model, h, substeps);
    sim.run_for(0.1);
    let mut model = sim.model.clone();
    let robot = model.robots[0].clone();
    for i in (0..robot.node_count as usize).step_by(7) {
        model.inv_mass[robot.robot_node_start as usize + i] = 0.0;
    }
    let mut state = sim.state.clone();
    let mut control = sim.control.clone();
    // velocities with a negative zero and a fixed node moving (predict
    // must zero it)
    state.velocity[3] = [-0.0, 1e-3, -2e-3];
    state.velocity[7] = [0.5, -0.25, 0.125];
    let before = state.velocity.clone();
    let h = h as f32;
    {
        let mut views = cpu::robot_views(&model, &mut state, &mut control);
        let inv_mass = &model.inv_mass[robot.nodes()];
        cpu::predict::predict(&robot, &mut views[0], inv_mass, h);
    }
    let g = robot.params.gravity;
    let dv = [h * g[0], h * g[1], h * g[2]];
    let n = robot.node_count as usize;
    let mut fixed = 0;
    for (i, old) in before.iter().enumerate().take(n) {
        let w = model.inv_mass[robot.robot_node_start as usize + i];
        fixed += (w == 0.0) as usize;
        for k in 0..3 {
            let next = old[k] + dv[k];
            let (v, d) = if w != 0.0 {
                (next, h * next)
            } else {
                (0.0, 0.0)
            };
            assert_eq!(state.velocity[i][k].to_bits(), v.to_bits(), "v of node {i}");
            assert_eq!(
                state.displacement[i][k].to_bits(),
                d.to_bits(),
                "dx of node {i}"
            );
        }
    }
    assert!(fixed > 100);
}

#[test]
fn the_vector_springs_give_the_bits_of_one_spring_at_a_time() {
    // where the CPU has AVX-512F the return springs are projected 16 per
    // vector (packed by the stage, or held for a frame); against one
    // spring after the other, on a crawling prototype's substep after the
    // stages before the springs
    if Width::widest() != Width::Avx512 {
        eprintln!("no AVX-512 on this CPU: the springs run one at a time; nothing to compare");
        return;
    }
    let (model, h, substeps, _) = bench_model(1).expect("bench model");
    let mut sim = Simulation::new(model, h, substeps);
    sim.run_for(0.3);
    let model = sim.model.clone();
    let robot = &model.robots[0];
    let h = h as f32;
    let run = |width: Width, held: bool| {
        let mut state = sim.state.clone();
        let mut control = sim.control.clone();
        let mut views = cpu::robot_views(&model, &mut state, &mut control);
        let view = &mut views[0];
        let ctx = StageContext {
            model: &model,
            robot,
            inv_mass: &model.inv_mass[robot.nodes()],
            h,
        };
        for stage in SUBSTEP_STAGES.iter().take_while(|s| s.name != "springs") {
            (stage.cpu)(&ctx, view);
        }
        let before = view.displacement.to_vec();
        let _springs = held.then(|| cpu::springs::FrameSprings::hold(&model, robot));
        cpu::springs::springs_with(&model, robot, view, ctx.inv_mass, h, width);
        (before, view.displacement.to_vec())
    };
    let (before, scalar) = run(Width::Scalar, false);
    let moved = before.iter().zip(&scalar).filter(|(a, b)| a != b).count();
    assert!(moved > 100, "the springs moved only {moved} nodes");
    for held in [false, true] {
        let (_, wide) = run(Width::Avx512, held);
        assert_eq!(bits(&wide), bits(&scalar), "held = {held}");
    }
}
