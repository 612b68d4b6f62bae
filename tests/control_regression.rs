//! The cam as a controller computes what the open-loop cam computed before
//! closed-loop control existed (issue 15): `tests/data/control_regression.json`
//! holds the numbers of the base commit f1d6448, recorded by this test with
//! `BRAIDWORM_BLESS=1` before any control code changed:
//!
//! - per scenario, a hash of every bit of the CPU state (positions, their
//!   residuals, velocities, origins, hoop tensions and activations) after
//!   the run's frames;
//! - a hash of each `timeseries.csv` column that `braidworm run --backend
//!   cpu` wrote then (columns added since must leave those unchanged);
//! - `summary.json` without the facts of the run (wall time, device).
//!
//! The CPU backend must give the same bits: any difference fails.
//!
//! Re-recorded on 24 December 2026 (`BRAIDWORM_BLESS=1`), when the bend
//! sweeps began to accumulate each constraint's multiplier
//! (docs/physics.md, "Bending: more sweeps"): that changed the solver at
//! the default two sweeps, not the control; at one sweep, where the fix
//! changes no arithmetic, the fixed code wrote the old code's
//! `timeseries.csv` byte for byte (prototype, continuous, water_main, 4.5 s,
//! `--set solver.bend_iterations=1`). The record now holds the bits of
//! that solver; the messages still name the base commit of the control
//! change. Re-recorded on 25 December 2026, when `solver.strand_passes =
//! "auto"` gave the planar chain (at the 1e-4 s cap) one strand pass after
//! the hoops (src/cpu/repass.rs): its bits changed; the prototype's and
//! the continuous mesh's did not (their summaries gained the key's echo).

mod support;

use braidworm::sim::Simulation;
use serde_json::{json, Map, Value};
use std::path::Path;

const SCENARIOS: [(&str, &str); 3] = [
    ("prototype", "2.02"),
    ("continuous", "2.02"),
    ("segmented_2d", "4.82"),
];

fn fnv(hash: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *hash ^= *b as u64;
        *hash = hash.wrapping_mul(0x100_0000_01b3);
    }
}

fn state_hash(name: &str) -> String {
    let text = braidworm::scenario::EMBEDDED
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .expect("embedded scenario");
    // (the substep the scenarios shipped with at f1d6448, before "auto")
    let scenario = support::scenarios::scenario(
        text,
        &[("solver.warmup_cycles", "0"), ("solver.substep", "1.25e-4")],
    );
    let mut sim = Simulation::from_scenario(&scenario).expect("simulation");
    sim.threads = 1;
    sim.step_frames_for_test(60);
    let s = &sim.state;
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for v in s
        .position
        .iter()
        .chain(&s.position_residual)
        .chain(&s.velocity)
    {
        for x in v {
            fnv(&mut hash, &x.to_bits().to_le_bytes());
        }
    }
    for o in &s.origin {
        for x in o {
            fnv(&mut hash, &x.to_bits().to_le_bytes());
        }
    }
    for x in s.hoop_tension.iter().chain(&s.hoop_activation) {
        fnv(&mut hash, &x.to_bits().to_le_bytes());
    }
    format!("{hash:016x}")
}

trait StepForTest {
    fn step_frames_for_test(&mut self, frames: u64);
}

impl StepForTest for Simulation {
    fn step_frames_for_test(&mut self, frames: u64) {
        for _ in 0..frames {
            self.step_frame();
        }
    }
}

fn run_cli(name: &str, duration: &str, out: &Path) {
    let out = out.to_string_lossy();
    support::cli::run_args(&[
        "run",
        name,
        "--duration",
        duration,
        "--set",
        "solver.warmup_cycles=0",
        "--set",
        "solver.substep=1.25e-4",
        "--backend",
        "cpu",
        "--threads",
        "1",
        "--out",
        &out,
    ])
    .ok();
}

fn column_hashes(path: &Path) -> Map<String, Value> {
    let (header, rows) = support::files::read_csv_fields(path);
    let mut out = Map::new();
    for (c, name) in header.iter().enumerate() {
        let mut hash = 0xcbf2_9ce4_8422_2325u64;
        for row in &rows {
            fnv(&mut hash, row[c].as_bytes());
            fnv(&mut hash, b"\n");
        }
        out.insert(name.clone(), json!(format!("{hash:016x} {}", rows.len())));
    }
    out
}

fn summary(path: &Path) -> Value {
    let mut json = support::files::read_json(path);
    if let Some(object) = json.as_object_mut() {
        for key in [
            "wall_s",
            "backend",
            "device",
            "fallback_warning",
            "git_revision",
        ] {
            object.remove(key);
        }
    }
    json
}

fn record(name: &str, duration: &str) -> Value {
    let out = support::files::temp_dir(&format!("control-regression-{name}"));
    run_cli(name, duration, &out);
    let record = json!({
        "state_after_60_frames": state_hash(name),
        "timeseries_columns": column_hashes(&out.join("timeseries.csv")),
        "summary": summary(&out.join("summary.json")),
    });
    let _ = std::fs::remove_dir_all(out);
    record
}

/// Every value of `then` is in `now` (objects: key by key, so keys added
/// since are allowed).
#[track_caller]
fn assert_contains(now: &Value, then: &Value, at: &str) {
    match then.as_object() {
        Some(object) => {
            for (key, value) in object {
                assert_contains(&now[key], value, &format!("{at} {key}"));
            }
        }
        None => assert_eq!(now, then, "{at} differs from f1d6448's"),
    }
}

fn expected_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/control_regression.json")
}

#[test]
fn the_cam_controller_gives_the_bits_of_the_open_loop_cam() {
    if std::env::var_os("BRAIDWORM_BLESS").is_some_and(|v| v == "1") {
        let mut all = Map::new();
        for (name, duration) in SCENARIOS {
            all.insert(name.to_string(), record(name, duration));
        }
        let text = serde_json::to_string_pretty(&Value::Object(all)).expect("json");
        std::fs::create_dir_all(expected_path().parent().expect("folder")).expect("mkdir");
        std::fs::write(expected_path(), text + "\n").expect("write");
        return;
    }
    let expected = support::files::read_json(&expected_path());
    for (name, duration) in SCENARIOS {
        let now = record(name, duration);
        let then = &expected[name];
        assert_eq!(
            now["state_after_60_frames"], then["state_after_60_frames"],
            "{name}: the CPU state after 60 frames differs from f1d6448's"
        );
        let columns = then["timeseries_columns"]
            .as_object()
            .expect("columns of the base commit");
        for (column, hash) in columns {
            assert_eq!(
                &now["timeseries_columns"][column], hash,
                "{name}: timeseries.csv column {column} differs from f1d6448's"
            );
        }
        assert_contains(
            &now["summary"],
            &then["summary"],
            &format!("{name}: summary.json"),
        );
    }
}
