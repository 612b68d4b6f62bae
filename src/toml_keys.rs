//! Generic helpers for TOML documents addressed by dotted keys
//! (`geometry.alpha_deg`): `file:line:column` of a byte offset or of a key's
//! value, parsing a value written on its own (a `--set` override), setting a
//! dotted key in a table, applying a list of overrides, and deserializing
//! with the dotted key an error is about (`serde_path_to_error`). Nothing here knows the scenario's
//! schema; [`crate::scenario`] and [`crate::sweep`] build on these.

#![warn(missing_docs)]

use crate::error::{Error, Result};

/// An invalid-scenario error naming `key`, `value` and the `reason`.
pub(crate) fn invalid(
    key: &str,
    value: impl std::fmt::Display,
    reason: impl Into<String>,
) -> Error {
    Error::InvalidScenario {
        location: String::new(),
        key: key.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// 1-based line and column of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// `origin:line:col: ` of a byte offset of `text`, the location prefix of
/// error messages.
pub fn location(origin: &str, text: &str, offset: usize) -> String {
    let (line, col) = line_col(text, offset);
    format!("{origin}:{line}:{col}: ")
}

/// Byte range of the value of `dotted_key` (e.g. `geometry.alpha_deg`) in
/// the TOML document `text`, for `file:line:column` in error messages;
/// `None` when the text does not parse or does not hold the key. A key whose
/// value is a table (`[geometry]`) gives the span of its header.
pub fn value_span(text: &str, dotted_key: &str) -> Option<std::ops::Range<usize>> {
    let document = toml::de::DeTable::parse(text).ok()?;
    let mut table = document.get_ref();
    let mut parts = dotted_key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (_, value) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        if parts.peek().is_none() {
            return Some(value.span());
        }
        match value.get_ref() {
            toml::de::DeValue::Table(inner) => table = inner,
            _ => return None,
        }
    }
    None
}

/// Parses a TOML value written on its own (`45`, `"sine"`, `[1, 2]`, `true`);
/// a bare word is taken as a string. `key` names the value in the error.
pub fn parse_value(key: &str, text: &str) -> Result<toml::Value> {
    let doc = format!("v = {text}");
    match toml::from_str::<toml::Table>(&doc) {
        Ok(mut t) => Ok(t
            .remove("v")
            .unwrap_or(toml::Value::String(text.to_string()))),
        Err(_)
            if !text.is_empty() && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') =>
        {
            Ok(toml::Value::String(text.to_string()))
        }
        Err(e) => Err(invalid(
            key,
            text,
            format!("not a TOML value: {}", e.message()),
        )),
    }
}

/// Sets `section.key` (dotted, any depth) in a TOML table, creating
/// sections as needed.
pub fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<()> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(invalid(key, "", "a dotted key such as geometry.alpha_deg"));
    }
    let mut current = table;
    for part in &parts[..parts.len() - 1] {
        let entry = current
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        current = match entry {
            toml::Value::Table(t) => t,
            _ => return Err(invalid(key, part, "is a value, not a section")),
        };
    }
    current.insert(parts[parts.len() - 1].to_string(), value);
    Ok(())
}

/// The TOML document `text` with `overrides` (dotted key, TOML value text,
/// e.g. `("geometry.alpha_deg", "45")`) set on top, written out again. A
/// syntax error of `text` is located in `origin`.
pub fn apply_overrides(text: &str, origin: &str, overrides: &[(String, String)]) -> Result<String> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| Error::ScenarioSyntax {
        location: e
            .span()
            .map(|span| location(origin, text, span.start))
            .unwrap_or_else(|| format!("{origin}: ")),
        message: e.message().trim().to_string(),
    })?;
    for (key, value) in overrides {
        set_dotted(&mut table, key, parse_value(key, value)?)?;
    }
    toml::to_string(&table).map_err(|e| invalid("(overrides)", "", e.to_string()))
}

/// A serde error of a TOML document with the dotted key it happened at
/// (`actuation.waveform`, `actuation.failed_actuators[2]`), recorded by
/// `serde_path_to_error` while deserializing (`None`: not inside a key).
#[derive(Debug)]
pub struct KeyedError {
    /// The key path, if the error is inside one.
    pub key: Option<String>,
    /// The value at that key as TOML text (`[[1], 2]`), where it is known.
    pub value: Option<String>,
    /// The error (its span, where toml knows it, points into the text).
    pub error: toml::de::Error,
}

impl From<serde_path_to_error::Error<toml::de::Error>> for KeyedError {
    fn from(e: serde_path_to_error::Error<toml::de::Error>) -> Self {
        let path = e.path().to_string();
        // `.` is the document itself; `?` a segment serde could not name
        let key = (path != "." && !path.contains('?')).then_some(path);
        KeyedError {
            key,
            value: None,
            error: e.into_inner(),
        }
    }
}

/// Deserializes `T` from the TOML document `text`, with the key of an error.
pub fn from_str_keyed<T: serde::de::DeserializeOwned>(
    text: &str,
) -> std::result::Result<T, Box<KeyedError>> {
    let de = toml::Deserializer::parse(text).map_err(|error| {
        Box::new(KeyedError {
            key: None,
            value: None,
            error,
        })
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let mut e = Box::new(KeyedError::from(e));
        e.value = e
            .error
            .span()
            .and_then(|span| text.get(span))
            .map(|v| v.trim().to_string());
        e
    })
}

/// Deserializes `T` from a TOML table, with the key of an error.
pub fn from_table_keyed<T: serde::de::DeserializeOwned>(
    table: toml::Table,
) -> std::result::Result<T, Box<KeyedError>> {
    let copy = table.clone();
    serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let mut e = Box::new(KeyedError::from(e));
        e.value = e
            .key
            .as_deref()
            .and_then(|k| lookup(&copy, k))
            .map(|v| v.to_string());
        e
    })
}

/// The value at a key path of `table` (`a.b`, `a.list[2]`).
fn lookup<'t>(table: &'t toml::Table, path: &str) -> Option<&'t toml::Value> {
    let mut parts = path.split('.');
    let mut value = table.get(parts.next()?.split('[').next()?)?;
    let index = |v: &'t toml::Value, segment: &str| {
        segment
            .split('[')
            .skip(1)
            .try_fold(v, |v, i| v.get(i.strip_suffix(']')?.parse::<usize>().ok()?))
    };
    value = index(value, path.split('.').next()?)?;
    for segment in parts {
        value = value.get(segment.split('[').next()?)?;
        value = index(value, segment)?;
    }
    Some(value)
}

/// The value serde names in an `unknown variant `X`, expected ...` error
/// (a spelling outside a closed set), or `None` for any other error.
pub fn unknown_variant(e: &toml::de::Error) -> Option<String> {
    e.message()
        .trim()
        .strip_prefix("unknown variant `")
        .and_then(|rest| rest.rsplit_once("`, expected"))
        .map(|(value, _)| value.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("a\nbc", 3), (2, 2));
        assert_eq!(location("f.toml", "a\nbc", 0), "f.toml:1:1: ");
    }

    #[test]
    fn dotted_keys_set_and_locate() {
        let mut t = toml::Table::new();
        set_dotted(&mut t, "a.b", toml::Value::Integer(1)).unwrap();
        assert_eq!(t["a"]["b"].as_integer(), Some(1));
        assert!(set_dotted(&mut t, "a..b", toml::Value::Integer(1)).is_err());
        assert_eq!(value_span("[a]\nb = 12\n", "a.b"), Some(8..10));
        assert_eq!(parse_value("k", "sine").unwrap().as_str(), Some("sine"));
        assert_eq!(
            parse_value("k", "[1, 2]")
                .unwrap()
                .as_array()
                .unwrap()
                .len(),
            2
        );
        assert!(parse_value("k", "1.2.3 x").is_err());
    }

    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Doc {
        section: Section,
    }

    #[derive(Debug, serde::Deserialize)]
    #[allow(dead_code)]
    struct Section {
        choice: Choice,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Choice {
        One,
        Two,
    }

    #[test]
    fn errors_name_their_key_and_unknown_spelling() {
        let e = from_str_keyed::<Doc>("[section]\nchoice = \"three\"\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("section.choice"));
        assert_eq!(unknown_variant(&e.error).as_deref(), Some("three"));
        let table: toml::Table = toml::from_str("[section]\nchoice = \"four\"\n").unwrap();
        let e = from_table_keyed::<Doc>(table).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("section.choice"));
        assert_eq!(unknown_variant(&e.error).as_deref(), Some("four"));
        // toml names no key for a list where a word belongs; the path does
        let e = from_str_keyed::<Doc>("[section]\nchoice = [[1], 2]\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("section.choice"));
    }
}
