//! Sweep files: parsing, the base scenario, expansion into variants, and
//! validation of every variant before anything runs (see [`super`] for the
//! format).
//!
//! The types of a sweep are here; `parse` reads a sweep file (top-level
//! keys, `[sweep]` lists, `mode`/`repeat`, the base, `[set]`), `expand`
//! combines the lists (cartesian or zip) into variants with their
//! fingerprints, `resolve` builds the scenario of a combination and
//! locates an error's value in the files, and `scale` checks and applies
//! the `scale` factor.

mod expand;
mod parse;
mod resolve;
mod scale;

use super::SweepError;
use crate::toml_keys::location;
use std::ops::Range;
use std::path::PathBuf;

/// How the parameter lists combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Every combination (the last parameter varies fastest).
    Cartesian,
    /// The i-th value of every list together (lists of equal length).
    Zip,
}

impl Mode {
    /// `cartesian` or `zip`.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Cartesian => "cartesian",
            Mode::Zip => "zip",
        }
    }
}

/// One swept parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The name as written in the sweep file (its column in `results.csv`).
    pub name: String,
    /// The dotted scenario key it sets, or [`SCALE`](crate::sweep::SCALE).
    pub key: String,
    /// Unit of the values (`-` for none).
    pub unit: String,
    /// The values, in the order written.
    pub values: Vec<toml::Value>,
    /// Byte ranges of the values in the sweep file.
    value_spans: Vec<Range<usize>>,
    /// Byte range of the key in the sweep file.
    key_span: Range<usize>,
}

/// One variant of a sweep: a combination of parameter values and a repeat.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    /// Index in expansion order (`combination * repeat + repeat_index`).
    pub id: usize,
    /// Repeat index, 0-based.
    pub repeat: u32,
    /// Index of the combination of parameter values.
    pub combination: usize,
    /// FNV-1a fingerprint of the resolved scenario and the repeat index.
    pub fingerprint: String,
    /// Substep h, s.
    pub substep: f64,
    /// Substeps per frame.
    pub substeps_per_frame: u32,
    /// Frames to simulate (`round(duration / frame_dt)`).
    pub frames: u64,
    /// Warm-up cycles skipped by the metrics.
    pub warmup_cycles: u32,
}

impl Variant {
    /// Simulated seconds of this variant.
    pub fn simulated_seconds(&self) -> f64 {
        self.frames as f64 * self.substeps_per_frame as f64 * self.substep
    }
}

/// A value given on the command line (`braidworm sweep --set KEY=VALUE`,
/// `--duration S`): applied to the base scenario after the file's `[set]`
/// and before the swept values; a key the sweep varies is refused.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The key as given: dotted, an alias, or `scale`.
    pub key: String,
    /// The value as TOML text (`45`, `"sine"`, `[1, 2]`; a bare word is a
    /// string).
    pub value: String,
    /// How the user gave it, for messages: `--set waves=3`, `--duration 4`.
    pub option: String,
}

/// Where the base scenario comes from.
#[derive(Debug, Clone, PartialEq)]
enum BaseSource {
    /// An embedded scenario: its name and text.
    Embedded { name: String, text: String },
    /// A file: its path and text.
    File { path: PathBuf, text: String },
    /// The `[base]` table of the sweep file.
    Inline,
}

/// A parsed, expanded and validated sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep file as named by the user (for messages).
    pub origin: String,
    /// `name` of the sweep file (or the file stem).
    pub name: String,
    /// `description` of the sweep file.
    pub description: String,
    /// How the lists combine.
    pub mode: Mode,
    /// Runs of each combination.
    pub repeat: u32,
    /// The swept parameters, in the order written.
    pub parameters: Vec<Parameter>,
    /// Every variant, by id.
    pub variants: Vec<Variant>,
    /// Fingerprint of the whole sweep (mode, parameters, every variant's;
    /// and whether it estimates errors).
    pub fingerprint: String,
    /// Each variant also runs at half its substep, and `results.csv` gains
    /// the relative error at h of every headline figure
    /// (`braidworm sweep --error-estimate`, [`Sweep::with_error_estimate`]).
    pub error_estimate: bool,
    /// The sweep file's text.
    text: String,
    /// The base scenario as a table, `[set]` applied.
    base: toml::Table,
    /// The base scenario as given (before `[set]`).
    base_given: toml::Table,
    /// `[set]` entries: canonical key and value, in the order written.
    set_values: Vec<(String, toml::Value)>,
    /// The `[set]` scale factor (1 if none).
    base_scale: f64,
    /// `[set]` entries: canonical key and span of the value in `text`.
    set_spans: Vec<(String, Range<usize>)>,
    /// Command-line overrides: canonical key and the option that gave it.
    overrides: Vec<(String, String)>,
    /// Where the base came from.
    base_source: BaseSource,
}

fn invalid(location: String, message: impl Into<String>) -> SweepError {
    SweepError::Invalid {
        location,
        message: message.into(),
    }
}

/// `origin:line:col: ` of a byte offset of `text`.
fn at(origin: &str, text: &str, offset: usize) -> String {
    location(origin, text, offset)
}

/// A TOML parse error of `text` with its location.
fn syntax(origin: &str, text: &str, e: &toml::de::Error) -> SweepError {
    let location = e
        .span()
        .map(|s| at(origin, text, s.start))
        .unwrap_or_else(|| format!("{origin}: "));
    invalid(location, e.message().trim().to_string())
}

impl Sweep {
    /// Where the base scenario came from, in words.
    pub fn base_description(&self) -> String {
        match &self.base_source {
            BaseSource::Embedded { name, .. } => format!("embedded {name}"),
            BaseSource::File { path, .. } => path.display().to_string(),
            BaseSource::Inline => "the [base] table".to_string(),
        }
    }

    /// The base scenario as the sweep names it (embedded, a file, or its
    /// `[base]` table), before `[set]`: its TOML table.
    pub fn base_table(&self) -> &toml::Table {
        &self.base_given
    }

    /// The `[set]` entries, by canonical dotted key (or `scale`), with their
    /// values, in the order written.
    pub fn set_values(&self) -> &[(String, toml::Value)] {
        &self.set_values
    }

    /// The sweep with error estimates (`--error-estimate`): every variant
    /// also runs at half its substep (its h/2 twin, right after it in the
    /// same run), and its row gains the relative error at h of each
    /// headline figure ([`crate::metrics::convergence::HEADLINE`]). The
    /// sweep's fingerprint changes with it (a folder of results without the
    /// error columns is not resumed with them); the variants' do not.
    pub fn with_error_estimate(mut self) -> Self {
        if !self.error_estimate {
            self.error_estimate = true;
            self.fingerprint =
                super::fingerprint(format!("{}\nerror_estimate\n", self.fingerprint).as_bytes());
        }
        self
    }

    /// Total robot-seconds simulated for the variants `ids` (twice their
    /// time with error estimates: each runs again at h/2).
    pub fn simulated_seconds(&self, ids: &[usize]) -> f64 {
        let runs = if self.error_estimate { 2.0 } else { 1.0 };
        runs * ids
            .iter()
            .filter_map(|&i| self.variants.get(i))
            .map(Variant::simulated_seconds)
            .sum::<f64>()
            // (an empty sum is -0.0: "0 to run here, -0.0 robot-s")
            + 0.0
    }
}
