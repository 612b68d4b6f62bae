//! `braidworm merge`: join the output folders of a sweep's shards into one
//! `results.csv` and `results.json`, checking that they hold the same sweep
//! and every variant exactly once. The merged `results.csv` equals the
//! unsharded run's row for row (sorted by id).

use super::sweep::cli_error;
use super::UsageError;
use braidworm::output::{ensure_dir, write_atomic};
use braidworm::sweep::merge;
use braidworm::sweep::results::{RESULTS_CSV, RESULTS_JSON};
use clap::Args;
use std::path::{Path, PathBuf};

/// Join the results folders of a sweep's shards into one.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard output folders (each written by `braidworm sweep --shard`).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Folder for the merged results.csv and results.json.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `braidworm merge`.
pub fn run(args: MergeArgs) -> anyhow::Result<()> {
    let dirs: Vec<&Path> = args.dirs.iter().map(PathBuf::as_path).collect();
    let merged = merge(&dirs).map_err(cli_error)?;
    ensure_dir(&args.out).map_err(|e| UsageError(format!("--out: {e}")))?;
    write_atomic(&args.out.join(RESULTS_JSON), merged.json.as_bytes())?;
    write_atomic(&args.out.join(RESULTS_CSV), merged.csv.as_bytes())?;
    outln!(
        "merged {} variants ({} failed) from {} folders into {}/{RESULTS_CSV} and {RESULTS_JSON}",
        merged.variants,
        merged.failed,
        dirs.len(),
        args.out.display()
    );
    Ok(())
}
