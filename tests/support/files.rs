//! Output folders of the tests and reading back what a run wrote.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// A path for a test's output folder that does not exist yet: under the
/// target's temporary folder, named after the test binary, `name`, the
/// process and a counter, so that every call gives another folder.
#[track_caller]
pub fn temp_dir(name: &str) -> PathBuf {
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "braidworm-{}-{name}-{}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    // (left over from an earlier process of the same id)
    let _ = std::fs::remove_dir_all(&dir);
    assert!(!dir.exists(), "{} cannot be removed", dir.display());
    dir
}

/// [`temp_dir`], created empty.
#[track_caller]
pub fn fresh_dir(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

/// Names of the entries of `dir`, sorted (none if it does not exist).
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = match std::fs::read_dir(dir) {
        Ok(entries) => entries
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect(),
        Err(_) => Vec::new(),
    };
    names.sort();
    names
}

/// Checks that nothing half-written (a hidden temporary file) is left in
/// `dir`.
#[track_caller]
pub fn assert_no_hidden_files(dir: &Path) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "left {name} in {}", dir.display());
    }
}

/// The text of a file.
#[track_caller]
pub fn read_text(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A JSON file, parsed.
#[track_caller]
pub fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&read_text(path)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Header and rows of a CSV file of plain numbers (no quoting), every row
/// as wide as the header.
#[track_caller]
pub fn read_csv_numbers(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = read_text(path);
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap_or_else(|| panic!("{path:?}: no header"))
        .split(',')
        .map(str::to_string)
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|line| {
            let row: Vec<f64> = line
                .split(',')
                .map(|v| {
                    v.parse::<f64>()
                        .unwrap_or_else(|_| panic!("{path:?}: {v:?} is not a number"))
                })
                .collect();
            assert_eq!(row.len(), header.len(), "{path:?}: row {line:?}");
            row
        })
        .collect();
    (header, rows)
}

/// Header and rows of a CSV file with quoted fields (a sweep's
/// results.csv), read with the crate's own parser; every row fills every
/// column.
#[track_caller]
pub fn read_csv_fields(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = read_text(path);
    let mut records = braidworm::output::table::parse(&text)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(!records.is_empty(), "{}: no header", path.display());
    let header = records.remove(0);
    for r in &records {
        assert_eq!(r.len(), header.len(), "every row fills every column");
    }
    (header, records)
}

/// Index of the column called `name`.
#[track_caller]
pub fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// Width and height, px, from the IHDR chunk of a PNG file, after checking
/// its signature.
#[track_caller]
pub fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(bytes.len() > 33, "{path:?} is too short for a PNG");
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{path:?}: PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR", "{path:?}: first chunk");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20))
}
