//! The sensitivity figure of README "Assumptions": reads the `results.csv`
//! of `assets/sweeps/sensitivity.toml` (variant 0 the prototype, variants
//! 2i+1 and 2i+2 the i-th assumption alone at its low and high value) and
//! draws, for each assumption, the speed change against the change of its
//! value (both relative to the prototype), with the elasticity
//! `d ln v / d ln x` of each in its legend and a table on stdout.
//!
//! ```sh
//! braidworm sweep assets/sweeps/sensitivity.toml --out /tmp/sensitivity
//! cargo run --release --example sensitivity -- /tmp/sensitivity/results.csv docs/images/sensitivity.svg
//! ```

use braidworm::plot::{LegendPosition, LineChart, Rgb, Series};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, csv_path, figure] = args.as_slice() else {
        return Err("usage: sensitivity RESULTS.csv FIGURE.(png|svg)".into());
    };
    let mut reader = csv::Reader::from_path(csv_path)?;
    let header: Vec<String> = reader.headers()?.iter().map(str::to_string).collect();
    let rows: Vec<Vec<String>> = reader
        .records()
        .map(|r| r.map(|r| r.iter().map(str::to_string).collect()))
        .collect::<Result<_, _>>()?;
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{csv_path}: no column {name}"))
    };
    let (id, speed) = (col("id")?, col("speed_m_per_s")?);
    let number = |row: &[String], c: usize| row[c].parse::<f64>().unwrap_or(f64::NAN);
    let by_id = |i: usize| {
        rows.iter()
            .find(|r| r[id] == i.to_string())
            .ok_or_else(|| format!("{csv_path}: no variant {i}"))
    };
    // the parameters are the columns between `repeat` and the metrics
    let first = col("repeat")? + 1;
    let parameters: Vec<&String> = header[first..col("speed_m_per_s")?]
        .iter()
        .take_while(|h| h.contains('.'))
        .collect();
    let base = by_id(0)?;
    let v0 = number(base, speed);
    let mut chart = LineChart::new(
        "Prototype: speed against each assumed value, one at a time",
        "value / prototype's value",
        "speed change (%)",
    )
    .with_legend(LegendPosition::UpperLeft);
    println!("| assumption | prototype | low → speed | high → speed | elasticity |");
    println!("|---|---|---|---|---|");
    for (i, name) in parameters.iter().enumerate() {
        let c = col(name)?;
        let (lo, hi) = (by_id(2 * i + 1)?, by_id(2 * i + 2)?);
        let x0 = number(base, c);
        let points: Vec<(f64, f64)> = [lo, base, hi]
            .iter()
            .map(|r| (number(r, c) / x0, 100.0 * (number(r, speed) / v0 - 1.0)))
            .collect();
        let elasticity =
            ((number(hi, speed) / number(lo, speed)).ln()) / ((number(hi, c) / number(lo, c)).ln());
        println!(
            "| `{name}` | {} | {} → {:.2} mm/s | {} → {:.2} mm/s | {elasticity:+.2} |",
            base[c],
            lo[c],
            1e3 * number(lo, speed),
            hi[c],
            1e3 * number(hi, speed)
        );
        let short = name.rsplit('.').next().unwrap_or(name);
        chart = chart.with_series(
            Series::new(format!("{short} ({elasticity:+.2})"), points)
                .markers()
                .color(Rgb::palette(i)),
        );
    }
    println!("prototype: {:.2} mm/s", 1e3 * v0);
    chart.write(std::path::Path::new(figure))?;
    println!("wrote {figure}");
    Ok(())
}
