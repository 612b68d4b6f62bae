//! `report.md` (the claims table, each claim's criterion, the figures) and
//! `claims.json` (the same, machine-readable), both written atomically.

use super::claims::{sig, Finding};
use super::{Mode, Report, Result};
use crate::output::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

/// Markdown table cell: no line breaks or pipes.
fn cell(text: &str) -> String {
    text.replace('|', "/").replace('\n', " ")
}

/// How many claims hold, do not hold and are uncertain, in words
/// (`2 hold, 1 does not hold, 6 uncertain`).
pub fn tally(report: &Report) -> String {
    let count = |o: Finding| report.claims.iter().filter(|c| c.verdict == o).count();
    let does = |n: usize| if n == 1 { "does" } else { "do" };
    format!(
        "{} hold, {} {} not hold, {} uncertain",
        count(Finding::Holds),
        count(Finding::DoesNotHold),
        does(count(Finding::DoesNotHold)),
        count(Finding::Uncertain)
    )
}

/// The report as Markdown.
pub fn markdown(report: &Report) -> String {
    let mut md = String::new();
    let mode = match report.mode {
        Mode::Quick => {
            "quick (coarse meshes, two steady cycles; a verdict can differ from the full run's)"
        }
        Mode::Full => "full (prototype-size robots, three steady cycles)",
    };
    let _ = writeln!(md, "# Reproducing Boxerbaum, Chiel & Quinn\n");
    let _ = writeln!(
        md,
        "Run: {mode}; device: {}; wall time {:.0} s. Of {} claims, by their criteria: {}. \
         A claim is uncertain when no part of its criterion fails by more than the numerical \
         error band of its numbers but one lies within that band of its bound.\n",
        report.device,
        report.wall_time_s,
        report.claims.len(),
        tally(report)
    );
    let _ = writeln!(
        md,
        "| # | claim | how tested (scenario; parameter = values) | measured | verdict |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|");
    for c in &report.claims {
        let _ = writeln!(
            md,
            "| {} | {} | {}; {} = {} | {} | {} |",
            c.id,
            cell(&c.title),
            cell(&c.scenario),
            cell(&c.parameter),
            cell(&c.values),
            cell(&c.headline),
            format_args!("**{}**", c.verdict)
        );
    }
    let _ = writeln!(md, "\n## Claims\n");
    for c in &report.claims {
        let _ = writeln!(md, "### {}. {}\n", c.id, c.title);
        let _ = writeln!(md, "- Method: {}", c.method);
        let _ = writeln!(md, "- Criterion: {}", c.criterion);
        let _ = writeln!(md, "- Measured: {}", c.headline);
        if !c.error_band.is_empty() {
            let _ = writeln!(md, "- Error band: {}", c.error_band);
        }
        let checks: Vec<String> = c.checks.iter().map(|k| k.describe(sig)).collect();
        let _ = writeln!(
            md,
            "- Checks (the criterion's units; value ± margin, the bound): {}",
            checks.join("; ")
        );
        let _ = writeln!(md, "- Verdict: **{}** — {}", c.verdict, c.reason);
        for f in &c.figures {
            let _ = writeln!(md, "\n![{f}]({f})");
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(md, "## Figures\n");
    for f in &report.figures {
        let _ = writeln!(md, "- [{f}]({f})");
    }
    let _ = writeln!(
        md,
        "\nEach figure is also drawn as SVG (the same name ending in `.svg`), and its data \
         is a CSV beside it (`.csv`: panel, axis labels, series, x, y)."
    );
    if !report.notes.is_empty() {
        let _ = writeln!(md, "\n## Notes\n");
        for n in &report.notes {
            let _ = writeln!(md, "- {n}");
        }
    }
    let _ = writeln!(
        md,
        "\nEvery number is in `claims.json` with the criterion that decides its verdict."
    );
    md
}

/// Writes `out/report.md` and `out/claims.json`.
pub fn write(out: &Path, report: &Report) -> Result<()> {
    write_atomic(
        &out.join("claims.json"),
        serde_json::to_string_pretty(report)?.as_bytes(),
    )?;
    write_atomic(&out.join("report.md"), markdown(report).as_bytes())?;
    Ok(())
}
