//! Running the `braidworm` binary built for these tests.

use std::path::Path;
use std::process::{Command, ExitStatus};

/// Variables from which `braidworm sweep` takes its shard (Slurm job
/// arrays, Kubernetes Indexed Jobs): removed from every command, so that
/// tests run inside a cluster job do not shard their sweeps.
pub const SHARD_VARIABLES: [&str; 5] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
    "BRAIDWORM_SHARD_COUNT",
];

/// A command for the `braidworm` binary, without the shard variables.
pub fn braidworm() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_braidworm"));
    for var in SHARD_VARIABLES {
        c.env_remove(var);
    }
    c
}

/// `braidworm sweep FILE --out OUT --backend cpu`.
pub fn sweep_cmd(file: &Path, out: &Path) -> Command {
    let mut c = braidworm();
    c.arg("sweep").arg(file).arg("--out").arg(out);
    c.args(["--backend", "cpu"]);
    c
}

/// A finished run: the command, its exit status and its output as text.
pub struct Run {
    /// The command line, for messages.
    pub command: String,
    /// How it exited.
    pub status: ExitStatus,
    /// Standard output (lossy UTF-8).
    pub stdout: String,
    /// Standard error (lossy UTF-8).
    pub stderr: String,
}

/// Runs `cmd` to the end (panics if it cannot start).
#[track_caller]
pub fn run(cmd: &mut Command) -> Run {
    let command = format!("{cmd:?}");
    let output = cmd
        .output()
        .unwrap_or_else(|e| panic!("{command} does not start: {e}"));
    Run {
        command,
        status: output.status,
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

/// Runs `braidworm ARGS...`.
#[track_caller]
pub fn run_args(args: &[&str]) -> Run {
    run(braidworm().args(args))
}

/// The one line of stderr of `braidworm run prototype --backend cpu --set
/// KEY_VALUE` (into a temporary folder named `folder`), which must be
/// refused: exit 2 and one line ([`Run::refused`]).
#[track_caller]
pub fn refused_prototype_setting(folder: &str, key_value: &str) -> String {
    let out = crate::support::files::temp_dir(folder);
    run_args(&[
        "run",
        "prototype",
        "--backend",
        "cpu",
        "--set",
        key_value,
        "--out",
        &out.to_string_lossy(),
    ])
    .refused()
    .to_string()
}

/// Runs `cmd` and panics, showing both streams, unless it exits with 3
/// (completed, a robot failed: [`Run::robot_failed`]).
#[track_caller]
pub fn run_robot_failed(cmd: &mut Command) -> Run {
    run(cmd).robot_failed()
}

/// Runs `cmd` and panics, showing both streams, unless it exits with 0.
#[track_caller]
pub fn run_ok(cmd: &mut Command) -> Run {
    run(cmd).ok()
}

impl Run {
    /// The exit code (`None` when killed by a signal).
    pub fn code(&self) -> Option<i32> {
        self.status.code()
    }

    /// Exited with 0.
    pub fn success(&self) -> bool {
        self.status.success()
    }

    /// Itself, after panicking (with the exit code and both streams)
    /// unless it exited with 0.
    #[track_caller]
    pub fn ok(self) -> Self {
        assert!(
            self.success(),
            "{} failed: exit {:?}\nstdout:\n{}\nstderr:\n{}",
            self.command,
            self.code(),
            self.stdout,
            self.stderr
        );
        self
    }

    /// Itself, after panicking (with the exit code and both streams)
    /// unless it exited with 3: the simulation completed, its outputs
    /// written, but a robot's health FAILED.
    #[track_caller]
    pub fn robot_failed(self) -> Self {
        assert_eq!(
            self.code(),
            Some(3),
            "{}: exit code 3 (a robot failed) expected\nstdout:\n{}\nstderr:\n{}",
            self.command,
            self.stdout,
            self.stderr
        );
        self
    }

    /// The one line of stderr of a refused command, after checking that it
    /// exited with code 2 and that stderr is exactly one non-blank line.
    #[track_caller]
    pub fn refused(&self) -> &str {
        assert_eq!(
            self.code(),
            Some(2),
            "{}: exit code 2 expected\nstdout:\n{}\nstderr:\n{}",
            self.command,
            self.stdout,
            self.stderr
        );
        let lines: Vec<&str> = self.stderr.lines().collect();
        assert_eq!(
            lines.len(),
            1,
            "{}: stderr must be one line, got {:?}",
            self.command,
            self.stderr
        );
        assert!(
            !lines[0].trim().is_empty(),
            "{}: the stderr line is blank",
            self.command
        );
        lines[0]
    }
}
