//! Sweep files: parsing, the base scenario, expansion into variants, and
//! validation of every variant before anything runs (see [`super`] for the
//! format).

use super::{canonical_key, closest_key, fingerprint, SweepError, MAX_REPEAT, MAX_VARIANTS, SCALE};
use crate::error::Error;
use crate::scenario::ranges::choice_error;
use crate::scenario::scaling::{is_scaled, scale_in_place, Similarity};
use crate::scenario::{Scenario, EMBEDDED};
use crate::toml_keys::{error_key, location, set_dotted, value_span};
use serde::Deserialize;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};

/// Top-level keys of a sweep file.
const FILE_KEYS: &[&str] = &[
    "name",
    "description",
    "base",
    "set",
    "sweep",
    "mode",
    "repeat",
];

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
    /// The dotted scenario key it sets, or [`SCALE`].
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
    /// Fingerprint of the whole sweep (mode, parameters, every variant's).
    pub fingerprint: String,
    /// The sweep file's text.
    text: String,
    /// The base scenario as a table, `[set]` applied.
    base: toml::Table,
    /// The `[set]` scale factor (1 if none).
    base_scale: f64,
    /// `[set]` entries: canonical key and span of the value in `text`.
    set_spans: Vec<(String, Range<usize>)>,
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

/// One leaf of a (nested) TOML table: dotted path, its components (a
/// quoted key may hold dots), key span, value span.
struct Leaf<'a> {
    path: String,
    parts: Vec<String>,
    key_span: Range<usize>,
    value: &'a toml::de::DeValue<'a>,
    value_span: Range<usize>,
}

/// The leaves of `table` below `prefix` (a value that is not a table is a
/// leaf), in the order they appear in the text.
fn leaves<'a>(table: &'a DeTable<'a>, prefix: &[String], out: &mut Vec<Leaf<'a>>) {
    for (key, value) in table.iter() {
        let mut parts = prefix.to_vec();
        parts.push(key.get_ref().to_string());
        match value.get_ref() {
            DeValue::Table(inner) => leaves(inner, &parts, out),
            other => out.push(Leaf {
                path: parts.join("."),
                parts,
                key_span: key.span(),
                value: other,
                value_span: value.span(),
            }),
        }
    }
    out.sort_by_key(|l| l.key_span.start);
}

/// The `toml::Value` at `section` then the key components `parts` of `table`.
fn value_at<'a>(
    table: &'a toml::Table,
    section: &str,
    parts: &[String],
) -> Option<&'a toml::Value> {
    let mut current = table.get(section)?;
    for part in parts {
        current = current.as_table()?.get(part)?;
    }
    Some(current)
}

/// Sets `key` in a scenario table; `frequency` and `wave_speed` replace
/// each other (a scenario gives one of them).
fn apply(table: &mut toml::Table, key: &str, value: toml::Value) -> crate::Result<()> {
    let other = match key {
        "actuation.frequency" => Some("wave_speed"),
        "actuation.wave_speed" => Some("frequency"),
        _ => None,
    };
    if let Some(other) = other {
        if let Some(toml::Value::Table(actuation)) = table.get_mut("actuation") {
            actuation.remove(other);
        }
    }
    set_dotted(table, key, value)
}

/// Multiplies every length of `scenario` by `s`, the same material (see
/// the module docs and [`crate::scenario::scaling`]).
fn apply_scale(scenario: &mut Scenario, s: f64) {
    scale_in_place(scenario, s, Similarity::SameMaterial);
}

/// Checks a scale factor.
fn scale_factor(value: &toml::Value) -> std::result::Result<f64, String> {
    let s = match value {
        toml::Value::Float(f) => *f,
        toml::Value::Integer(i) => *i as f64,
        other => return Err(format!("scale = {other}: must be a number")),
    };
    if s.is_finite() && s > 0.0 && s <= 1000.0 {
        Ok(s)
    } else {
        Err(format!(
            "scale = {s}: allowed range (0, 1000]; a factor on every length of the robot"
        ))
    }
}

/// A scenario error: the dotted key it is about (if known) and its text
/// without location.
fn scenario_error_key(e: &Error) -> (Option<String>, String) {
    match e {
        Error::InvalidScenario {
            key, value, reason, ..
        } => (Some(key.clone()), format!("{key} = {value}: {reason}")),
        Error::ScenarioSyntax { message, .. } => (None, message.clone()),
        other => (None, other.to_string()),
    }
}

/// The dotted key a serde error of a scenario table is about: toml's
/// message ends `in `path``; unknown and missing fields add the field.
/// A spelling outside a closed set is the error of its key, as a range
/// error is.
fn structural_error(e: &toml::de::Error) -> (Option<String>, String) {
    if let Some(choice) = choice_error(e) {
        return scenario_error_key(&choice);
    }
    let message = e.message().trim().to_string();
    let path = error_key(e);
    let field = ["unknown field `", "missing field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
        .and_then(|rest| rest.split('`').next())
        .map(str::to_string);
    let key = match (&path, field) {
        (Some(p), Some(f)) => Some(format!("{p}.{f}")),
        (None, Some(f)) => Some(f),
        (Some(p), None) => Some(p.clone()),
        (None, None) => None,
    };
    let message = match &path {
        Some(p) => format!("{p}: {message}"),
        None => message,
    };
    (key, message)
}

impl Sweep {
    /// Loads a sweep file; a base path in it is relative to the file.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| invalid(format!("{origin}: "), format!("cannot read the file: {e}")))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str(&text, &origin, dir)
    }

    /// Parses, expands and validates a sweep; `origin` names the file in
    /// messages and `base_dir` is where a base path is looked up.
    pub fn from_toml_str(text: &str, origin: &str, base_dir: &Path) -> Result<Self, SweepError> {
        let table: toml::Table = toml::from_str(text).map_err(|e| syntax(origin, text, &e))?;
        let spanned = DeTable::parse(text).map_err(|e| syntax(origin, text, &e))?;
        let doc = spanned.get_ref();
        let top_span = |key: &str| {
            doc.iter()
                .find(|(k, _)| k.get_ref().as_ref() == key)
                .map(|(k, v)| (k.span(), v.span()))
        };
        let loc = |span: Range<usize>| at(origin, text, span.start);
        for (key, _) in doc.iter() {
            let name = key.get_ref().as_ref();
            if !FILE_KEYS.contains(&name) {
                return Err(invalid(
                    loc(key.span()),
                    format!(
                        "unknown key `{name}`; a sweep file holds {} (the scenario's keys go \
                         in [set] or [sweep], e.g. [sweep] alpha_deg = [45, 60])",
                        FILE_KEYS.join(", ")
                    ),
                ));
            }
        }
        let string_of = |key: &str| -> Result<Option<String>, SweepError> {
            match (table.get(key), top_span(key)) {
                (None, _) => Ok(None),
                (Some(toml::Value::String(s)), _) => Ok(Some(s.clone())),
                (Some(other), span) => Err(invalid(
                    span.map(|s| loc(s.1)).unwrap_or_default(),
                    format!("{key} = {other}: must be a string"),
                )),
            }
        };
        let name = string_of("name")?.unwrap_or_else(|| {
            Path::new(origin)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
        let description = string_of("description")?.unwrap_or_default();

        // [sweep]: parameters, and `mode` / `repeat` if given there.
        let mut options: Vec<(String, toml::Value, Range<usize>)> = Vec::new();
        for key in ["mode", "repeat"] {
            if let (Some(v), Some((_, span))) = (table.get(key), top_span(key)) {
                options.push((key.to_string(), v.clone(), span));
            }
        }
        let mut parameters: Vec<Parameter> = Vec::new();
        match top_span("sweep") {
            None => {}
            Some((_, value_span)) => {
                let sweep_table = match doc
                    .iter()
                    .find(|(k, _)| k.get_ref().as_ref() == "sweep")
                    .map(|(_, v)| v.get_ref())
                {
                    Some(DeValue::Table(t)) => t,
                    _ => {
                        return Err(invalid(
                            loc(value_span),
                            "`sweep` must be a table of parameter lists, e.g. [sweep] \
                             alpha_deg = [45, 60]",
                        ))
                    }
                };
                let mut found = Vec::new();
                leaves(sweep_table, &[], &mut found);
                for leaf in found {
                    if (leaf.path == "mode" || leaf.path == "repeat") && !leaf.value.is_array() {
                        let v = value_at(&table, "sweep", &leaf.parts)
                            .cloned()
                            .unwrap_or(toml::Value::Boolean(false));
                        if options.iter().any(|(k, _, _)| *k == leaf.path) {
                            return Err(invalid(
                                loc(leaf.key_span),
                                format!("`{}` is given twice (top level and [sweep])", leaf.path),
                            ));
                        }
                        options.push((leaf.path.clone(), v, leaf.value_span));
                        continue;
                    }
                    let Some((key, unit)) = canonical_key(&leaf.path) else {
                        return Err(invalid(
                            loc(leaf.key_span),
                            format!(
                                "unknown scenario key `{}` (did you mean `{}`?); sweepable are \
                                 every dotted scenario key, its last component, and `scale`",
                                leaf.path,
                                closest_key(&leaf.path)
                            ),
                        ));
                    };
                    let DeValue::Array(items) = leaf.value else {
                        return Err(invalid(
                            loc(leaf.value_span),
                            format!(
                                "{} must be a list of values, e.g. {} = [1, 2] (a fixed value \
                                 goes in [set])",
                                leaf.path, leaf.path
                            ),
                        ));
                    };
                    if items.is_empty() {
                        return Err(invalid(
                            loc(leaf.value_span),
                            format!("{}: the list of values is empty", leaf.path),
                        ));
                    }
                    if let Some(other) = parameters.iter().find(|p| p.key == key) {
                        return Err(invalid(
                            loc(leaf.key_span),
                            format!(
                                "{} sets {key}, which `{}` already sweeps",
                                leaf.path, other.name
                            ),
                        ));
                    }
                    let values = match value_at(&table, "sweep", &leaf.parts) {
                        Some(toml::Value::Array(values)) => values.clone(),
                        _ => {
                            return Err(invalid(
                                loc(leaf.value_span),
                                format!("{}: not a list", leaf.path),
                            ))
                        }
                    };
                    parameters.push(Parameter {
                        name: leaf.path.clone(),
                        key: key.to_string(),
                        unit: unit.to_string(),
                        values,
                        value_spans: items.iter().map(|i| i.span()).collect(),
                        key_span: leaf.key_span.clone(),
                    });
                }
            }
        }
        // Nothing to run: an empty file (or one with only a name) would
        // silently run the embedded prototype once.
        if parameters.is_empty() && !table.contains_key("base") && !table.contains_key("set") {
            return Err(invalid(
                format!("{origin}: "),
                "the sweep file names no base scenario and sweeps nothing; a sweep file needs \
                 [sweep] lists of values (e.g. [sweep] alpha_deg = [45, 60]) and may name its \
                 base (base = \"prototype\", a path or a [base] table; default the prototype) \
                 and fixed values ([set])",
            ));
        }
        let mut mode = Mode::Cartesian;
        let mut repeat = 1u32;
        for (key, value, span) in &options {
            match (key.as_str(), value) {
                ("mode", toml::Value::String(s)) if s == "cartesian" => mode = Mode::Cartesian,
                ("mode", toml::Value::String(s)) if s == "zip" => mode = Mode::Zip,
                ("mode", other) => {
                    return Err(invalid(
                        loc(span.clone()),
                        format!(
                            "mode = {other}: one of \"cartesian\" (every combination) or \
                             \"zip\" (the lists taken together)"
                        ),
                    ))
                }
                ("repeat", toml::Value::Integer(n)) if (1..=MAX_REPEAT as i64).contains(n) => {
                    repeat = *n as u32
                }
                (_, other) => {
                    return Err(invalid(
                        loc(span.clone()),
                        format!(
                            "repeat = {other}: allowed range 1..={MAX_REPEAT} runs of each \
                             combination"
                        ),
                    ))
                }
            }
        }

        // The base scenario.
        let (base_source, mut base) = match (table.get("base"), top_span("base")) {
            (None, _) => (
                BaseSource::Embedded {
                    name: "prototype".into(),
                    text: crate::scenario::PROTOTYPE_TOML.to_string(),
                },
                None,
            ),
            (Some(toml::Value::Table(t)), _) => (BaseSource::Inline, Some(t.clone())),
            (Some(toml::Value::String(s)), span) => {
                let span = span.map(|s| s.1).unwrap_or(0..0);
                if let Some((n, t)) = EMBEDDED.iter().find(|(n, _)| *n == s) {
                    (
                        BaseSource::Embedded {
                            name: n.to_string(),
                            text: t.to_string(),
                        },
                        None,
                    )
                } else {
                    let path = base_dir.join(s);
                    let text = std::fs::read_to_string(&path).map_err(|e| {
                        invalid(
                            loc(span.clone()),
                            format!(
                                "base = {s:?}: cannot read {}: {e}; give an embedded scenario \
                                 ({}), a path relative to the sweep file, or a [base] table",
                                path.display(),
                                EMBEDDED
                                    .iter()
                                    .map(|(n, _)| *n)
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        )
                    })?;
                    (BaseSource::File { path, text }, None)
                }
            }
            (Some(other), span) => {
                return Err(invalid(
                    span.map(|s| loc(s.1)).unwrap_or_default(),
                    format!(
                        "base = {other}: give an embedded scenario name, a path, or a [base] \
                         table"
                    ),
                ))
            }
        };
        let base_table = match (&base_source, base.take()) {
            (_, Some(t)) => t,
            (BaseSource::Embedded { name, text }, None) => toml::from_str(text)
                .map_err(|e| syntax(&format!("{name}.toml (embedded)"), text, &e))?,
            (BaseSource::File { path, text }, None) => {
                toml::from_str(text).map_err(|e| syntax(&path.display().to_string(), text, &e))?
            }
            (BaseSource::Inline, None) => toml::Table::new(),
        };

        let mut sweep = Sweep {
            origin: origin.to_string(),
            name,
            description,
            mode,
            repeat,
            parameters,
            variants: Vec::new(),
            fingerprint: String::new(),
            text: text.to_string(),
            base: base_table,
            base_scale: 1.0,
            set_spans: Vec::new(),
            base_source,
        };

        // [set]: fixed overrides.
        if let Some((_, span)) = top_span("set") {
            let set_table =
                match doc
                    .iter()
                    .find(|(k, _)| k.get_ref().as_ref() == "set")
                    .map(|(_, v)| v.get_ref())
                {
                    Some(DeValue::Table(t)) => t,
                    _ => return Err(invalid(
                        loc(span),
                        "`set` must be a table of fixed values, e.g. [set] geometry.length = 0.3",
                    )),
                };
            let mut found = Vec::new();
            leaves(set_table, &[], &mut found);
            for leaf in found {
                let Some((key, _)) = canonical_key(&leaf.path) else {
                    return Err(invalid(
                        loc(leaf.key_span),
                        format!(
                            "unknown scenario key `{}` (did you mean `{}`?)",
                            leaf.path,
                            closest_key(&leaf.path)
                        ),
                    ));
                };
                let value = value_at(&table, "set", &leaf.parts)
                    .cloned()
                    .ok_or_else(|| invalid(loc(leaf.value_span.clone()), "no value"))?;
                if sweep.set_spans.iter().any(|(k, _)| k == key) {
                    return Err(invalid(
                        loc(leaf.key_span),
                        format!("{key} is set twice in [set]"),
                    ));
                }
                if key == SCALE {
                    sweep.base_scale = scale_factor(&value)
                        .map_err(|m| invalid(loc(leaf.value_span.clone()), m))?;
                } else {
                    apply(&mut sweep.base, key, value).map_err(|e| {
                        invalid(loc(leaf.value_span.clone()), scenario_error_key(&e).1)
                    })?;
                }
                sweep.set_spans.push((key.to_string(), leaf.value_span));
            }
        }
        if let Some(p) = sweep.parameters.iter().find(|p| p.key == SCALE) {
            for (v, span) in p.values.iter().zip(&p.value_spans) {
                scale_factor(v).map_err(|m| invalid(loc(span.clone()), m))?;
            }
        }
        sweep.expand()?;
        Ok(sweep)
    }

    /// Number of combinations of parameter values.
    pub fn combinations(&self) -> usize {
        self.combination_count().unwrap_or(usize::MAX)
    }

    fn combination_count(&self) -> Result<usize, SweepError> {
        let origin = &self.origin;
        match self.mode {
            Mode::Zip => {
                let Some(first) = self.parameters.first() else {
                    return Ok(1);
                };
                if let Some(p) = self
                    .parameters
                    .iter()
                    .find(|p| p.values.len() != first.values.len())
                {
                    let lengths: Vec<String> = self
                        .parameters
                        .iter()
                        .map(|p| format!("{} has {}", p.name, p.values.len()))
                        .collect();
                    return Err(invalid(
                        at(origin, &self.text, p.key_span.start),
                        format!(
                            "mode = \"zip\" takes the lists together, so they need equal \
                             lengths: {}",
                            lengths.join(", ")
                        ),
                    ));
                }
                Ok(first.values.len())
            }
            Mode::Cartesian => self.parameters.iter().try_fold(1usize, |n, p| {
                n.checked_mul(p.values.len())
                    .filter(|&n| n <= MAX_VARIANTS)
                    .ok_or_else(|| {
                        invalid(
                            format!("{origin}: "),
                            format!("the cartesian product exceeds {MAX_VARIANTS} variants"),
                        )
                    })
            }),
        }
    }

    /// Index into each parameter's values of combination `c`.
    pub fn value_indices(&self, c: usize) -> Vec<usize> {
        match self.mode {
            Mode::Zip => vec![c; self.parameters.len()],
            Mode::Cartesian => {
                let mut rest = c;
                let mut indices = vec![0; self.parameters.len()];
                for (i, p) in self.parameters.iter().enumerate().rev() {
                    indices[i] = rest % p.values.len();
                    rest /= p.values.len();
                }
                indices
            }
        }
    }

    /// The swept values of variant `id` (one per parameter).
    pub fn values(&self, id: usize) -> Vec<&toml::Value> {
        let c = id / self.repeat as usize;
        self.value_indices(c)
            .into_iter()
            .zip(&self.parameters)
            .map(|(i, p)| &p.values[i])
            .collect()
    }

    /// `name = value, ...` of variant `id`.
    pub fn describe(&self, id: usize) -> String {
        let parts: Vec<String> = self
            .parameters
            .iter()
            .zip(self.values(id))
            .map(|(p, v)| format!("{} = {v}", p.name))
            .collect();
        if parts.is_empty() {
            "the base scenario".into()
        } else {
            parts.join(", ")
        }
    }

    /// The scenario of variant `id`.
    pub fn scenario(&self, id: usize) -> Result<Scenario, SweepError> {
        self.combination_scenario(id / self.repeat as usize)
            .map_err(|(location, reason)| SweepError::Variant {
                location,
                id,
                parameters: self.describe(id),
                reason,
                more: String::new(),
            })
    }

    /// The scenario of combination `c`, or the error's location and text.
    fn combination_scenario(&self, c: usize) -> Result<Scenario, (String, String)> {
        let indices = self.value_indices(c);
        let mut table = self.base.clone();
        let mut scale = self.base_scale;
        for (p, &i) in self.parameters.iter().zip(&indices) {
            let value = p.values[i].clone();
            if p.key == SCALE {
                scale *= scale_factor(&value)
                    .map_err(|m| (at(&self.origin, &self.text, p.value_spans[i].start), m))?;
                continue;
            }
            apply(&mut table, &p.key, value).map_err(|e| {
                (
                    at(&self.origin, &self.text, p.value_spans[i].start),
                    scenario_error_key(&e).1,
                )
            })?;
        }
        let mut scenario = Scenario::deserialize(toml::Value::Table(table)).map_err(|e| {
            let (key, message) = structural_error(&e);
            (self.locate(key.as_deref(), &indices), message)
        })?;
        if scale != 1.0 {
            apply_scale(&mut scenario, scale);
        }
        scenario
            .validate()
            .and_then(|()| scenario.check_run_duration())
            .map_err(|e| {
                let (key, message) = scenario_error_key(&e);
                (self.locate(key.as_deref(), &indices), message)
            })?;
        Ok(scenario)
    }

    /// `file:line:column: ` of where the value of `key` in the combination
    /// with `indices` comes from: the swept value, the `[set]` entry, the
    /// scale factor, or the base.
    fn locate(&self, key: Option<&str>, indices: &[usize]) -> String {
        let in_sweep = |span: &Range<usize>| at(&self.origin, &self.text, span.start);
        let Some(key) = key else {
            return format!("{}: ", self.origin);
        };
        if let Some((p, &i)) = self
            .parameters
            .iter()
            .zip(indices)
            .find(|(p, _)| p.key == key)
        {
            return in_sweep(&p.value_spans[i]);
        }
        if let Some((_, span)) = self.set_spans.iter().find(|(k, _)| k == key) {
            return in_sweep(span);
        }
        if is_scaled(key, Similarity::SameMaterial) {
            if let Some((p, &i)) = self
                .parameters
                .iter()
                .zip(indices)
                .find(|(p, _)| p.key == SCALE)
            {
                return in_sweep(&p.value_spans[i]);
            }
            if let Some((_, span)) = self.set_spans.iter().find(|(k, _)| k == SCALE) {
                return in_sweep(span);
            }
        }
        match &self.base_source {
            BaseSource::Inline => value_span(&self.text, &format!("base.{key}"))
                .map(|s| in_sweep(&s))
                .unwrap_or_else(|| format!("{}: ", self.origin)),
            BaseSource::File { path, text } => {
                let origin = path.display().to_string();
                value_span(text, key)
                    .map(|s| at(&origin, text, s.start))
                    .unwrap_or_else(|| format!("{origin}: "))
            }
            BaseSource::Embedded { name, text } => {
                let origin = format!("{name}.toml (embedded)");
                value_span(text, key)
                    .map(|s| at(&origin, text, s.start))
                    .unwrap_or_else(|| format!("{}: base {name}: ", self.origin))
            }
        }
    }

    /// Builds and validates every variant, computing fingerprints.
    fn expand(&mut self) -> Result<(), SweepError> {
        let combinations = self.combination_count()?;
        let total = combinations
            .checked_mul(self.repeat as usize)
            .filter(|&n| n <= MAX_VARIANTS)
            .ok_or_else(|| {
                invalid(
                    format!("{}: ", self.origin),
                    format!(
                        "{combinations} combinations x repeat {} exceed {MAX_VARIANTS} variants",
                        self.repeat
                    ),
                )
            })?;
        let mut variants = Vec::with_capacity(total);
        let mut first_error: Option<SweepError> = None;
        let mut invalid_count = 0usize;
        for c in 0..combinations {
            let scenario = match self.combination_scenario(c) {
                Ok(s) => s,
                Err((location, reason)) => {
                    invalid_count += 1;
                    if first_error.is_none() {
                        let id = c * self.repeat as usize;
                        first_error = Some(SweepError::Variant {
                            location,
                            id,
                            parameters: self.describe(id),
                            reason,
                            more: String::new(),
                        });
                    }
                    continue;
                }
            };
            let canonical = toml::to_string(&scenario).map_err(|e| {
                invalid(
                    format!("{}: ", self.origin),
                    format!("combination {c}: {e}"),
                )
            })?;
            let solver = &scenario.solver;
            let substeps_per_frame = scenario.substeps_per_frame();
            let frame_dt = substeps_per_frame as f64 * solver.substep;
            let frames = (solver.duration / frame_dt).round().max(1.0) as u64;
            for r in 0..self.repeat {
                let id = c * self.repeat as usize + r as usize;
                variants.push(Variant {
                    id,
                    repeat: r,
                    combination: c,
                    fingerprint: fingerprint(format!("{canonical}\nrepeat = {r}\n").as_bytes()),
                    substep: solver.substep,
                    substeps_per_frame,
                    frames,
                    warmup_cycles: solver.warmup_cycles,
                });
            }
        }
        if let Some(mut e) = first_error {
            if let SweepError::Variant { more, .. } = &mut e {
                if invalid_count > 1 {
                    *more = format!(
                        " [{invalid_count} of {combinations} combinations are invalid; the \
                         first is shown]"
                    );
                }
            }
            return Err(e);
        }
        let mut whole = format!("mode = {}\nrepeat = {}\n", self.mode.name(), self.repeat);
        for p in &self.parameters {
            whole.push_str(&format!("parameter {} = {}\n", p.name, p.key));
        }
        for v in &variants {
            whole.push_str(&v.fingerprint);
            whole.push('\n');
        }
        self.fingerprint = fingerprint(whole.as_bytes());
        self.variants = variants;
        Ok(())
    }

    /// Where the base scenario came from, in words.
    pub fn base_description(&self) -> String {
        match &self.base_source {
            BaseSource::Embedded { name, .. } => format!("embedded {name}"),
            BaseSource::File { path, .. } => path.display().to_string(),
            BaseSource::Inline => "the [base] table".to_string(),
        }
    }

    /// Total simulated seconds of the variants `ids`.
    pub fn simulated_seconds(&self, ids: &[usize]) -> f64 {
        ids.iter()
            .filter_map(|&i| self.variants.get(i))
            .map(Variant::simulated_seconds)
            .sum()
    }
}
