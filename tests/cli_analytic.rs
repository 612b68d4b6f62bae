//! End-to-end tests of `braidworm analytic ...`: the CSV and PNG files of
//! Figs. 11–13, and the one-line, exit-code-2 answer to bad input.

mod support;

use std::path::Path;
use support::cli::run_args;
use support::files::{column, files_in, png_size, read_csv_numbers as read_csv, temp_dir};

/// Size of a single chart, px.
const CHART_SIZE: (u32, u32) = (960, 600);

#[test]
fn strain_prints_the_reference_value() {
    let stdout = run_args(&[
        "analytic",
        "strain",
        "--alpha-deg",
        "60",
        "--contraction",
        "0.1",
    ])
    .ok()
    .stdout;
    assert!(stdout.contains("0.252996"), "{stdout}");
    assert!(stdout.contains("0.723418"), "e' missing: {stdout}");
    let stdout = run_args(&[
        "analytic",
        "strain",
        "--alpha-deg",
        "90",
        "--contraction",
        "0.4",
        "--d",
        "2",
    ])
    .ok()
    .stdout;
    assert!(stdout.contains("0.166190"), "{stdout}");
}

#[test]
fn alpha_sweep_writes_fig12() {
    let out = temp_dir("alpha-sweep");
    let stdout = run_args(&[
        "analytic",
        "alpha-sweep",
        "--contraction",
        "0.1",
        "--d",
        "1",
        "--out",
        out.to_str().unwrap(),
    ])
    .ok()
    .stdout;
    assert!(stdout.contains("fig12_strain_vs_alpha.csv"));
    let (header, rows) = read_csv(&out.join("fig12_strain_vs_alpha.csv"));
    assert_eq!(
        header,
        ["alpha_deg", "strain", "axial_length", "rest_axial_length"]
    );
    assert_eq!(rows.len(), 161);
    assert_eq!(rows[0][0], 10.0);
    assert_eq!(rows[160][0], 170.0);
    let at_60 = rows
        .iter()
        .find(|r| r[0] == 60.0)
        .expect("a row at 60 degrees");
    assert!(
        (at_60[1] - 0.2530).abs() < 1e-4,
        "strain at 60 deg: {}",
        at_60[1]
    );
    assert!((at_60[2] - 0.723418).abs() < 1e-6);
    assert!(
        rows.windows(2).all(|w| w[1][1] < w[0][1]),
        "strain must fall with alpha"
    );
    assert_eq!(png_size(&out.join("fig12_strain_vs_alpha.png")), CHART_SIZE);
    assert_svg(&out.join("fig12_strain_vs_alpha.svg"), "strain");
    assert_eq!(
        files_in(&out),
        [
            "fig12_strain_vs_alpha.csv",
            "fig12_strain_vs_alpha.png",
            "fig12_strain_vs_alpha.svg"
        ],
        "no temporaries left"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn alpha_sweep_honours_range_and_steps() {
    let out = temp_dir("alpha-sweep-range");
    run_args(&[
        "analytic",
        "alpha-sweep",
        "--contraction",
        "0.2",
        "--from-deg",
        "30",
        "--to-deg",
        "90",
        "--steps",
        "7",
        "--out",
        out.to_str().unwrap(),
    ])
    .ok();
    let (_, rows) = read_csv(&out.join("fig12_strain_vs_alpha.csv"));
    let alphas: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(alphas, [30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0]);
    assert!(
        (rows[6][1] - 0.16619).abs() < 1e-5,
        "strain at 90 deg, c = 0.2: {}",
        rows[6][1]
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn cam_writes_fig11() {
    let out = temp_dir("cam");
    let stdout = run_args(&[
        "analytic",
        "cam",
        "--arm-ratios",
        "0.3,0.6,0.9",
        "--out",
        out.to_str().unwrap(),
    ])
    .ok()
    .stdout;
    let (header, rows) = read_csv(&out.join("fig11_cam_waveforms.csv"));
    assert_eq!(
        header,
        [
            "phase_cycles",
            "cam_angle_deg",
            "w_arm_ratio_0.3",
            "w_arm_ratio_0.6",
            "w_arm_ratio_0.9"
        ]
    );
    // Two cycles by default, full contraction at phase 0, 1 and 2.
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[rows.len() - 1][0], 2.0);
    for row in &rows {
        assert!((row[1] - 360.0 * row[0]).abs() < 1e-9);
        for &w in &row[2..] {
            assert!((0.0..=1.0).contains(&w), "w = {w}");
        }
    }
    for &w in &rows[0][2..] {
        assert!((w - 1.0).abs() < 1e-12);
    }
    let half = rows
        .iter()
        .find(|r| r[0] == 0.5)
        .expect("a row at phase 0.5");
    for &w in &half[2..] {
        assert!(w.abs() < 1e-12);
    }
    // Law of cosines with a = 1, b = 0.6 at phase 0.25.
    let quarter = rows
        .iter()
        .find(|r| r[0] == 0.25)
        .expect("a row at phase 0.25");
    let expected = (1.6 - (1.0f64 + 0.36).sqrt()) / 1.2;
    assert!((quarter[3] - expected).abs() < 1e-12);
    // The printed statistics: one line per ratio, mean and curvature.
    let stats: Vec<&str> = stdout
        .lines()
        .filter(|l| l.trim_start().starts_with("0."))
        .collect();
    assert_eq!(stats.len(), 3, "{stdout}");
    assert!(
        stats[0].contains("28.1"),
        "peak curvature of b/a = 0.3 is about 28.2: {stdout}"
    );
    assert_eq!(png_size(&out.join("fig11_cam_waveforms.png")), CHART_SIZE);
    assert_svg(&out.join("fig11_cam_waveforms.svg"), "b/a");
    let _ = std::fs::remove_dir_all(&out);
}

/// `path` is an SVG drawing (as `reproduce` writes beside its PNGs) whose
/// text holds `label` (an axis label or legend entry of the chart).
#[track_caller]
fn assert_svg(path: &std::path::Path, label: &str) {
    let svg = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
        "{}: not an SVG",
        path.display()
    );
    assert!(
        svg.contains("<polyline") || svg.contains("<path"),
        "{}: no lines drawn",
        path.display()
    );
    assert!(
        svg.contains(label),
        "{}: no {label:?} in its text",
        path.display()
    );
}

/// Reads the number after `label` on the first stdout line that contains it.
fn printed(stdout: &str, label: &str) -> Vec<f64> {
    let line = stdout
        .lines()
        .find(|l| l.contains(label))
        .unwrap_or_else(|| panic!("no line {label:?} in\n{stdout}"));
    line[line.find(label).unwrap() + label.len()..]
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect()
}

#[test]
fn kinematics_writes_fig13() {
    let out = temp_dir("kinematics");
    let stdout = run_args(&[
        "analytic",
        "kinematics",
        "--alpha-deg",
        "60",
        "--contraction",
        "0.1",
        "--waves",
        "2",
        "--wave-speed",
        "0.05",
        "--q",
        "0.05",
        "--out",
        out.to_str().unwrap(),
    ])
    .ok()
    .stdout;
    let (header, rows) = read_csv(&out.join("fig13_kinematics.csv"));
    assert_eq!(
        header,
        [
            "time_s",
            "phase_cycles",
            "contraction",
            "strain",
            "position_q_m",
            "velocity_q_m_per_s",
            "position_ideal_m",
            "velocity_ideal_m_per_s"
        ]
    );
    let [t, c, eps, p_q, v_q, p_0, v_0] = [
        "time_s",
        "contraction",
        "strain",
        "position_q_m",
        "velocity_q_m_per_s",
        "position_ideal_m",
        "velocity_ideal_m_per_s",
    ]
    .map(|name| column(&header, name));
    // f = V n / L = 0.1 Hz: two cycles last 20 s.
    let first = &rows[0];
    let last = &rows[rows.len() - 1];
    assert_eq!(first[t], 0.0);
    assert!((last[t] - 20.0).abs() < 1e-12);
    assert_eq!(first[p_q], 0.0);
    assert!((first[c] - 0.1).abs() < 1e-12);
    assert!(
        (first[eps] - 0.2530).abs() < 1e-4,
        "strain at full contraction"
    );
    for row in &rows {
        assert!((row[v_0] - 0.05 * row[eps]).abs() < 1e-15);
        assert!((row[v_q] - (row[v_0] - 0.05 * 0.05)).abs() < 1e-15);
        assert!(row[p_q] <= row[p_0] + 1e-15);
    }
    assert!(
        rows.iter().any(|r| r[v_q] < 0.0),
        "Q = 0.05 must make the velocity dip below zero"
    );
    assert!(rows.iter().all(|r| r[v_0] >= 0.0));
    // Printed numbers agree with the CSV: mean speed = P(2T) / 2T, stride = P(T).
    let speed = printed(&stdout, "mean speed (m/s)");
    let per_minute = printed(&stdout, "mean speed (m/min)");
    let stride = printed(&stdout, "stride per cycle (m)");
    assert!((speed[0] - last[p_q] / 20.0).abs() < 1e-6, "{stdout}");
    assert!((speed[1] - last[p_0] / 20.0).abs() < 1e-6, "{stdout}");
    assert!((per_minute[0] - 60.0 * last[p_q] / 20.0).abs() < 1e-6);
    assert!((stride[0] - last[p_q] / 2.0).abs() < 1e-6);
    assert!(
        (speed[1] - speed[0] - 0.05 * 0.05).abs() < 2e-6,
        "Q V_wave is lost"
    );
    assert!(stdout.contains("cycle time 10.000000 s"), "{stdout}");
    assert_eq!(
        png_size(&out.join("fig13_kinematics.png")),
        (CHART_SIZE.0, 2 * CHART_SIZE.1)
    );
    assert_svg(&out.join("fig13_kinematics.svg"), "velocity");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn kinematics_with_sine_waveform() {
    let out = temp_dir("kinematics-sine");
    let stdout = run_args(&[
        "analytic",
        "kinematics",
        "--alpha-deg",
        "90",
        "--contraction",
        "0.4",
        "--d",
        "2",
        "--waves",
        "1",
        "--wave-speed",
        "0.2",
        "--body-length",
        "0.5",
        "--q",
        "0",
        "--waveform",
        "sine",
        "--cycles",
        "1",
        "--out",
        out.to_str().unwrap(),
    ])
    .ok()
    .stdout;
    let (header, rows) = read_csv(&out.join("fig13_kinematics.csv"));
    let eps = column(&header, "strain");
    assert!((rows[0][eps] - 0.16619).abs() < 1e-5);
    let last = &rows[rows.len() - 1];
    assert!(
        (last[column(&header, "time_s")] - 2.5).abs() < 1e-12,
        "f = 0.2 * 1 / 0.5 = 0.4 Hz"
    );
    assert!(stdout.contains("cycle time 2.500000 s"), "{stdout}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn help_explains_units_and_figures() {
    let stdout = run_args(&["analytic", "kinematics", "--help"]).ok().stdout;
    for word in ["m/s", "Fig. 13", "--wave-speed", "--arm-ratio", "degrees"] {
        assert!(
            stdout.contains(word),
            "kinematics --help lacks {word:?}:\n{stdout}"
        );
    }
    let stdout = run_args(&["analytic", "alpha-sweep", "--help"]).ok().stdout;
    assert!(stdout.contains("Fig. 12") && stdout.contains("fig12_strain_vs_alpha.csv"));
    let stdout = run_args(&["analytic", "cam", "--help"]).ok().stdout;
    assert!(stdout.contains("Fig. 11") && stdout.contains("b/a"));
}

/// Runs a command that must be refused; checks exit code 2, one stderr line
/// naming `option` and `value`, and no files in `out`.
fn refused(args: &[&str], out: &Path, option: &str, value: &str) {
    let result = run_args(args);
    let line = result.refused();
    assert!(
        line.contains(option),
        "{args:?}: {line:?} does not name {option}"
    );
    assert!(
        line.contains(value),
        "{args:?}: {line:?} does not show {value}"
    );
    assert!(
        files_in(out).is_empty(),
        "{args:?} left {:?} in {out:?}",
        files_in(out)
    );
}

const KINEMATICS_OK: [(&str, &str); 5] = [
    ("--alpha-deg", "60"),
    ("--contraction", "0.1"),
    ("--waves", "2"),
    ("--wave-speed", "0.05"),
    ("--q", "0.05"),
];

/// `analytic kinematics` with one option changed.
fn kinematics_with(out: &Path, option: &str, value: &str) -> Vec<String> {
    let mut args = vec!["analytic".to_string(), "kinematics".to_string()];
    let mut replaced = false;
    for (o, v) in KINEMATICS_OK {
        args.push(o.to_string());
        if o == option {
            args.push(value.to_string());
            replaced = true;
        } else {
            args.push(v.to_string());
        }
    }
    if !replaced {
        args.push(option.to_string());
        args.push(value.to_string());
    }
    args.push("--out".to_string());
    args.push(out.to_string_lossy().into_owned());
    args
}

#[test]
fn bad_kinematics_input_is_refused_before_writing() {
    for (option, value) in [
        ("--alpha-deg", "0"),
        ("--alpha-deg", "180"),
        ("--alpha-deg", "NaN"),
        ("--contraction", "1"),
        ("--contraction", "-0.1"),
        ("--q", "-0.05"),
        ("--q", "inf"),
        ("--waves", "0"),
        ("--wave-speed", "0"),
        ("--wave-speed", "-1"),
        ("--body-length", "0"),
        ("--d", "0"),
        ("--arm-ratio", "1"),
        ("--cycles", "0"),
        ("--samples-per-cycle", "1"),
    ] {
        let out = temp_dir("bad-kinematics");
        let args = kinematics_with(&out, option, value);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, &out, option, value);
        assert!(!out.exists(), "{option} {value}: --out was created");
    }
}

#[test]
fn bad_sweep_and_cam_input_is_refused_before_writing() {
    let cases: [(&[&str], &str, &str); 9] = [
        (
            &["alpha-sweep", "--contraction", "1", "--d", "1"],
            "--contraction",
            "1",
        ),
        (
            &["alpha-sweep", "--contraction", "0.1", "--from-deg", "0"],
            "--from-deg",
            "0",
        ),
        (
            &["alpha-sweep", "--contraction", "0.1", "--to-deg", "180"],
            "--to-deg",
            "180",
        ),
        (
            &["alpha-sweep", "--contraction", "0.1", "--steps", "1"],
            "--steps",
            "1",
        ),
        (
            &["alpha-sweep", "--contraction", "nan"],
            "--contraction",
            "NaN",
        ),
        (&["cam", "--arm-ratios", ""], "--arm-ratios", "\"\""),
        (&["cam", "--arm-ratios", "0.3,1.2"], "--arm-ratios", "1.2"),
        (&["cam", "--arm-ratios", "0.3,abc"], "--arm-ratios", "abc"),
        (&["cam", "--arm-ratios", "0.3,0"], "--arm-ratios", "0"),
    ];
    for (args, option, value) in cases {
        // Once into a missing folder, once into an existing empty one.
        for precreate in [false, true] {
            let out = temp_dir("bad-input");
            if precreate {
                std::fs::create_dir_all(&out).unwrap();
            }
            let mut full = vec!["analytic"];
            full.extend_from_slice(args);
            full.extend_from_slice(&["--out", out.to_str().unwrap()]);
            refused(&full, &out, option, value);
            assert_eq!(out.exists(), precreate, "{args:?}");
            let _ = std::fs::remove_dir_all(&out);
        }
    }
    let result = run_args(&[
        "analytic",
        "strain",
        "--alpha-deg",
        "180",
        "--contraction",
        "0.1",
    ]);
    let line = result.refused();
    assert!(
        line.contains("--alpha-deg") && line.contains("180") && line.contains("between 0 and 180"),
        "{line}"
    );
}

#[test]
fn unwritable_out_is_refused() {
    let base = temp_dir("unwritable");
    std::fs::create_dir_all(&base).unwrap();
    let file = base.join("a-file");
    std::fs::write(&file, b"not a folder").unwrap();
    for out in [file.join("sub"), file.clone()] {
        let out_text = out.to_str().unwrap().to_string();
        let result = run_args(&[
            "analytic",
            "alpha-sweep",
            "--contraction",
            "0.1",
            "--out",
            &out_text,
        ]);
        let line = result.refused();
        assert!(line.contains("--out") && line.contains(&out_text), "{line}");
    }
    assert_eq!(files_in(&base), ["a-file"]);
    assert_eq!(std::fs::read(&file).unwrap(), b"not a folder");
    let _ = std::fs::remove_dir_all(&base);
}
