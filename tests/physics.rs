//! Validation of the CPU reference against things it did not write: the
//! paper's eq. (8), Coulomb's law on an incline, conservation of momentum,
//! the analytic ideal speed, and invariances (translation, batching,
//! direction of the wave, time step).

mod support;

use braidworm::analytic::strain;
use braidworm::builder::{build_batch, default_params, single_node};
use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::reproduce::quasi_static::{centroid_length, free_mesh_spec, QuasiStaticSetup};
use braidworm::scenario::{CONTINUOUS_TOML, PROTOTYPE_TOML, SEGMENTED_2D_TOML};
use braidworm::sim::Simulation;
use glam::DVec3;
use support::scenarios::{model_of, scenario};

/// Allowed relative error of the quasi-static strain against eq. (8).
const QUASI_STATIC_TOLERANCE: f64 = 0.02;
/// Allowed relative error of the sliding acceleration on an incline.
const FRICTION_TOLERANCE: f64 = 0.02;

/// A free braided mesh (no gravity, no ground, no springs) whose every ring
/// is contracted slowly by c gives the axial strain of eq. (8).
#[test]
fn quasi_static_strain_matches_equation_8() {
    // s from c = 0 to c_max, then held: slow enough to be quasi-static (at
    // a 4 s ramp each case's error moves by at most 0.2 percentage points:
    // worst -0.91 % against -1.02 % at 2 s, alpha 60 deg, c/d 0.2)
    let ramp = 2.0;
    let setup = QuasiStaticSetup {
        rest_radius: 0.125,
        length: 0.6,
        strands_per_family: 16,
        ramp,
        substep: 6.25e-5,
    };
    let mut specs = Vec::new();
    let mut cases = Vec::new();
    // three braid angles at c/d = 0.1, and the middle angle at a smaller
    // and a larger contraction (the cross of the 3 x 3 grid)
    for (alpha_deg, c_ratio) in [
        (40.0f64, 0.1),
        (60.0, 0.05),
        (60.0, 0.1),
        (60.0, 0.2),
        (90.0, 0.1),
    ] {
        specs.push(free_mesh_spec(alpha_deg, c_ratio, &setup).expect("spec"));
        cases.push((alpha_deg, c_ratio));
    }
    let mut sim = Simulation::new(build_batch(&specs), setup.substep, 160);
    // Axial length: arc length through the ring centroids (insensitive to
    // the slow rigid drift a free body may pick up).
    let length = centroid_length;
    let rest: Vec<f64> = (0..cases.len()).map(|r| length(&sim, r)).collect();
    sim.run_for(ramp);
    let mut report = String::new();
    let mut worst = 0.0f64;
    for (r, &(alpha_deg, c_ratio)) in cases.iter().enumerate() {
        let d = sim.model.robots[r].cell.d;
        let expected = strain(c_ratio * d, d, alpha_deg.to_radians()).unwrap();
        let measured = length(&sim, r) / rest[r] - 1.0;
        let err = measured / expected - 1.0;
        worst = worst.max(err.abs());
        report += &format!(
            "alpha {alpha_deg} c/d {c_ratio}: eps sim {measured:.5} eq.8 {expected:.5} rel err {err:+.4}\n"
        );
    }
    println!("{report}");
    assert!(
        worst < QUASI_STATIC_TOLERANCE,
        "quasi-static strain off by {worst:.4}:\n{report}"
    );
}

fn incline_node(phi_deg: f64, mu_static: f32, mu_kinetic: f32) -> Simulation {
    let wave =
        TravellingWave::from_frequency(Waveform::Sine, 1.0, 1.0, 1.0, WaveDirection::HeadToTail)
            .unwrap();
    let mut params = default_params(wave, 0.0);
    let g = 9.81f64;
    let phi = phi_deg.to_radians();
    params.gravity = [(-g * phi.sin()) as f32, 0.0, (-g * phi.cos()) as f32];
    params.mu_static = mu_static;
    params.mu_kinetic = mu_kinetic;
    let r = params.contact_radius;
    let model = single_node(0.01, [0.0, 0.0, r], params);
    Simulation::new(model, 1e-4, 100)
}

/// A node on an incline sticks when tan(phi) < mu_s and otherwise slides
/// with a = g (sin phi - mu_k cos phi).
#[test]
fn friction_on_an_incline_follows_coulomb() {
    let (mu_s, mu_k) = (0.5f32, 0.3f32);
    // sticks: tan(20 deg) = 0.364 < 0.5
    let mut sim = incline_node(20.0, mu_s, mu_k);
    sim.run_for(1.0);
    let x = sim.state.world_position(0, 0)[0];
    assert!(
        x.abs() < 1e-9,
        "node crept {x} m on a 20 deg slope with mu_s = 0.5"
    );
    // slides: tan(35 deg) = 0.700 > 0.5
    for phi_deg in [35.0f64, 50.0] {
        let mut sim = incline_node(phi_deg, mu_s, mu_k);
        let t = 1.0;
        sim.run_for(t);
        let x = sim.state.world_position(0, 0)[0];
        let phi = phi_deg.to_radians();
        let expected = 9.81 * (phi.sin() - mu_k as f64 * phi.cos());
        let measured = -2.0 * x / (t * t);
        let err = measured / expected - 1.0;
        println!(
            "phi {phi_deg}: a = {measured:.4} m/s^2, Coulomb {expected:.4} (rel err {err:+.5})"
        );
        assert!(
            err.abs() < FRICTION_TOLERANCE,
            "phi {phi_deg}: a {measured} vs {expected}"
        );
        let z = sim.state.world_position(0, 0)[2];
        assert!((z - 0.003).abs() < 1e-6, "node left the slope: z = {z}");
    }
}

/// The prototype lying on the ground with no actuation settles and then its
/// centre of mass creeps less than 5e-5 m in 5 s (the prototype's mesh at
/// half its length, 0.3 m, for half the nodes: it crept 3.3e-6 m, the 0.6 m
/// robot 3.1e-6 m).
#[test]
fn prototype_at_rest_does_not_creep() {
    let s = scenario(
        PROTOTYPE_TOML,
        &[("actuation.c_max", "0.0"), ("geometry.length", "0.3")],
    );
    let mut sim = Simulation::new(model_of(&s), s.substep(), s.substeps_per_frame());
    // settle: it drops onto the ground and rolls sideways onto a stable
    // contact line, which takes the 0.6 m robot about 10 s (6.2 mm; its
    // centre moved 0.11 mm between 5 and 10 s, 6 um between 10 and 15 s,
    // then < 1 um)
    sim.run_for(10.0);
    let before = sim.samples[0].last().unwrap().com;
    sim.run_for(5.0);
    let after = sim.samples[0].last().unwrap().com;
    let creep = DVec3::from_array(after) - DVec3::from_array(before);
    println!("creep over 5 s: {creep:?} m");
    assert!(sim.samples[0].iter().all(|s| s.finite));
    assert!(creep.length() < 5e-5, "centre of mass crept {creep:?} m");
}

/// A free robot (no gravity, no ground) running its wave keeps its centre of
/// mass where it was: every internal correction sums to zero.
#[test]
fn free_robot_keeps_its_centre_of_mass() {
    let s = scenario(
        CONTINUOUS_TOML,
        &[("ground.gravity", "0.0"), ("ground.enabled", "false")],
    );
    let mut sim = Simulation::new(model_of(&s), s.substep(), s.substeps_per_frame());
    sim.run_for(0.01);
    let start = sim.samples[0][0].com;
    sim.run_for(2.0);
    let end = sim.samples[0].last().unwrap().com;
    let drift = DVec3::from_array(end) - DVec3::from_array(start);
    println!("free-robot centre-of-mass drift over 2 s: {drift:?} m");
    assert!(drift.length() < 1e-4, "free robot moved {drift:?} m");
}

fn summaries(sim: &Simulation, warmup: u32) -> Vec<braidworm::metrics::Summary> {
    sim.summaries(warmup)
}

/// `continuous.toml` crawls forward, opposite to its wave; reversing the
/// wave reverses it; its speed is within 25 % of the analytic ideal; the
/// segmented 2-D robot is slower and has the larger fitted Q. The
/// continuous robot runs one warm-up and two steady cycles (its shipped
/// duration has three).
#[test]
fn continuous_mesh_crawls_against_its_wave_near_the_analytic_ideal() {
    let forward = scenario(CONTINUOUS_TOML, &[]);
    let backward = scenario(CONTINUOUS_TOML, &[("actuation.direction", "tail_to_head")]);
    let model = build_batch(&[
        forward.robot_spec().unwrap(),
        backward.robot_spec().unwrap(),
    ]);
    let period = forward.wave(forward.body_length()).unwrap().period();
    let mut sim = Simulation::new(model, forward.substep(), forward.substeps_per_frame());
    sim.run_for(3.0 * period + forward.solver.frame_dt);
    let s = summaries(&sim, forward.solver.warmup_cycles);
    let (fwd, bwd) = (&s[0], &s[1]);
    println!(
        "continuous: forward {:.5} m/s, reversed {:.5} m/s, ideal {:.5} m/s, Q {:.4}",
        fwd.speed_m_per_s, bwd.speed_m_per_s, fwd.ideal_speed_m_per_s, fwd.fitted_q
    );
    assert!(fwd.failure.is_none() && bwd.failure.is_none());
    assert!(fwd.steady_cycles >= 2);
    assert!(
        fwd.speed_m_per_s > 0.0,
        "a head-to-tail wave must drive the robot toward +x"
    );
    assert!(
        bwd.speed_m_per_s < 0.0,
        "a tail-to-head wave must drive the robot toward -x"
    );
    let asymmetry = (fwd.speed_m_per_s + bwd.speed_m_per_s).abs() / fwd.speed_m_per_s;
    assert!(asymmetry < 0.10, "reversed speed differs by {asymmetry:.3}");
    let ratio = fwd.speed_m_per_s / fwd.ideal_speed_m_per_s;
    assert!((ratio - 1.0).abs() < 0.25, "speed / ideal = {ratio:.3}");

    let seg = scenario(SEGMENTED_2D_TOML, &[]);
    let mut seg_sim = Simulation::new(model_of(&seg), seg.substep(), seg.substeps_per_frame());
    seg_sim.run_for(seg.solver.duration);
    let sg = &summaries(&seg_sim, seg.solver.warmup_cycles)[0];
    // Fig. 13: does the tracked point slide backward around touchdown?
    let t0 = sg.warmup_cycles as f64 * sg.cycle_time_s;
    let min_vx = seg_sim.samples[0]
        .iter()
        .filter(|s| s.time > t0)
        .map(|s| s.tracked_velocity[0])
        .fold(f64::INFINITY, f64::min);
    println!(
        "segmented 2-D: {:.5} m/s, ideal {:.5} m/s, Q {:.4}, slowest tracked-point velocity {:.5} m/s",
        sg.speed_m_per_s, sg.ideal_speed_m_per_s, sg.fitted_q, min_vx
    );
    assert!(sg.failure.is_none());
    assert!(sg.speed_m_per_s > 0.0);
    assert!(
        sg.speed_m_per_s < fwd.speed_m_per_s,
        "segmented must be slower"
    );
    assert!(
        sg.fitted_q > fwd.fitted_q,
        "segmented must lose more strain (larger Q)"
    );
}

/// The segmented 2-D chain reverses with its wave and its speed converges
/// as h halves (docs/physics.md, "Scenarios and sweeps", warns that such a chain is fragile).
#[test]
fn segmented_chain_reverses_with_its_wave() {
    let fwd = scenario(SEGMENTED_2D_TOML, &[]);
    let bwd = scenario(
        SEGMENTED_2D_TOML,
        &[("actuation.direction", "tail_to_head")],
    );
    let model = build_batch(&[fwd.robot_spec().unwrap(), bwd.robot_spec().unwrap()]);
    let mut sim = Simulation::new(model, fwd.substep(), fwd.substeps_per_frame());
    sim.run_for(fwd.solver.duration);
    let s = summaries(&sim, fwd.solver.warmup_cycles);
    println!(
        "segmented: forward {:.5}, reversed {:.5} m/s",
        s[0].speed_m_per_s, s[1].speed_m_per_s
    );
    assert!(s[0].speed_m_per_s > 0.0 && s[1].speed_m_per_s < 0.0);
    let asymmetry = (s[0].speed_m_per_s + s[1].speed_m_per_s).abs() / s[0].speed_m_per_s;
    assert!(asymmetry < 0.10, "reversed speed differs by {asymmetry:.3}");
    // and its speed converges in h
    let half_h = format!("{:e}", fwd.substep() / 2.0);
    let half = scenario(SEGMENTED_2D_TOML, &[("solver.substep", half_h.as_str())]);
    let mut fine = Simulation::new(model_of(&half), half.substep(), half.substeps_per_frame());
    fine.run_for(half.solver.duration);
    let v_half = summaries(&fine, half.solver.warmup_cycles)[0].speed_m_per_s;
    let change = (v_half / s[0].speed_m_per_s - 1.0).abs();
    println!(
        "segmented: at h/2 {v_half:.5} m/s ({:.2} %)",
        100.0 * change
    );
    assert!(
        change < 0.06,
        "segmented speed changed by {change:.3} when h halved"
    );
}

/// The same robot started at x = 50 m has the same steady speed as at x = 0
/// (positions are f32 relative to a per-robot f64 origin), over one
/// warm-up and one steady cycle (a 0.3 m prototype, as in the batch test
/// below: half the nodes and half the cycle of the 0.6 m one).
#[test]
fn translation_does_not_change_the_speed() {
    let mut s = scenario(PROTOTYPE_TOML, &[("geometry.length", "0.3")]);
    let period = s.wave(s.body_length()).unwrap().period();
    s.solver.warmup_cycles = 1;
    s.solver.duration = ((2.0 * period / s.solver.frame_dt).ceil() + 1.0) * s.solver.frame_dt;
    let spec = s.robot_spec().unwrap();
    let model = build_batch(&[spec.clone(), spec]);
    let mut sim = Simulation::with_origins(
        model,
        s.substep(),
        s.substeps_per_frame(),
        &[[0.0, 0.0, 0.0], [50.0, 0.0, 0.0]],
    );
    sim.run_for(s.solver.duration);
    let r = summaries(&sim, s.solver.warmup_cycles);
    println!(
        "speed at x = 0: {:.6}, at x = 50 m: {:.6}",
        r[0].speed_m_per_s, r[1].speed_m_per_s
    );
    assert!(r[0].speed_m_per_s > 0.0);
    let diff = (r[1].speed_m_per_s / r[0].speed_m_per_s - 1.0).abs();
    assert!(diff < 0.02, "speed differs by {diff:.4} at x = 50 m");
    let x_end = sim.samples[1].last().unwrap().com[0];
    assert!(
        x_end > 50.0,
        "the robot at 50 m reports world positions: {x_end}"
    );
}

/// A batch of 8 copies of one robot gives each the single robot's
/// trajectory exactly.
#[test]
fn batch_of_copies_matches_the_single_robot_exactly() {
    let s = scenario(PROTOTYPE_TOML, &[("geometry.length", "0.3")]);
    let spec = s.robot_spec().unwrap();
    let mut one = Simulation::new(
        build_batch(std::slice::from_ref(&spec)),
        s.substep(),
        s.substeps_per_frame(),
    );
    let mut eight = Simulation::new(
        build_batch(&vec![spec; 8]),
        s.substep(),
        s.substeps_per_frame(),
    );
    one.run_for(1.0);
    eight.run_for(1.0);
    for r in 0..8 {
        assert_eq!(
            one.samples[0], eight.samples[r],
            "copy {r} differs from the single robot"
        );
    }
    let n = one.model.node_count();
    for r in 0..8 {
        assert_eq!(
            &one.state.position[..],
            &eight.state.position[r * n..(r + 1) * n]
        );
    }
}
