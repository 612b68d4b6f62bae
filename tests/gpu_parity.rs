//! On an adapter that rounds like the CPU (lavapipe, llvmpipe), the GPU
//! backend computes the CPU reference's bits: `braidworm run` writes
//! byte-identical `timeseries.csv` files on both backends for the
//! prototype and the continuous robot over 2.02 s (one 2.018 s cycle, no
//! warm-up: `run` needs a steady cycle), and the same summary
//! figures. (A hardware GPU may fuse multiply-adds; there parity is on
//! converged figures, not bits.)

mod support;

use std::path::Path;

fn run(scenario: &str, backend: &str, out: &Path) {
    let out = out.to_string_lossy();
    support::cli::run_args(&[
        "run",
        scenario,
        "--duration",
        "2.02",
        "--set",
        "solver.warmup_cycles=0",
        "--backend",
        backend,
        "--out",
        &out,
    ])
    .ok();
}

fn summary_without_run_facts(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    let mut json: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    if let Some(object) = json.as_object_mut() {
        for key in ["wall_s", "backend", "device", "fallback_warning"] {
            object.remove(key);
        }
    }
    json
}

fn bitwise(scenario: &str) {
    let Some(pair) = support::gpu::gpu() else {
        return;
    };
    if !pair.0.info.device_type.eq(&wgpu::DeviceType::Cpu) {
        eprintln!("skipped: a hardware GPU need not round as the CPU does");
        return;
    }
    let path = format!(
        "{}/assets/scenarios/{scenario}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let cpu = support::files::temp_dir(&format!("parity-{scenario}-cpu"));
    let gpu = support::files::temp_dir(&format!("parity-{scenario}-gpu"));
    run(&path, "cpu", &cpu);
    run(&path, "gpu", &gpu);
    let a = std::fs::read(cpu.join("timeseries.csv")).unwrap_or_default();
    let b = std::fs::read(gpu.join("timeseries.csv")).unwrap_or_default();
    assert!(a.len() > 1000, "{scenario}: timeseries.csv is too short");
    if a != b {
        let (a, b) = (String::from_utf8_lossy(&a), String::from_utf8_lossy(&b));
        let line = a.lines().zip(b.lines()).position(|(x, y)| x != y);
        panic!(
            "{scenario}: timeseries.csv differs between the backends, first at line {line:?}:\n\
             cpu {:?}\ngpu {:?}",
            line.and_then(|l| a.lines().nth(l)),
            line.and_then(|l| b.lines().nth(l))
        );
    }
    assert_eq!(
        summary_without_run_facts(&cpu.join("summary.json")),
        summary_without_run_facts(&gpu.join("summary.json")),
        "{scenario}: summary.json"
    );
    let _ = std::fs::remove_dir_all(cpu);
    let _ = std::fs::remove_dir_all(gpu);
}

#[test]
fn prototype_timeseries_is_bitwise_identical_on_cpu_and_gpu() {
    bitwise("prototype");
}

#[test]
fn continuous_timeseries_is_bitwise_identical_on_cpu_and_gpu() {
    bitwise("continuous");
}
