//! A minimal braidworm program: build the paper's prototype from its
//! embedded scenario, simulate it on the CPU reference, and print how fast
//! it crawls compared with the paper's analytic ideal.
//!
//! Run with `cargo run --release --example crawl`.

use braidworm::builder::build_batch;
use braidworm::scenario::Scenario;
use braidworm::sim::Simulation;

fn main() -> Result<(), braidworm::Error> {
    // 1. A scenario: the embedded prototype (25 cm braided mesh, 10 hoops,
    //    2 waves). Any value can be changed by its dotted key.
    let overrides = vec![("actuation.waves".to_string(), "2".to_string())];
    let scenario = Scenario::from_toml_with_overrides(
        braidworm::scenario::PROTOTYPE_TOML,
        "prototype.toml",
        &overrides,
    )?;

    // 2. The immutable model of a batch (here one robot): nodes on the
    //    rings of the braid, strands, hoops, springs, coloured constraints.
    let model = build_batch(&[scenario.robot_spec()?]);
    let robot = &model.robots[0];
    println!(
        "{} nodes, {} stretch / {} bend / {} spring constraints, {} hoops",
        robot.node_count,
        model.stretch.len(),
        model.bend.len(),
        model.springs.len(),
        model.hoops.len()
    );

    // 3. A simulation from rest: substep h, frames of whole substeps.
    let mut sim = Simulation::new(model, scenario.substep(), scenario.substeps_per_frame());
    sim.run_for(scenario.solver.duration);

    // 4. Per-variant figures over the steady cycles.
    let summary = &sim.summaries(scenario.solver.warmup_cycles)[0];
    println!(
        "speed {:.4} m/s ({:.3} m/min); analytic ideal {:.4} m/s; fitted Q {:.4}",
        summary.speed_m_per_s,
        summary.speed_m_per_min,
        summary.ideal_speed_m_per_s,
        summary.fitted_q
    );
    Ok(())
}
