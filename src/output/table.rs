//! The one CSV dialect of every table braidworm writes (`results.csv` of a
//! sweep, `timeseries.csv` of `run`, the data beside each figure, the
//! tables of `analytic`) and reads back (resume, merge): written and read
//! by the `csv` crate, comma-separated, `\n` line ends, a field in double
//! quotes (quotes doubled) only where it holds a comma, a quote or a line
//! break. Numbers are written by [`number`] (shortest round-trip form) or
//! [`rounded`] (a fixed number of decimals, for figures whose last digits
//! are rounding noise); both write NaN as `NaN` and infinities as `inf` /
//! `-inf`, which Rust, Python and pandas read back as numbers.

use crate::error::{Error, Result};

/// The dialect's writer builder (what every table is written with).
fn builder() -> csv::WriterBuilder {
    let mut b = csv::WriterBuilder::new();
    b.delimiter(b',')
        .quote(b'"')
        .double_quote(true)
        .quote_style(csv::QuoteStyle::Necessary)
        .terminator(csv::Terminator::Any(b'\n'))
        .flexible(false)
        .has_headers(false);
    b
}

/// A CSV table being written in the dialect: a header, then rows with as
/// many fields as the header.
pub struct Table {
    writer: csv::Writer<Vec<u8>>,
    columns: usize,
    rows: usize,
}

impl Table {
    /// A table with the column names `header`.
    pub fn new<I, S>(header: I) -> Result<Self>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<str>,
    {
        let header: Vec<String> = header.into_iter().map(|h| h.as_ref().to_string()).collect();
        if header.is_empty() {
            return Err(Error::out_of_domain(
                "csv header",
                "(empty)",
                "at least one column",
                "a table needs columns",
            ));
        }
        let mut writer = builder().from_writer(Vec::new());
        writer
            .write_record(&header)
            .map_err(|e| csv_error("csv header", e))?;
        Ok(Table {
            writer,
            columns: header.len(),
            rows: 0,
        })
    }

    /// Appends one row; it must have one field per column.
    pub fn row<I, S>(&mut self, fields: I) -> Result<()>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<str>,
    {
        let fields: Vec<String> = fields.into_iter().map(|f| f.as_ref().to_string()).collect();
        if fields.len() != self.columns {
            return Err(Error::out_of_domain(
                format!("csv row {}", self.rows),
                format!("{} values", fields.len()),
                format!("{} values, one per column", self.columns),
                "every row fills every column",
            ));
        }
        self.writer
            .write_record(&fields)
            .map_err(|e| csv_error(&format!("csv row {}", self.rows), e))?;
        self.rows += 1;
        Ok(())
    }

    /// The table's text.
    pub fn finish(self) -> String {
        let bytes = self
            .writer
            .into_inner()
            .expect("writing to memory does not fail");
        String::from_utf8(bytes).expect("every field was a str")
    }
}

fn csv_error(what: &str, e: csv::Error) -> Error {
    Error::out_of_domain(
        what,
        e.to_string(),
        "a CSV record",
        "the table is malformed",
    )
}

/// Parses CSV text of the dialect (any record lengths) into records, the
/// header first. A file with CRLF line ends reads the same.
pub fn parse(text: &str) -> std::result::Result<Vec<Vec<String>>, String> {
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(b',')
        .quote(b'"')
        .double_quote(true)
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut records = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| match e.position() {
            Some(p) => format!("line {}: {e}", p.line()),
            None => format!("record {}: {e}", i + 1),
        })?;
        records.push(record.iter().map(str::to_string).collect());
    }
    Ok(records)
}

/// Shortest round-trip form of a number, in exponent form below 1e-5 and
/// from 1e16 (`1e-20`, not twenty zeros); `NaN`, `inf`, `-inf`.
pub fn number(v: f64) -> String {
    let magnitude = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&magnitude) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// `v` to `decimals` decimals, trailing zeros trimmed, never `-0`; `NaN`,
/// `inf`, `-inf` as [`number`] writes them.
pub fn rounded(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return v.to_string();
    }
    let text = format!("{v:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.')
    } else {
        &text
    };
    match text {
        "-0" => "0".to_string(),
        t => t.to_string(),
    }
}

/// A table of numbers: `header`, then one line per row in [`number`]'s
/// form. Every row must have `header.len()` finite values (NaN and
/// infinity are refused: these tables hold physical quantities).
pub fn numbers_csv<S: AsRef<str>>(header: &[S], rows: &[Vec<f64>]) -> Result<String> {
    let mut table = Table::new(header)?;
    for (i, row) in rows.iter().enumerate() {
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            let column = header.get(j).map_or("?", |h| h.as_ref());
            return Err(Error::out_of_domain(
                format!("csv row {i} column {column}"),
                row[j],
                "a finite number",
                "NaN and infinity have no physical meaning",
            ));
        }
        table.row(row.iter().map(|&v| number(v)))?;
    }
    Ok(table.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn awkward_fields_round_trip() {
        let fields = [
            "a",
            "b,c",
            "say \"hi\"",
            "",
            "[0, 9]",
            "x\ny",
            " lead",
            "cr\r\nlf",
        ];
        let mut t = Table::new(fields).unwrap();
        t.row(fields).unwrap();
        let text = t.finish();
        assert_eq!(
            text.lines().next(),
            Some("a,\"b,c\",\"say \"\"hi\"\"\",,\"[0, 9]\",\"x")
        );
        let parsed = parse(&text).unwrap();
        assert_eq!(parsed.len(), 2);
        for r in &parsed {
            assert_eq!(r, &fields.map(String::from).to_vec());
        }
        assert_eq!(
            parse("a,b\r\n1,2\r\n").unwrap(),
            vec![vec!["a", "b"], vec!["1", "2"]]
        );
    }

    #[test]
    fn rows_must_fill_the_header() {
        let mut t = Table::new(["a", "b"]).unwrap();
        assert!(t.row(["1"]).is_err());
        assert!(Table::new(Vec::<String>::new()).is_err());
    }

    #[test]
    fn number_tables_are_checked() {
        let text = numbers_csv(&["a", "b"], &[vec![1.0, 0.25], vec![-2.5, 1e-20]]).unwrap();
        assert_eq!(text, "a,b\n1,0.25\n-2.5,1e-20\n");
        assert!(numbers_csv(&["a", "b"], &[vec![1.0]]).is_err());
        assert!(numbers_csv(&["a"], &[vec![f64::NAN]]).is_err());
        assert!(numbers_csv::<&str>(&[], &[]).is_err());
        // a header name with a comma is quoted, and reads back whole
        let text = numbers_csv(&["x, m", "y"], &[vec![1.0, 2.0]]).unwrap();
        assert_eq!(parse(&text).unwrap()[0], vec!["x, m", "y"]);
    }

    #[test]
    fn numbers_round_trip() {
        for v in [0.0, 1.0, -2.5, 1e-20, 0.1 + 0.2, 123456.789, 1e17, 6.02e23] {
            assert_eq!(number(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(number(60.0), "60");
        assert_eq!(number(1e-20), "1e-20");
        assert!(number(f64::NAN).parse::<f64>().unwrap().is_nan());
        assert_eq!(
            number(f64::NEG_INFINITY).parse::<f64>().unwrap(),
            f64::NEG_INFINITY
        );
        assert_eq!(rounded(-0.000000000000000022962126831610672, 9), "0");
        assert_eq!(rounded(1.5, 9), "1.5");
        assert!(rounded(f64::NAN, 9).parse::<f64>().unwrap().is_nan());
    }
}
