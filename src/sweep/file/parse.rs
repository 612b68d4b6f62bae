//! Reading a sweep file: its top-level keys, the `[sweep]` lists, `mode`
//! and `repeat`, the base scenario and the `[set]` overrides.

use super::resolve::{apply, scenario_error_key};
use super::scale::scale_factor;
use super::{at, invalid, syntax, BaseSource, Mode, Override, Parameter, Sweep};
use crate::scenario::{parse_value, EMBEDDED};
use crate::sweep::{canonical_key, closest_key, SweepError, MAX_REPEAT, SCALE};
use std::ops::Range;
use std::path::Path;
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

impl Sweep {
    /// Loads a sweep file; a base path in it is relative to the file.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        Self::load_with_overrides(path, &[])
    }

    /// [`Sweep::load`] with command-line `overrides` ([`Override`]) applied
    /// to the base after the file's `[set]`.
    pub fn load_with_overrides(path: &Path, overrides: &[Override]) -> Result<Self, SweepError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| invalid(format!("{origin}: "), format!("cannot read the file: {e}")))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str_with_overrides(&text, &origin, dir, overrides)
    }

    /// Parses, expands and validates a sweep; `origin` names the file in
    /// messages and `base_dir` is where a base path is looked up.
    pub fn from_toml_str(text: &str, origin: &str, base_dir: &Path) -> Result<Self, SweepError> {
        Self::from_toml_str_with_overrides(text, origin, base_dir, &[])
    }

    /// [`Sweep::from_toml_str`] with command-line `overrides`: each is
    /// applied to the base after the file's `[set]` (replacing an entry
    /// there) and before the swept values; a key the sweep varies is
    /// refused (the swept values would replace it).
    pub fn from_toml_str_with_overrides(
        text: &str,
        origin: &str,
        base_dir: &Path,
        overrides: &[Override],
    ) -> Result<Self, SweepError> {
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
            error_estimate: false,
            text: text.to_string(),
            base_given: base_table.clone(),
            set_values: Vec::new(),
            base: base_table,
            base_scale: 1.0,
            set_spans: Vec::new(),
            overrides: Vec::new(),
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
                sweep.set_values.push((key.to_string(), value.clone()));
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
        // --set and --duration: after [set], before the swept values.
        for o in overrides {
            let fail = |message: String| invalid(format!("{}: ", o.option), message);
            let Some((key, _)) = canonical_key(&o.key) else {
                return Err(fail(format!(
                    "unknown scenario key `{}` (did you mean `{}`?)",
                    o.key,
                    closest_key(&o.key)
                )));
            };
            if let Some(p) = sweep.parameters.iter().find(|p| p.key == key) {
                return Err(fail(format!(
                    "the sweep varies {key} (`{}` in [sweep] of {origin}); its swept values \
                     would replace this one",
                    p.name
                )));
            }
            let value = parse_value(key, &o.value).map_err(|e| fail(e.to_string()))?;
            if key == SCALE {
                sweep.base_scale = scale_factor(&value).map_err(fail)?;
            } else {
                apply(&mut sweep.base, key, value).map_err(|e| fail(scenario_error_key(&e).1))?;
            }
            sweep.set_spans.retain(|(k, _)| k != key);
            sweep.overrides.retain(|(k, _)| k != key);
            sweep.overrides.push((key.to_string(), o.option.clone()));
        }
        if let Some(p) = sweep.parameters.iter().find(|p| p.key == SCALE) {
            for (v, span) in p.values.iter().zip(&p.value_spans) {
                scale_factor(v).map_err(|m| invalid(loc(span.clone()), m))?;
            }
        }
        sweep.expand()?;
        Ok(sweep)
    }
}
