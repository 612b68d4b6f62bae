//! Which solver stage pushes a pipe route's robot into the wall
//! (docs/physics.md, "Pipe routes": the steered elbow's large wall
//! forces). Runs `elbow_90.toml` (bend radius 0.6 m, `contact_turning` on
//! 2-sector hoops, no warm-up, as the docs' runs) on the CPU reference and
//! steps the frames of a time window stage by stage: per frame, each
//! stage's push on the nodes that touch the wall at the substep's end, the
//! outward normal part of the stage's displacement correction over `h^2`
//! times the node's mass (N, the frame's mean over substeps: the stages'
//! pushes sum to the wall's normal force, which the pipe stage takes back),
//! the wall's largest frame-mean ring force (the sensors' ring contact
//! force) and the ring that bears it, and the commanded sector gains.
//!
//! Run with `cargo run --release --example wall_force_stages -- FROM TO
//! [HOLD] [KEY=VALUE ...]`: frames ending in (FROM, TO] s are measured,
//! the frames before them run as usual; HOLD (s, or `-` for none) keeps,
//! from the frame ending after HOLD on, the commands of the frame before
//! (the controller's command is then not applied: the counterfactual of a
//! command step); KEY=VALUE are scenario overrides (e.g.
//! `solver.substep=4.5045045045045046e-05`, `control.min_stroke_time=0.3`).

use braidworm::cpu::{self, pipe::route_wall};
use braidworm::layout::HoopFrame;
use braidworm::scenario::{Scenario, ELBOW_90_TOML};
use braidworm::sensors::BatchSensors;
use braidworm::sim::Simulation;
use braidworm::stages::{StageContext, SUBSTEP_STAGES};
use glam::DVec3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let from: f64 = args.first().map_or(Ok(2.0), |a| a.parse())?;
    let to: f64 = args.get(1).map_or(Ok(2.1), |a| a.parse())?;
    let hold: Option<f64> = match args.get(2).map(String::as_str) {
        None | Some("-") => None,
        Some(a) => Some(a.parse()?),
    };
    let mut keys: Vec<(String, String)> = [
        ("pipe.bend_radius", "0.6"),
        ("control.controller", "\"contact_turning\""),
        ("control.sectors", "2"),
        // the unlimited turn of the docs' runs (elbow_90.toml ships 1/s)
        ("control.max_turn_rate", "0"),
        ("solver.warmup_cycles", "0"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    for kv in args.iter().skip(3) {
        let (k, v) = kv.split_once('=').ok_or("KEY=VALUE")?;
        keys.push((k.to_string(), v.to_string()));
    }
    let scenario = Scenario::from_toml_with_overrides(ELBOW_90_TOML, "elbow_90.toml", &keys)?;
    let mut sim = Simulation::from_scenario(&scenario)?;
    sim.threads = 1;
    let (h, substeps) = (sim.h, sim.substeps_per_frame);
    println!("h = {h:.6e} s, {substeps} substeps per frame; overrides {keys:?}");
    let frame_dt = h * substeps as f64;
    while sim.time() + frame_dt <= from + 1e-9 {
        sim.step_frame();
    }
    let names: Vec<&str> = SUBSTEP_STAGES.iter().map(|s| s.name).collect();
    println!(
        "t_end_s  gains(left,right)  wall_ring_N(ring)  touching  | push on touching nodes, N: {}",
        names.join(" ")
    );
    let mut held = None;
    while sim.time() + frame_dt <= to + 1e-9 {
        let t_end = sim.time() + frame_dt;
        let frame = sim.state.step / substeps as u64;
        let previous = sim.state.hoop_command.clone();
        let t = sim.time();
        sim.controllers
            .command(frame, t, &sim.sensors, &mut sim.state.hoop_command);
        if hold.is_some_and(|th| t_end > th + 1e-9) {
            let keep = held.get_or_insert(previous).clone();
            sim.state.hoop_command = keep;
        }
        let gains = (
            sim.state.hoop_command[0].wave_gain,
            sim.state.hoop_command[1].wave_gain,
        );
        let row = instrumented_frame(&mut sim);
        let rings = sim.sensor_map.ring_start[1];
        let (ring, force) = (0..rings)
            .map(|g| (g, sim.sensors.ring_contact_force[g]))
            .fold((0, 0.0f32), |a, b| if b.1 > a.1 { b } else { a });
        println!(
            "{t_end:.2}  ({:.2},{:.2})  {force:8.2} ({ring:2})  {:6.1}  | {}",
            gains.0,
            gains.1,
            row.touching,
            row.push
                .iter()
                .map(|p| format!("{p:9.2}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        println!(
            "      ring {ring:2}: {}",
            row.ring_push[ring]
                .iter()
                .map(|p| format!("{p:9.2}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    Ok(())
}

/// One frame's stage pushes: per stage the frame-mean outward push on the
/// wall-touching nodes (N), and the mean count of touching nodes.
struct StageRow {
    push: Vec<f64>,
    /// `(rings, stages)` the same per ring (the sensors' ring of each node).
    ring_push: Vec<Vec<f64>>,
    touching: f64,
}

/// Steps robot 0 of `sim` by one frame as `cpu::step_robot_frame` does,
/// stage by stage, measuring each stage's correction, then finishes the
/// frame as `Simulation::step_frame` does on the CPU (sample, sensors).
fn instrumented_frame(sim: &mut Simulation) -> StageRow {
    let (h, substeps) = (sim.h, sim.substeps_per_frame);
    let hf = h as f32;
    let model = &sim.model;
    let robot = &model.robots[0];
    let route = robot.params.route.clone().expect("a route");
    let inv_mass = &model.inv_mass[robot.nodes()];
    let step0 = sim.state.step;
    let mut views = cpu::robot_views(model, &mut sim.state, &mut sim.control);
    let view = &mut views[0];
    *view.wall_peak_force = 0.0;
    view.contact_force.fill([0.0; 3]);
    let n = view.position.len();
    let mut push = vec![0.0f64; SUBSTEP_STAGES.len()];
    let rings = sim.sensor_map.ring_start[1];
    let mut ring_push = vec![vec![0.0f64; SUBSTEP_STAGES.len()]; rings];
    let mut touching = 0.0;
    let mut contacts = 0;
    let mut hoop_frames = vec![HoopFrame::default(); view.hoop_tension.len()];
    let r = robot.params.contact_radius as f64;
    let pipe = SUBSTEP_STAGES
        .iter()
        .position(|s| s.name == "pipe")
        .expect("a pipe stage");
    for s in 0..substeps {
        let t_end = (step0 + s as u64 + 1) as f64 * h;
        cpu::control(model, robot, view, t_end, hf);
        let ctx = StageContext {
            model,
            robot,
            inv_mass,
            h: hf,
        };
        // each stage's correction of every node's displacement (predict:
        // the displacement it sets, from zero)
        let mut delta = vec![vec![DVec3::ZERO; n]; SUBSTEP_STAGES.len()];
        for (k, stage) in SUBSTEP_STAGES.iter().enumerate() {
            let before: Vec<[f32; 3]> = if stage.name == "predict" {
                vec![[0.0; 3]; n]
            } else {
                view.displacement.to_vec()
            };
            contacts += (stage.cpu)(&ctx, view);
            for i in 0..n {
                let (a, b) = (before[i], view.displacement[i]);
                delta[k][i] = DVec3::new(
                    (b[0] - a[0]) as f64,
                    (b[1] - a[1]) as f64,
                    (b[2] - a[2]) as f64,
                );
            }
        }
        for (frame, (&t, &l)) in hoop_frames
            .iter_mut()
            .zip(view.hoop_tension.iter().zip(view.hoop_shortening.iter()))
        {
            braidworm::metrics::reduce::accumulate_hoop(frame, t, l);
        }
        // the nodes the wall pushed this substep, and its outward normal
        // where the pipe stage put them
        let shift = DVec3::from_array(*view.origin) - DVec3::from_array(*view.frame_origin);
        for i in 0..n {
            if inv_mass[i] == 0.0 || delta[pipe][i] == DVec3::ZERO {
                continue;
            }
            let p = DVec3::from_array(view.position[i].map(f64::from));
            let d = DVec3::from_array(view.displacement[i].map(f64::from));
            let Some(wall) = route_wall(&route, shift + p + d, r) else {
                continue;
            };
            touching += 1.0;
            let scale = 1.0 / (inv_mass[i] as f64 * h * h);
            let ring = sim.sensor_map.node_ring[i] as usize;
            for k in 0..SUBSTEP_STAGES.len() {
                let f = delta[k][i].dot(wall.normal) * scale;
                push[k] += f;
                ring_push[ring][k] += f;
            }
        }
    }
    let per = substeps.max(1) as f64;
    let sample = cpu::end_frame(
        model,
        robot,
        view,
        &hoop_frames,
        step0 + substeps as u64,
        contacts,
        substeps,
        h,
    );
    drop(views);
    sim.state.step += substeps as u64;
    sim.samples[0].push(sample);
    sim.sensors = BatchSensors::measure(&sim.model, &sim.sensor_map, &sim.state, substeps);
    StageRow {
        push: push.iter().map(|p| p / per).collect(),
        ring_push: ring_push
            .iter()
            .map(|r| r.iter().map(|p| p / per).collect())
            .collect(),
        touching: touching / per,
    }
}
