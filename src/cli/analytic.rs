//! `braidworm analytic`: the paper's analytic model on the command line —
//! four-bar strain (eqs. 3–8), the strain-vs-angle curve (Fig. 12), the cam
//! waveforms (Fig. 11) and the kinematics of a point (eqs. 10–12, Fig. 13).
//!
//! Every option is checked before anything is created or written; a bad
//! value ends the program with exit code 2 and one line naming the option,
//! the value and the allowed range. Files are written atomically.

use super::UsageError;
use braidworm::analytic::{self, FourBar, Kinematics};
use braidworm::cam::{TravellingWave, WaveDirection, Waveform};
use braidworm::output::ensure_dir;
use braidworm::plot::{
    write_csv, write_stacked_as, write_stacked_png, ImageFormat, LegendPosition, LineChart, Rgb,
    Series,
};
use braidworm::reproduce::figures::fig11_chart;
use braidworm::Error;
use clap::{Args, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};

/// The paper's analytic model: four-bar strain, cam waveforms, kinematics.
///
/// Lengths of the mesh cell (--d, --contraction) share one unit; only their
/// ratio matters for the strain. Angles are in degrees, times in s, speeds
/// in m/s, the body length in m.
#[derive(Debug, Args)]
pub struct AnalyticArgs {
    /// What to compute.
    #[command(subcommand)]
    pub command: AnalyticCommand,
}

/// The subcommands of `braidworm analytic`.
#[derive(Debug, Subcommand)]
pub enum AnalyticCommand {
    /// Axial strain of one mesh cell under a hoop contraction (eqs. 3–8).
    ///
    /// A cell of the braided mesh is a rhombus with hoop diagonal d and
    /// vertex angle alpha at the ends of d. Contracting the hoop diagonal by
    /// c lengthens the axial diagonal from e = d tan(alpha/2) to
    /// e' = sqrt((d / cos(alpha/2))^2 - (d - c)^2); the strain is
    /// eps = (e' - e) / e. Prints f, d', e, e' and eps.
    Strain(StrainArgs),
    /// Fig. 12: axial strain against the initial angle alpha at a fixed
    /// hoop contraction.
    ///
    /// Writes DIR/fig12_strain_vs_alpha.csv (columns alpha_deg, strain,
    /// axial_length, rest_axial_length; lengths in the unit of --d) and
    /// DIR/fig12_strain_vs_alpha.png and .svg. Small start angles give the most
    /// strain (but need the largest actuator forces).
    AlphaSweep(AlphaSweepArgs),
    /// Fig. 11: cam waveforms, one line per cam arm ratio b/a.
    ///
    /// A cam head on an arm of length b turns about an axis; the cable leaves
    /// its sheath at a distance a > b from it. The normalised pull
    /// w = ((a + b) - sqrt(a^2 + b^2 - 2ab cos phi)) / (2b) (1 = hoop fully
    /// contracted) is drawn against the phase phi / 360 deg. As b/a -> 1 the
    /// turn through full contraction (phi = 0) sharpens into a near-singularity
    /// (its curvature grows like 1 / (1 - b/a); the steepest slope stays pi
    /// per cycle). Writes
    /// DIR/fig11_cam_waveforms.csv, .png and .svg and prints each waveform's mean,
    /// peak curvature and slopes.
    Cam(CamArgs),
    /// Fig. 13 (dashed lines): position and velocity of one point of the
    /// body, with a strain loss Q and with Q = 0.
    ///
    /// The hoop at the point follows c(t) = c_max w(f t); the point moves at
    /// V(t) = (eps(c(t)) - Q) V_wave (eqs. 11, 12) and its position is the
    /// time integral of V (eqs. 10, 12). The frequency is
    /// f = V_wave n_waves / body_length. Writes DIR/fig13_kinematics.csv
    /// (time, phase, contraction, strain, position and velocity with Q and
    /// with Q = 0) and DIR/fig13_kinematics.png and .svg (position on top,
    /// velocity below), and prints the mean speed, stride per cycle and cycle time.
    Kinematics(KinematicsArgs),
}

/// Writes `charts` stacked as the PNG `png` and as SVG beside it (the
/// same name ending in `.svg`), as `reproduce` writes its figures
/// (`src/reproduce/figures.rs`).
fn write_png_and_svg(png: &Path, charts: &[LineChart]) -> Result<(), Error> {
    write_stacked_png(png, charts)?;
    write_stacked_as(&png.with_extension("svg"), charts, ImageFormat::Svg)
}

/// Options of `braidworm analytic strain`.
#[derive(Debug, Args)]
pub struct StrainArgs {
    /// Vertex angle alpha of the cell at the ends of the hoop diagonal, in
    /// degrees, strictly between 0 and 180 (alpha/2 is the angle between a
    /// strand and the hoop).
    #[arg(long, allow_negative_numbers = true)]
    pub alpha_deg: f64,
    /// Hoop diagonal d of the cell at rest (any length unit, > 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub d: f64,
    /// Hoop contraction c, in the unit of --d, 0 <= c < d.
    #[arg(long, allow_negative_numbers = true)]
    pub contraction: f64,
}

/// Options of `braidworm analytic alpha-sweep`.
#[derive(Debug, Args)]
pub struct AlphaSweepArgs {
    /// Fixed hoop contraction c, in the unit of --d, 0 <= c < d.
    #[arg(long, allow_negative_numbers = true)]
    pub contraction: f64,
    /// Hoop diagonal d of the cell at rest (any length unit, > 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub d: f64,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// First angle of the sweep, degrees, strictly between 0 and 180.
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    pub from_deg: f64,
    /// Last angle of the sweep, degrees, greater than --from-deg and below 180.
    #[arg(long, default_value_t = 170.0, allow_negative_numbers = true)]
    pub to_deg: f64,
    /// Number of equally spaced angles, both ends included (>= 2; the
    /// default gives 1-degree steps).
    #[arg(long, default_value_t = 161)]
    pub steps: usize,
}

/// Options of `braidworm analytic cam`.
#[derive(Debug, Args)]
pub struct CamArgs {
    /// Comma-separated cam arm ratios b/a, each strictly between 0 and 1.
    #[arg(long, default_value = "0.3,0.6,0.9", allow_hyphen_values = true)]
    pub arm_ratios: String,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Number of cycles to draw (> 0, at most 100).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub cycles: f64,
    /// Samples per cycle in the CSV and the plot (8 to 10000).
    #[arg(long, default_value_t = 720)]
    pub samples_per_cycle: usize,
}

/// Waveform of the hoop actuators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WaveformKind {
    /// The prototype's law-of-cosines cam (set --arm-ratio).
    Cam,
    /// w = (1 + cos(2 pi phase)) / 2.
    Sine,
}

/// Options of `braidworm analytic kinematics`.
#[derive(Debug, Args)]
pub struct KinematicsArgs {
    /// Vertex angle alpha of the mesh cells, degrees, strictly between 0 and 180.
    #[arg(long, allow_negative_numbers = true)]
    pub alpha_deg: f64,
    /// Peak hoop contraction c_max, in the unit of --d, 0 <= c_max < d.
    #[arg(long, allow_negative_numbers = true)]
    pub contraction: f64,
    /// Number of waves on the body, n_waves (> 0).
    #[arg(long, allow_negative_numbers = true)]
    pub waves: f64,
    /// Speed of the contraction wave along the body, V_wave, in m/s (> 0).
    #[arg(long, allow_negative_numbers = true)]
    pub wave_speed: f64,
    /// Strain loss Q of eq. (12) (dimensionless, 0 <= Q <= <eps>, the
    /// cycle-mean strain; Q larger than the momentary strain makes the point
    /// move backwards for a while).
    #[arg(long, allow_negative_numbers = true)]
    pub q: f64,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Waveform of the hoop actuators.
    #[arg(long, value_enum, default_value_t = WaveformKind::Cam)]
    pub waveform: WaveformKind,
    /// Cam arm ratio b/a, strictly between 0 and 1 (used with --waveform cam).
    #[arg(long, default_value_t = 0.6, allow_negative_numbers = true)]
    pub arm_ratio: f64,
    /// Body length L in m (> 0); the wavelength is L / n_waves.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub body_length: f64,
    /// Hoop diagonal d of a cell at rest (> 0, unit of --contraction).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub d: f64,
    /// Number of cycles to draw (> 0, at most 100).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub cycles: f64,
    /// Samples per cycle in the CSV and the plot (8 to 10000).
    #[arg(long, default_value_t = 200)]
    pub samples_per_cycle: usize,
}

/// Runs `braidworm analytic ...`.
pub fn run(args: AnalyticArgs) -> anyhow::Result<()> {
    match args.command {
        AnalyticCommand::Strain(a) => run_strain(a),
        AnalyticCommand::AlphaSweep(a) => run_alpha_sweep(a),
        AnalyticCommand::Cam(a) => run_cam(a),
        AnalyticCommand::Kinematics(a) => run_kinematics(a),
    }
}

/// Renames the value of a library domain error to the command-line option
/// it came from, using `(library name, option)` pairs.
fn as_option(error: Error, names: &[(&str, &str)]) -> Error {
    match error {
        Error::OutOfDomain {
            name,
            value,
            allowed,
            reason,
        } => {
            let name = names
                .iter()
                .find(|(lib, _)| *lib == name)
                .map(|(_, opt)| opt.to_string())
                .unwrap_or(name);
            Error::OutOfDomain {
                name,
                value,
                allowed,
                reason,
            }
        }
        other => other,
    }
}

/// Formats an input value for echoing: Rust's shortest round-trip form,
/// in exponent notation when very small or very large.
fn show(v: f64) -> String {
    if v == 0.0 || (1e-4..1e9).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// Formats a computed value with 6 decimals, or 6 significant digits in
/// exponent notation when that would hide it.
fn sig(v: f64) -> String {
    if v == 0.0 || (1e-3..1e7).contains(&v.abs()) {
        format!("{v:.6}")
    } else {
        format!("{v:.5e}")
    }
}

/// `v`, or 0 where it is rounding noise against `scale`.
fn snap(v: f64, scale: f64) -> f64 {
    if v.abs() < 1e-12 * scale.abs() {
        0.0
    } else {
        v
    }
}

/// Checks a count option against `lo..=hi`.
fn check_count(option: &str, value: usize, lo: usize, hi: usize) -> Result<usize, Error> {
    if (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(Error::out_of_domain(
            option,
            value,
            format!("{lo} to {hi}"),
            "the number of samples must be usable and finite in memory",
        ))
    }
}

/// Checks a cycle count: finite, `> 0`, at most 100.
fn check_cycles(cycles: f64) -> Result<f64, Error> {
    braidworm::error::require_finite("--cycles", cycles)?;
    if cycles > 0.0 && cycles <= 100.0 {
        Ok(cycles)
    } else {
        Err(Error::out_of_domain(
            "--cycles",
            cycles,
            "greater than 0 and at most 100",
            "the plot shows a positive, readable number of cycles",
        ))
    }
}

/// Creates the output folder, reporting failure as a usage error.
fn prepare_out(out: &Path) -> anyhow::Result<()> {
    if out.as_os_str().is_empty() {
        return Err(UsageError(
            "--out = \"\" is not a folder: give the path of an output folder".into(),
        )
        .into());
    }
    ensure_dir(out).map_err(|e| {
        UsageError(format!(
            "--out = {} is not a writable folder ({e})",
            out.display()
        ))
    })?;
    Ok(())
}

fn run_strain(a: StrainArgs) -> anyhow::Result<()> {
    let names = [
        ("d", "--d"),
        ("alpha_deg", "--alpha-deg"),
        ("c", "--contraction"),
    ];
    let cell = FourBar::from_degrees(a.d, a.alpha_deg).map_err(|e| as_option(e, &names))?;
    let c = a.contraction;
    let d_prime = cell
        .contracted_hoop_length(c)
        .map_err(|e| as_option(e, &names))?;
    let e_prime = cell.axial_length(c).map_err(|e| as_option(e, &names))?;
    let eps = cell.strain(c).map_err(|e| as_option(e, &names))?;
    outln!(
        "four-bar cell: d = {}, alpha = {} deg, hoop contraction c = {} (lengths in the unit of d)",
        show(a.d),
        show(a.alpha_deg),
        show(c)
    );
    outln!(
        "  side                f  = d / (2 cos(alpha/2))        = {}   eq. (3)",
        sig(cell.side())
    );
    outln!(
        "  contracted hoop     d' = d - c                       = {}   eq. (4)",
        sig(d_prime)
    );
    outln!(
        "  rest axial          e  = d tan(alpha/2)              = {}   eq. (7)",
        sig(cell.rest_axial_length())
    );
    outln!(
        "  contracted axial    e' = sqrt((2f)^2 - d'^2)         = {}   eq. (5)",
        sig(e_prime)
    );
    outln!(
        "  axial strain        eps = (e' - e) / e              = {} ({} %)   eq. (8)",
        sig(eps),
        sig(100.0 * eps)
    );
    Ok(())
}

fn run_alpha_sweep(a: AlphaSweepArgs) -> anyhow::Result<()> {
    let names = [
        ("d", "--d"),
        ("from_deg", "--from-deg"),
        ("to_deg", "--to-deg"),
        ("steps", "--steps"),
        ("c", "--contraction"),
    ];
    check_count("--steps", a.steps, 2, 1_000_000)?;
    let points = analytic::alpha_sweep_deg(a.contraction, a.d, a.from_deg, a.to_deg, a.steps)
        .map_err(|e| as_option(e, &names))?;
    let rows: Vec<Vec<f64>> = points
        .iter()
        .map(|p| vec![p.alpha_deg, p.strain, p.axial_length, p.rest_axial_length])
        .collect();
    let chart = LineChart::new(
        format!(
            "Fig. 12: axial strain vs initial angle (c = {}, d = {})",
            show(a.contraction),
            show(a.d)
        ),
        "initial vertex angle α (deg)",
        "axial strain ε = (e' − e) / e (−)",
    )
    .with_series(
        Series::new(
            format!("eq. (8), c / d = {}", show(a.contraction / a.d)),
            points.iter().map(|p| (p.alpha_deg, p.strain)).collect(),
        )
        .color(Rgb::BLUE),
    );
    prepare_out(&a.out)?;
    let csv = a.out.join("fig12_strain_vs_alpha.csv");
    let png = a.out.join("fig12_strain_vs_alpha.png");
    write_csv(
        &csv,
        &["alpha_deg", "strain", "axial_length", "rest_axial_length"],
        &rows,
    )?;
    write_png_and_svg(&png, std::slice::from_ref(&chart))?;
    let (first, last) = (&points[0], &points[points.len() - 1]);
    outln!(
        "strain at c = {} (d = {}): {} at alpha = {} deg down to {} at {} deg",
        show(a.contraction),
        show(a.d),
        sig(first.strain),
        show(first.alpha_deg),
        sig(last.strain),
        show(last.alpha_deg)
    );
    outln!("wrote {}", csv.display());
    outln!("wrote {}", png.display());
    Ok(())
}

/// Parses `--arm-ratios`: a non-empty comma-separated list of cam ratios.
fn parse_arm_ratios(text: &str) -> Result<Vec<(f64, Waveform)>, Error> {
    let allowed = "a comma-separated list of at least one ratio b/a, each strictly between 0 and 1";
    if text.trim().is_empty() {
        return Err(Error::out_of_domain(
            "--arm-ratios",
            format!("{text:?}"),
            allowed,
            "Fig. 11 needs at least one cam",
        ));
    }
    text.split(',')
        .map(|item| {
            let item = item.trim();
            let ratio: f64 = item.parse().map_err(|_| {
                Error::out_of_domain(
                    "--arm-ratios",
                    format!("{text:?} (item {item:?} is not a number)"),
                    allowed,
                    "each item is the cam arm length over the cable-exit distance",
                )
            })?;
            let waveform =
                Waveform::cam(ratio).map_err(|e| as_option(e, &[("arm_ratio", "--arm-ratios")]))?;
            Ok((ratio, waveform))
        })
        .collect()
}

fn run_cam(a: CamArgs) -> anyhow::Result<()> {
    let cams = parse_arm_ratios(&a.arm_ratios)?;
    let cycles = check_cycles(a.cycles)?;
    let per_cycle = check_count("--samples-per-cycle", a.samples_per_cycle, 8, 10_000)?;
    let samples = (cycles * per_cycle as f64).ceil() as usize + 1;
    let phases: Vec<f64> = (0..samples)
        .map(|i| cycles * i as f64 / (samples - 1) as f64)
        .collect();
    let header_names: Vec<String> = cams
        .iter()
        .map(|(r, _)| format!("w_arm_ratio_{r}"))
        .collect();
    let mut header: Vec<&str> = vec!["phase_cycles", "cam_angle_deg"];
    header.extend(header_names.iter().map(String::as_str));
    let rows: Vec<Vec<f64>> = phases
        .iter()
        .map(|&p| {
            let mut row = vec![p, 360.0 * p];
            row.extend(cams.iter().map(|(_, w)| w.shape(p)));
            row
        })
        .collect();
    let chart = fig11_chart(&cams, &phases);
    prepare_out(&a.out)?;
    let csv = a.out.join("fig11_cam_waveforms.csv");
    let png = a.out.join("fig11_cam_waveforms.png");
    write_csv(&csv, &header, &rows)?;
    write_png_and_svg(&png, std::slice::from_ref(&chart))?;
    outln!(
        "{:>8}  {:>10}  {:>26}  {:>22}",
        "b/a",
        "mean w",
        "peak |w''| (1/cycle^2)",
        "|w'| at w = 0.95"
    );
    for (ratio, waveform) in &cams {
        outln!(
            "{:>8}  {:>10.6}  {:>26.3}  {:>22.5}",
            ratio,
            waveform.mean(),
            waveform.peak_curvature(4096),
            waveform.slope_near_peak(0.95)
        );
    }
    outln!("(the steepest slope |dw/dphase| is pi per cycle for every ratio, by the law of sines)");
    outln!("wrote {}", csv.display());
    outln!("wrote {}", png.display());
    Ok(())
}

/// `--q` against the cycle-mean strain `<eps>` of the cell and waveform:
/// Q is strain lost to slip (eq. 12), so at most the strain there is; at
/// `Q = <eps>` the point stands still on average.
fn check_q_below_mean_strain(q: f64, mean_strain: f64) -> Result<(), Error> {
    if q <= mean_strain {
        return Ok(());
    }
    Err(Error::out_of_domain(
        "--q",
        show(q),
        format!(
            "0 <= Q <= <eps> = {} (the cycle-mean strain of eq. 8 for this cell, contraction \
             and waveform)",
            show(mean_strain)
        ),
        "Q is strain lost to slip (eq. 12): at Q = <eps> all of the stride slips away and the \
         point stands still on average; a larger loss would drive it backwards",
    ))
}

fn run_kinematics(a: KinematicsArgs) -> anyhow::Result<()> {
    let names = [
        ("d", "--d"),
        ("alpha_deg", "--alpha-deg"),
        ("c_max", "--contraction"),
        ("q", "--q"),
        ("arm_ratio", "--arm-ratio"),
        ("waves", "--waves"),
        ("body_length", "--body-length"),
        ("wave_speed", "--wave-speed"),
        ("frequency", "--wave-speed"),
    ];
    let opt = |e: Error| as_option(e, &names);
    let cell = FourBar::from_degrees(a.d, a.alpha_deg).map_err(opt)?;
    let waveform = match a.waveform {
        WaveformKind::Cam => Waveform::cam(a.arm_ratio).map_err(opt)?,
        WaveformKind::Sine => Waveform::Sine,
    };
    // Check each wave option on its own so the error names the right one.
    for (option, value) in [
        ("--waves", a.waves),
        ("--body-length", a.body_length),
        ("--wave-speed", a.wave_speed),
    ] {
        braidworm::error::require_finite(option, value)?;
        if value <= 0.0 {
            return Err(Error::out_of_domain(
                option,
                value,
                "greater than 0",
                "the travelling wave needs a positive count, length and speed",
            )
            .into());
        }
    }
    let wave = TravellingWave::from_wave_speed(
        waveform,
        a.waves,
        a.body_length,
        a.wave_speed,
        WaveDirection::HeadToTail,
    )
    .map_err(opt)?;
    let ideal = Kinematics::new(cell, a.contraction, wave, 0.0).map_err(opt)?;
    let with_q = ideal.with_q(a.q).map_err(opt)?;
    check_q_below_mean_strain(a.q, ideal.mean_strain())?;
    let cycles = check_cycles(a.cycles)?;
    let per_cycle = check_count("--samples-per-cycle", a.samples_per_cycle, 8, 10_000)?;
    let samples = (cycles * per_cycle as f64).ceil() as usize + 1;
    let duration = cycles * with_q.cycle_time();
    let path_q = with_q.trajectory(duration, samples)?;
    let path_ideal = ideal.trajectory(duration, samples)?;

    let rows: Vec<Vec<f64>> = path_q
        .iter()
        .zip(&path_ideal)
        .map(|(q, i)| {
            vec![
                q.time,
                q.phase,
                q.contraction,
                q.strain,
                q.position,
                q.velocity,
                i.position,
                i.velocity,
            ]
        })
        .collect();
    let label_q = format!("analytic, Q = {}", show(a.q));
    // As in the paper's Fig. 13: the ideal (Q = 0) line is red dashed, the
    // slip-corrected analytic line black dashed.
    let label_ideal = "analytic, Q = 0 (ideal)";
    let describe = match &with_q.wave().waveform {
        Waveform::Cam { arm_ratio } => format!("cam b/a = {}", show(*arm_ratio)),
        Waveform::Sine => "sine".to_string(),
        Waveform::Table { .. } => "table".to_string(),
    };
    let setting = format!(
        "α = {}°, c/d = {}, {} waves, V_wave = {} m/s, {describe}",
        show(a.alpha_deg),
        show(a.contraction / a.d),
        show(a.waves),
        show(a.wave_speed)
    );
    let position = LineChart::new(
        format!("Fig. 13 (top): position of a point — {setting}"),
        "time t (s)",
        "position P (m)",
    )
    .with_legend(LegendPosition::UpperLeft)
    .with_series(
        Series::new(
            label_ideal,
            path_ideal.iter().map(|s| (s.time, s.position)).collect(),
        )
        .dashed()
        .color(Rgb::RED),
    )
    .with_series(
        Series::new(
            label_q.clone(),
            path_q.iter().map(|s| (s.time, s.position)).collect(),
        )
        .dashed()
        .color(Rgb::BLACK),
    );
    // The point starts fully contracted, at peak velocity: put the legend
    // at the centre, away from the curves (below a peak, above a trough).
    let mid_phase = (0.5 * cycles).fract();
    let velocity_legend = if (mid_phase - 0.5).abs() < 0.25 {
        LegendPosition::UpperMiddle
    } else {
        LegendPosition::LowerMiddle
    };
    let velocity = LineChart::new(
        "Fig. 13 (bottom): velocity of the point, V = (ε − Q) V_wave",
        "time t (s)",
        "velocity V (m/s)",
    )
    .with_legend(velocity_legend)
    .with_series(
        Series::new(
            label_ideal,
            path_ideal.iter().map(|s| (s.time, s.velocity)).collect(),
        )
        .dashed()
        .color(Rgb::RED),
    )
    .with_series(
        Series::new(
            label_q,
            path_q.iter().map(|s| (s.time, s.velocity)).collect(),
        )
        .dashed()
        .color(Rgb::BLACK),
    );

    prepare_out(&a.out)?;
    let csv = a.out.join("fig13_kinematics.csv");
    let png = a.out.join("fig13_kinematics.png");
    write_csv(
        &csv,
        &[
            "time_s",
            "phase_cycles",
            "contraction",
            "strain",
            "position_q_m",
            "velocity_q_m_per_s",
            "position_ideal_m",
            "velocity_ideal_m_per_s",
        ],
        &rows,
    )?;
    write_png_and_svg(&png, &[position, velocity])?;

    let min_velocity = |path: &[analytic::KinematicSample]| {
        path.iter()
            .map(|s| s.velocity)
            .fold(f64::INFINITY, f64::min)
    };
    let peak_strain = path_q.iter().map(|s| s.strain).fold(0.0, f64::max);
    outln!("kinematics of a point of the body (paper eqs. 10-12), {setting}");
    outln!(
        "  wave: wavelength {} m, frequency {} Hz, cycle time {} s",
        sig(with_q.wavelength()),
        sig(with_q.frequency()),
        sig(with_q.cycle_time())
    );
    outln!(
        "  strain: mean over a cycle {}, peak {}",
        sig(with_q.mean_strain()),
        sig(peak_strain)
    );
    outln!(
        "  {:<24}{:>16}{:>16}",
        "",
        format!("Q = {}", show(a.q)),
        "Q = 0 (ideal)"
    );
    let line = |name: &str, q: f64, i: f64| outln!("  {name:<24}{:>16}{:>16}", sig(q), sig(i));
    line("mean speed (m/s)", with_q.mean_speed(), ideal.mean_speed());
    line(
        "mean speed (m/min)",
        60.0 * with_q.mean_speed(),
        60.0 * ideal.mean_speed(),
    );
    line(
        "stride per cycle (m)",
        with_q.stride_per_cycle(),
        ideal.stride_per_cycle(),
    );
    line(
        "min velocity (m/s)",
        snap(min_velocity(&path_q), with_q.wave_speed()),
        snap(min_velocity(&path_ideal), with_q.wave_speed()),
    );
    outln!("wrote {}", csv.display());
    outln!("wrote {}", png.display());
    Ok(())
}
