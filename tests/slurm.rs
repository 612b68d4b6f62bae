//! docs/cluster.md's Slurm recipe on a real cluster: a small sweep submitted
//! as an `sbatch --array` job, one task per shard, merges into exactly the
//! unsharded run's results.csv and results.json; a task cancelled mid-run
//! (`scancel JOB_K`) leaves the variants it finished, the merge names the
//! missing ones, and resubmitting that index (`sbatch --array=K`) resumes
//! from them into the same merged files.
//!
//! Needs `sbatch` and a running cluster whose nodes see this machine's
//! files (`.ci/slurm-localhost` starts a one-node one on localhost). Without
//! one it prints "skipped: ..." and passes, unless `BRAIDWORM_REQUIRE_SLURM=1`,
//! which turns a missing cluster into a failure (as `.ci/run` sets it).

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use support::cli::{braidworm, run, run_ok, sweep_cmd, SHARD_VARIABLES};
use support::files::{fresh_dir, read_csv_fields, read_text as read};

/// 6 x 2 x 2 = 24 variants of the planar chain, 16 s each (about half a
/// second of wall time on one core): six per shard, so that a task runs for
/// a few seconds and can be cancelled between its variants.
const SWEEP: &str = r#"
name = "slurm"
base = "segmented_2d"
[set]
solver.duration = 16.0
[sweep]
wave_speed = [1.0, 1.2, 1.4, 1.6, 1.8, 2.0]   # m/s
mu_static = [0.8, 1.0]
c_max = [0.10, 0.15]
"#;
const VARIANTS: usize = 24;
const SHARDS: usize = 4;
/// The task cancelled mid-run.
const VICTIM: usize = 1;
/// The longest wait for a job, or for the victim to get going.
const PATIENCE: Duration = Duration::from_secs(150);

/// `text` as one shell word.
fn sh_quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// docs/cluster.md's job script, with the shard count fixed in it and the
/// index taken from the array (a 0-based array), so that a resubmitted
/// index runs the same shard. `$1`: the folder of the shard folders. Each
/// task writes its exit code to `$1/rc-JOB_K` (a cancelled one writes none).
fn job_script(sweep: &Path) -> String {
    format!(
        "#!/bin/bash\n\
         #SBATCH --job-name=braidworm-slurm-test\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --time=10\n\
         root=$1\n\
         {bin} sweep {sweep} --out \"$root/shard-$SLURM_ARRAY_TASK_ID\" \\\n  \
           --shard \"$SLURM_ARRAY_TASK_ID/{SHARDS}\" --backend cpu \\\n  \
           --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --batch-size 1\n\
         rc=$?\n\
         echo $rc >\"$root/rc-${{SLURM_ARRAY_JOB_ID}}_$SLURM_ARRAY_TASK_ID\"\n\
         exit $rc\n",
        bin = sh_quote(env!("CARGO_BIN_EXE_braidworm")),
        sweep = sh_quote(&sweep.to_string_lossy()),
    )
}

/// The same script with the shard taken from Slurm's array variables alone
/// (no `--shard`): right for the whole array, wrong for a resubmitted index.
fn env_shard_script(sweep: &Path) -> String {
    let script = job_script(sweep);
    let shard = format!("--shard \"$SLURM_ARRAY_TASK_ID/{SHARDS}\" ");
    assert!(script.contains(&shard));
    script.replace(&shard, "")
}

/// A Slurm command, without the shard variables of a job this test might
/// itself run in.
fn slurm(program: &str) -> Command {
    let mut c = Command::new(program);
    for var in SHARD_VARIABLES {
        c.env_remove(var);
    }
    c
}

/// Stdout of a Slurm command that must succeed.
#[track_caller]
fn slurm_ok(cmd: &mut Command) -> String {
    let out = run(cmd);
    assert!(
        out.success(),
        "{} failed: exit {:?}\n{}{}",
        out.command,
        out.code(),
        out.stdout,
        out.stderr
    );
    out.stdout
}

/// Why this machine cannot submit to a working cluster, or `None`.
fn cluster_missing() -> Option<String> {
    match slurm("sbatch").arg("--version").output() {
        Err(e) => return Some(format!("no sbatch on PATH: {e}")),
        Ok(o) if !o.status.success() => return Some("`sbatch --version` fails".into()),
        Ok(_) => {}
    }
    let out = match slurm("sinfo").args(["-h", "-o", "%T"]).output() {
        Err(e) => return Some(format!("sinfo: {e}")),
        Ok(o) => o,
    };
    if !out.status.success() {
        return Some(format!(
            "no controller answers: sinfo: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    // (a state with a suffix such as `idle*` is a node not responding)
    let states = String::from_utf8_lossy(&out.stdout).into_owned();
    let usable = states.lines().any(|s| {
        matches!(
            s.trim(),
            "idle" | "mixed" | "allocated" | "completing" | "planned"
        )
    });
    if !usable {
        return Some(format!(
            "no node takes jobs (sinfo states: {:?})",
            states.split_whitespace().collect::<Vec<_>>()
        ));
    }
    None
}

/// Whether to go on: a cluster is there, or the test is skipped (a failure
/// under `BRAIDWORM_REQUIRE_SLURM=1`).
fn cluster_or_skip() -> bool {
    let Some(reason) = cluster_missing() else {
        return true;
    };
    if std::env::var("BRAIDWORM_REQUIRE_SLURM").as_deref() == Ok("1") {
        panic!(
            "BRAIDWORM_REQUIRE_SLURM=1 but no Slurm cluster: {reason} \
             (start one with .ci/slurm-localhost)"
        );
    }
    println!("skipped: no Slurm cluster ({reason}); .ci/slurm-localhost starts one");
    false
}

/// Submitted jobs, cancelled when the test ends early (a panic), so that
/// nothing is left running.
struct Jobs(Vec<String>);

impl Drop for Jobs {
    fn drop(&mut self) {
        if std::thread::panicking() && !self.0.is_empty() {
            let _ = slurm("scancel")
                .args(&self.0)
                .stderr(Stdio::null())
                .status();
        }
    }
}

impl Jobs {
    /// `sbatch --parsable --array=ARRAY SCRIPT ROOT`: the job id.
    #[track_caller]
    fn submit(&mut self, array: &str, script: &Path, root: &Path, dir: &Path) -> String {
        std::fs::create_dir_all(root).unwrap();
        let logs = dir.join("logs");
        std::fs::create_dir_all(&logs).unwrap();
        let stdout = slurm_ok(
            slurm("sbatch")
                .arg("--parsable")
                .arg(format!("--array={array}"))
                .arg("--chdir")
                .arg(dir)
                .arg("--output")
                .arg(logs.join("%A_%a.log"))
                .arg(script)
                .arg(root),
        );
        // "JOBID" or "JOBID;CLUSTER"
        let id = stdout.trim().split(';').next().unwrap().to_string();
        assert!(
            !id.is_empty() && id.bytes().all(|b| b.is_ascii_digit()),
            "sbatch --parsable said {stdout:?}"
        );
        self.0.push(id.clone());
        id
    }
}

/// Waits until no task of `job` is pending or running.
#[track_caller]
fn wait_for(job: &str, dir: &Path) {
    let started = Instant::now();
    loop {
        let out = slurm("squeue")
            .args(["-h", "-j", job, "-o", "%i %T"])
            .stderr(Stdio::null())
            .output()
            .unwrap();
        // (an unknown id, a job already purged, is an error: done too)
        if !out.status.success() || String::from_utf8_lossy(&out.stdout).trim().is_empty() {
            return;
        }
        assert!(
            started.elapsed() < PATIENCE,
            "job {job} still queued or running after {PATIENCE:?}:\n{}\nlogs:\n{}",
            String::from_utf8_lossy(&out.stdout),
            logs(dir)
        );
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// Every job log, for failure messages.
fn logs(dir: &Path) -> String {
    let mut text = String::new();
    if let Ok(entries) = std::fs::read_dir(dir.join("logs")) {
        let mut paths: Vec<PathBuf> = entries.filter_map(|e| Some(e.ok()?.path())).collect();
        paths.sort();
        for p in paths {
            text += &format!("--- {}\n{}", p.display(), read(&p));
        }
    }
    text
}

/// The exit code task `job_k` ("JOB_K") wrote, if it wrote one.
fn task_rc(root: &Path, job_k: &str) -> Option<i32> {
    let text = std::fs::read_to_string(root.join(format!("rc-{job_k}"))).ok()?;
    Some(text.trim().parse().unwrap())
}

/// Ids of the rows of a shard's results.csv (none without the file).
fn ids(shard: &Path) -> Vec<usize> {
    let csv = shard.join("results.csv");
    if !csv.exists() {
        return Vec::new();
    }
    let (_, rows) = read_csv_fields(&csv);
    rows.iter().map(|r| r[0].parse().unwrap()).collect()
}

/// The variants of shard `k`, in order.
fn shard_ids(k: usize) -> Vec<usize> {
    (0..VARIANTS).filter(|i| i % SHARDS == k).collect()
}

/// `braidworm merge ROOT/shard-0 ... --out OUT`.
fn merge_cmd(root: &Path, out: &Path) -> Command {
    let mut cmd = braidworm();
    cmd.arg("merge");
    for k in 0..SHARDS {
        cmd.arg(root.join(format!("shard-{k}")));
    }
    cmd.arg("--out").arg(out);
    cmd
}

/// Checks that `merged` holds the unsharded run's files, byte for byte.
#[track_caller]
fn assert_same_as_whole(merged: &Path, whole: &Path) {
    assert_eq!(
        read(&merged.join("results.csv")),
        read(&whole.join("results.csv")),
        "the merged shards reproduce the unsharded results.csv row for row"
    );
    assert_eq!(
        read(&merged.join("results.json")),
        read(&whole.join("results.json")),
        "and results.json"
    );
}

#[test]
fn an_array_job_merges_into_the_unsharded_run_and_a_cancelled_task_resumes() {
    if !cluster_or_skip() {
        return;
    }
    let started = Instant::now();
    let dir = fresh_dir("slurm");
    let sweep = dir.join("slurm.toml");
    std::fs::write(&sweep, SWEEP).unwrap();
    let script = dir.join("sweep.sbatch");
    std::fs::write(&script, job_script(&sweep)).unwrap();
    let env_script = dir.join("env-shard.sbatch");
    std::fs::write(&env_script, env_shard_script(&sweep)).unwrap();
    let mut jobs = Jobs(Vec::new());

    // The reference: the whole sweep in one run, here, in batches of 32.
    let whole = dir.join("whole");
    run_ok(&mut sweep_cmd(&sweep, &whole));

    // 1. The array job, one task per shard, waited for and merged.
    let root = dir.join("array");
    let job = jobs.submit(&format!("0-{}", SHARDS - 1), &script, &root, &dir);
    wait_for(&job, &dir);
    for k in 0..SHARDS {
        assert_eq!(
            task_rc(&root, &format!("{job}_{k}")),
            Some(0),
            "task {k} exit code\n{}",
            logs(&dir)
        );
        assert_eq!(ids(&root.join(format!("shard-{k}"))), shard_ids(k));
    }
    let merged = dir.join("merged");
    let out = run_ok(&mut merge_cmd(&root, &merged));
    assert!(out.stdout.contains("merged 24 variants"), "{}", out.stdout);
    assert_same_as_whole(&merged, &whole);
    eprintln!(
        "array job {job}: {SHARDS} shards merged, identical ({:.1} s)",
        started.elapsed().as_secs_f64()
    );

    // 2. The same array again; task VICTIM is cancelled once it has written
    // two of its six variants.
    let root = dir.join("cancelled");
    let job = jobs.submit(&format!("0-{}", SHARDS - 1), &script, &root, &dir);
    let victim = format!("{job}_{VICTIM}");
    let victim_dir = root.join(format!("shard-{VICTIM}"));
    let waiting = Instant::now();
    loop {
        let rows = std::fs::read_to_string(victim_dir.join("results.csv"))
            .map(|t| t.lines().count().saturating_sub(1))
            .unwrap_or(0);
        if rows >= 2 {
            break;
        }
        assert!(
            task_rc(&root, &victim).is_none(),
            "task {victim} ended before it could be cancelled (variants too fast?)\n{}",
            logs(&dir)
        );
        assert!(
            waiting.elapsed() < PATIENCE,
            "task {victim} wrote no results in {PATIENCE:?}\n{}",
            logs(&dir)
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    slurm_ok(slurm("scancel").arg(&victim));
    wait_for(&job, &dir);
    assert_eq!(
        task_rc(&root, &victim),
        None,
        "task {victim} was killed, not finished"
    );
    let done = ids(&victim_dir);
    let all = shard_ids(VICTIM);
    assert!(
        done.len() >= 2 && done.len() < all.len(),
        "task {victim} cancelled mid-run: finished {done:?} of {all:?} \
         (it ended before the signal landed: variants too fast?)"
    );
    assert_eq!(
        done,
        all[..done.len()],
        "the variants it finished, valid rows"
    );
    for k in (0..SHARDS).filter(|&k| k != VICTIM) {
        assert_eq!(task_rc(&root, &format!("{job}_{k}")), Some(0), "task {k}");
        assert_eq!(ids(&root.join(format!("shard-{k}"))), shard_ids(k));
    }
    // The merge names what is missing and writes nothing.
    let merged = dir.join("merged-cancelled");
    let out = run(&mut merge_cmd(&root, &merged));
    assert_eq!(out.code(), Some(2), "{}", out.stderr);
    let missing: Vec<String> = all[done.len()..].iter().map(|i| i.to_string()).collect();
    assert!(
        out.stderr.contains(&missing.join(", ")),
        "merge names the missing variants {missing:?}: {}",
        out.stderr
    );
    assert!(!merged.exists());

    // A resubmitted index whose shard comes from the array variables alone
    // is shard 0/1 (the whole sweep): the folder of shard 1/4 refuses it.
    let before = read(&victim_dir.join("results.csv"));
    let wrong = jobs.submit(&VICTIM.to_string(), &env_script, &root, &dir);
    wait_for(&wrong, &dir);
    assert_eq!(
        task_rc(&root, &format!("{wrong}_{VICTIM}")),
        Some(2),
        "{}",
        logs(&dir)
    );
    assert_eq!(read(&victim_dir.join("results.csv")), before);

    // 3. Resubmitting the index with the recipe's script resumes the shard.
    let again = jobs.submit(&VICTIM.to_string(), &script, &root, &dir);
    wait_for(&again, &dir);
    let log = read(&dir.join("logs").join(format!("{again}_{VICTIM}.log")));
    assert_eq!(
        task_rc(&root, &format!("{again}_{VICTIM}")),
        Some(0),
        "{log}"
    );
    let resumed = format!(
        "{} already done, {} to run",
        done.len(),
        all.len() - done.len()
    );
    assert!(
        log.contains(&resumed),
        "the task resumes ({resumed}):\n{log}"
    );
    assert_eq!(ids(&victim_dir), all);
    run_ok(&mut merge_cmd(&root, &merged));
    assert_same_as_whole(&merged, &whole);
    eprintln!(
        "task {victim} cancelled after {} of {} variants, resumed as {again}_{VICTIM}; \
         merge identical ({:.1} s in all)",
        done.len(),
        all.len(),
        started.elapsed().as_secs_f64()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
