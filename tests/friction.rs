//! Issue 14, first-hour friction: embedded scenarios by name (`braidworm
//! run prototype`, `braidworm scenarios`, `scenarios show NAME`).

mod support;

use braidworm::scenario::{EMBEDDED, PROTOTYPE_TOML, SEGMENTED_2D_TOML};
use support::cli::{braidworm, run_args, run_ok};
use support::files::{fresh_dir, read_json, temp_dir};

/// A short, fast run of a scenario: the segmented chain's wave at 3 m/s
/// has a period of a few frames, so 0.3 s holds a steady cycle.
const FAST: [&str; 6] = [
    "--set",
    "actuation.wave_speed=3.0",
    "--set",
    "solver.warmup_cycles=0",
    "--duration",
    "0.3",
];

#[test]
fn scenarios_lists_every_embedded_scenario_with_its_description() {
    let out = run_args(&["scenarios"]).ok();
    let lines: Vec<&str> = out.stdout.lines().collect();
    assert_eq!(lines.len(), EMBEDDED.len(), "{}", out.stdout);
    for ((name, text), line) in EMBEDDED.iter().zip(&lines) {
        let table: toml::Table = toml::from_str(text).unwrap();
        let description = table["description"].as_str().unwrap();
        assert!(
            line.starts_with(name) && line.ends_with(description),
            "{line:?}: {name} and {description:?} expected"
        );
    }
    assert!(out.stderr.is_empty(), "{}", out.stderr);
}

#[test]
fn scenarios_show_prints_the_toml_and_refuses_unknown_names() {
    let out = run_args(&["scenarios", "show", "prototype"]).ok();
    assert_eq!(out.stdout, PROTOTYPE_TOML);
    let out = run_args(&["scenarios", "show", "segmented_2d"]).ok();
    assert_eq!(out.stdout, SEGMENTED_2D_TOML);
    let refused = run_args(&["scenarios", "show", "protoype"]);
    let line = refused.refused();
    for (name, _) in EMBEDDED {
        assert!(line.contains(name), "{line}");
    }
    assert!(refused.stdout.is_empty());
}

#[test]
fn run_takes_an_embedded_name_and_an_unknown_name_exits_2_listing_the_names() {
    let out = temp_dir("by_name");
    let mut cmd = braidworm();
    cmd.args(["run", "segmented_2d", "--backend", "cpu", "--out"])
        .arg(&out)
        .args(FAST);
    run_ok(&mut cmd);
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["scenario"]["name"], "segmented_2d");

    let missing = temp_dir("unknown_name");
    let missing_s = missing.to_str().unwrap();
    for args in [
        vec!["run", "no_such_robot", "--out", missing_s],
        vec!["converge", "no_such_robot"],
        vec!["render", "no_such_robot", "--out", missing_s],
    ] {
        let result = run_args(&args);
        let line = result.refused();
        assert!(line.contains("\"no_such_robot\""), "{args:?}: {line}");
        for (name, _) in EMBEDDED {
            assert!(line.contains(name), "{args:?}: {line}");
        }
        assert!(!missing.exists(), "{args:?}: refused, yet --out was made");
    }
    // a path that does not exist stays a missing file
    let line = run_args(&["run", "no_such_robot.toml"])
        .refused()
        .to_string();
    assert!(line.contains("cannot read scenario"), "{line}");
}

#[test]
fn an_existing_file_wins_over_the_embedded_name() {
    // a file named `prototype` in the working folder holding the chain
    let dir = fresh_dir("file_wins");
    std::fs::write(dir.join("prototype"), SEGMENTED_2D_TOML).unwrap();
    let mut cmd = braidworm();
    cmd.current_dir(&dir)
        .args(["run", "prototype", "--backend", "cpu", "--out", "out"])
        .args(FAST);
    run_ok(&mut cmd);
    let summary = read_json(&dir.join("out/summary.json"));
    assert_eq!(summary["scenario"]["name"], "segmented_2d");
}

/// A two-variant sweep of the segmented chain, short and fast (see
/// [`FAST`]); its path.
fn small_sweep(name: &str) -> std::path::PathBuf {
    let dir = fresh_dir(name);
    let file = dir.join("waves.toml");
    std::fs::write(
        &file,
        "name = \"waves\"\nbase = \"segmented_2d\"\n[set]\nsolver.duration = 0.3\n\
         solver.warmup_cycles = 0\nactuation.wave_speed = 3.0\n[sweep]\nwaves = [2, 3]\n",
    )
    .unwrap();
    file
}

#[test]
fn sweep_set_and_duration_apply_to_the_base_before_the_swept_values() {
    let file = small_sweep("sweep_set");
    let dir = file.parent().unwrap();
    // --check: --duration replaces the file's [set] solver.duration
    let check = |extra: &[&str]| {
        let mut cmd = braidworm();
        cmd.arg("sweep")
            .arg(&file)
            .args(["--out", "unused", "--check"]);
        cmd.args(extra);
        run_ok(&mut cmd).stdout
    };
    assert!(check(&[]).contains("0.6 robot-s"), "{}", check(&[]));
    let longer = check(&["--duration", "0.5"]);
    assert!(longer.contains("1.0 robot-s"), "{longer}");
    assert_ne!(
        check(&["--set", "ground.mu_static=0.9"]),
        check(&[]),
        "the fingerprint includes --set"
    );

    // each row is the run of the same scenario with the same values
    let out = dir.join("out");
    let sets = ["--set", "mu_static=0.9", "--set", "ground.mu_kinetic=0.7"];
    run_ok(
        support::cli::sweep_cmd(&file, &out)
            .args(sets)
            .args(["--duration", "0.4"]),
    );
    let (header, rows) = support::files::read_csv_fields(&out.join("results.csv"));
    assert_eq!(rows.len(), 2);
    for (row, waves) in rows.iter().zip(["2", "3"]) {
        let run_out = dir.join(format!("run{waves}"));
        let mut cmd = braidworm();
        cmd.args(["run", "segmented_2d", "--backend", "cpu", "--out"])
            .arg(&run_out)
            .args(["--set", "ground.mu_static=0.9"])
            .args(["--set", "ground.mu_kinetic=0.7"])
            .args(["--set", &format!("actuation.waves={waves}")])
            .args(&FAST[..4])
            .args(["--duration", "0.4"]);
        run_ok(&mut cmd);
        let summary = read_json(&run_out.join("summary.json"));
        assert_eq!(summary["scenario"]["ground"]["mu_static"], 0.9);
        for metric in ["speed_m_per_s", "stride_per_cycle_m", "steady_cycles"] {
            let swept: f64 = row[support::files::column(&header, metric)]
                .parse()
                .unwrap();
            let single = summary["summary"][metric].as_f64().unwrap();
            assert!(
                (swept - single).abs() <= 1e-12 * single.abs(),
                "waves = {waves}: {metric} {swept} in the sweep, {single} in run"
            );
        }
    }
}

#[test]
fn sweep_set_of_a_swept_or_unknown_key_and_a_bad_duration_are_refused() {
    let file = small_sweep("sweep_set_refused");
    let out = file.parent().unwrap().join("out");
    let refused = |extra: &[&str]| {
        let r = support::cli::run(support::cli::sweep_cmd(&file, &out).args(extra));
        let line = r.refused().to_string();
        assert!(!out.exists(), "{extra:?}: refused, yet --out was made");
        line
    };
    let line = refused(&["--set", "actuation.waves=3"]);
    assert!(
        line.contains("--set actuation.waves=3") && line.contains("varies actuation.waves"),
        "{line}"
    );
    let line = refused(&["--set", "wave_sped=3"]);
    assert!(
        line.contains("did you mean `actuation.wave_speed`"),
        "{line}"
    );
    let line = refused(&["--set", "mu_static=-1"]);
    assert!(
        line.contains("--set mu_static=-1") && line.contains("[0, 10]"),
        "{line}"
    );
    let line = refused(&["--duration", "0.01"]);
    assert!(
        line.contains("--duration 0.01") && line.contains("solver.duration"),
        "{line}"
    );
    let line = refused(&["--duration", "-1"]);
    assert!(line.contains("--duration = -1"), "{line}");
    let line = refused(&["--set", "nothing"]);
    assert!(line.contains("KEY=VALUE"), "{line}");
}

#[test]
fn progress_steps_the_same_frames_in_chunks_and_counts_robot_seconds() {
    let scenario = support::scenarios::scenario(
        SEGMENTED_2D_TOML,
        &[
            ("actuation.wave_speed", "3.0"),
            ("solver.warmup_cycles", "0"),
        ],
    );
    let duration = 0.37;
    let mut whole = braidworm::sim::Simulation::from_scenario(&scenario).unwrap();
    whole.try_run_for(duration).unwrap();
    let mut chunked = braidworm::sim::Simulation::from_scenario(&scenario).unwrap();
    braidworm::progress::enable(true);
    let before = braidworm::progress::simulated_robot_seconds();
    let mut reports = Vec::new();
    braidworm::progress::run_for(&mut chunked, duration, |s| reports.push(s.time())).unwrap();
    let counted = braidworm::progress::simulated_robot_seconds() - before;
    braidworm::progress::enable(false);
    assert_eq!(
        reports.len(),
        37,
        "one report per frame of 0.01 s: {reports:?}"
    );
    assert!(reports.windows(2).all(|w| w[1] > w[0]));
    assert!((counted - chunked.time()).abs() < 1e-5, "{counted} robot-s");
    assert_eq!(whole.time(), chunked.time());
    assert_eq!(
        whole.samples, chunked.samples,
        "the same frames, bit for bit"
    );
    assert_eq!(whole.state.position, chunked.state.position);
}

#[test]
fn progress_stays_off_stderr_in_a_pipe_and_off_stdout() {
    // stderr is a pipe here: no bar, no progress lines
    let out = temp_dir("quiet_run");
    let mut cmd = braidworm();
    cmd.args(["run", "segmented_2d", "--backend", "cpu", "--out"])
        .arg(&out)
        .args(FAST);
    let run = run_ok(&mut cmd);
    assert!(run.stderr.is_empty(), "run: {:?}", run.stderr);
    assert!(!run.stdout.contains("ETA"), "{}", run.stdout);
    let converge = run_ok(
        braidworm()
            .args(["converge", "segmented_2d", "--backend", "cpu"])
            .args(FAST),
    );
    assert!(
        converge.stderr.is_empty(),
        "converge: {:?}",
        converge.stderr
    );
    // sweep: its one opening line (what runs, what is done) and nothing else
    let file = small_sweep("quiet_sweep");
    let sweep = run_ok(&mut support::cli::sweep_cmd(
        &file,
        &file.parent().unwrap().join("out"),
    ));
    let lines: Vec<&str> = sweep.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "sweep: {:?}", sweep.stderr);
    assert!(
        lines[0].contains("0 already done, 2 to run"),
        "{}",
        lines[0]
    );
}

#[test]
fn sweep_plots_as_svg_with_marked_values_whole_ticks_and_no_flat_inputs() {
    let file = small_sweep("plots");
    let out = file.parent().unwrap().join("out");
    run_ok(support::cli::sweep_cmd(&file, &out).args(["--plot-format", "svg"]));
    let plots = support::files::files_in(&out.join("plots"));
    assert!(plots.iter().all(|p| p.ends_with(".svg")), "{plots:?}");
    // the mass and the nodes do not depend on the number of waves
    for flat in [
        "mass_kg_vs_waves.svg",
        "nodes_vs_waves.svg",
        "body_length_m_vs_waves.svg",
    ] {
        assert!(!plots.iter().any(|p| p == flat), "{flat} drawn: {plots:?}");
    }
    let svg = support::files::read_text(&out.join("plots/speed_m_per_s_vs_waves.svg"));
    assert!(svg.starts_with("<svg"), "not an SVG");
    assert_eq!(
        svg.matches("<circle").count(),
        2 + 1,
        "two values and the legend's"
    );
    // waves 2 and 3: whole-number ticks only (plotters writes a text
    // element's content on its own line)
    let label = |l: &str| svg.contains(&format!("\n{l}\n</text>"));
    assert!(label("2") && label("3"));
    for fraction in ["2.2", "2.5", "2.8"] {
        assert!(!label(fraction), "tick {fraction}");
    }
}
