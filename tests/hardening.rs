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
