//! Line charts written as PNG files, and a small CSV writer, for the paper's
//! figures and for sweeps of the simulator.
//!
//! A [`LineChart`] has a title, axis labels (with units), and any number of
//! [`Series`], each drawn solid, dashed or as markers in its own colour and named in the
//! legend. [`LineChart::write_png`] draws one chart; [`write_stacked_png`]
//! draws several charts one above the other (the paper's Fig. 13 has position
//! on top of velocity). Text uses the DejaVu Sans font shipped in
//! `assets/fonts/` (no system fonts are read). Every file is written to a
//! temporary sibling and renamed into place ([`crate::output`]), so a reader
//! never sees half a file.

use crate::error::{Error, Result};
use crate::output::{write_atomic, write_atomic_with};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::OnceLock;

/// Default chart size in pixels, `(width, height)`.
pub const DEFAULT_SIZE: (u32, u32) = (960, 600);

/// Largest accepted image side in pixels.
pub const MAX_SIDE: u32 = 8192;

/// Font family name under which the shipped font is registered.
const FONT: &str = "sans-serif";

/// Registers the shipped font once; the outcome is remembered.
fn ensure_font() -> std::result::Result<(), String> {
    static REGISTERED: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(
                FONT,
                FontStyle::Normal,
                include_bytes!("../assets/fonts/DejaVuSans.ttf"),
            )
            .map_err(|_| "the shipped font DejaVuSans.ttf could not be read".to_string())
        })
        .clone()
}

/// How a series' line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// A continuous line.
    #[default]
    Solid,
    /// A dashed line (dashes of 10 px, gaps of 6 px).
    Dashed,
    /// Filled circles at the points, no line (measured values over a curve).
    Markers,
}

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// Red.
    pub const RED: Rgb = Rgb(214, 39, 40);
    /// Blue.
    pub const BLUE: Rgb = Rgb(31, 119, 180);
    /// Green.
    pub const GREEN: Rgb = Rgb(44, 160, 44);
    /// Orange.
    pub const ORANGE: Rgb = Rgb(255, 127, 14);
    /// Purple.
    pub const PURPLE: Rgb = Rgb(148, 103, 189);
    /// Grey.
    pub const GREY: Rgb = Rgb(127, 127, 127);

    /// The `i`-th colour of a palette of distinguishable colours (cycles).
    pub fn palette(i: usize) -> Rgb {
        const COLOURS: [Rgb; 7] = [
            Rgb::BLUE,
            Rgb::ORANGE,
            Rgb::GREEN,
            Rgb::RED,
            Rgb::PURPLE,
            Rgb::GREY,
            Rgb::BLACK,
        ];
        COLOURS[i % COLOURS.len()]
    }
}

/// One named line of a chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Name shown in the legend.
    pub name: String,
    /// `(x, y)` points in the units of the chart's axes, joined in order;
    /// at least one, all finite.
    pub points: Vec<(f64, f64)>,
    /// Solid or dashed.
    pub style: LineStyle,
    /// Line colour.
    pub color: Rgb,
}

impl Series {
    /// A solid black series.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            style: LineStyle::Solid,
            color: Rgb::BLACK,
        }
    }

    /// The same series drawn dashed.
    pub fn dashed(mut self) -> Self {
        self.style = LineStyle::Dashed;
        self
    }

    /// The same series drawn as filled circles without a line.
    pub fn markers(mut self) -> Self {
        self.style = LineStyle::Markers;
        self
    }

    /// The same series in another colour.
    pub fn color(mut self, color: Rgb) -> Self {
        self.color = color;
        self
    }
}

/// Where the legend sits inside the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// Top left corner.
    UpperLeft,
    /// Top, centred.
    UpperMiddle,
    /// Top right corner.
    #[default]
    UpperRight,
    /// Bottom left corner.
    LowerLeft,
    /// Bottom, centred.
    LowerMiddle,
    /// Bottom right corner.
    LowerRight,
}

/// A titled line chart with labelled axes and a legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title above the chart.
    pub title: String,
    /// Label of the horizontal axis, with its unit: `"time t (s)"`.
    pub x_label: String,
    /// Label of the vertical axis, with its unit: `"velocity V (m/s)"`.
    pub y_label: String,
    /// The lines, drawn in order; at least one.
    pub series: Vec<Series>,
    /// Image size in pixels, `(width, height)`, each in `1..=MAX_SIDE`.
    pub size: (u32, u32),
    /// Fixed x range `(min, max)`; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range `(min, max)`; `None` fits the data with a 5 % margin.
    pub y_range: Option<(f64, f64)>,
    /// Legend placement.
    pub legend: LegendPosition,
}

impl LineChart {
    /// An empty chart of [`DEFAULT_SIZE`] with the given title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        LineChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            size: DEFAULT_SIZE,
            x_range: None,
            y_range: None,
            legend: LegendPosition::default(),
        }
    }

    /// The same chart with one more series.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// The same chart with the legend elsewhere.
    pub fn with_legend(mut self, legend: LegendPosition) -> Self {
        self.legend = legend;
        self
    }

    /// Checks that the chart can be drawn: a valid size, at least one series,
    /// every series non-empty with finite points, finite increasing ranges.
    /// `path` only labels the error.
    pub fn validate(&self, path: &Path) -> Result<()> {
        let fail = |message: String| Err(plot_error(path, message));
        let (w, h) = self.size;
        if w == 0 || h == 0 || w > MAX_SIDE || h > MAX_SIDE {
            return fail(format!(
                "image size {w} x {h} px is outside 1..={MAX_SIDE} px per side"
            ));
        }
        if self.series.is_empty() {
            return fail(format!("chart '{}' has no series", self.title));
        }
        for s in &self.series {
            if s.points.is_empty() {
                return fail(format!("series '{}' has no points", s.name));
            }
            if let Some((i, (x, y))) = s
                .points
                .iter()
                .enumerate()
                .find(|(_, (x, y))| !(x.is_finite() && y.is_finite()))
            {
                return fail(format!(
                    "series '{}' point {i} = ({x}, {y}) is not finite",
                    s.name
                ));
            }
        }
        for (axis, range) in [("x", self.x_range), ("y", self.y_range)] {
            if let Some((lo, hi)) = range {
                if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                    return fail(format!(
                        "{axis} range ({lo}, {hi}) must be finite with min < max"
                    ));
                }
            }
        }
        Ok(())
    }

    /// The x and y ranges to draw: the fixed ones or the data's, widened
    /// where the data span is zero.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let points = || self.series.iter().flat_map(|s| s.points.iter());
        let span = |values: &mut dyn Iterator<Item = f64>, margin: f64| {
            let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
            widen(lo, hi, margin)
        };
        let x = self
            .x_range
            .unwrap_or_else(|| span(&mut points().map(|p| p.0), 0.0));
        let y = self
            .y_range
            .unwrap_or_else(|| span(&mut points().map(|p| p.1), 0.05));
        (x, y)
    }

    /// Draws the chart into the PNG file `path` (atomically).
    pub fn write_png(&self, path: &Path) -> Result<()> {
        write_stacked_png(path, std::slice::from_ref(self))
    }
}

/// `(lo, hi)` with a relative margin, and a non-zero span even when
/// `lo == hi` (a constant series).
fn widen(lo: f64, hi: f64, margin: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > f64::EPSILON * hi.abs().max(lo.abs()).max(1e-300) {
        (lo - margin * span, hi + margin * span)
    } else {
        let pad = if lo.abs() > 0.0 { 0.05 * lo.abs() } else { 1.0 };
        (lo - pad, hi + pad)
    }
}

fn plot_error(path: &Path, message: impl Into<String>) -> Error {
    Error::Plot {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// Draws `charts` one above the other into the PNG file `path` (atomically).
/// The image is as wide as the widest chart and as tall as all of them
/// together. Every chart is checked with [`LineChart::validate`] before
/// anything is written.
pub fn write_stacked_png(path: &Path, charts: &[LineChart]) -> Result<()> {
    if charts.is_empty() {
        return Err(plot_error(path, "no charts to draw"));
    }
    for chart in charts {
        chart.validate(path)?;
    }
    let width = charts
        .iter()
        .map(|c| c.size.0)
        .max()
        .unwrap_or(DEFAULT_SIZE.0);
    let height: u64 = charts.iter().map(|c| u64::from(c.size.1)).sum();
    if height > u64::from(MAX_SIDE) {
        return Err(plot_error(
            path,
            format!("stacked height {height} px exceeds {MAX_SIDE} px"),
        ));
    }
    let height = height as u32;
    ensure_font().map_err(|m| plot_error(path, m))?;
    write_atomic_with(path, |tmp| {
        let err = |e: &dyn std::fmt::Display| plot_error(path, e.to_string());
        let root = BitMapBackend::new(tmp, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut rest = root.clone();
        for chart in charts {
            let (top, bottom) = rest.split_vertically(chart.size.1);
            draw_chart(&top, chart).map_err(|e| err(&e))?;
            rest = bottom;
        }
        root.present().map_err(|e| err(&e))?;
        Ok(())
    })
}

type DrawResult<E> = std::result::Result<(), DrawingAreaErrorKind<E>>;

/// Draws one chart into `area`.
fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &LineChart,
) -> DrawResult<DB::ErrorType> {
    let ((x0, x1), (y0, y1)) = chart.ranges();
    // Shrink a long title until it fits the width (down to 12 px).
    let max_width = area.dim_in_pixel().0.saturating_sub(2 * 18);
    let mut title_size = 26.0;
    while title_size > 12.0 {
        let (width, _) =
            area.estimate_text_size(&chart.title, &(FONT, title_size).into_text_style(area))?;
        if width <= max_width {
            break;
        }
        title_size -= 1.0;
    }
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, (FONT, title_size))
        .margin(18)
        .x_label_area_size(56)
        .y_label_area_size(88)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 19))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()?;
    for series in &chart.series {
        let Rgb(r, g, b) = series.color;
        let style = RGBColor(r, g, b).stroke_width(2);
        let points = series.points.iter().copied();
        match series.style {
            LineStyle::Solid => ctx
                .draw_series(LineSeries::new(points, style))?
                .label(series.name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], style)),
            LineStyle::Dashed => ctx
                .draw_series(DashedLineSeries::new(points, 10, 6, style))?
                .label(series.name.as_str())
                .legend(move |(x, y)| {
                    DashedPathElement::new(vec![(x, y), (x + 30, y)], 8, 4, style)
                }),
            LineStyle::Markers => {
                let fill = RGBColor(r, g, b).filled();
                ctx.draw_series(points.map(|p| Circle::new(p, 5, fill)))?
                    .label(series.name.as_str())
                    .legend(move |(x, y)| Circle::new((x + 15, y), 5, fill))
            }
        };
    }
    let position = match chart.legend {
        LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
        LegendPosition::UpperMiddle => SeriesLabelPosition::UpperMiddle,
        LegendPosition::UpperRight => SeriesLabelPosition::UpperRight,
        LegendPosition::LowerLeft => SeriesLabelPosition::LowerLeft,
        LegendPosition::LowerMiddle => SeriesLabelPosition::LowerMiddle,
        LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
    };
    ctx.configure_series_labels()
        .position(position)
        .margin(12)
        .legend_area_size(40)
        .label_font((FONT, 16))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Formats a CSV table: `header` then one line per row, values in Rust's
/// shortest round-trip form (exponent notation below 1e-5 and from 1e16). Every row must have `header.len()` finite
/// values; header names must not contain commas, quotes or line breaks.
pub fn csv_string(header: &[&str], rows: &[Vec<f64>]) -> Result<String> {
    if header.is_empty() {
        return Err(Error::out_of_domain(
            "csv header",
            "(empty)",
            "at least one column",
            "a table needs columns",
        ));
    }
    if let Some(bad) = header
        .iter()
        .find(|h| h.is_empty() || h.contains([',', '"', '\n', '\r']))
    {
        return Err(Error::out_of_domain(
            "csv header",
            format!("{bad:?}"),
            "non-empty names without commas, quotes or line breaks",
            "names are written unquoted",
        ));
    }
    let mut text = header.join(",");
    text.push('\n');
    for (i, row) in rows.iter().enumerate() {
        if row.len() != header.len() {
            return Err(Error::out_of_domain(
                format!("csv row {i}"),
                format!("{} values", row.len()),
                format!("{} values, one per column", header.len()),
                "every row fills every column",
            ));
        }
        for (j, v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::out_of_domain(
                    format!("csv row {i} column {}", header[j]),
                    v,
                    "a finite number",
                    "NaN and infinity have no physical meaning",
                ));
            }
            if j > 0 {
                text.push(',');
            }
            text.push_str(&format_number(*v));
        }
        text.push('\n');
    }
    Ok(text)
}

/// Shortest round-trip form of `v`, in exponent notation when very small or
/// very large (`1e-20`, not twenty zeros).
fn format_number(v: f64) -> String {
    let magnitude = v.abs();
    if v == 0.0 || (1e-5..1e16).contains(&magnitude) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// Writes a CSV table (see [`csv_string`]) to `path` atomically.
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    let text = csv_string(header, rows)?;
    write_atomic(path, text.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "braidworm-plot-{name}-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn png_size(bytes: &[u8]) -> (u32, u32) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&bytes[12..16], b"IHDR");
        let be =
            |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        (be(16), be(20))
    }

    fn chart() -> LineChart {
        LineChart::new("test chart", "time t (s)", "speed v (m/s)")
            .with_series(Series::new(
                "solid",
                vec![(0.0, 0.0), (1.0, 1.0), (2.0, 0.5)],
            ))
            .with_series(
                Series::new("dashed", vec![(0.0, 1.0), (2.0, 0.0)])
                    .dashed()
                    .color(Rgb::RED),
            )
    }

    #[test]
    fn writes_png_of_the_requested_size_and_no_temporary() {
        let dir = temp_dir("ok");
        let path = dir.join("chart.png");
        let mut c = chart();
        c.size = (400, 300);
        c.write_png(&path).unwrap();
        assert_eq!(png_size(&std::fs::read(&path).unwrap()), (400, 300));
        // A constant, single-point series still draws.
        let flat = LineChart::new("flat", "x (m)", "y (m)")
            .with_series(Series::new("one", vec![(1.0, 2.0)]));
        flat.write_png(&dir.join("flat.png")).unwrap();
        let stacked = dir.join("stacked.png");
        write_stacked_png(&stacked, &[chart(), flat]).unwrap();
        assert_eq!(png_size(&std::fs::read(&stacked).unwrap()), (960, 1200));
        let mut names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, ["chart.png", "flat.png", "stacked.png"]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_charts_are_errors_and_write_nothing() {
        let dir = temp_dir("bad");
        let path = dir.join("bad.png");
        let empty = LineChart::new("t", "x", "y");
        let mut no_points = chart();
        no_points.series[1].points.clear();
        let mut nan = chart();
        nan.series[0].points[1].1 = f64::NAN;
        let mut inf = chart();
        inf.series[0].points[0].0 = f64::INFINITY;
        let mut zero_size = chart();
        zero_size.size = (0, 100);
        let mut bad_range = chart();
        bad_range.y_range = Some((1.0, 1.0));
        for c in [empty, no_points, nan, inf, zero_size, bad_range] {
            match c.write_png(&path) {
                Err(Error::Plot { .. }) => {}
                other => panic!("expected a plot error, got {other:?}"),
            }
        }
        assert!(write_stacked_png(&path, &[]).is_err());
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn csv_rows_are_checked() {
        let text = csv_string(&["a", "b"], &[vec![1.0, 0.25], vec![-2.5, 1e-20]]).unwrap();
        assert_eq!(text, "a,b\n1,0.25\n-2.5,1e-20\n");
        assert!(csv_string(&["a", "b"], &[vec![1.0]]).is_err());
        assert!(csv_string(&["a"], &[vec![f64::NAN]]).is_err());
        assert!(csv_string(&["a,b"], &[]).is_err());
        assert!(csv_string(&[], &[]).is_err());
    }
}
