//! On an adapter that rounds like the CPU (lavapipe, llvmpipe), the GPU
//! backend computes the CPU reference's bits: `braidworm run` writes
//! byte-identical `timeseries.csv` files on both backends for the
//! prototype and the continuous robot with the wave at 1.2 m/s over 0.26 s
//! (one 0.2523 s cycle, no warm-up: `run` needs a steady cycle; at the
//! shipped 0.15 m/s one cycle is 2.018 s, eight times the test's time on
//! lavapipe for the same kernels), and the same summary figures. A hardware GPU may fuse multiply-adds (naga marks no operation
//! exact): there the steady speed agrees within [`HARDWARE_SPEED_RTOL`]
//! and the health outcome is the same. On any adapter two GPU runs of one
//! input write the same bytes.

mod support;

use std::path::Path;

/// Steady speeds of the two backends agree to this fraction on a hardware
/// adapter (issue 18).
const HARDWARE_SPEED_RTOL: f64 = 0.005;

fn run_for(scenario: &str, backend: &str, out: &Path, duration: &str, sets: &[&str]) {
    let out = out.to_string_lossy();
    let mut args = vec![
        "run",
        scenario,
        "--duration",
        duration,
        "--set",
        "solver.warmup_cycles=0",
    ];
    for set in sets {
        args.extend(["--set", set]);
    }
    args.extend(["--backend", backend, "--out", &out]);
    support::cli::run_args(&args).ok();
}

fn run(scenario: &str, backend: &str, out: &Path, extra: &[&str]) {
    let mut sets = vec!["actuation.wave_speed=1.2"];
    sets.extend_from_slice(extra);
    run_for(scenario, backend, out, "0.26", &sets);
}

/// The first line where two files differ, for the failure message.
fn first_difference(a: &[u8], b: &[u8]) -> String {
    let (a, b) = (String::from_utf8_lossy(a), String::from_utf8_lossy(b));
    let line = a.lines().zip(b.lines()).position(|(x, y)| x != y);
    format!(
        "first at line {line:?}:\n{:?}\n{:?}",
        line.and_then(|l| a.lines().nth(l)),
        line.and_then(|l| b.lines().nth(l))
    )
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
    bitwise_with(scenario, &[]);
}

/// [`bitwise`] with `extra` `--set` keys.
fn bitwise_with(scenario: &str, extra: &[&str]) {
    let Some(pair) = support::gpu::gpu() else {
        return;
    };
    let path = format!(
        "{}/assets/scenarios/{scenario}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let cpu = support::files::temp_dir(&format!("parity-{scenario}-cpu"));
    let gpu = support::files::temp_dir(&format!("parity-{scenario}-gpu"));
    run(&path, "cpu", &cpu, extra);
    run(&path, "gpu", &gpu, extra);
    let a = std::fs::read(cpu.join("timeseries.csv")).unwrap_or_default();
    let b = std::fs::read(gpu.join("timeseries.csv")).unwrap_or_default();
    assert!(a.len() > 1000, "{scenario}: timeseries.csv is too short");
    let (cs, gs) = (
        summary_without_run_facts(&cpu.join("summary.json")),
        summary_without_run_facts(&gpu.join("summary.json")),
    );
    if pair.0.info.device_type == wgpu::DeviceType::Cpu {
        assert!(
            a == b,
            "{scenario}: timeseries.csv differs between the backends, {}",
            first_difference(&a, &b)
        );
        assert_eq!(cs, gs, "{scenario}: summary.json");
    } else {
        // a hardware adapter: the converged figures, not the bits
        let figure = |s: &serde_json::Value, key: &str| s["summary"][key].clone();
        assert_eq!(
            figure(&cs, "failure"),
            figure(&gs, "failure"),
            "{scenario}: health outcome"
        );
        let speed = |s: &serde_json::Value| figure(s, "speed_m_per_s").as_f64().unwrap_or(f64::NAN);
        let (vc, vg) = (speed(&cs), speed(&gs));
        eprintln!(
            "{scenario} on {}: steady speed cpu {vc} gpu {vg} m/s ({:+.3} %)",
            pair.0.describe(),
            100.0 * (vg / vc - 1.0)
        );
        assert!(
            vc.abs() > 1e-3 && (vg - vc).abs() <= HARDWARE_SPEED_RTOL * vc.abs(),
            "{scenario}: steady speed cpu {vc} gpu {vg} m/s"
        );
    }
    let _ = std::fs::remove_dir_all(cpu);
    let _ = std::fs::remove_dir_all(gpu);
}

/// Two `braidworm run --backend gpu` of one input on one adapter write the
/// same `timeseries.csv` and `summary.json` (but for wall time): the
/// kernels have no race and no order-dependent reduction, on any adapter
/// (issue 18: a hardware GPU runs far more threads truly at once than
/// lavapipe). A short, fast-wave prototype (0.3 m at 1.2 m/s: one whole
/// cycle of 0.3 s, no warm-up).
#[test]
fn two_gpu_runs_write_the_same_bytes_on_one_adapter() {
    if support::gpu::gpu().is_none() {
        return;
    }
    let sets = ["actuation.wave_speed=1.2", "geometry.length=0.3"];
    let outs = [
        support::files::temp_dir("repeat-first"),
        support::files::temp_dir("repeat-second"),
    ];
    for out in &outs {
        run_for("prototype", "gpu", out, "0.31", &sets);
    }
    let read = |out: &Path| std::fs::read(out.join("timeseries.csv")).unwrap_or_default();
    let (a, b) = (read(&outs[0]), read(&outs[1]));
    assert!(a.len() > 1000, "timeseries.csv is too short");
    assert!(
        a == b,
        "two GPU runs wrote different timeseries.csv, {}",
        first_difference(&a, &b)
    );
    assert_eq!(
        summary_without_run_facts(&outs[0].join("summary.json")),
        summary_without_run_facts(&outs[1].join("summary.json")),
        "summary.json"
    );
    for out in outs {
        let _ = std::fs::remove_dir_all(out);
    }
}

#[test]
fn prototype_timeseries_is_bitwise_identical_on_cpu_and_gpu() {
    bitwise("prototype");
}

#[test]
fn continuous_timeseries_is_bitwise_identical_on_cpu_and_gpu() {
    bitwise("continuous");
}

/// The strand passes after the hoops (`solver.strand_passes`,
/// shaders/repass.wgsl): the one-segment-per-bar prototype with one pass,
/// its hoop tensions (summed over the passes) and work included.
#[test]
fn strand_passes_are_bitwise_identical_on_cpu_and_gpu() {
    bitwise_with(
        "prototype",
        &["geometry.segments_per_bar=1", "solver.strand_passes=1"],
    );
}
