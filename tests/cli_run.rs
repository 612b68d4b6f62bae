//! `braidworm run` end to end: the embedded prototype crawls forward and the
//! outputs are written; bad input exits with code 2 and writes nothing.

mod support;

use support::cli::{braidworm, run};
use support::files::{assert_no_hidden_files, fresh_dir, read_json, read_text, temp_dir};

#[test]
fn run_without_arguments_crawls_forward_and_writes_outputs() {
    let out = temp_dir("default");
    let started = std::time::Instant::now();
    let result = run(braidworm().args(["run", "--out"]).arg(&out));
    let wall = started.elapsed().as_secs_f64();
    let stdout = &result.stdout;
    println!("{stdout}\n(wall {wall:.1} s)");
    let result = result.ok();
    let summary = read_json(&out.join("summary.json"));
    let speed = summary["summary"]["speed_m_per_s"].as_f64().unwrap();
    assert!(speed > 0.0, "the prototype must crawl forward: {speed} m/s");
    assert!(summary["summary"]["failure"].is_null());
    assert!(result.stdout.contains("speed"), "the table shows the speed");
    let csv = read_text(&out.join("timeseries.csv"));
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
    assert_no_hidden_files(&out);
}

#[test]
fn bad_input_exits_with_code_2_and_writes_nothing() {
    let dir = fresh_dir("bad-file");
    let bad_file = dir.join("bad.toml");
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
        let result = run(braidworm().arg("run").args(args).arg("--out").arg(&out));
        let line = result.refused();
        assert!(line.contains(named), "{args:?}: {line} should name {named}");
        assert!(!out.exists(), "{args:?}: wrote {out:?}");
    }
    let _ = std::fs::remove_dir_all(dir);
}
