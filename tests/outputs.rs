//! Issue 14: output folders. A failed write leaves the folder's earlier
//! outputs as they were (14.4); temporary files of killed runs are removed,
//! those of live ones kept; a folder is locked by the command writing it,
//! so a second sweep (or a shard sharing the folder) is refused naming the
//! folder and the other process (14.5); a robot that failed is no longer
//! stepped and a run whose robots all failed stops (14.10); the outputs
//! record the braidworm version and git revision, a sweep's `[set]` and
//! base, and `timeseries.csv` holds no rounding noise or `-0`.

mod support;

use braidworm::output::{lock_dir, LOCK_FILE};
use std::path::Path;
use std::process::Stdio;
use support::cli::{run, run_args, sweep_cmd};
use support::files::{assert_no_hidden_files, files_in, fresh_dir, read_json, read_text};

/// A fast `braidworm run` of the prototype (a 1.5 m/s wave: 0.2 s
/// cycles; 0.5 s) into `out`, with `extra` arguments.
fn fast_run(out: &Path, extra: &[&str]) -> support::cli::Run {
    let out_s = out.to_str().unwrap();
    let mut args = vec![
        "run",
        "--backend",
        "cpu",
        "--set",
        "actuation.wave_speed=1.5",
        "--duration",
        "0.5",
        "--out",
        out_s,
    ];
    args.extend_from_slice(extra);
    run_args(&args)
}

/// The id of a process that has ended (and been reaped).
fn dead_pid() -> u32 {
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let pid = child.id();
    child.wait().unwrap();
    pid
}

#[test]
fn a_failed_write_leaves_the_earlier_outputs_intact() {
    let dir = fresh_dir("failed-write");
    let out = dir.join("run");
    std::fs::create_dir_all(&out).unwrap();
    // an earlier run's summary, and a timeseries.csv that cannot be
    // replaced (a folder in its place: the rename fails, as a full disk
    // fails the write)
    std::fs::write(out.join("summary.json"), "{\"old\": true}\n").unwrap();
    std::fs::create_dir_all(out.join("timeseries.csv").join("x")).unwrap();
    let run = fast_run(&out, &[]);
    assert_eq!(run.code(), Some(1), "{}\n{}", run.stdout, run.stderr);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {:?}", run.stderr);
    assert!(lines[0].contains("timeseries.csv"), "{}", lines[0]);
    // the cause once, not "...: Is a directory (os error 21): Is a directory (os error 21)"
    assert_eq!(lines[0].matches("os error").count(), 1, "{}", lines[0]);
    assert_eq!(
        read_text(&out.join("summary.json")),
        "{\"old\": true}\n",
        "the earlier summary.json must stay beside the earlier timeseries"
    );
    assert_no_hidden_files(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn temporaries_of_killed_runs_are_removed_and_those_of_live_ones_kept() {
    let dir = fresh_dir("stale");
    let out = dir.join("run");
    std::fs::create_dir_all(&out).unwrap();
    let dead = dead_pid();
    let live = std::process::id();
    let stale = [
        // as braidworm names them now (tempfile's random part) ...
        format!(".timeseries.csv.tmp-{dead}.Ab3xYz"),
        format!(".final.png.tmp-{dead}.q9Rst0.png"),
        // ... and as it did before
        format!(".summary.json.tmp-{dead}"),
        format!(".final.png.tmp-{dead}.png"),
    ];
    let kept = format!(".summary.json.tmp-{live}");
    for name in stale.iter().chain([&kept]) {
        std::fs::write(out.join(name), "half").unwrap();
    }
    fast_run(&out, &[]).ok();
    assert_eq!(
        files_in(&out),
        [kept.as_str(), "summary.json", "timeseries.csv"],
        "the dead process's temporaries go, the live one's stay"
    );
    // a sweep cleans its folder the same way
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "base = \"segmented_2d\"\n[set]\nsolver.duration = 0.5\nsolver.warmup_cycles = 0\n\
         actuation.wave_speed = 3.0\n[sweep]\nwaves = [1, 2]\n",
    )
    .unwrap();
    let sweep_out = dir.join("sweep");
    std::fs::create_dir_all(&sweep_out).unwrap();
    std::fs::write(sweep_out.join(format!(".results.csv.tmp-{dead}")), "x").unwrap();
    std::fs::write(sweep_out.join(format!(".results.json.tmp-{live}")), "x").unwrap();
    support::cli::run_ok(&mut sweep_cmd(&file, &sweep_out));
    assert_eq!(
        files_in(&sweep_out),
        [
            format!(".results.json.tmp-{live}").as_str(),
            "results.csv",
            "results.json"
        ]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A sweep file of quick variants of the planar chain, one per wave count.
fn tiny_sweep(dir: &Path, name: &str, waves: &[u32]) -> std::path::PathBuf {
    let file = dir.join(format!("{name}.toml"));
    let list: Vec<String> = waves.iter().map(|w| w.to_string()).collect();
    std::fs::write(
        &file,
        format!(
            "name = \"{name}\"\nbase = \"segmented_2d\"\n[set]\nsolver.duration = 0.5\n\
             solver.warmup_cycles = 0\nactuation.wave_speed = 3.0\n[sweep]\nwaves = [{}]\n",
            list.join(", ")
        ),
    )
    .unwrap();
    file
}

#[test]
fn a_folder_in_use_is_refused_naming_it_and_the_other_process() {
    let dir = fresh_dir("locked");
    let file = tiny_sweep(&dir, "tiny", &[1, 2, 3, 4]);
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let out_s = out.display().to_string();
    let pid = std::process::id();

    // Another process holds the folder: sweep, shards and run are refused.
    let lock = lock_dir(&out).unwrap();
    let shards: [&[&str]; 3] = [&[], &["--shard", "0/2"], &["--shard", "1/2"]];
    for extra in shards {
        let run = run(sweep_cmd(&file, &out).args(extra));
        let line = run.refused();
        assert!(
            line.contains(&out_s) && line.contains(&format!("pid {pid}")) && line.contains("--out"),
            "{extra:?}: {line}"
        );
    }
    let line = fast_run(&out, &[]).refused().to_string();
    assert!(
        line.contains(&out_s) && line.contains(&format!("pid {pid}")),
        "{line}"
    );
    assert_eq!(files_in(&out), [LOCK_FILE], "nothing was written");
    drop(lock);
    assert_eq!(
        files_in(&out),
        Vec::<String>::new(),
        "unlocked, the lock file goes"
    );

    // Two shards one after the other on one folder: the second is refused
    // (it would mix the shards' rows), not silently merged.
    support::cli::run_ok(sweep_cmd(&file, &out).args(["--shard", "0/2"]));
    let run = run(sweep_cmd(&file, &out).args(["--shard", "1/2"]));
    let line = run.refused();
    assert!(
        line.contains("shard 0/2") && line.contains("own --out folder"),
        "{line}"
    );
    let (_, rows) = support::files::read_csv_fields(&out.join("results.csv"));
    assert_eq!(rows.len(), 2, "shard 0/2's rows, untouched");
    assert_no_hidden_files(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_sweep_on_a_running_sweeps_folder_is_refused_and_a_killed_ones_lock_is_taken_over() {
    let dir = fresh_dir("two-sweeps");
    // Two prototype variants of 8.5 s: several seconds of work.
    let file = dir.join("slow.toml");
    std::fs::write(&file, "base = \"prototype\"\n[sweep]\nwaves = [2, 3]\n").unwrap();
    let out = dir.join("out");
    let mut first = sweep_cmd(&file, &out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let lock_file = out.join(LOCK_FILE);
    let started = std::time::Instant::now();
    while std::fs::read_to_string(&lock_file).map_or(true, |t| t.is_empty()) {
        assert!(
            started.elapsed().as_secs() < 120,
            "the first sweep never locked its folder"
        );
        assert!(first.try_wait().unwrap().is_none(), "the first sweep ended");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = run(&mut sweep_cmd(&file, &out));
    let line = second.refused().to_string();
    let killed = first.try_wait().unwrap().is_none();
    // (killed by its handle: this test started it)
    let _ = first.kill();
    let _ = first.wait();
    assert!(
        killed,
        "the first sweep ended before the second was refused"
    );
    assert!(
        line.contains(&out.display().to_string()) && line.contains(&format!("pid {}", first.id())),
        "{line}"
    );
    // Killed, it left its lock file (and maybe temporaries); the next
    // sweep on the folder takes it over and cleans up.
    assert!(lock_file.exists());
    std::fs::write(out.join(format!(".results.csv.tmp-{}", dead_pid())), "x").unwrap();
    support::cli::run_ok(sweep_cmd(&file, &out).args(["--max-variants", "0"]));
    assert_no_hidden_files(&out);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_robot_stops_being_stepped() {
    // The run: stopped at the failure, which it reports.
    let dir = fresh_dir("stops");
    let out = dir.join("run");
    let run = fast_run(&out, &["--set", "material.youngs_modulus=1e3"]).robot_failed();
    assert!(
        run.stdout.contains("stopped: the robot failed"),
        "{}",
        run.stdout
    );
    let summary = read_json(&out.join("summary.json"));
    let failed_at = summary["summary"]["failure"]["time"].as_f64().unwrap();
    let simulated = summary["simulated_s"].as_f64().unwrap();
    assert!(
        failed_at < 0.5 && (simulated - failed_at).abs() < 1e-9,
        "{summary}"
    );
    let (_, rows) = support::files::read_csv_numbers(&out.join("timeseries.csv"));
    assert_eq!(
        rows.len(),
        (failed_at / 0.01).round() as usize,
        "frames up to the failure, not 50"
    );

    // A batch: the failed robot is frozen, the healthy one goes on with
    // the same bits as on its own; once all failed, stepping stops.
    use braidworm::scenario::SEGMENTED_2D_TOML;
    use braidworm::sim::Simulation;
    use support::scenarios::{model_of, models, scenario};
    let fast = [
        ("actuation.wave_speed", "3.0"),
        ("solver.warmup_cycles", "0"),
    ];
    let healthy = scenario(SEGMENTED_2D_TOML, &fast);
    let mut weak = fast.to_vec();
    weak.push(("material.youngs_modulus", "1e3"));
    let failing = scenario(SEGMENTED_2D_TOML, &weak);
    let (h, substeps) = (healthy.substep(), healthy.substeps_per_frame());
    let mut sim = Simulation::new(models(&[failing.clone(), healthy.clone()]), h, substeps);
    sim.threads = 1;
    sim.run_for(0.5);
    assert!(sim.failed[0] && !sim.failed[1]);
    let kept = sim.samples[0].len();
    assert!(kept < 50, "{kept} frames of the failed robot");
    assert_eq!(sim.samples[1].len(), 50);
    let nodes = sim.model.robots[0].nodes();
    let frozen = sim.state.position[nodes.clone()].to_vec();
    sim.run_for(0.1);
    assert_eq!(
        sim.state.position[nodes].to_vec(),
        frozen,
        "no longer stepped"
    );
    assert_eq!(sim.samples[0].len(), kept, "no longer recorded");
    let mut alone = Simulation::new(model_of(&healthy), h, substeps);
    alone.run_for(0.6);
    let bits = |s: &[braidworm::metrics::FrameSample]| {
        s.iter()
            .map(|f| f.com.map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&sim.samples[1]), bits(&alone.samples[0]));

    let mut all = Simulation::new(models(&[failing.clone(), failing]), h, substeps);
    all.run_for(10.0);
    assert!(all.all_failed());
    assert!(all.time() < 0.5, "stopped at {} s, not 10 s", all.time());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn outputs_record_version_revision_set_and_base_and_round_their_numbers() {
    let dir = fresh_dir("records");
    let out = dir.join("run");
    fast_run(&out, &[]).ok();
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["braidworm_version"], env!("CARGO_PKG_VERSION"));
    let revision = summary["git_revision"].as_str().unwrap();
    assert!(
        revision == "unknown" || revision.len() >= 40,
        "a commit hash or unknown: {revision}"
    );
    assert_eq!(revision, braidworm::GIT_REVISION);
    let version = run_args(&["--version"]).ok().stdout;
    assert!(version.contains(revision), "{version}");

    // timeseries.csv: no rounding noise in exponent form, no -0
    let text = read_text(&out.join("timeseries.csv"));
    for (i, line) in text.lines().enumerate().skip(1) {
        for cell in line.split(',') {
            assert!(
                cell != "-0" && !cell.contains(['e', 'E']) && cell.len() <= 20,
                "line {}: {cell}",
                i + 1
            );
            let v: f64 = cell.parse().unwrap();
            assert!(
                !(v == 0.0 && cell.starts_with('-')),
                "line {}: {cell}",
                i + 1
            );
        }
    }
    // results.json: version, revision, base and [set]
    let file = dir.join("s.toml");
    std::fs::write(
        &file,
        "base = \"segmented_2d\"\n[set]\nsolver.duration = 0.5\nsolver.warmup_cycles = 0\n\
         wave_speed = 3.0\n[sweep]\nwaves = [1, 2]\n",
    )
    .unwrap();
    let sweep_out = dir.join("sweep");
    support::cli::run_ok(&mut sweep_cmd(&file, &sweep_out));
    let results = read_json(&sweep_out.join("results.json"));
    let meta = &results["sweep"];
    assert_eq!(meta["braidworm_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(meta["git_revision"], braidworm::GIT_REVISION);
    assert_eq!(meta["set"]["solver.duration"], 0.5);
    assert_eq!(meta["set"]["actuation.wave_speed"], 3.0);
    assert_eq!(meta["set"]["solver.warmup_cycles"], 0);
    assert_eq!(meta["base"]["source"], "embedded segmented_2d");
    assert_eq!(meta["base"]["scenario"]["geometry"]["kind"], "planar_chain");
    assert_eq!(
        meta["base"]["scenario"]["actuation"]["wave_speed"], 0.15,
        "the base as given, before [set]"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- Issue 14, records: one CSV dialect (the `csv` crate) for every table.

use braidworm::metrics::{timeseries, Failure, FrameSample};
use braidworm::output::table::{self, Table};
use braidworm::plot::{charts_csv, LineChart, Series};
use braidworm::sweep::results::{read_existing, write_results};
use braidworm::sweep::{ResultRow, Sweep, METRICS};

/// Text no CSV writer may garble: commas, quotes, line breaks (LF and
/// CRLF), leading space.
const AWKWARD: [&str; 5] = [
    "a, b",
    "say \"hi\"",
    "two\nlines",
    " leading space",
    "cr\r\nlf",
];

/// `text` is what the dialect writes for the records it reads as.
#[track_caller]
fn assert_in_the_dialect(text: &str) {
    let records = table::parse(text).unwrap();
    let mut again = Table::new(&records[0]).unwrap();
    for r in &records[1..] {
        again.row(r).unwrap();
    }
    assert_eq!(again.finish(), text, "not the one CSV dialect");
}

/// The same number, NaN equal to NaN.
fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

#[test]
fn results_csv_round_trips_awkward_text_and_nan_through_resume_and_merge() {
    let sweep = Sweep::from_toml_str(
        "name = \"awkward\"\nbase = \"segmented_2d\"\n[sweep]\nwaves = [1, 2, 3, 1, 2]\n",
        "awkward.toml",
        Path::new("."),
    )
    .unwrap();
    let rows: Vec<ResultRow> = sweep
        .variants
        .iter()
        .enumerate()
        .map(|(i, v)| ResultRow {
            id: v.id,
            repeat: v.repeat,
            fingerprint: v.fingerprint.clone(),
            metrics: METRICS
                .iter()
                .enumerate()
                .map(|(j, m)| match (j + i) % 3 {
                    _ if m.integer => Some(j as f64),
                    0 => Some(f64::NAN),
                    1 => Some(0.1 + 0.2 * i as f64 - 1e-20),
                    _ => None,
                })
                .collect(),
            relative_errors: Vec::new(),
            failure: (i % 2 == 0).then(|| Failure {
                check: AWKWARD[i].to_string(),
                time: 0.25 * i as f64,
                detail: AWKWARD[(i + 1) % AWKWARD.len()].to_string(),
            }),
            backend: AWKWARD[(i + 2) % AWKWARD.len()].to_string(),
        })
        .collect();
    let dir = support::files::fresh_dir("csv-results-awkward");
    write_results(&dir, &sweep, &rows, None).unwrap();
    let text = read_text(&dir.join("results.csv"));
    assert_in_the_dialect(&text);
    let back = read_existing(&dir, &sweep, None).unwrap();
    assert_eq!(back.len(), rows.len());
    for (a, b) in rows.iter().zip(&back) {
        assert_eq!(
            (a.id, a.repeat, &a.fingerprint),
            (b.id, b.repeat, &b.fingerprint)
        );
        assert_eq!(a.backend, b.backend);
        assert_eq!(a.failure.is_some(), b.failure.is_some());
        if let (Some(fa), Some(fb)) = (&a.failure, &b.failure) {
            assert_eq!((&fa.check, &fa.detail), (&fb.check, &fb.detail));
            assert!(same(fa.time, fb.time));
        }
        for (x, y) in a.metrics.iter().zip(&b.metrics) {
            assert_eq!(x.is_some(), y.is_some());
            assert!(same(x.unwrap_or(0.0), y.unwrap_or(0.0)), "{x:?} {y:?}");
        }
    }
    // merge reads the folder and writes the same bytes again
    let merged = braidworm::sweep::merge(&[dir.as_path()]).unwrap();
    assert_eq!(merged.csv, text);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn timeseries_csv_round_trips_nan_and_rounds_each_column() {
    let sample = |t: f64, x: f64| FrameSample {
        time: t,
        com: [x, -2e-17, f64::NAN],
        tracked_position: [1.0 / 3.0, 0.0, f64::INFINITY],
        tracked_velocity: [-0.0, 1e-3, 2.5],
        hoop_peak_tension: vec![12.345_67, f32::NAN],
        hoop_mean_tension: vec![1.0, 2.0],
        actuator_work: 1.234_567_890_123_4e-9,
        contact_fraction: 0.5,
        max_strand_strain: 0.01,
        finite: false,
        route: None,
    };
    let samples = vec![sample(0.02, 0.1), sample(0.04, f64::NAN)];
    let text = timeseries::timeseries_csv(&samples);
    assert_in_the_dialect(&text);
    let records = table::parse(&text).unwrap();
    let columns = timeseries::columns(&samples);
    assert_eq!(
        records[0],
        columns.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>()
    );
    assert_eq!(records.len(), 3);
    for (i, record) in records[1..].iter().enumerate() {
        for ((name, values), cell) in columns.iter().zip(record) {
            let read: f64 = cell.parse().unwrap_or_else(|_| panic!("{name} = {cell:?}"));
            let places = timeseries::decimals(name) as i32;
            let want = values[i];
            assert!(
                same(read, want) || (read - want).abs() <= 0.5 * 10f64.powi(-places),
                "{name}: {read} vs {want}"
            );
            assert_ne!(cell, "-0", "{name}");
        }
    }
}

#[test]
fn chart_data_round_trips_awkward_labels_and_nan() {
    let charts: Vec<LineChart> = AWKWARD
        .iter()
        .enumerate()
        .map(|(i, label)| {
            LineChart::new(*label, *label, AWKWARD[(i + 1) % AWKWARD.len()]).with_series(
                Series::new(
                    AWKWARD[(i + 2) % AWKWARD.len()],
                    vec![(i as f64, f64::NAN), (0.1 + 0.2, 1e-20)],
                ),
            )
        })
        .collect();
    let text = charts_csv(&charts);
    assert_in_the_dialect(&text);
    let records = table::parse(&text).unwrap();
    assert_eq!(records[0].join(","), braidworm::plot::CHARTS_CSV_HEADER);
    assert_eq!(records.len(), 1 + 2 * AWKWARD.len());
    for (k, r) in records[1..].iter().enumerate() {
        let (i, p) = (k / 2, k % 2);
        let chart = &charts[i];
        assert_eq!(r[0], (i + 1).to_string());
        assert_eq!((&r[1], &r[2]), (&chart.x_label, &chart.y_label));
        assert_eq!(r[3], chart.series[0].name);
        let (x, y) = chart.series[0].points[p];
        assert!(same(r[4].parse().unwrap(), x) && same(r[5].parse().unwrap(), y));
    }
}

#[test]
fn number_tables_round_trip_awkward_column_names_and_refuse_nan() {
    let header: Vec<String> = AWKWARD.iter().map(|s| format!("{s} (m)")).collect();
    let rows = vec![vec![0.1 + 0.2, -2.5, 1e-20, 6.02e23, 0.0]];
    let dir = support::files::fresh_dir("csv-numbers-awkward");
    let path = dir.join("t.csv");
    let names: Vec<&str> = header.iter().map(String::as_str).collect();
    braidworm::plot::write_csv(&path, &names, &rows).unwrap();
    let text = read_text(&path);
    assert_in_the_dialect(&text);
    let records = table::parse(&text).unwrap();
    assert_eq!(records[0], header);
    let back: Vec<f64> = records[1].iter().map(|c| c.parse().unwrap()).collect();
    assert_eq!(back, rows[0]);
    let nan = braidworm::plot::write_csv(&path, &names[..1], &[vec![f64::NAN]]).unwrap_err();
    assert!(nan.to_string().contains("finite"), "{nan}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Threads of one process writing the same file at once (a notebook's
/// workers; the temporaries once shared the name `.NAME.tmp-PID`, so one
/// writer's rename took the other's half-written file or failed): every
/// write succeeds, the file is one writer's whole content, no temporary
/// is left.
#[test]
fn concurrent_atomic_writes_of_one_file_never_mix_or_fail() {
    let dir = fresh_dir("concurrent-writes");
    let path = dir.join("summary.json");
    let contents: Vec<Vec<u8>> = (0..4u8).map(|t| vec![b'a' + t; 64 * 1024]).collect();
    std::thread::scope(|scope| {
        for content in &contents {
            let (path, content) = (&path, content);
            scope.spawn(move || {
                for _ in 0..40 {
                    braidworm::output::write_atomic(path, content).unwrap();
                    braidworm::output::write_atomic_with(path, |tmp| {
                        std::fs::write(tmp, content).map_err(|source| braidworm::Error::Io {
                            path: tmp.display().to_string(),
                            source,
                        })
                    })
                    .unwrap();
                }
            });
        }
    });
    let bytes = std::fs::read(&path).unwrap();
    assert!(contents.contains(&bytes), "a mix of writers' bytes");
    assert_eq!(files_in(&dir), ["summary.json"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// An atomically written output file has the mode an ordinary
/// `File::create` gives (0666 less the umask), not the temporary's private
/// 0600.
#[cfg(unix)]
#[test]
fn atomic_writes_make_ordinary_files() {
    use std::os::unix::fs::PermissionsExt;
    let dir = support::files::fresh_dir("atomic-mode");
    let plain = dir.join("plain.txt");
    std::fs::write(&plain, b"x").unwrap();
    let written = dir.join("written.txt");
    braidworm::output::write_atomic(&written, b"y").unwrap();
    let mode = |p: &std::path::Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(
        mode(&written),
        mode(&plain),
        "{:o} vs {:o}",
        mode(&written),
        mode(&plain)
    );
    let _ = std::fs::remove_dir_all(&dir);
}
