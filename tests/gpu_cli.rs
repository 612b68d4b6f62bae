//! The GPU side of the command line: `braidworm info`, `run --backend`,
//! the CPU fallback's single warning line, and `bench --json`.

mod gpu_support;

use std::path::PathBuf;
use std::process::Command;

fn braidworm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_braidworm"))
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("braidworm-gpu-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn summary_backend(out: &std::path::Path) -> String {
    let text = match std::fs::read_to_string(out.join("summary.json")) {
        Ok(t) => t,
        Err(e) => panic!("summary.json: {e}"),
    };
    let json: serde_json::Value = match serde_json::from_str(&text) {
        Ok(j) => j,
        Err(e) => panic!("summary.json: {e}"),
    };
    json["backend"].as_str().unwrap_or_default().to_string()
}

#[test]
fn info_lists_adapters() {
    let out = match braidworm().arg("info").output() {
        Ok(o) => o,
        Err(e) => panic!("{e}"),
    };
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("adapter 0:") || stdout.contains("no GPU adapter found"),
        "{stdout}"
    );
    if gpu_support::gpu().is_some() {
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
    let json = match braidworm().args(["info", "--json"]).output() {
        Ok(o) => o,
        Err(e) => panic!("{e}"),
    };
    let doc: serde_json::Value = match serde_json::from_slice(&json.stdout) {
        Ok(d) => d,
        Err(e) => panic!("info --json: {e}"),
    };
    assert!(doc["adapters"].is_array());
}

#[test]
fn run_on_each_backend() {
    let out = temp_dir("cpu");
    let result = braidworm()
        .args(["run", "--backend", "cpu", "--duration", "0.05", "--out"])
        .arg(&out)
        .output();
    let result = match result {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert_eq!(summary_backend(&out), "cpu");
    if gpu_support::gpu().is_none() {
        return;
    }
    let out = temp_dir("gpu");
    let result = match braidworm()
        .args(["run", "--backend", "gpu", "--duration", "0.05", "--out"])
        .arg(&out)
        .output()
    {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert_eq!(summary_backend(&out), "gpu");
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert!(stdout.contains("gpu backend"), "{stdout}");
}

#[cfg(target_os = "linux")]
#[test]
fn auto_without_an_adapter_warns_once_and_runs_on_the_cpu() {
    // Metal does not exist on Linux: no adapter at all.
    let out = temp_dir("fallback");
    let result = match braidworm()
        .env("WGPU_BACKEND", "metal")
        .args(["run", "--duration", "0.05", "--out"])
        .arg(&out)
        .output()
    {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(result.status.success());
    let stderr = String::from_utf8_lossy(&result.stderr);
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
    let result = match braidworm()
        .env("WGPU_BACKEND", "metal")
        .args(["run", "--backend", "gpu", "--duration", "0.05", "--out"])
        .arg(&out)
        .output()
    {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(!result.status.success());
    assert!(!out.join("summary.json").exists());
}

#[test]
fn bad_backend_is_a_usage_error() {
    let result = match braidworm().args(["run", "--backend", "tpu"]).output() {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(result.status.code(), Some(2));
    let result = match braidworm().args(["bench", "--backend", "tpu"]).output() {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(result.status.code(), Some(2));
}

#[test]
fn bench_writes_json() {
    let dir = temp_dir("bench");
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("{e}");
    }
    let file = dir.join("bench.json");
    let backends = if gpu_support::gpu().is_some() {
        "gpu,cpu"
    } else {
        "cpu"
    };
    let result = match braidworm()
        .args([
            "bench",
            "--variants",
            "1,2",
            "--frames",
            "1",
            "--repeats",
            "1",
            "--backend",
            backends,
            "--json",
        ])
        .arg(&file)
        .output()
    {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let text = match std::fs::read_to_string(&file) {
        Ok(t) => t,
        Err(e) => panic!("{e}"),
    };
    let doc: serde_json::Value = match serde_json::from_str(&text) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let cases = doc["cases"].as_array().cloned().unwrap_or_default();
    let per_backend = if backends == "gpu,cpu" { 2 } else { 1 };
    assert_eq!(cases.len(), 2 * per_backend);
    for case in &cases {
        assert!(case["node_substeps_per_s"].as_f64().unwrap_or(0.0) > 0.0);
        assert!(case["robot_seconds_per_wall_s"].as_f64().unwrap_or(0.0) > 0.0);
        if case["backend"] == "gpu" {
            let bytes = case["device_bytes_per_node"].as_f64().unwrap_or(0.0);
            assert!(
                bytes > 0.0 && bytes <= 160.0,
                "device bytes per node {bytes}"
            );
            assert!(case["gpu_over_cpu"].as_f64().unwrap_or(0.0) > 0.0);
        }
    }
}
