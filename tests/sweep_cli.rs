//! `braidworm sweep` and `braidworm merge` on a cluster's terms: shards
//! cover every variant exactly once and merge back into the unsharded file
//! row for row; an interrupted run (stopped early, or killed) resumes into
//! the same file as an uninterrupted one; a folder holding another sweep is
//! refused. Tiny robots (the planar chain) on the CPU backend.

mod support;

use std::collections::BTreeSet;
use std::path::Path;
use std::time::{Duration, Instant};
use support::cli::{braidworm, run, run_ok, run_robot_failed, sweep_cmd};
use support::files::{fresh_dir, read_csv_fields, read_json, read_text as read};

/// Ids of the rows of a results.csv (checking every row is complete).
fn ids(csv: &Path) -> Vec<usize> {
    let (_, rows) = read_csv_fields(csv);
    rows.iter().map(|r| r[0].parse().unwrap()).collect()
}

/// 3 x 3 x repeat 2 = 18 variants of the planar chain, 0.5 s each; the
/// variants with E = 1 kPa fail (every shard of 4 holds one, so every
/// sweep of it exits with code 3).
const SHARDED: &str = r#"
name = "sharded"
base = "segmented_2d"
repeat = 2
[set]
solver.duration = 0.5
solver.warmup_cycles = 0
actuation.wave_speed = 3.0   # m/s: a fast wave, so that 0.5 s hold a whole cycle
[sweep]
alpha_deg = [55.0, 60.0, 65.0]
youngs_modulus = [2.0e9, 1.0e3, 5.0e8]
"#;

#[test]
fn shards_cover_every_variant_once_and_merge_reproduces_the_unsharded_file() {
    let dir = fresh_dir("shards");
    let file = dir.join("sharded.toml");
    std::fs::write(&file, SHARDED).unwrap();
    let whole = dir.join("whole");
    run_robot_failed(&mut sweep_cmd(&file, &whole));
    let all = ids(&whole.join("results.csv"));
    assert_eq!(all, (0..18).collect::<Vec<_>>());

    let n = 4;
    let mut shard_dirs = Vec::new();
    let mut seen = BTreeSet::new();
    for k in 0..n {
        let out = dir.join(format!("shard{k}"));
        let mut cmd = sweep_cmd(&file, &out);
        match k {
            // From Slurm's array variables (1-based array: --array=1-4).
            1 => {
                cmd.env("SLURM_ARRAY_TASK_ID", "2")
                    .env("SLURM_ARRAY_TASK_MIN", "1")
                    .env("SLURM_ARRAY_TASK_COUNT", "4");
            }
            // From a Kubernetes Indexed Job, the count on the command line.
            2 => {
                cmd.env("JOB_COMPLETION_INDEX", "2").args(["--shard", "4"]);
            }
            // Kubernetes, the count from the environment.
            3 => {
                cmd.env("JOB_COMPLETION_INDEX", "3")
                    .env("BRAIDWORM_SHARD_COUNT", "4");
            }
            _ => {
                cmd.args(["--shard", &format!("{k}/{n}")]);
            }
        }
        run_robot_failed(&mut cmd);
        let mine = ids(&out.join("results.csv"));
        let expected: Vec<usize> = (0..18).filter(|i| i % n == k).collect();
        assert_eq!(mine, expected, "shard {k}/{n}");
        for id in mine {
            assert!(seen.insert(id), "variant {id} in two shards");
        }
        let json = read_json(&out.join("results.json"));
        assert_eq!(json["sweep"]["shard"]["index"], k);
        assert_eq!(json["sweep"]["shard"]["count"], n);
        shard_dirs.push(out);
    }
    assert_eq!(seen.len(), 18, "the shards cover every variant");

    let merged = dir.join("merged");
    let mut cmd = braidworm();
    cmd.arg("merge").args(&shard_dirs).arg("--out").arg(&merged);
    let out = run_ok(&mut cmd);
    assert!(out.stdout.contains("merged 18 variants"));
    assert_eq!(
        read(&merged.join("results.csv")),
        read(&whole.join("results.csv")),
        "merge reproduces the unsharded results.csv row for row"
    );
    assert_eq!(
        read(&merged.join("results.json")),
        read(&whole.join("results.json")),
        "and results.json"
    );

    // A missing shard: exit 2 naming the missing ids; nothing written.
    let partial = dir.join("partial");
    let mut cmd = braidworm();
    cmd.arg("merge")
        .args(&shard_dirs[..3])
        .arg("--out")
        .arg(&partial);
    let out = run(&mut cmd);
    let stderr = &out.stderr;
    assert_eq!(out.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("variants 3, 7, 11, 15 of 18 are missing"),
        "{stderr}"
    );
    assert!(!partial.exists());
    // A shard given twice: exit 2 naming the duplicated ids.
    let mut cmd = braidworm();
    cmd.arg("merge")
        .args(&shard_dirs)
        .arg(&shard_dirs[1])
        .arg("--out")
        .arg(&partial);
    let out = run(&mut cmd);
    let stderr = &out.stderr;
    assert_eq!(out.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("variants 1, 5, 9, 13, 17 appear more than once"),
        "{stderr}"
    );
    assert!(!partial.exists());
    // Shards of another sweep do not merge.
    let other_file = dir.join("other.toml");
    std::fs::write(&other_file, SHARDED.replace("65.0", "66.0")).unwrap();
    let other = dir.join("other");
    run_robot_failed(sweep_cmd(&other_file, &other).args(["--shard", "0/4"]));
    let mut cmd = braidworm();
    cmd.arg("merge")
        .arg(&other)
        .args(&shard_dirs[1..])
        .arg("--out")
        .arg(&partial);
    let out = run(&mut cmd);
    assert_eq!(out.code(), Some(2));
    assert!(out.stderr.contains("different sweeps"));
    // A shard folder rerun as another shard is refused.
    let out = run(sweep_cmd(&file, &shard_dirs[0]).args(["--shard", "1/4"]));
    assert_eq!(out.code(), Some(2));
    assert!(out.stderr.contains("own --out folder"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn resuming_an_interrupted_run_gives_the_uninterrupted_file() {
    let dir = fresh_dir("resume");
    let file = dir.join("sharded.toml");
    std::fs::write(&file, SHARDED).unwrap();
    let whole = dir.join("whole");
    run_robot_failed(sweep_cmd(&file, &whole).args(["--batch-size", "5"]));

    // Stopped after 7 variants, in batches of 3: the file holds them all.
    let part = dir.join("part");
    run_robot_failed(sweep_cmd(&file, &part).args(["--batch-size", "3", "--max-variants", "7"]));
    assert_eq!(ids(&part.join("results.csv")), (0..7).collect::<Vec<_>>());
    // A temporary file left by a killed writer is cleaned up.
    std::fs::write(part.join(".results.csv.tmp-999999"), "half a file").unwrap();
    let out = run_robot_failed(sweep_cmd(&file, &part).args(["--batch-size", "4"]));
    assert!(
        out.stderr.contains("7 already done, 11 to run"),
        "{}",
        out.stderr
    );
    assert_eq!(
        read(&part.join("results.csv")),
        read(&whole.join("results.csv"))
    );
    assert_eq!(
        read(&part.join("results.json")),
        read(&whole.join("results.json"))
    );
    assert!(!part.join(".results.csv.tmp-999999").exists());
    // Rerunning a finished sweep runs nothing and changes nothing.
    let out = run_robot_failed(&mut sweep_cmd(&file, &part));
    assert!(out.stderr.contains("18 already done, 0 to run"));
    assert_eq!(
        read(&part.join("results.csv")),
        read(&whole.join("results.csv"))
    );

    // Another sweep into the same folder is refused (exit 2), the file kept.
    let changed = dir.join("changed.toml");
    std::fs::write(
        &changed,
        SHARDED.replace("duration = 0.5", "duration = 0.6"),
    )
    .unwrap();
    let before = read(&part.join("results.csv"));
    let out = run(&mut sweep_cmd(&changed, &part));
    let stderr = &out.stderr;
    assert_eq!(out.code(), Some(2), "{stderr}");
    assert!(stderr.contains("different sweep"), "{stderr}");
    assert_eq!(read(&part.join("results.csv")), before);
    // So is a results.csv whose rows belong to another sweep, even without
    // its results.json.
    let forged = dir.join("forged");
    std::fs::create_dir_all(&forged).unwrap();
    std::fs::write(
        forged.join("results.csv"),
        read(&whole.join("results.csv")).replacen(",cpu,", ",cpu,0", 1),
    )
    .unwrap();
    let out = run(&mut sweep_cmd(&file, &forged));
    assert_eq!(out.code(), Some(2));
    assert!(out.stderr.contains("fingerprint"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn killing_a_run_leaves_a_valid_file_that_resumes() {
    let dir = fresh_dir("kill");
    let file = dir.join("kill.toml");
    // 24 variants of ~0.1 s of wall time each, one per batch.
    std::fs::write(
        &file,
        "name = \"kill\"\nbase = \"segmented_2d\"\n[set]\nsolver.duration = 2.0\n[sweep]\n\
         wave_speed = [1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8, 1.9, 2.0, 2.1]\n\
         mu_static = [0.8, 0.9]\n",
    )
    .unwrap();
    let whole = dir.join("whole");
    run_ok(&mut sweep_cmd(&file, &whole));
    let killed = dir.join("killed");
    let mut child = sweep_cmd(&file, &killed)
        .args(["--batch-size", "1"])
        .stderr(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    loop {
        let rows = std::fs::read_to_string(killed.join("results.csv"))
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0);
        if rows >= 3 || started.elapsed() > Duration::from_secs(120) {
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = child.kill(); // SIGKILL: no chance to clean up
    let _ = child.wait();
    // Whatever it had finished is a valid, complete file.
    let done = ids(&killed.join("results.csv"));
    assert!(!done.is_empty());
    assert_eq!(done, (0..done.len()).collect::<Vec<_>>());
    let json = read_json(&killed.join("results.json"));
    assert!(json["variants"].as_array().unwrap().len() >= done.len());
    run_ok(&mut sweep_cmd(&file, &killed));
    assert_eq!(
        read(&killed.join("results.csv")),
        read(&whole.join("results.csv"))
    );
    assert_eq!(
        read(&killed.join("results.json")),
        read(&whole.join("results.json"))
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_validates_without_writing() {
    let dir = fresh_dir("check");
    let file = dir.join("s.toml");
    std::fs::write(&file, SHARDED).unwrap();
    let out = run_ok(sweep_cmd(&file, &dir.join("out")).args(["--check", "--shard", "1/4"]));
    let stdout = out.stdout;
    assert!(
        stdout.contains("9 combinations x repeat 2 = 18 variants (shard 1/4): 5 to run here"),
        "{stdout}"
    );
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two variants of the planar chain, 1.5 s each at an explicit substep.
const ERROR_ESTIMATE: &str = r#"
name = "error_estimate"
base = "segmented_2d"
[set]
solver.duration = 1.5
solver.warmup_cycles = 0
solver.substep = 2.0e-4
actuation.wave_speed = 3.0
[sweep]
alpha_deg = [55.0, 65.0]
"#;

/// Column `name` of every row of a results.csv, as numbers.
fn column(csv: &Path, name: &str) -> Vec<f64> {
    let (header, rows) = read_csv_fields(csv);
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    rows.iter().map(|r| r[i].parse().unwrap()).collect()
}

#[test]
fn error_estimate_adds_each_variants_half_step_twin() {
    let dir = fresh_dir("error-estimate");
    let file = dir.join("sweep.toml");
    std::fs::write(&file, ERROR_ESTIMATE).unwrap();
    let with = dir.join("with");
    let out = run_ok(sweep_cmd(&file, &with).arg("--error-estimate"));
    assert!(out.stdout.contains("ran 2 variants"), "{}", out.stdout);
    // the same sweep at h and at h/2, each on its own
    let at_h = dir.join("at_h");
    run_ok(&mut sweep_cmd(&file, &at_h));
    let at_half = dir.join("at_half");
    run_ok(sweep_cmd(&file, &at_half).args(["--set", "solver.substep=1.0e-4"]));
    let csv = with.join("results.csv");
    // the figures at h are those of the sweep without twins
    for metric in ["speed_m_per_s", "peak_cable_tension_n", "max_strand_strain"] {
        let (v, v_h) = (
            column(&csv, metric),
            column(&at_h.join("results.csv"), metric),
        );
        assert_eq!(v, v_h, "{metric}");
        let half = column(&at_half.join("results.csv"), metric);
        let errors = column(&csv, &format!("{metric}_rel_error"));
        for ((e, f1), f2) in errors.iter().zip(&v_h).zip(&half) {
            let estimate = 2.0 * f2 - f1;
            assert_eq!(*e, (f1 - estimate) / estimate.abs(), "{metric}");
        }
    }
    // every variant has a finite error of every headline figure (the
    // sign is the figure's own: the largest strand strain of this fast,
    // coarse chain falls at 55 deg, 0.39 % to 0.12 %, and rises at 65 deg,
    // 0.13 % to 0.17 %: a peak need not fall monotonically)
    for metric in braidworm::metrics::convergence::HEADLINE {
        let errors = column(&csv, &format!("{}_rel_error", metric.column));
        assert!(
            errors.len() == 2 && errors.iter().all(|e| e.is_finite()),
            "{}: {errors:?}",
            metric.column
        );
    }
    let json = read_json(&with.join("results.json"));
    assert_eq!(json["sweep"]["error_estimate"], true);
    assert!(json["variants"][0]["relative_errors"]["speed_m_per_s"].is_number());
    // a folder of results without the error columns is not resumed with them
    let refused = run(sweep_cmd(&file, &at_h).arg("--error-estimate"));
    assert_eq!(refused.status.code(), Some(2), "{}", refused.stderr);
    assert!(
        refused.stderr.contains("different sweep"),
        "{}",
        refused.stderr
    );
    // and rerunning the sweep with them resumes (nothing left to run)
    let before = read(&csv);
    let again = run_ok(sweep_cmd(&file, &with).arg("--error-estimate"));
    assert!(again.stdout.contains("ran 0 variants"), "{}", again.stdout);
    assert_eq!(before, read(&csv));
}
