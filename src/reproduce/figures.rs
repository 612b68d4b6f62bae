//! The report's figures: Figs. 11–13 of the paper and the claims' sweeps,
//! drawn with [`crate::plot`]. Each claim's own sweep plot is drawn by its
//! `plot` (see [`super::claims`]) with [`xy_stacked`]. Every figure is
//! written by [`write_figure`]: the PNG the report shows, the same charts
//! as SVG, and their data as CSV beside it.

use super::quasi_static::StrainPoint;
use crate::analytic::alpha_sweep_deg;
use crate::cam::Waveform;
use crate::error::Result;
use crate::metrics::trajectory::PointFit;
use crate::output::write_atomic;
use crate::plot::{
    charts_csv, write_stacked_as, write_stacked_png, ImageFormat, LegendPosition, LineChart, Rgb,
    Series,
};
use std::path::Path;

/// Writes a figure of the report: `charts` stacked as the PNG `path`, as
/// SVG beside it (the same name ending in `.svg`) and their data as CSV
/// ([`charts_csv`]: panel, axis labels, series, x, y; `.csv`).
pub fn write_figure(path: &Path, charts: &[LineChart]) -> Result<()> {
    write_stacked_png(path, charts)?;
    write_stacked_as(&path.with_extension("svg"), charts, ImageFormat::Svg)?;
    write_atomic(&path.with_extension("csv"), charts_csv(charts).as_bytes())
}

/// Arm ratios `b / a` of the report's Fig. 11.
pub const FIG11_ARM_RATIOS: [f64; 3] = [0.3, 0.6, 0.9];

/// The chart of Fig. 11: the normalised pull `w` of each `(b / a, cam)` at
/// `phases` (cycles): the report's Fig. 11 ([`fig11`]), and any other
/// ratios and phases (`braidworm analytic cam` draws the same chart).
pub fn fig11_chart(cams: &[(f64, Waveform)], phases: &[f64]) -> LineChart {
    let mut chart = LineChart::new(
        "Fig. 11: cam waveforms (law of cosines)",
        "phase (cycles; cam angle φ / 360°)",
        "normalised pull w = p / (2b) (−)",
    )
    .with_legend(LegendPosition::UpperRight);
    // head room above w = 1 for the legend
    chart.y_range = Some((-0.02, 1.5));
    for (i, (ratio, waveform)) in cams.iter().enumerate() {
        chart = chart.with_series(
            Series::new(
                format!("b/a = {ratio}"),
                phases.iter().map(|&p| (p, waveform.shape(p))).collect(),
            )
            .color(Rgb::palette(i)),
        );
    }
    chart
}

/// Fig. 11: the law-of-cosines cam's normalised pull over one cycle for
/// the arm ratios [`FIG11_ARM_RATIOS`].
pub fn fig11(path: &Path) -> Result<()> {
    let cams = FIG11_ARM_RATIOS
        .iter()
        .map(|&r| Ok((r, Waveform::cam(r)?)))
        .collect::<Result<Vec<_>>>()?;
    let phases: Vec<f64> = (0..=400).map(|k| k as f64 / 400.0).collect();
    write_figure(path, &[fig11_chart(&cams, &phases)])
}

/// Fig. 12: eq. (8) against the initial angle at fixed `c / d`, with the
/// quasi-static strain of simulated meshes as points.
pub fn fig12(path: &Path, points: &[StrainPoint], c_ratio: f64) -> Result<()> {
    let curve = alpha_sweep_deg(c_ratio, 1.0, 20.0, 100.0, 161)?;
    let chart = LineChart::new(
        format!("Fig. 12: axial strain vs initial angle (c / d = {c_ratio})"),
        "initial vertex angle α (deg)",
        "axial strain ε = (e' − e) / e (−)",
    )
    .with_series(
        Series::new(
            "eq. (8)",
            curve.iter().map(|p| (p.alpha_deg, p.strain)).collect(),
        )
        .color(Rgb::BLUE),
    )
    .with_series(
        Series::new(
            "simulated mesh, quasi-static",
            points.iter().map(|p| (p.alpha_deg, p.simulated)).collect(),
        )
        .markers()
        .color(Rgb::RED),
    );
    write_figure(path, &[chart])
}

/// Fig. 13: position (top) and velocity (bottom) of one point of the
/// segmented robot: simulation solid, eq. (12) with the fitted Q black
/// dashed, Q = 0 red dashed; the continuous mesh's point for comparison.
pub fn fig13(
    path: &Path,
    seg: &PointFit,
    continuous_position: &[(f64, f64)],
    continuous_velocity: &[(f64, f64)],
) -> Result<()> {
    let zip = |a: &[f64], b: &[f64]| a.iter().copied().zip(b.iter().copied()).collect();
    let q_label = format!("analytic, fitted Q = {:.3}", seg.q);
    let mut position = LineChart::new(
        "Fig. 13 (top): position of a point, segmented 2-D robot",
        "time since the start of the steady cycles t (s)",
        "position P (m)",
    )
    .with_legend(LegendPosition::UpperLeft)
    .with_series(
        Series::new("simulation, segmented", zip(&seg.time, &seg.position)).color(Rgb::BLUE),
    )
    .with_series(
        Series::new(q_label.clone(), zip(&seg.time, &seg.position_fit))
            .dashed()
            .color(Rgb::BLACK),
    )
    .with_series(
        Series::new(
            "analytic, Q = 0 (ideal)",
            zip(&seg.time, &seg.position_ideal),
        )
        .dashed()
        .color(Rgb::RED),
    );
    let mut velocity = LineChart::new(
        "Fig. 13 (bottom): velocity of the point (centred difference over 0.1 s)",
        "time since the start of the steady cycles t (s)",
        "velocity V (m/s)",
    )
    .with_legend(LegendPosition::UpperRight)
    .with_series(
        Series::new("simulation, segmented", zip(&seg.time, &seg.velocity)).color(Rgb::BLUE),
    )
    .with_series(
        Series::new(q_label, zip(&seg.time, &seg.velocity_fit))
            .dashed()
            .color(Rgb::BLACK),
    )
    .with_series(
        Series::new(
            "analytic, Q = 0 (ideal)",
            zip(&seg.time, &seg.velocity_ideal),
        )
        .dashed()
        .color(Rgb::RED),
    );
    if !continuous_position.is_empty() {
        position = position.with_series(
            Series::new("simulation, continuous mesh", continuous_position.to_vec())
                .color(Rgb::GREEN),
        );
        velocity = velocity.with_series(
            Series::new("simulation, continuous mesh", continuous_velocity.to_vec())
                .color(Rgb::GREEN),
        );
    }
    write_figure(path, &[position, velocity])
}

/// One panel of [`xy_stacked`]: y label and `(name, points, dashed)` series.
pub type Panel = (&'static str, Vec<(String, Vec<(f64, f64)>, bool)>);

/// Charts stacked one above the other sharing the x label; the first
/// carries `title`, series drawn in palette order (dashed when asked), each
/// point of these sweeps marked. With an empty `x_label` each panel's label
/// reads `"Y vs X"` and gives both. Panels of amounts (speed, stride,
/// tension, strain) include zero. Written by [`write_figure`].
pub fn xy_stacked(path: &Path, title: &str, x_label: &str, panels: &[Panel]) -> Result<()> {
    let charts: Vec<LineChart> = panels
        .iter()
        .enumerate()
        .map(|(i, (y_label, series))| {
            let name = if i == 0 {
                title.to_string()
            } else {
                String::new()
            };
            let (y, x) = match y_label.split_once(" vs ") {
                Some((y, x)) if x_label.is_empty() => (y, x),
                _ => (*y_label, x_label),
            };
            let mut chart = LineChart::new(name, x, y).with_legend(LegendPosition::UpperLeft);
            chart.size = (960, 480);
            // amounts (speeds, strides, tensions, strains) drawn from zero,
            // so that a flat curve looks flat
            let amount = ["speed (mm/s)", "stride", "tension", "strain"]
                .iter()
                .any(|k| y.contains(k));
            let (lo, hi) = series
                .iter()
                .flat_map(|(_, points, _)| points.iter().map(|p| p.1))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
            if amount && lo.is_finite() && hi > 0.0 {
                chart.y_range = Some((lo.min(0.0) - 0.05 * (hi - lo.min(0.0)), 1.15 * hi));
            }
            for (k, (n, points, dashed)) in series.iter().enumerate() {
                let s = Series::new(n.clone(), points.clone())
                    .color(Rgb::palette(k))
                    .marked();
                chart = chart.with_series(if *dashed { s.dashed() } else { s });
            }
            chart
        })
        .collect();
    write_figure(path, &charts)
}
