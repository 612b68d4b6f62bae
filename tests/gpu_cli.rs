//! The GPU side of the command line: `braidworm info`, `run --backend`,
//! the CPU fallback's single warning line, and `bench --json`.

mod support;

use std::path::Path;
use support::cli::{braidworm, run, run_ok};
use support::files::{fresh_dir, read_json, temp_dir};
use support::gpu::gpu;

fn summary_backend(out: &Path) -> String {
    let json = read_json(&out.join("summary.json"));
    json["backend"].as_str().unwrap_or_default().to_string()
}

#[test]
fn info_lists_adapters() {
    let info = run(braidworm().arg("info"));
    assert!(info.success());
    let stdout = &info.stdout;
    assert!(
        stdout.contains("adapter 0:") || stdout.contains("no GPU adapter found"),
        "{stdout}"
    );
    if gpu().is_some() {
        for key in [
            "backend",
            "device type",
            "driver info",
            "max storage buffers per shader stage",
            "max storage buffer binding size",
            "max compute workgroup size x",
            "max compute workgroups per dimension",
            "--backend gpu uses:",
        ] {
            assert!(stdout.contains(key), "info lacks {key}:\n{stdout}");
        }
    }
    let json = run(braidworm().args(["info", "--json"]));
    let doc: serde_json::Value = match serde_json::from_str(&json.stdout) {
        Ok(d) => d,
        Err(e) => panic!("info --json: {e}"),
    };
    assert!(doc["adapters"].is_array());
}

/// A wave fast enough (a 0.047 s cycle) for a 0.05 s run to hold one
/// steady cycle, which `run` requires.
const FAST_RUN: [&str; 4] = [
    "--set",
    "solver.warmup_cycles=0",
    "--set",
    "actuation.wave_speed=6.5",
];

#[test]
fn run_on_each_backend() {
    let out = temp_dir("cpu");
    run_ok(
        braidworm()
            .args(["run", "--backend", "cpu", "--duration", "0.05"])
            .args(FAST_RUN)
            .arg("--out")
            .arg(&out),
    );
    assert_eq!(summary_backend(&out), "cpu");
    if gpu().is_none() {
        return;
    }
    let out = temp_dir("gpu");
    let result = run_ok(
        braidworm()
            .args(["run", "--backend", "gpu", "--duration", "0.05"])
            .args(FAST_RUN)
            .arg("--out")
            .arg(&out),
    );
    assert_eq!(summary_backend(&out), "gpu");
    assert!(result.stdout.contains("gpu backend"), "{}", result.stdout);
}

#[cfg(target_os = "linux")]
#[test]
fn auto_without_an_adapter_warns_once_and_runs_on_the_cpu() {
    // Metal does not exist on Linux: no adapter at all.
    let out = temp_dir("fallback");
    let result = run(braidworm()
        .env("WGPU_BACKEND", "metal")
        .args(["run", "--duration", "0.05"])
        .args(FAST_RUN)
        .arg("--out")
        .arg(&out));
    assert!(result.success());
    let stderr = &result.stderr;
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one warning line, got: {stderr}");
    assert!(lines[0].starts_with("warning: "), "{stderr}");
    assert!(
        lines[0].contains("apt-get install mesa-vulkan-drivers"),
        "{stderr}"
    );
    assert_eq!(summary_backend(&out), "cpu");
    // --backend gpu fails instead, and writes nothing
    let out = temp_dir("gpu-missing");
    let result = run(braidworm()
        .env("WGPU_BACKEND", "metal")
        .args(["run", "--backend", "gpu", "--duration", "0.05"])
        .args(FAST_RUN)
        .arg("--out")
        .arg(&out));
    assert!(!result.success());
    assert!(!out.join("summary.json").exists());
}

#[test]
fn bad_backend_is_a_usage_error() {
    let result = run(braidworm().args(["run", "--backend", "tpu"]));
    assert_eq!(result.code(), Some(2));
    let result = run(braidworm().args(["bench", "--backend", "tpu"]));
    assert_eq!(result.code(), Some(2));
}

/// Runs `braidworm bench ARGS --frames 1 --repeats 1 --json FILE` in a
/// fresh folder `folder` and returns the JSON it wrote.
fn bench_json(folder: &str, args: &[&str]) -> serde_json::Value {
    let file = fresh_dir(folder).join("bench.json");
    run_ok(
        braidworm()
            .arg("bench")
            .args(args)
            .args(["--frames", "1", "--repeats", "1", "--json"])
            .arg(&file),
    );
    read_json(&file)
}

#[test]
fn bench_writes_json() {
    let backends = if gpu().is_some() { "gpu,cpu" } else { "cpu" };
    let doc = bench_json("bench", &["--variants", "1,2", "--backend", backends]);
    let cases = doc["cases"].as_array().cloned().unwrap_or_default();
    let per_backend = if backends == "gpu,cpu" { 2 } else { 1 };
    assert_eq!(cases.len(), 2 * per_backend);
    // every case runs at the prototype's auto substep
    let h = braidworm::scenario::Scenario::prototype().substep();
    for case in &cases {
        let used = case["substep_s"].as_f64().unwrap_or(0.0);
        assert!(
            (used - h).abs() <= 1e-12 * h,
            "substep {used} s, auto {h} s"
        );
        assert!(case["node_substeps_per_s"].as_f64().unwrap_or(0.0) > 0.0);
        assert!(case["robot_seconds_per_wall_s"].as_f64().unwrap_or(0.0) > 0.0);
        if case["backend"] == "gpu" {
            let bytes = case["device_bytes_per_node"].as_f64().unwrap_or(0.0);
            // (about 130 B of node state and constraints, plus the strand
            // solve's scratch, src/gpu/buffers.rs)
            assert!(
                bytes > 0.0 && bytes <= 256.0,
                "device bytes per node {bytes}"
            );
            assert!(case["gpu_over_cpu"].as_f64().unwrap_or(0.0) > 0.0);
        }
    }
}

/// `bench --displacements workgroup,nodes`: one GPU row each, naming where
/// the frame kernel kept the substep's displacements (the prototype's
/// 2080 nodes in a workgroup array of 2304 where the adapter has the room,
/// src/gpu/kernels.rs `DisplacementStore`); a name it does not know is a
/// usage error.
#[test]
fn bench_times_each_displacement_store() {
    let result = run(braidworm().args(["bench", "--displacements", "shared"]));
    assert_eq!(result.code(), Some(2));
    assert!(
        result.stderr.contains("--displacements shared"),
        "{}",
        result.stderr
    );
    let Some((ctx, _)) = gpu() else {
        return;
    };
    let doc = bench_json(
        "bench-displacements",
        &[
            "--variants",
            "1",
            "--backend",
            "gpu",
            "--displacements",
            "workgroup,nodes",
        ],
    );
    let cases = doc["cases"].as_array().cloned().unwrap_or_default();
    let stores: Vec<_> = cases
        .iter()
        .map(|c| c["displacements"].as_str().unwrap_or("").to_string())
        .collect();
    let room = braidworm::gpu::kernels::workgroup_bytes(2304);
    let expected = if room <= ctx.limits.max_compute_workgroup_storage_size as u64 {
        "workgroup (2304 nodes)"
    } else {
        "nodes"
    };
    assert_eq!(stores, [expected, "nodes"]);
}

/// `bench --control`: per backend the cam, the cam on 2-sector hoops and the
/// heading controller, each stepped as a run steps it, with its wall time
/// against the cam's (the cost of closed-loop control, docs/control.md).
#[test]
fn bench_control_times_the_controllers_against_the_cam() {
    let backends = if gpu().is_some() { "gpu,cpu" } else { "cpu" };
    let doc = bench_json(
        "bench-control",
        &["--variants", "1", "--control", "--backend", backends],
    );
    let cases = doc["cases"].as_array().cloned().unwrap_or_default();
    let control: Vec<_> = cases.iter().filter(|c| !c["control"].is_null()).collect();
    let per_backend = if backends == "gpu,cpu" { 2 } else { 1 };
    assert_eq!(cases.len() - control.len(), per_backend, "the plain cases");
    assert_eq!(control.len(), 3 * per_backend, "{control:?}");
    for backend in backends.split(',') {
        let rows: Vec<_> = control.iter().filter(|c| c["backend"] == backend).collect();
        let names: Vec<_> = rows
            .iter()
            .map(|c| c["control"].as_str().unwrap_or(""))
            .collect();
        assert_eq!(names, ["cam", "cam, 2 sectors", "heading, 2 sectors"]);
        assert_eq!(rows[0]["control_cost"].as_f64(), Some(0.0), "the baseline");
        for row in &rows {
            let cost = row["control_cost"].as_f64().unwrap_or(f64::NAN);
            assert!(cost.is_finite() && cost > -1.0, "{row}");
            assert!(row["robot_seconds_per_wall_s"].as_f64().unwrap_or(0.0) > 0.0);
        }
    }
}
