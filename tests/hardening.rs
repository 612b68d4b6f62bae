//! Issue 14: bad input that used to run (or panic) is refused with exit
//! code 2 and one line naming the key, the value and the allowed range;
//! output to a closed pipe is no panic; a run whose robot failed exits 3.

mod support;

use support::cli::run_args;
use support::files::temp_dir;

/// `braidworm run ARGS` (CPU backend), refused: the one stderr line, after
/// checking that no output folder was made.
fn refused_run_args(extra: &[&str]) -> String {
    let out = temp_dir("refused");
    let out_s = out.to_str().unwrap();
    let mut args = vec!["run", "--backend", "cpu", "--out", out_s];
    args.extend_from_slice(extra);
    let line = run_args(&args).refused().to_string();
    assert!(!out.exists(), "{extra:?}: refused, yet {out_s} was made");
    line
}

/// [`refused_run_args`] of the prototype with `--set` overrides.
fn refused_run(sets: &[&str]) -> String {
    let mut args = Vec::new();
    for s in sets {
        args.push("--set");
        args.push(*s);
    }
    refused_run_args(&args)
}

#[test]
fn damping_and_warmup_cycles_are_range_checked() {
    for value in ["nan", "-inf", "inf", "-50", "1e5"] {
        let line = refused_run(&[&format!("solver.damping={value}")]);
        assert!(
            line.contains("solver.damping") && line.contains("[0, 10000]") && line.contains("1/s"),
            "{value}: {line}"
        );
    }
    let line = refused_run(&["solver.warmup_cycles=1000"]);
    assert!(
        line.contains("solver.warmup_cycles") && line.contains("1000") && line.contains("0..=100"),
        "{line}"
    );
}

/// A scenario file in a fresh folder: its path.
fn scenario_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = support::files::fresh_dir(name);
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn actuator_settings_outside_the_body_are_refused_not_clamped() {
    // The prototype: 10 actuators on its rings.
    let line = refused_run(&["actuation.actuators=1000"]);
    assert!(
        line.contains("actuation.actuators = 1000")
            && line.contains("1..=")
            && line.contains("rings"),
        "{line}"
    );
    for (set, ring) in [
        ("actuation.failed_actuators=[99]", "99"),
        ("actuation.failed_actuators=[10]", "10"),
    ] {
        let line = refused_run(&[set]);
        assert!(
            line.contains("actuation.failed_actuators")
                && line.contains(&format!("actuator {ring} is out of range"))
                && line.contains("0..=9")
                && line.contains("10 actuators"),
            "{set}: {line}"
        );
    }
    let line = refused_run(&["actuation.actuator_rings=[0, 500]"]);
    assert!(
        line.contains("actuation.actuator_rings = [0, 500]")
            && line.contains("ring 500 is out of range")
            && line.contains("rings"),
        "{line}"
    );
    let line = refused_run(&["actuation.actuator_rings=[3, 3, 5]"]);
    assert!(
        line.contains("actuation.actuator_rings = [3, 3, 5]")
            && line.contains("ring 3 is given twice"),
        "{line}"
    );
    // With explicit rings, failed actuators count those rings.
    let line = refused_run(&[
        "actuation.actuator_rings=[3, 5]",
        "actuation.failed_actuators=[2]",
    ]);
    assert!(
        line.contains("0..=1") && line.contains("2 actuators"),
        "{line}"
    );

    // The planar chain: one actuator per cell.
    let chain = scenario_file("chain", braidworm::scenario::SEGMENTED_2D_TOML);
    let chain_s = chain.to_str().unwrap();
    let line = refused_run_args(&[chain_s, "--set", "actuation.actuators=50"]);
    assert!(
        line.contains("actuation.actuators = 50") && line.contains("10..=10"),
        "{line}"
    );
    let line = refused_run_args(&[chain_s, "--set", "actuation.failed_actuators=[10]"]);
    assert!(line.contains("actuation.failed_actuators"), "{line}");
    let line = refused_run_args(&[chain_s, "--set", "actuation.actuator_rings=[1, 2]"]);
    assert!(line.contains("actuation.actuator_rings"), "{line}");
}

#[test]
fn kinematics_q_beyond_the_mean_strain_is_refused() {
    let out = temp_dir("q");
    let out_s = out.to_str().unwrap();
    let args = |q: &'static str| {
        vec![
            "analytic",
            "kinematics",
            "--alpha-deg",
            "60",
            "--contraction",
            "0.1",
            "--waves",
            "2",
            "--wave-speed",
            "0.05",
            "--q",
            q,
            "--out",
            out_s,
        ]
    };
    for q in ["2", "0.5"] {
        let line = run_args(&args(q)).refused().to_string();
        assert!(
            line.contains(&format!("--q = {q}"))
                && line.contains("<eps> =")
                && line.contains("slip"),
            "{q}: {line}"
        );
        assert!(!out.exists(), "--q {q}: {out_s} was made");
    }
    run_args(&args("0.05")).ok();
}

#[test]
fn an_empty_sweep_file_is_refused() {
    for (name, text) in [
        ("empty", ""),
        ("blank", "\n# nothing here\n"),
        ("named", "name = \"nothing\"\n"),
        ("no-lists", "name = \"nothing\"\n[sweep]\n"),
    ] {
        let dir = support::files::fresh_dir(name);
        let file = dir.join("s.toml");
        std::fs::write(&file, text).unwrap();
        let out = dir.join("out");
        let run = support::cli::run(&mut support::cli::sweep_cmd(&file, &out));
        let line = run.refused();
        assert!(
            line.contains("s.toml") && line.contains("[sweep]") && line.contains("base"),
            "{name}: {line}"
        );
        assert!(!out.exists(), "{name}: refused, yet --out was made");
    }
}

/// Runs `braidworm ARGS` with its standard output a pipe whose reading end
/// is closed before the command starts (as `| head -1` soon is): every
/// write to stdout meets EPIPE.
fn run_into_closed_pipe(args: &[&str]) -> support::cli::Run {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let mut cmd = support::cli::braidworm();
    cmd.args(args).stdout(writer);
    support::cli::run(&mut cmd)
}

#[test]
fn a_closed_stdout_pipe_is_no_panic_and_run_still_writes_its_folder() {
    let dir = support::files::fresh_dir("pipe");
    let cam = dir.join("cam");
    let cam_s = cam.to_str().unwrap();
    for args in [
        vec!["info", "--json"],
        vec!["info"],
        vec!["analytic", "cam", "--arm-ratios", "0.3,0.6", "--out", cam_s],
    ] {
        let run = run_into_closed_pipe(&args);
        assert_eq!(
            run.code(),
            Some(0),
            "{args:?} into a closed pipe\nstderr:\n{}",
            run.stderr
        );
        assert!(!run.stderr.contains("panicked"), "{args:?}: {}", run.stderr);
    }
    assert_eq!(
        support::files::files_in(&cam),
        [
            "fig11_cam_waveforms.csv",
            "fig11_cam_waveforms.png",
            "fig11_cam_waveforms.svg"
        ]
    );

    // `run` goes on and writes its folder completely.
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let run = run_into_closed_pipe(&[
        "run",
        "--backend",
        "cpu",
        "--set",
        "actuation.wave_speed=1.5",
        "--duration",
        "0.5",
        "--out",
        out_s,
    ]);
    assert_eq!(
        run.code(),
        Some(0),
        "run into a closed pipe\nstderr:\n{}",
        run.stderr
    );
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
    assert_eq!(
        support::files::files_in(&out),
        ["summary.json", "timeseries.csv"]
    );
    let summary = support::files::read_json(&out.join("summary.json"));
    assert!(summary["summary"]["steady_cycles"].as_u64().unwrap() >= 1);
    let (_, rows) = support::files::read_csv_numbers(&out.join("timeseries.csv"));
    assert_eq!(rows.len(), 50, "one row per frame of 0.01 s");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The lower end of the first `allowed range [lo, ...` of a message.
fn lower_end(line: &str) -> f64 {
    let start = line.find("allowed range [").unwrap() + "allowed range [".len();
    let end = start + line[start..].find(',').unwrap();
    line[start..end].parse().unwrap()
}

#[test]
fn runs_too_short_for_a_steady_cycle_are_refused_up_front() {
    // The prototype's cycle is 2.018 s; one warm-up cycle and one steady
    // cycle take 404 frames of 0.01 s.
    for d in ["2", "0.001", "4.02"] {
        let line = refused_run_args(&["--duration", d]);
        assert!(
            line.contains(&format!("--duration = {d} ")) && line.contains("[4.04, "),
            "{d}: {line}"
        );
        assert!(line.contains("warm-up") && line.contains("2.018"), "{line}");
    }
    let line = refused_run(&["solver.duration=2"]);
    assert!(
        line.contains("solver.duration = 2") && line.contains("[4.04, "),
        "{line}"
    );
    // More warm-up cycles need more time: 4 + 1 cycles > 8.5 s.
    let line = refused_run(&["solver.warmup_cycles=4"]);
    assert!(
        line.contains("solver.duration = 8.5")
            && line.contains("solver.warmup_cycles = 4 warm-up cycles")
            && line.contains("[10.1, "),
        "{line}"
    );

    // The minimum the message gives is enough: one steady cycle.
    let fast = ["--set", "actuation.wave_speed=1.5"];
    let mut args = fast.to_vec();
    args.extend(["--duration", "0.3"]);
    let min = lower_end(&refused_run_args(&args));
    let out = support::files::fresh_dir("shortest");
    let min_s = min.to_string();
    let mut args = vec!["run", "--backend", "cpu", "--out", out.to_str().unwrap()];
    args.extend(fast);
    args.extend(["--duration", &min_s]);
    run_args(&args).ok();
    let summary = support::files::read_json(&out.join("summary.json"));
    assert_eq!(summary["summary"]["warmup_cycles"], 1);
    assert_eq!(summary["summary"]["steady_cycles"], 1);
    let _ = std::fs::remove_dir_all(&out);

    // A sweep: every variant is checked before anything runs.
    let dir = support::files::fresh_dir("short-sweep");
    let file = dir.join("short.toml");
    std::fs::write(
        &file,
        "base = \"segmented_2d\"\n[set]\nsolver.duration = 10.0\n[sweep]\n\
         wave_speed = [0.15, 0.05]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let run = support::cli::run(&mut support::cli::sweep_cmd(&file, &out));
    let line = run.refused();
    assert!(
        line.contains("variant 1")
            && line.contains("wave_speed = 0.05")
            && line.contains("solver.duration = 10")
            && line.contains("warm-up"),
        "{line}"
    );
    assert!(!out.exists(), "refused, yet --out was made");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn results_json_floats_survive_a_round_trip() {
    // `merge` parses each shard's results.json and writes it again: with
    // serde_json's default (fast, inexact) float parsing the last digit of
    // a figure could change, and the merged file differ from the unsharded
    // one (hidden while too-short runs reported zeros).
    for text in [
        "1.9012205417917702",
        "0.9211861374407585",
        "46.77272586473756",
    ] {
        let v: serde_json::Value = serde_json::from_str(text).unwrap();
        assert_eq!(serde_json::to_string(&v).unwrap(), text);
    }
}

#[test]
fn a_failed_robot_exits_with_code_3_and_its_outputs_written() {
    let dir = support::files::fresh_dir("failed");
    // A strand of rubber-band stiffness (E = 1 kPa) overstretches at once.
    let out = dir.join("run");
    let run = run_args(&[
        "run",
        "--backend",
        "cpu",
        "--set",
        "material.youngs_modulus=1e3",
        "--set",
        "actuation.wave_speed=1.5",
        "--duration",
        "0.5",
        "--out",
        out.to_str().unwrap(),
    ])
    .robot_failed();
    assert!(run.stdout.contains("FAILED"), "{}", run.stdout);
    assert!(
        run.stderr.contains("health FAILED") && run.stderr.contains("exit code 3"),
        "{}",
        run.stderr
    );
    assert_eq!(
        support::files::files_in(&out),
        ["summary.json", "timeseries.csv"]
    );
    let summary = support::files::read_json(&out.join("summary.json"));
    assert!(summary["summary"]["failure"]["check"].is_string());

    // A sweep with one failing variant of two: every row written, exit 3.
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "base = \"segmented_2d\"\n[set]\nsolver.duration = 0.5\nsolver.warmup_cycles = 0\n\
         actuation.wave_speed = 3.0\n[sweep]\nyoungs_modulus = [2.0e9, 1.0e3]\n",
    )
    .unwrap();
    let sweep_out = dir.join("sweep");
    let run = support::cli::run_robot_failed(&mut support::cli::sweep_cmd(&file, &sweep_out));
    assert!(run.stderr.contains("1 of 2 variants"), "{}", run.stderr);
    let (_, rows) = support::files::read_csv_fields(&sweep_out.join("results.csv"));
    assert_eq!(rows.len(), 2);
    // Rerun: nothing to do, the failure still stands.
    support::cli::run_robot_failed(&mut support::cli::sweep_cmd(&file, &sweep_out));
    // Healthy variants only: 0.
    std::fs::write(
        &file,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace(", 1.0e3", ""),
    )
    .unwrap();
    support::cli::run_ok(&mut support::cli::sweep_cmd(&file, &dir.join("healthy")));

    // Documented in --help.
    let help = run_args(&["--help"]).ok().stdout;
    assert!(
        help.contains("Exit codes") && help.contains("3  run, sweep"),
        "{help}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 14.9: a refused `--snapshot` (run) or `--video` (render) leaves no
/// output folder behind: every check comes before the folder is made.
#[test]
fn refused_snapshot_and_video_paths_make_no_output_folder() {
    let line = refused_run_args(&["--snapshot", "final.jpg"]);
    assert!(line.contains("--snapshot"), "{line}");
    let out = temp_dir("refused-video");
    let out_s = out.to_str().unwrap();
    let run = run_args(&[
        "render",
        "--out",
        out_s,
        "--video",
        "x.avi",
        "--duration",
        "0.1",
    ]);
    let line = run.refused().to_string();
    assert!(line.contains("avi") || line.contains("--video"), "{line}");
    assert!(
        !out.exists(),
        "render refused --video x.avi, yet {out_s} was made"
    );
}

/// Issue 14.7: a value of the wrong type names its key, the value, the
/// type expected and the allowed range (not serde's bare `invalid type:
/// string "abc", expected f64` or "did not match any variant of untagged
/// enum ActuatorCount"); a key with two limits reports one range.
#[test]
fn wrong_types_and_ranges_name_key_value_and_allowed_values() {
    let line = refused_run(&["actuation.waves=abc"]);
    assert!(
        line.contains("actuation.waves = \"abc\"")
            && line.contains("expected a number")
            && line.contains("(0, 100]"),
        "{line}"
    );
    let line = refused_run(&["geometry.strands_per_family=abc"]);
    assert!(
        line.contains("geometry.strands_per_family = \"abc\"")
            && line.contains("expected a whole number")
            && line.contains("3..=64"),
        "{line}"
    );
    for value in ["-1", "2.5"] {
        let line = refused_run(&[&format!("actuation.actuators={value}")]);
        assert!(
            line.contains(&format!("actuation.actuators = {value}:"))
                && line.contains("1..")
                && line.contains("\"every_ring\"")
                && !line.contains("untagged")
                && !line.contains("did not match"),
            "{value}: {line}"
        );
    }
    // the value given, and the range that is accepted (-89 is)
    let line = refused_run(&["ground.incline_deg=-90"]);
    assert!(
        line.contains("ground.incline_deg = -90:") && line.contains("[-89, 89]"),
        "{line}"
    );
    // above one row's limit, below the other's: one allowed range
    for value in ["200", "5", "0"] {
        let line = refused_run(&[&format!("geometry.alpha_deg={value}")]);
        assert!(
            line.contains(&format!("geometry.alpha_deg = {value}:"))
                && line.contains("allowed range [10, 179]"),
            "{value}: {line}"
        );
    }

    // in a sweep file: the key, the value, where it is
    let dir = support::files::fresh_dir("types");
    for (name, text, want) in [
        (
            "swept",
            "base = \"prototype\"\n[sweep]\nwaves = [\"abc\", 2]\n",
            "actuation.waves = \"abc\": expected a number",
        ),
        (
            "set",
            "base = \"prototype\"\n[set]\nactuators = 2.5\n[sweep]\nwaves = [1, 2]\n",
            "actuation.actuators = 2.5:",
        ),
    ] {
        let file = dir.join(format!("{name}.toml"));
        std::fs::write(&file, text).unwrap();
        let out = dir.join(name);
        let run = support::cli::run(&mut support::cli::sweep_cmd(&file, &out));
        let line = run.refused();
        assert!(
            line.contains(want) && line.contains(&format!("{name}.toml:")),
            "{name}: {line}"
        );
        assert!(!out.exists());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 14.8: a `[geometry]` key of the other kind of body is refused,
/// naming the key, its value and the kind it belongs to.
#[test]
fn geometry_keys_of_the_other_body_kind_are_refused() {
    for set in ["geometry.d=-1", "geometry.d=0.3", "geometry.cells=12"] {
        let (key, value) = set.split_once('=').unwrap();
        let line = refused_run(&[set]);
        assert!(
            line.contains(&format!("{key} = {value}:"))
                && line.contains("planar_chain")
                && line.contains("other kind")
                && line.contains("braided_cylinder"),
            "{set}: {line}"
        );
    }
    let chain = scenario_file("chain-kind", braidworm::scenario::SEGMENTED_2D_TOML);
    let line = refused_run_args(&[chain.to_str().unwrap(), "--set", "geometry.rest_radius=0.1"]);
    assert!(
        line.contains("geometry.rest_radius = 0.1:")
            && line.contains("\"braided_cylinder\"")
            && line.contains("other kind"),
        "{line}"
    );
    // in a sweep: located at the swept value
    let dir = support::files::fresh_dir("kind-sweep");
    let file = dir.join("d.toml");
    std::fs::write(&file, "base = \"prototype\"\n[sweep]\nd = [0.1, 0.2]\n").unwrap();
    let out = dir.join("out");
    let run = support::cli::run(&mut support::cli::sweep_cmd(&file, &out));
    let line = run.refused();
    assert!(
        line.contains("d.toml:3:")
            && line.contains("geometry.d = 0.1:")
            && line.contains("other kind"),
        "{line}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 14.7: a sweep's `--out` error comes before anything the backend
/// says (`--backend auto` warns when it falls back to the CPU), and a shard
/// with nothing to run reports 0.0 robot-s, not -0.0.
#[test]
fn sweep_out_errors_come_first_and_empty_shards_have_no_negative_zero() {
    let friction = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/sweeps/friction.toml");
    // 6 variants: shard 7/10 has none
    let run = run_args(&[
        "sweep",
        friction,
        "--out",
        "/nonexistent",
        "--check",
        "--shard",
        "7/10",
    ])
    .ok();
    assert!(
        run.stdout.contains("0 to run here, 0.0 robot-s") && !run.stdout.contains("-0.0"),
        "{}",
        run.stdout
    );
    if std::path::Path::new("/proc/self").exists() {
        // (nothing can be made in /proc, whoever runs the test)
        let mut cmd = support::cli::braidworm();
        cmd.args([
            "sweep",
            friction,
            "--backend",
            "auto",
            "--out",
            "/proc/braidworm-test/out",
        ]);
        let run = support::cli::run(&mut cmd);
        let line = run.refused();
        assert!(
            line.contains("--out") && line.contains("/proc/braidworm-test/out"),
            "{line}"
        );
    }
}
