//! Line charts written as PNG or SVG files, and their data as CSV, for the
//! paper's figures and for sweeps of the simulator.
//!
//! A [`LineChart`] has a title, axis labels (with units), and any number of
//! [`Series`], each drawn solid, dashed or as markers in its own colour and named in the
//! legend; a series of discrete values (a sweep's) also marks its points
//! ([`Series::marked`]). An axis whose values are all whole numbers (a
//! count of waves or hoops, a list index) gets whole-number ticks.
//! [`LineChart::write`] draws one chart; [`write_stacked`] draws several
//! charts one above the other (the paper's Fig. 13 has position on top of
//! velocity), as PNG or, for a `.svg` path, as SVG ([`ImageFormat`]);
//! [`charts_csv`] gives the charts' data as a table. Text uses the DejaVu
//! Sans font shipped in `assets/fonts/` (no system fonts are read; an SVG
//! names the font family `sans-serif`). Every file is written to a
//! temporary sibling and renamed into place ([`crate::output`]), so a reader
//! never sees half a file.

use crate::error::{Error, Result};
use crate::output::table::{number, numbers_csv, Table};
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
    /// Also a filled circle at every point (discrete values joined by a
    /// line; [`LineStyle::Markers`] draws circles only).
    pub marked: bool,
}

impl Series {
    /// A solid black series.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series {
            name: name.into(),
            points,
            style: LineStyle::Solid,
            color: Rgb::BLACK,
            marked: false,
        }
    }

    /// The same series with a circle at every point as well as its line
    /// (the values of a sweep, discrete).
    pub fn marked(mut self) -> Self {
        self.marked = true;
        self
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
        // a whole-number axis of one value: one unit either side
        let whole_span = |values: &mut dyn Iterator<Item = f64>, margin: f64| {
            let values: Vec<f64> = values.collect();
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            if lo == hi && whole_numbers(&mut values.iter().copied()) {
                (lo - 1.0, hi + 1.0)
            } else {
                span(&mut values.into_iter(), margin)
            }
        };
        // markers at the ends stay whole inside the plotting area
        let marked = self
            .series
            .iter()
            .any(|s| s.marked || s.style == LineStyle::Markers);
        let x_margin = if marked { 0.03 } else { 0.0 };
        let x = self
            .x_range
            .unwrap_or_else(|| whole_span(&mut points().map(|p| p.0), x_margin));
        let y = self
            .y_range
            .unwrap_or_else(|| whole_span(&mut points().map(|p| p.1), 0.05));
        (x, y)
    }

    /// Whether the x and the y values are all whole numbers.
    fn whole_axes(&self) -> (bool, bool) {
        let points = || self.series.iter().flat_map(|s| s.points.iter());
        (
            whole_numbers(&mut points().map(|p| p.0)),
            whole_numbers(&mut points().map(|p| p.1)),
        )
    }

    /// Draws the chart into the PNG file `path` (atomically).
    pub fn write_png(&self, path: &Path) -> Result<()> {
        write_stacked_png(path, std::slice::from_ref(self))
    }

    /// Draws the chart into `path`, SVG for a `.svg` path, else PNG
    /// ([`write_stacked`]).
    pub fn write(&self, path: &Path) -> Result<()> {
        write_stacked(path, std::slice::from_ref(self))
    }
}

/// The image formats of a chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ImageFormat {
    /// A bitmap, the chart's size in pixels.
    #[default]
    Png,
    /// Vector graphics (text as `<text>` in the `sans-serif` family).
    Svg,
}

impl ImageFormat {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            ImageFormat::Png => "png",
            ImageFormat::Svg => "svg",
        }
    }

    /// SVG for a path ending in `.svg` (any case), else PNG.
    pub fn of_path(path: &Path) -> Self {
        match path.extension() {
            Some(e) if e.eq_ignore_ascii_case("svg") => ImageFormat::Svg,
            _ => ImageFormat::Png,
        }
    }
}

/// Whether every value is a whole number (an axis of counts or list
/// indices: drawn with whole-number ticks).
fn whole_numbers(values: &mut dyn Iterator<Item = f64>) -> bool {
    let mut any = false;
    for v in values {
        if !(v.abs() < 1e9 && v == v.round()) {
            return false;
        }
        any = true;
    }
    any
}

/// The ticks of a whole-number axis over `(lo, hi)`: at most one per
/// whole number (plotters picks steps of 1, 2, 5, 10, ... when it may draw
/// no more ticks than there are whole numbers in the range), at most 10.
fn whole_ticks((lo, hi): (f64, f64)) -> usize {
    let count = (hi.floor() - lo.ceil()).max(0.0) as usize + 1;
    count.clamp(1, 10)
}

/// The label of a tick on a whole-number axis: the number, or nothing
/// between whole numbers.
fn whole_label(v: &f64) -> String {
    if (v - v.round()).abs() < 1e-9 {
        format!("{v:.0}")
    } else {
        String::new()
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
    write_stacked_as(path, charts, ImageFormat::Png)
}

/// [`write_stacked_png`] as SVG for a `.svg` path ([`ImageFormat::of_path`]),
/// else PNG.
pub fn write_stacked(path: &Path, charts: &[LineChart]) -> Result<()> {
    write_stacked_as(path, charts, ImageFormat::of_path(path))
}

/// [`write_stacked_png`] in `format`, whatever the path's extension.
pub fn write_stacked_as(path: &Path, charts: &[LineChart], format: ImageFormat) -> Result<()> {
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
    write_atomic_with(path, |tmp| match format {
        ImageFormat::Png => draw_stacked(
            path,
            BitMapBackend::new(tmp, (width, height)).into_drawing_area(),
            charts,
        ),
        ImageFormat::Svg => draw_stacked(
            path,
            SVGBackend::new(tmp, (width, height)).into_drawing_area(),
            charts,
        ),
    })
}

/// Draws `charts` one above the other into `root` and presents it.
fn draw_stacked<DB: DrawingBackend>(
    path: &Path,
    root: DrawingArea<DB, Shift>,
    charts: &[LineChart],
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| plot_error(path, e.to_string());
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut rest = root.clone();
    for chart in charts {
        let (top, bottom) = rest.split_vertically(chart.size.1);
        draw_chart(&top, chart).map_err(|e| err(&e))?;
        rest = bottom;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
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
    let (x_whole, y_whole) = chart.whole_axes();
    let mut mesh = ctx.configure_mesh();
    mesh.x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 19))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205));
    // whole-number axes: ticks on whole numbers only, no lines between
    if x_whole {
        mesh.x_labels(whole_ticks((x0, x1)))
            .x_label_formatter(&whole_label)
            .x_max_light_lines(0);
    }
    if y_whole {
        mesh.y_labels(whole_ticks((y0, y1)))
            .y_label_formatter(&whole_label)
            .y_max_light_lines(0);
    }
    mesh.draw()?;
    for series in &chart.series {
        let Rgb(r, g, b) = series.color;
        let style = RGBColor(r, g, b).stroke_width(2);
        let fill = RGBColor(r, g, b).filled();
        let points = series.points.iter().copied();
        let marked = series.marked && series.style != LineStyle::Markers;
        let drawn = match series.style {
            LineStyle::Solid => ctx
                .draw_series(LineSeries::new(points, style))?
                .label(series.name.as_str()),
            LineStyle::Dashed => ctx
                .draw_series(DashedLineSeries::new(points, 10, 6, style))?
                .label(series.name.as_str()),
            LineStyle::Markers => ctx
                .draw_series(points.map(|p| Circle::new(p, 5, fill)))?
                .label(series.name.as_str()),
        };
        match (series.style, marked) {
            (LineStyle::Solid, false) => {
                drawn.legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 30, y)], style))
            }
            (LineStyle::Dashed, false) => drawn.legend(move |(x, y)| {
                DashedPathElement::new(vec![(x, y), (x + 30, y)], 8, 4, style)
            }),
            (LineStyle::Solid, true) => drawn.legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (30, 0)], style)
                    + Circle::new((15, 0), 4, fill)
            }),
            (LineStyle::Dashed, true) => drawn.legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + DashedPathElement::new(vec![(0, 0), (30, 0)], 8, 4, style)
                    + Circle::new((15, 0), 4, style)
            }),
            (LineStyle::Markers, _) => {
                drawn.legend(move |(x, y)| Circle::new((x + 15, y), 5, fill))
            }
        };
        if marked {
            // the markers of a dashed line are hollow, told apart from a solid one's
            let points = series.points.iter().copied();
            match series.style {
                LineStyle::Dashed => {
                    ctx.draw_series(points.map(|p| Circle::new(p, 4, style)))?;
                }
                _ => {
                    ctx.draw_series(points.map(|p| Circle::new(p, 4, fill)))?;
                }
            }
        }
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

/// The header of [`charts_csv`].
pub const CHARTS_CSV_HEADER: &str = "panel,x_label,y_label,series,x,y";

/// The data of `charts` as one CSV table, one row per point: the panel
/// (1 for the top chart of a stacked figure), its axis labels (with
/// units), the series' legend name, x and y in the axes' units, in the
/// dialect of [`crate::output::table`] (numbers in shortest round-trip form;
/// a label with commas, quotes or line breaks is quoted).
pub fn charts_csv(charts: &[LineChart]) -> String {
    let mut table = Table::new(CHARTS_CSV_HEADER.split(',')).expect("the header has columns");
    for (i, chart) in charts.iter().enumerate() {
        let panel = (i + 1).to_string();
        for series in &chart.series {
            for (x, y) in &series.points {
                table
                    .row([
                        panel.as_str(),
                        &chart.x_label,
                        &chart.y_label,
                        &series.name,
                        &number(*x),
                        &number(*y),
                    ])
                    .expect("six fields");
            }
        }
    }
    table.finish()
}

/// Writes `charts` as the image `path` ([`write_stacked`]: SVG for a
/// `.svg` path) and their data ([`charts_csv`]) beside it, the same name
/// ending in `.csv`. Every chart is checked before anything is written.
pub fn write_stacked_with_csv(path: &Path, charts: &[LineChart]) -> Result<()> {
    write_stacked(path, charts)?;
    write_atomic(&path.with_extension("csv"), charts_csv(charts).as_bytes())
}

/// Writes a table of numbers ([`numbers_csv`]: finite values, shortest
/// round-trip form) to `path` atomically.
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    let text = numbers_csv(header, rows)?;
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
    fn svg_for_an_svg_path_and_the_data_as_csv_beside_it() {
        let dir = temp_dir("svg");
        let svg = dir.join("chart.svg");
        let chart = chart().with_series(
            Series::new("a, quoted \"name\"", vec![(1.0, 2.0), (3.0, 1e-20)])
                .marked()
                .color(Rgb::GREEN),
        );
        write_stacked_with_csv(&svg, &[chart.clone(), chart.clone()]).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
        assert!(text.contains("test chart") && text.contains("sans-serif"));
        assert!(text.contains("<circle"), "marked points are circles");
        let csv = std::fs::read_to_string(dir.join("chart.csv")).unwrap();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(CHARTS_CSV_HEADER));
        let points: usize = chart.series.iter().map(|s| s.points.len()).sum();
        assert_eq!(csv.lines().count(), 1 + 2 * points);
        assert!(csv.contains("2,time t (s),speed v (m/s),\"a, quoted \"\"name\"\"\",3,1e-20\n"));
        assert_eq!(ImageFormat::of_path(Path::new("a.SVG")), ImageFormat::Svg);
        assert_eq!(ImageFormat::of_path(Path::new("a.png")), ImageFormat::Png);
        // PNG for any other path
        chart.write(&dir.join("chart.png")).unwrap();
        let png = std::fs::read(dir.join("chart.png")).unwrap();
        assert_eq!(png_size(&png), DEFAULT_SIZE);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn whole_number_axes_get_whole_number_ticks() {
        assert!(whole_numbers(&mut [1.0, 2.0, 3.0].into_iter()));
        assert!(!whole_numbers(&mut [1.0, 2.5].into_iter()));
        assert!(!whole_numbers(&mut std::iter::empty()));
        // 1, 2, 3 waves: three ticks, labelled without decimals
        assert_eq!(whole_ticks((1.0, 3.0)), 3);
        assert_eq!(whole_ticks((4.0, 44.0)), 10);
        assert_eq!(whole_ticks((1.9, 2.1)), 1);
        assert_eq!(whole_label(&2.0), "2");
        assert_eq!(whole_label(&1.2), "");
        // one value: one unit either side (not 1.9 to 2.1)
        let one =
            LineChart::new("t", "waves (-)", "y").with_series(Series::new("s", vec![(2.0, 0.5)]));
        assert_eq!(one.ranges().0, (1.0, 3.0));
        let chart = LineChart::new("waves", "waves (-)", "speed (m/s)")
            .with_series(Series::new("s", vec![(1.0, 0.1), (2.0, 0.2), (3.0, 0.15)]).marked());
        assert_eq!(chart.whole_axes(), (true, false));
        let dir = temp_dir("whole");
        let svg = dir.join("waves.svg");
        chart.write(&svg).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        // the x ticks are 1, 2, 3: no label with a decimal point on that axis
        // (plotters writes a text element's content on its own line)
        let label = |l: &str| text.contains(&format!("\n{l}\n</text>"));
        for l in ["1.5", "1.2", "2.5"] {
            assert!(!label(l), "tick {l} in {svg:?}");
        }
        for l in ["1", "2", "3", "0.1", "0.2"] {
            assert!(label(l), "no tick {l} in {svg:?}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
