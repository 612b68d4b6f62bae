//! The small robot of tests/steering.rs steering on its cables: every
//! 0.25 s its heading, its roll about its long axis and the cables'
//! tensions (docs/control.md, "Steering with cables": why its turn to 90
//! deg is not converged in the substep).
//!
//! The roll is the elevation of the left cable's crossing on a ring seen
//! from the ring's centroid, deg (0 at rest when the crossing is level
//! with the centre; the middle ring and the head ring).
//!
//! Run with `cargo run --release --example cable_roll -- [SECONDS]
//! [SUBSTEP_SCALE] [KEY=VALUE ...]` (default 22 s at the auto substep;
//! SUBSTEP_SCALE 0.5 runs at half of it; the keys override the robot's,
//! e.g. `control.heading_gain=2`; the cables always run from ring 0 to
//! the last even ring).
#[path = "common/small_cable_robot.rs"]
mod small_cable_robot;

use braidworm::builder::build_batch;
use braidworm::scenario::{Scenario, PROTOTYPE_TOML};
use braidworm::sensors::BatchSensors;
use braidworm::sim::Simulation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map_or(Ok(22.0), |s| s.parse())?;
    let scale: f64 = args.next().map_or(Ok(1.0), |s| s.parse())?;
    let extra: Vec<(String, String)> = args
        .map(|a| {
            let (k, v) = a.split_once('=').expect("KEY=VALUE");
            (k.to_string(), v.to_string())
        })
        .collect();
    let mut keys = small_cable_robot::keys();
    keys.extend(extra);
    // the cables to the last ring of this mesh
    let probe: Vec<(String, String)> = keys
        .iter()
        .filter(|(k, _)| k != "control.cables")
        .cloned()
        .collect();
    let p = Scenario::from_toml_with_overrides(PROTOTYPE_TOML, "p", &probe)?;
    let rings_n = build_batch(&[p.robot_spec()?]).robots[0].rings.len();
    let last = (rings_n - 1) / 2 * 2;
    for kv in keys.iter_mut() {
        if kv.0 == "control.cables" {
            kv.1 = small_cable_robot::sides(last);
        }
    }
    let s = Scenario::from_toml_with_overrides(PROTOTYPE_TOML, "p", &keys)?;
    let frame = s.solver.frame_dt;
    let substeps = (s.substeps_per_frame() as f64 / scale).round() as u32;
    let h = frame / substeps as f64;
    let mut sim = Simulation::new(build_batch(&[s.robot_spec()?]), h, substeps);
    let names = BatchSensors::names(&sim.model, &sim.sensor_map, 0);
    let k = names.iter().position(|n| n == "heading_rad").unwrap();
    let robot = sim.model.robots[0].clone();
    let ncables = robot.cable_count();
    let first_cable = robot.hoops.end as usize - ncables;
    let left = sim.model.hoops[first_cable];
    let lpath: Vec<u32> = sim.model.hoop_nodes
        [left.path_start as usize..(left.path_start + left.path_len) as usize]
        .to_vec();
    let rings = robot.rings.clone();
    println!(
        "substep {h:e} s; cables to ring {last}\ntime_s heading_deg roll_mid_deg roll_head_deg head_z_m left_tension_n right_tension_n"
    );
    let every = (0.25 / frame).round() as u64;
    let mut f = 0u64;
    while sim.time() < seconds - 1e-9 {
        sim.step_frame();
        f += 1;
        if !f.is_multiple_of(every) {
            continue;
        }
        let roll = |ring: usize| {
            let nodes = &rings[ring];
            let mut c = [0.0f64; 3];
            for &n in nodes.iter() {
                let p = sim.state.world_position(0, n as usize);
                for (c, p) in c.iter_mut().zip(p) {
                    *c += p / nodes.len() as f64;
                }
            }
            // the left cable's node on this ring
            let node = lpath
                .iter()
                .find(|&&p| nodes.contains(&p))
                .copied()
                .unwrap_or(lpath[ring.min(lpath.len() - 1)]);
            let p = sim.state.world_position(0, node as usize);
            let d = [p[0] - c[0], p[1] - c[1], p[2] - c[2]];
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            (d[2] / len).asin().to_degrees()
        };
        let hz = {
            let last = &rings[rings.len() - 1];
            last.iter()
                .map(|&n| sim.state.world_position(0, n as usize)[2])
                .sum::<f64>()
                / last.len() as f64
        };
        let log = &sim.sensor_log[0];
        let hd = log[log.len() - 1][k].to_degrees();
        let t0 = sim.state.hoop_tension[first_cable];
        let t1 = sim.state.hoop_tension[first_cable + 1];
        println!(
            "{:6.2} {hd:7.2} {:7.2} {:7.2} {hz:.4} {t0:6.1} {t1:6.1}",
            sim.time(),
            roll(rings.len() / 2),
            roll(rings.len() - 1)
        );
    }
    Ok(())
}
