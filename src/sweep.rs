//! Sweeps (docs/physics.md, "Scenarios and sweeps"): many variants of one base scenario,
//! simulated in batches, with results a researcher can load as they are.
//!
//! A sweep file is TOML:
//!
//! ```toml
//! name = "alpha_vs_waves"
//! base = "prototype"          # an embedded scenario, a path relative to
//!                             # this file, or an inline [base] table
//! mode = "cartesian"          # or "zip" (lists of equal length, taken together)
//! repeat = 1                  # runs of each combination (column `repeat`)
//!
//! [set]                       # fixed overrides of the base, by dotted key
//! geometry.length = 0.3
//! solver.duration = 4.0
//!
//! [sweep]                     # the swept parameters, one list each
//! alpha_deg = [45, 60, 75]    # short alias of geometry.alpha_deg
//! actuation.waves = [1, 2]    # any scenario key by its dotted name
//! ```
//!
//! - **Keys.** Every scenario key ([`SCENARIO_KEYS`]) can be set or swept by
//!   its dotted name; its last component alone is an alias (every leaf name
//!   of the schema is unique: `alpha_deg`, `waves`, `mu_static`, ...).
//!   Setting `actuation.frequency` removes the base's `wave_speed` and the
//!   other way round, so either can be swept over a base that gives the other.
//! - **`scale`** (a pseudo-key, in `[set]` or `[sweep]`) is a geometric
//!   factor `s` applied after every other value: it multiplies every length
//!   of the robot (`geometry.rest_radius`, `geometry.length`, `geometry.d`,
//!   `material.strand_radius`) and the wave speed by `s` (a `frequency` is
//!   kept), so the cycle time and the wave's shape in body lengths are the
//!   same at every scale and speeds in body lengths per cycle compare
//!   directly (the paper's scale-invariance claim). The material stays the
//!   same (the rules are [`crate::scenario::scaling::SCALE_RULES`]):
//!   `linear_density` (kg/m, a cross-section) scales by `s^2`, the
//!   lumped `hoop_mass`, `head_mass` and `tail_mass` by `s^3`, and
//!   `spring_stiffness` (`E A / L` of a latex tube), `ring_spring_stiffness`
//!   and `hoop_stiffness` by `s`; a `pipe.radius` is a length. Angles, `c_max`
//!   (a ratio), friction, gravity, Young's modulus and the solver settings
//!   are unchanged.
//! - **Expansion.** `cartesian`: every combination, parameters in the order
//!   written, the last varying fastest (nested loops). `zip`: the i-th value
//!   of every list together. Each combination is run `repeat` times; there
//!   is no randomness in the physics, so repeats are identical (the column
//!   exists so that seeds can come later without changing the file format).
//!   Variant ids are the index in expansion order, `combination * repeat +
//!   repeat_index`, so they are stable and deterministic.
//! - **Validation.** Every variant's scenario is built and validated before
//!   anything runs; an error names the file, line and column of the value
//!   that caused it (the swept value, the `[set]` entry, or the key in the
//!   base), the key, the value, the allowed range and the reason.
//! - **Fingerprints.** Each variant has a 64-bit FNV-1a fingerprint of its
//!   whole resolved scenario (and repeat index); a results folder is
//!   resumed only where id and fingerprint match, and a folder holding
//!   another sweep's results is refused.
//!
//! Submodules: [`file`](mod@file) (parsing and expansion), [`results`] (rows,
//! `results.csv`/`results.json`, resume, merge), [`run`] (batching on a
//! backend), [`plot`] (PNGs of each metric against each parameter).

pub mod file;
pub mod plot;
pub mod results;
pub mod run;

pub use file::{Mode, Override, Parameter, Sweep, Variant};
pub use results::{merge, Merged, ResultRow, Shard, METRICS};
pub use run::{Observer, RunOptions, Runner};

use std::sync::LazyLock;
use thiserror::Error;

/// Every key of a scenario, dotted, with its unit (`-` for none): the keys
/// of [`crate::scenario::KEYS`], each once, in its order. Each can be set
/// (`[set]`) or swept (`[sweep]`) by this name or by its last component.
pub static SCENARIO_KEYS: LazyLock<Vec<(&'static str, &'static str)>> = LazyLock::new(|| {
    let mut keys: Vec<(&'static str, &'static str)> = Vec::new();
    for e in crate::scenario::KEYS {
        // a pipe route's sections are tables of an array and its radius
        // table an array of pairs: no dotted key names one number of them
        if e.key.starts_with("pipe.route") || e.key == "pipe.radius_table" {
            continue;
        }
        if !keys.iter().any(|(k, _)| *k == e.key) {
            keys.push((e.key, e.unit));
        }
    }
    keys
});

/// The geometric scale factor pseudo-key (see the module documentation).
pub const SCALE: &str = "scale";

/// Most variants one sweep may expand to.
pub const MAX_VARIANTS: usize = 1_000_000;

/// Most repeats of one combination.
pub const MAX_REPEAT: u32 = 10_000;

/// The canonical dotted key of `name` (a dotted key, an alias, or
/// [`SCALE`]) and its unit, or `None` when no scenario key has that name.
pub fn canonical_key(name: &str) -> Option<(&'static str, &'static str)> {
    if name == SCALE {
        return Some((SCALE, "-"));
    }
    SCENARIO_KEYS
        .iter()
        .find(|(key, _)| {
            *key == name || (!name.contains('.') && key.rsplit('.').next() == Some(name))
        })
        .copied()
}

/// The scenario key closest to `name` (edit distance), for "did you mean".
pub fn closest_key(name: &str) -> &'static str {
    let leaf = |k: &'static str| k.rsplit('.').next().unwrap_or(k);
    SCENARIO_KEYS
        .iter()
        .map(|(k, _)| *k)
        .chain(std::iter::once(SCALE))
        .min_by_key(|k| {
            let target = if name.contains('.') { k } else { &leaf(k) };
            edit_distance(name, target)
        })
        .unwrap_or(SCALE)
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (diagonal + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(above + 1);
            diagonal = above;
        }
    }
    row[b.len()]
}

/// 64-bit FNV-1a of `bytes` as 16 hex digits: stable across platforms and
/// Rust versions (std's hasher is not).
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= b as u64;
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// Errors of sweeps.
#[derive(Debug, Error)]
pub enum SweepError {
    /// The sweep file (or its base) is invalid.
    #[error("{location}invalid sweep: {message}")]
    Invalid {
        /// `file:line:column: `, or `file: `.
        location: String,
        /// What is wrong, with the allowed values and why.
        message: String,
    },
    /// One variant's scenario is invalid.
    #[error("{location}invalid sweep: variant {id} ({parameters}): {reason}{more}")]
    Variant {
        /// `file:line:column: ` of the value that caused it, or `file: `.
        location: String,
        /// Variant id.
        id: usize,
        /// The variant's swept values, `name = value, ...`.
        parameters: String,
        /// The scenario error: key, value, allowed range, reason.
        reason: String,
        /// How many more variants are invalid, if any.
        more: String,
    },
    /// A command-line choice is invalid (shard, batch size).
    #[error("{0}")]
    Usage(String),
    /// An output folder holds results that cannot be resumed.
    #[error("{path}: {message}")]
    Results {
        /// The file.
        path: String,
        /// Why it cannot be used, and what to do.
        message: String,
    },
    /// Shard outputs cannot be merged.
    #[error("merge: {0}")]
    Merge(String),
    /// A library error (I/O, plotting).
    #[error(transparent)]
    Library(#[from] crate::Error),
    /// A GPU error.
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
}

impl SweepError {
    /// True for errors caused by bad user input (CLI exit code 2).
    pub fn is_user_input(&self) -> bool {
        match self {
            SweepError::Invalid { .. }
            | SweepError::Variant { .. }
            | SweepError::Usage(_)
            | SweepError::Results { .. }
            | SweepError::Merge(_) => true,
            SweepError::Library(e) => e.is_user_input(),
            SweepError::Gpu(_) => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aliases_resolve_to_dotted_keys() {
        assert_eq!(
            canonical_key("alpha_deg").map(|k| k.0),
            Some("geometry.alpha_deg")
        );
        assert_eq!(
            canonical_key("mu_static").map(|k| k.0),
            Some("ground.mu_static")
        );
        assert_eq!(
            canonical_key("ground.mu_static").map(|k| k.0),
            Some("ground.mu_static")
        );
        assert_eq!(canonical_key("scale").map(|k| k.0), Some("scale"));
        assert!(canonical_key("alpha").is_none());
        assert!(canonical_key("solver.alpha_deg").is_none());
        assert_eq!(closest_key("alpha_dg"), "geometry.alpha_deg");
        assert_eq!(closest_key("geometry.alph_deg"), "geometry.alpha_deg");
    }

    #[test]
    fn leaf_names_are_unique() {
        let mut leaves: Vec<&str> = SCENARIO_KEYS
            .iter()
            .map(|(k, _)| k.rsplit('.').next().unwrap_or(k))
            .collect();
        let n = leaves.len();
        leaves.sort_unstable();
        leaves.dedup();
        assert_eq!(leaves.len(), n, "every alias must name one key");
    }

    #[test]
    fn fingerprint_is_fnv1a() {
        assert_eq!(fingerprint(b""), "cbf29ce484222325");
        assert_eq!(fingerprint(b"a"), "af63dc4c8601ec8c");
    }
}
