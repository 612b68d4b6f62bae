//! The CSV dialect of `results.csv`: RFC 4180 quoting, numbers in their
//! shortest round-trip form.

/// Shortest round-trip form of a number, in exponent form when very small
/// or very large.
pub fn format_number(v: f64) -> String {
    let magnitude = v.abs();
    if v == 0.0 || (1e-5..1e16).contains(&magnitude) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// One CSV field, quoted when it holds a comma, a quote, a line break or
/// leading or trailing space.
fn escape(field: &str) -> String {
    let needs_quotes =
        field.contains([',', '"', '\n', '\r']) || field.starts_with(' ') || field.ends_with(' ');
    if needs_quotes {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// Appends `fields`, escaped, as one line to `out`.
pub(super) fn csv_line(out: &mut String, fields: &[String]) {
    let escaped: Vec<String> = fields.iter().map(|f| escape(f)).collect();
    out.push_str(&escaped.join(","));
    out.push('\n');
}

/// Parses CSV text (RFC 4180: quoted fields, doubled quotes) into records.
pub fn parse_csv(text: &str) -> Result<Vec<Vec<String>>, String> {
    let mut records = Vec::new();
    let mut record = Vec::new();
    let mut field = String::new();
    let mut chars = text.chars().peekable();
    let mut line = 1usize;
    let mut quoted = false;
    let mut at_field_start = true;
    while let Some(c) = chars.next() {
        if quoted {
            match c {
                '"' if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                '"' => quoted = false,
                '\n' => {
                    line += 1;
                    field.push(c);
                }
                _ => field.push(c),
            }
            continue;
        }
        match c {
            '"' if at_field_start => {
                quoted = true;
                at_field_start = false;
            }
            '"' => return Err(format!("line {line}: a quote inside an unquoted field")),
            ',' => {
                record.push(std::mem::take(&mut field));
                at_field_start = true;
            }
            '\r' if chars.peek() == Some(&'\n') => {}
            '\n' => {
                record.push(std::mem::take(&mut field));
                records.push(std::mem::take(&mut record));
                line += 1;
                at_field_start = true;
            }
            _ => {
                field.push(c);
                at_field_start = false;
            }
        }
    }
    if quoted {
        return Err(format!("line {line}: an unterminated quoted field"));
    }
    if !field.is_empty() || !record.is_empty() {
        record.push(field);
        records.push(record);
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_quotes_commas_and_empty_cells() {
        let fields: Vec<String> = ["a", "b,c", "say \"hi\"", "", "[0, 9]", "x\ny"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        let mut text = String::new();
        csv_line(&mut text, &fields);
        csv_line(&mut text, &fields);
        assert_eq!(
            text.lines().next(),
            Some("a,\"b,c\",\"say \"\"hi\"\"\",,\"[0, 9]\",\"x")
        );
        let parsed = parse_csv(&text).unwrap();
        assert_eq!(parsed, vec![fields.clone(), fields]);
        assert!(parse_csv("a,\"b\n").is_err());
        assert!(parse_csv("a,b\"c\n").is_err());
    }

    #[test]
    fn numbers_round_trip() {
        for v in [0.0, 1.0, -2.5, 1e-20, 0.1 + 0.2, 123456.789, 1e17, 6.02e23] {
            assert_eq!(format_number(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(format_number(60.0), "60");
        assert_eq!(format_number(1e-20), "1e-20");
    }
}
