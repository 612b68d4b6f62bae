//! The paper's other robots (issue 7), validated on the CPU reference:
//! in-pipe locomotion, the hydrostatic SMA worm (volume constraint, SMA
//! lag), hydraulic push-mode hoops and setae (anisotropic) friction.
//! (Per-stage CPU/GPU parity of the new stages is in tests/gpu_stages.rs.)

mod support;

use braidworm::builder::{default_params, single_node};
use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::control::{robot_hoop_targets, Control};
use braidworm::cpu::volume::chamber_volume;
use braidworm::model::{Friction, Pipe};
use braidworm::scenario::{
    Scenario, HYDRAULIC_TOML, PROTOTYPE_TOML, SEGMENTED_2D_TOML, SMA_1CM_TOML, WATER_MAIN_TOML,
};
use braidworm::sim::Simulation;
use support::scenarios::{models, scenario};

/// Simulation of several variants of one scenario (same substep) side by side.
fn batch(scenarios: &[Scenario]) -> Simulation {
    let s = &scenarios[0];
    Simulation::new(models(scenarios), s.substep(), s.substeps_per_frame())
}

/// Volume of rings `range` of robot `r` at the simulation's positions.
fn volume_of(sim: &Simulation, r: usize, range: std::ops::RangeInclusive<usize>) -> f64 {
    let robot = &sim.model.robots[r];
    let zero = vec![[0.0f32; 3]; sim.state.position.len()];
    chamber_volume(&robot.rings, range, 0, &sim.state.position, &zero) as f64
}

/// The hydrostatic worm's enclosed volume stays within 0.5 % of its rest
/// value over three wave cycles (one warm-up and two steady: 6 s at its
/// fine auto substep, 1.14e-5 s) while its hoops squeeze, and it crawls
/// forward.
#[test]
fn hydrostatic_volume_is_held_over_three_cycles() {
    let s = scenario(SMA_1CM_TOML, &[]);
    let mut sim = batch(std::slice::from_ref(&s));
    let rings = sim.model.robots[0].rings.len();
    let v0 = volume_of(&sim, 0, 0..=rings - 1);
    let period = s.wave(s.body_length()).unwrap().period();
    let mut worst = 0.0f64;
    let mut squeeze = 0.0f64;
    for _ in 0..30 {
        sim.run_for(0.1 * period);
        let v = volume_of(&sim, 0, 0..=rings - 1);
        worst = worst.max((v / v0 - 1.0).abs());
        // the squeezed sections: the smallest ring cross-section
        let robot = &sim.model.robots[0];
        let zero = vec![[0.0f32; 3]; sim.state.position.len()];
        let smallest = (0..rings - 1)
            .map(|i| chamber_volume(&robot.rings, i..=i + 1, 0, &sim.state.position, &zero) as f64)
            .fold(f64::INFINITY, f64::min);
        let rest_section = v0 / (rings - 1) as f64;
        squeeze = squeeze.max(1.0 - smallest / rest_section);
    }
    let summary = &sim.summaries(1)[0];
    println!(
        "sma_1cm: worst volume error {:.4} % over 3 cycles; the most squeezed ring gap lost {:.1} % of its volume; speed {:.3e} m/s = {:.4} body lengths/cycle, failure {:?}",
        100.0 * worst,
        100.0 * squeeze,
        summary.speed_m_per_s,
        summary.body_lengths_per_cycle,
        summary.failure
    );
    assert!(worst < 0.005, "volume drifted {:.3} %", 100.0 * worst);
    assert!(squeeze > 0.02, "the hoops hardly squeezed ({squeeze})");
    assert!(summary.failure.is_none(), "{:?}", summary.failure);
}

/// Contracting one section of the hydrostat (one SMA hoop at mid length,
/// held contracted) pushes its fluid into the rest of the body: the
/// squeezed middle loses volume, the tail and head thirds gain it, the
/// total stays.
#[test]
fn squeezing_one_section_expands_its_neighbours() {
    let s = scenario(
        SMA_1CM_TOML,
        &[
            ("actuation.actuator_rings", "[8]"),
            ("actuation.waveform", "\"table\""),
            ("actuation.waveform_table", "[1.0, 1.0]"),
        ],
    );
    let mut sim = batch(&[s]);
    let rings = sim.model.robots[0].rings.len();
    let third = (rings - 1) / 3;
    let measure = |sim: &Simulation| {
        [
            volume_of(sim, 0, 0..=third),
            volume_of(sim, 0, 7..=9),
            volume_of(sim, 0, rings - 1 - third..=rings - 1),
            volume_of(sim, 0, 0..=rings - 1),
        ]
    };
    let before = measure(&sim);
    sim.run_for(2.0);
    let after = measure(&sim);
    let change: Vec<f64> = (0..4).map(|k| after[k] / before[k] - 1.0).collect();
    println!(
        "one hoop squeezed at ring 8 of {rings}: rings 7-9 {:+.2} %, tail third {:+.2} %, head third {:+.2} %, whole body {:+.4} %",
        100.0 * change[1],
        100.0 * change[0],
        100.0 * change[2],
        100.0 * change[3]
    );
    assert!(change[1] < -0.01, "the squeezed section kept its volume");
    assert!(change[0] > 0.002, "the tail section did not expand");
    assert!(change[2] > 0.002, "the head section did not expand");
    assert!(change[3].abs() < 0.005);
}

/// SMA actuators follow a step command as `1 - e^{-t / tau}`.
#[test]
fn sma_activation_lags_with_its_time_constant() {
    let s = scenario(
        SMA_1CM_TOML,
        &[
            ("actuation.waveform", "\"table\""),
            ("actuation.waveform_table", "[1.0, 1.0]"),
            ("solver.actuation_ramp_cycles", "0.0"),
        ],
    );
    let model = models(std::slice::from_ref(&s));
    let robot = &model.robots[0];
    let tau = s.actuation.response_time;
    let h = s.substep();
    let mut control = Control::slack(&model);
    let mut activation = vec![0.0f32; model.hoops.len()];
    let steps = (tau / h).round() as usize;
    for n in 1..=steps {
        let k = robot.hoops.start as usize..robot.hoops.end as usize;
        robot_hoop_targets(
            &model,
            robot,
            n as f64 * h,
            h as f32 as f64,
            &vec![braidworm::controller::HoopCommand::WAVE; k.len()],
            &mut control.hoop_target[k.clone()],
            &mut activation[k],
        );
    }
    let w = activation[0] as f64;
    let expected = 1.0 - (-(steps as f64 * h) / tau).exp();
    println!("after tau = {tau} s: activation {w:.5}, 1 - 1/e = {expected:.5}");
    assert!((w - expected).abs() < 1e-3, "{w} vs {expected}");
    let hoop = &model.hoops[0];
    let target = hoop.rest_perimeter - hoop.max_shortening * activation[0];
    assert_eq!(control.hoop_target[0], target);
}

/// A node pressed against the pipe wall, at the bottom, on the side or at
/// the top (gravity pointing there), sticks while tan(phi) < mu_s and
/// otherwise slides along the axis with a = g (sin phi - mu_k cos phi), as
/// on the ground.
#[test]
fn pipe_wall_friction_follows_coulomb_all_around() {
    let (mu_s, mu_k) = (0.5f32, 0.3f32);
    let radius = 0.15f32;
    for around_deg in [-90.0f64, 0.0, 90.0] {
        for (phi_deg, sticks) in [(20.0f64, true), (35.0, false), (50.0, false)] {
            let wave = TravellingWave::from_frequency(
                Waveform::Sine,
                1.0,
                1.0,
                1.0,
                WaveDirection::HeadToTail,
            )
            .unwrap();
            let mut params = default_params(wave, 0.0);
            params.ground = false;
            params.mu_static = mu_s;
            params.mu_kinetic = mu_k;
            params.pipe = Some(Pipe {
                radius,
                axis: [0.0, radius],
            });
            // the wall point at angle `around` (-90 = bottom, 0 = side, 90 = top)
            let a = around_deg.to_radians();
            let (ny, nz) = (a.cos(), a.sin());
            let g = 9.81f64;
            let phi = phi_deg.to_radians();
            params.gravity = [
                (-g * phi.sin()) as f32,
                (g * phi.cos() * ny) as f32,
                (g * phi.cos() * nz) as f32,
            ];
            let limit = (radius - params.contact_radius) as f64;
            let start = [
                0.0f32,
                (limit * ny) as f32,
                (radius as f64 + limit * nz) as f32,
            ];
            let model = single_node(0.01, start, params);
            let mut sim = Simulation::new(model, 1e-4, 100);
            let t = 1.0;
            sim.run_for(t);
            let p = sim.state.world_position(0, 0);
            let x = p[0];
            let off_wall = ((p[1]).hypot(p[2] - radius as f64) - limit).abs();
            assert!(off_wall < 1e-5, "node left the wall by {off_wall} m");
            if sticks {
                // (the wall 0.147 m from the axis is resolved to ~1e-8 m in
                // f32 against a penetration of ~1e-7 m per substep, so a
                // stuck node may creep by rounding: microns, not metres)
                println!("wall at {around_deg:+} deg, slope {phi_deg}: crept {x:.2e} m in {t} s");
                assert!(
                    x.abs() < 1e-4,
                    "around {around_deg}: crept {x} m at {phi_deg} deg"
                );
            } else {
                let expected = g * (phi.sin() - mu_k as f64 * phi.cos());
                let measured = -2.0 * x / (t * t);
                let err = measured / expected - 1.0;
                println!(
                    "wall at {around_deg:+} deg, slope {phi_deg}: a = {measured:.4} m/s^2, Coulomb {expected:.4} ({err:+.5})"
                );
                assert!(err.abs() < 0.02, "a {measured} vs {expected}");
            }
        }
    }
}

/// The prototype in a water main crawls along a level pipe, up a pipe
/// inclined at 10 deg, and with gravity off (anchored by the wall all
/// around), where on flat ground without gravity it cannot move.
#[test]
fn prototype_crawls_in_a_pipe_level_inclined_and_weightless() {
    let duration = 4.5;
    let variants = [
        scenario(WATER_MAIN_TOML, &[]),
        scenario(WATER_MAIN_TOML, &[("ground.incline_deg", "10.0")]),
        scenario(WATER_MAIN_TOML, &[("ground.gravity", "0.0")]),
        scenario(PROTOTYPE_TOML, &[("ground.gravity", "0.0")]),
    ];
    let mut sim = batch(&variants);
    sim.run_for(duration);
    let summaries = sim.summaries(1);
    let names = [
        "level pipe",
        "pipe up 10 deg",
        "pipe, no gravity",
        "flat ground, no gravity",
    ];
    for (name, s) in names.iter().zip(&summaries) {
        println!(
            "{name}: {:.5} m/s = {:.4} body lengths/cycle, contact {:.2} % of nodes, {:?}",
            s.speed_m_per_s,
            s.body_lengths_per_cycle,
            100.0 * s.contact_fraction,
            s.failure
        );
        assert!(s.failure.is_none());
    }
    assert!(summaries[0].speed_m_per_s > 0.005);
    assert!(summaries[1].speed_m_per_s > 0.003);
    assert!(summaries[1].speed_m_per_s < summaries[0].speed_m_per_s);
    assert!(
        summaries[2].speed_m_per_s > 0.002,
        "no crawling without gravity"
    );
    assert!(summaries[3].speed_m_per_s.abs() < 0.1 * summaries[2].speed_m_per_s);
    // anchored all around: nodes on the wall above the axis as well as below
    let robot = &sim.model.robots[2];
    let pipe = robot.params.pipe.unwrap();
    let limit = (pipe.radius - robot.params.contact_radius) as f64;
    let (mut upper, mut lower) = (0, 0);
    for i in robot.nodes() {
        let p = sim.state.position[i];
        let (qy, qz) = ((p[1] - pipe.axis[0]) as f64, (p[2] - pipe.axis[1]) as f64);
        if qy.hypot(qz) > limit - 1e-4 {
            if qz > 0.0 {
                upper += 1;
            } else {
                lower += 1;
            }
        }
    }
    println!("no gravity: {upper} nodes on the wall above the axis, {lower} below");
    assert!(upper > 10 && lower > 10);
}

/// Hydraulic hoops push a contractile mesh out: the robot crawls forward
/// with its wave, and its hoop "tensions" are compressive pushes (< 0).
#[test]
fn hydraulic_push_robot_crawls_with_compressive_hoops() {
    let s = scenario(HYDRAULIC_TOML, &[("solver.duration", "4.5")]);
    let mut sim = batch(std::slice::from_ref(&s));
    sim.run_for(4.5);
    let summary = &sim.summaries(1)[0];
    let most_pulling = sim.samples[0]
        .iter()
        .flat_map(|f| f.hoop_peak_tension.iter())
        .fold(f32::NEG_INFINITY, |a, &b| a.max(b));
    println!(
        "hydraulic: {:.5} m/s ({:.0} % of the ideal {:.5}), peak hoop force {:.2} N (negative = push), largest per-frame peak {most_pulling:.3} N",
        summary.speed_m_per_s,
        100.0 * summary.speed_m_per_s / summary.ideal_speed_m_per_s,
        summary.ideal_speed_m_per_s,
        summary.peak_cable_tension_n
    );
    assert!(summary.failure.is_none());
    assert!(summary.speed_m_per_s > 0.3 * summary.ideal_speed_m_per_s);
    assert!(summary.peak_cable_tension_n < -0.1, "hoops did not push");
    assert!(
        most_pulling <= 0.0,
        "a push-mode hoop pulled ({most_pulling} N)"
    );
}

/// Setae: with backward friction much higher than forward, the segmented
/// robot slips less and crawls faster.
#[test]
fn setae_cut_the_slip_of_the_segmented_robot() {
    let base = scenario(SEGMENTED_2D_TOML, &[]);
    let setae = scenario(
        SEGMENTED_2D_TOML,
        &[
            ("ground.mu_static", "0.3"),
            ("ground.mu_kinetic", "0.2"),
            ("ground.mu_static_backward", "3.0"),
            ("ground.mu_kinetic_backward", "2.5"),
        ],
    );
    let mut sim = batch(&[base.clone(), setae]);
    sim.run_for(base.solver.duration);
    let s = sim.summaries(base.solver.warmup_cycles);
    println!(
        "segmented 2-D: isotropic mu 0.8/0.6: {:.5} m/s, slip {:.3}, Q {:.4}; setae fwd 0.3/0.2 back 3.0/2.5: {:.5} m/s, slip {:.3}, Q {:.4}",
        s[0].speed_m_per_s, s[0].slip_ratio, s[0].fitted_q, s[1].speed_m_per_s, s[1].slip_ratio, s[1].fitted_q
    );
    assert!(s[1].slip_ratio < s[0].slip_ratio);
    assert!(s[1].speed_m_per_s > s[0].speed_m_per_s);
}

/// A block on setae ground: pushed forward (gravity tilted toward +x) it
/// slides; pushed backward as hard it sticks.
#[test]
fn setae_block_slides_forward_and_sticks_backward() {
    let wave =
        TravellingWave::from_frequency(Waveform::Sine, 1.0, 1.0, 1.0, WaveDirection::HeadToTail)
            .unwrap();
    let mut params = default_params(wave, 0.0);
    params.friction = Some(Friction {
        static_forward: 0.2,
        static_backward: 1.5,
        static_lateral: 0.8,
        kinetic_forward: 0.15,
        kinetic_backward: 1.2,
        kinetic_lateral: 0.6,
    });
    let g = 9.81f64;
    let phi = 30f64.to_radians(); // tan 30 = 0.58: above 0.2, below 1.5
    let mut x = [0.0f64; 2];
    for (k, sign) in [1.0f64, -1.0].iter().enumerate() {
        let mut p = params.clone();
        p.gravity = [(sign * g * phi.sin()) as f32, 0.0, (-g * phi.cos()) as f32];
        let r = p.contact_radius;
        let mut sim = Simulation::new(single_node(0.01, [0.0, 0.0, r], p), 1e-4, 100);
        sim.run_for(1.0);
        x[k] = sim.state.world_position(0, 0)[0];
    }
    let expected = 0.5 * g * (phi.sin() - 0.15 * phi.cos());
    println!(
        "setae block: pushed forward it slid {:.4} m in 1 s (Coulomb {expected:.4}), pushed backward {:.2e} m",
        x[0], x[1]
    );
    assert!((x[0] / expected - 1.0).abs() < 0.02);
    assert!(x[1].abs() < 1e-6);
}
