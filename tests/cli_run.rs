//! `braidworm run` end to end: the embedded prototype crawls forward and the
//! outputs are written; bad input exits with code 2 and writes nothing.

use std::path::PathBuf;
use std::process::Command;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("braidworm-cli-run-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn braidworm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_braidworm"))
}

#[test]
fn run_without_arguments_crawls_forward_and_writes_outputs() {
    let out = temp_dir("default");
    let started = std::time::Instant::now();
    let result = braidworm()
        .args(["run", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let wall = started.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&result.stdout);
    println!("{stdout}\n(wall {wall:.1} s)");
    assert!(
        result.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&result.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let speed = summary["summary"]["speed_m_per_s"].as_f64().unwrap();
    assert!(speed > 0.0, "the prototype must crawl forward: {speed} m/s");
    assert!(summary["summary"]["failure"].is_null());
    assert!(stdout.contains("speed"), "the table shows the speed");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "time_s");
    assert!(header.contains(&"com_x_m") && header.contains(&"tracked_vx_m_per_s"));
    assert!(header.iter().filter(|h| h.ends_with("_tension_n")).count() == 10);
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 850, "8.5 s at 100 frames per second");
    assert!(rows
        .iter()
        .all(|r| r.len() == header.len() && r.iter().all(|v| v.is_finite())));
    // no temporary files are left behind
    for entry in std::fs::read_dir(&out).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "left {name}");
    }
}

#[test]
fn bad_input_exits_with_code_2_and_writes_nothing() {
    let bad_file = std::env::temp_dir().join(format!("braidworm-bad-{}.toml", std::process::id()));
    std::fs::write(
        &bad_file,
        "[geometry]\nkind = \"braided_cylinder\"\nalpha_deg = 60.0\nstrands = 3\n",
    )
    .unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--set".into(), "geometry.alpha_deg=200".into()],
            "geometry.alpha_deg",
        ),
        (
            vec!["--set".into(), "actuation.c_max=1.2".into()],
            "actuation.c_max",
        ),
        (
            vec!["--set".into(), "ground.mu_static=-1".into()],
            "ground.mu_static",
        ),
        (
            vec!["--set".into(), "geometry.alpah_deg=20".into()],
            "alpah_deg",
        ),
        (vec!["--duration".into(), "-3".into()], "--duration"),
        (vec![bad_file.display().to_string()], "strands"),
        (vec!["/nonexistent/scenario.toml".into()], "nonexistent"),
    ];
    for (i, (args, named)) in cases.iter().enumerate() {
        let out = temp_dir(&format!("bad{i}"));
        let result = braidworm()
            .arg("run")
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
        let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{args:?}: one line expected, got {stderr}");
        assert!(
            lines[0].contains(named),
            "{args:?}: {stderr} should name {named}"
        );
        assert!(!out.exists(), "{args:?}: wrote {out:?}");
    }
    let _ = std::fs::remove_file(bad_file);
}
