//! Sweeps (issue 6): expansion, every scenario key sweepable, validation
//! errors with file:line:column, and the `braidworm sweep` / `merge`
//! commands end to end on tiny robots (the planar chain, ~70 nodes, under a
//! second of simulated time) on the CPU backend: failed variants, shards
//! and merge, resume after an interruption.

mod support;

use braidworm::scenario::{Scenario, EMBEDDED, PROTOTYPE_TOML};
use braidworm::sweep::{Mode, Sweep, SweepError, SCENARIO_KEYS};
use std::collections::BTreeSet;
use std::path::Path;
use support::cli::{braidworm, run, run_ok, sweep_cmd};
use support::files::{column, fresh_dir, read_csv_fields as read_csv, read_json, read_text};

fn sweep_of(text: &str) -> Result<Sweep, SweepError> {
    Sweep::from_toml_str(text, "test.toml", Path::new("."))
}

/// A tiny sweep of the planar chain: `combos` of alpha x waves, 0.5 s.
const TINY: &str = r#"
name = "tiny"
base = "segmented_2d"
repeat = 2
[set]
solver.duration = 0.5
solver.warmup_cycles = 0
actuation.wave_speed = 3.0   # m/s: a fast wave, so that 0.5 s hold a whole cycle
[sweep]
alpha_deg = [55.0, 60.0]
waves = [1, 2, 3]
"#;

#[test]
fn cartesian_expansion_is_nested_loops_in_file_order() {
    let sweep = sweep_of(TINY).unwrap();
    assert_eq!(sweep.mode, Mode::Cartesian);
    assert_eq!(sweep.repeat, 2);
    assert_eq!(sweep.variants.len(), 2 * 3 * 2);
    let names: Vec<&str> = sweep.parameters.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["alpha_deg", "waves"]);
    assert_eq!(sweep.parameters[0].key, "geometry.alpha_deg");
    assert_eq!(sweep.parameters[1].key, "actuation.waves");
    let mut expected = Vec::new();
    for alpha in [55.0, 60.0] {
        for waves in [1.0, 2.0, 3.0] {
            for repeat in 0..2 {
                expected.push((alpha, waves, repeat));
            }
        }
    }
    for (id, (alpha, waves, repeat)) in expected.into_iter().enumerate() {
        let v = &sweep.variants[id];
        assert_eq!(v.id, id);
        assert_eq!(v.repeat, repeat);
        let s = sweep.scenario(id).unwrap();
        assert_eq!(s.geometry.alpha_deg, alpha, "variant {id}");
        assert_eq!(s.actuation.waves, waves, "variant {id}");
        assert_eq!(s.solver.duration, 0.5, "[set] applies to every variant");
        assert_eq!(s.geometry.cells, 10, "the base's own values stay");
    }
    // Repeats are identical scenarios with their own fingerprints.
    assert_ne!(sweep.variants[0].fingerprint, sweep.variants[1].fingerprint);
    let fps: BTreeSet<&str> = sweep
        .variants
        .iter()
        .map(|v| v.fingerprint.as_str())
        .collect();
    assert_eq!(fps.len(), 12, "fingerprints are unique");
    // Deterministic: the same file expands the same way.
    let again = sweep_of(TINY).unwrap();
    assert_eq!(again.variants, sweep.variants);
    assert_eq!(again.fingerprint, sweep.fingerprint);
    // A dotted key written first comes first.
    let swapped = sweep_of(
        "base = \"segmented_2d\"\n[sweep]\nactuation.waves = [1, 2]\nalpha_deg = [55, 60]\n",
    )
    .unwrap();
    assert_eq!(swapped.parameters[0].name, "actuation.waves");
    assert_eq!(swapped.scenario(1).unwrap().geometry.alpha_deg, 60.0);
    assert_eq!(swapped.scenario(1).unwrap().actuation.waves, 1.0);
}

#[test]
fn zip_takes_lists_together_and_refuses_unequal_lengths() {
    let sweep = sweep_of(
        "base = \"segmented_2d\"\nmode = \"zip\"\n[sweep]\nmu_static = [0.5, 0.8, 1.0]\n\
         mu_kinetic = [0.4, 0.6, 0.9]\n",
    )
    .unwrap();
    assert_eq!(sweep.mode, Mode::Zip);
    assert_eq!(sweep.variants.len(), 3);
    for (id, (s, k)) in [(0.5, 0.4), (0.8, 0.6), (1.0, 0.9)].into_iter().enumerate() {
        let scenario = sweep.scenario(id).unwrap();
        assert_eq!(
            (scenario.ground.mu_static, scenario.ground.mu_kinetic),
            (s, k)
        );
    }
    let text = "base = \"segmented_2d\"\nmode = \"zip\"\n[sweep]\nmu_static = [0.5, 0.8]\n\
                mu_kinetic = [0.4, 0.6, 0.7]\n";
    let e = sweep_of(text).unwrap_err().to_string();
    assert!(
        e.starts_with("test.toml:5:1:")
            && e.contains("mu_static has 2")
            && e.contains("mu_kinetic has 3"),
        "{e}"
    );
    // `mode` may also sit in [sweep].
    let inner =
        sweep_of("base = \"segmented_2d\"\n[sweep]\nmode = \"zip\"\nwaves = [1, 2]\n").unwrap();
    assert_eq!(inner.mode, Mode::Zip);
}

/// Every leaf of a TOML table, dotted.
fn flatten(table: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            toml::Value::Table(t) => flatten(t, &key, out),
            other => out.push((key, other.clone())),
        }
    }
}

/// A valid value different from `v` for `key` of the prototype.
fn changed(key: &str, v: &toml::Value) -> toml::Value {
    use toml::Value as V;
    match key {
        "solver.substep" => return V::Float(1.0e-4),
        "solver.strand_passes" => return V::Integer(1),
        "solver.frame_dt" => return V::Float(0.02),
        "geometry.kind" => return V::String("planar_chain".into()),
        "actuation.direction" => return V::String("tail_to_head".into()),
        "actuation.hoop_mode" => return V::String("push".into()),
        "control.controller" => return V::String("heading".into()),
        "control.oscillator_direction" => return V::String("tail_to_head".into()),
        "control.heading_sensor" => return V::String("cycle_mean".into()),
        "control.amplitude" => return V::Float(0.5),
        "control.period" => return V::Float(0.03),
        // (its default is the range's top, 0.9)
        "control.cable_stroke" => return V::Float(0.7),
        "material.spring_preload" => return V::Float(0.1),
        "actuation.waveform" => return V::String("sine".into()),
        "actuation.actuators" => return V::Integer(8),
        "actuation.actuator_rings" => return V::Array(vec![V::Integer(5), V::Integer(20)]),
        "actuation.failed_actuators" => return V::Array(vec![V::Integer(1)]),
        "control.cables" => {
            let mut cable = toml::Table::new();
            cable.insert("from_ring".into(), V::Integer(0));
            cable.insert("to_ring".into(), V::Integer(20));
            cable.insert("side".into(), V::String("left".into()));
            return V::Array(vec![V::Table(cable)]);
        }
        "actuation.waveform_table" => {
            return V::Array(vec![V::Float(0.0), V::Float(1.0), V::Float(0.0)])
        }
        _ => {}
    }
    match v {
        V::Float(f) if *f == 0.0 => V::Float(1.0),
        V::Float(f) => V::Float(f * 1.1),
        V::Integer(i) => V::Integer(i + 1),
        V::Boolean(b) => V::Boolean(!b),
        V::String(s) => V::String(format!("{s} (changed)")),
        other => panic!("{key} = {other}: add a changed value for this type"),
    }
}

fn same(a: &toml::Value, b: &toml::Value) -> bool {
    match (a, b) {
        (toml::Value::Float(x), toml::Value::Float(y)) => (x - y).abs() <= 1e-12 * x.abs().max(1.0),
        (toml::Value::Float(x), toml::Value::Integer(y))
        | (toml::Value::Integer(y), toml::Value::Float(x)) => *x == *y as f64,
        _ => a == b,
    }
}

#[test]
fn every_dotted_key_of_the_scenario_is_sweepable() {
    // Every key of a parsed scenario's TOML table (defaults included), plus
    // `actuation.frequency`, which the prototype leaves out (it gives
    // wave_speed; a scenario gives one of the two).
    // (with the optional `[control]` section, all its keys defaulted)
    let mut prototype = Scenario::prototype();
    prototype.control = Some(braidworm::scenario::ControlConfig::default());
    let table: toml::Table = toml::from_str(&toml::to_string(&prototype).unwrap()).unwrap();
    let mut keys = Vec::new();
    flatten(&table, "", &mut keys);
    keys.push(("actuation.frequency".into(), toml::Value::Float(0.25)));
    // optional keys the prototype leaves out
    for (key, value) in [
        ("ground.mu_static_backward", 0.9),
        ("ground.mu_kinetic_backward", 0.5),
        ("ground.mu_static_lateral", 0.9),
        ("ground.mu_kinetic_lateral", 0.5),
        ("pipe.radius", 0.2),
        // a pipe route's keys, each swept over a shipped route (below)
        ("pipe.start", 0.2),
        ("pipe.bend_radius", 1.0),
        ("pipe.bend_angle_deg", 90.0),
        ("pipe.end_radius", 0.11),
        ("pipe.taper_start", 0.85),
        ("pipe.taper_length", 0.4),
        ("pipe.throat_radius", 0.13),
        ("pipe.waist_centre", 1.25),
        ("pipe.waist_length", 0.8),
        ("volume.bulk_modulus", 1e6),
        ("control.period", 0.02),
        ("control.oscillator_frequency", 0.25),
    ] {
        keys.push((key.into(), toml::Value::Float(value)));
    }
    keys.push(("volume.chambers".into(), toml::Value::Integer(2)));
    let listed: BTreeSet<&str> = SCENARIO_KEYS.iter().map(|(k, _)| *k).collect();
    let found: BTreeSet<&str> = keys.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        listed, found,
        "SCENARIO_KEYS lists exactly the scenario's keys"
    );
    assert!(keys.len() >= 38, "{} keys", keys.len());
    // A key of one kind of body is refused on the other (issue 14.8): the
    // planar chain's keys are swept over the segmented robot (an actuator
    // on every cell, so that the cell count can change), and the kind over
    // the prototype without the keys of either kind (their defaults apply).
    let mut kindless: toml::Table = toml::from_str(PROTOTYPE_TOML).unwrap();
    if let Some(toml::Value::Table(g)) = kindless.get_mut("geometry") {
        for k in ["rest_radius", "length", "strands_per_family", "cells", "d"] {
            g.remove(k);
        }
    }
    let mut inline = toml::Table::new();
    inline.insert("base".into(), toml::Value::Table(kindless));
    let inline_base = toml::to_string(&inline).unwrap();
    for (key, value) in &keys {
        let new = changed(key, value);
        let alias = key.rsplit('.').next().unwrap();
        for name in [key.as_str(), alias] {
            // Two variants: the base's value and a changed one.
            // (the planar chain's cycle is longer than the prototype's
            // 8.5 s hold a warm-up and a steady one of)
            let (base, set) = match key.as_str() {
                "geometry.kind" => (inline_base.as_str(), "[set]\nsolver.duration = 10.0\n"),
                "geometry.cells" | "geometry.d" => (
                    "base = \"segmented_2d\"\n",
                    "[set]\nactuation.actuators = \"every_ring\"\n",
                ),
                "pipe.start" | "pipe.bend_radius" | "pipe.bend_angle_deg" => {
                    ("base = \"elbow_90\"\n", "")
                }
                "pipe.end_radius" | "pipe.taper_start" | "pipe.taper_length" => {
                    ("base = \"taper\"\n", "")
                }
                "pipe.throat_radius" | "pipe.waist_centre" | "pipe.waist_length" => {
                    ("base = \"hourglass\"\n", "")
                }
                _ => ("base = \"prototype\"\n", ""),
            };
            let text = format!(
                "{base}{set}[sweep]\n\"{name}\" = [{value}, {new}]\n",
                value = if key == "actuation.frequency" {
                    new.clone()
                } else {
                    value.clone()
                }
            );
            let sweep = sweep_of(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
            assert_eq!(sweep.variants.len(), 2, "{name}");
            let scenario = sweep.scenario(1).unwrap();
            let got: toml::Table = toml::from_str(&toml::to_string(&scenario).unwrap()).unwrap();
            let mut leaves = Vec::new();
            flatten(&got, "", &mut leaves);
            let set = leaves
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| v.clone())
                .unwrap_or_else(|| panic!("{name}: {key} missing from the variant"));
            assert!(same(&set, &new), "{name}: {key} = {set}, expected {new}");
            if key == "actuation.frequency" {
                assert_eq!(
                    scenario.actuation.wave_speed, None,
                    "frequency replaces wave_speed"
                );
            }
        }
    }
}

#[test]
fn scale_multiplies_every_length_and_keeps_the_cycle() {
    let sweep = sweep_of("base = \"prototype\"\n[sweep]\nscale = [1.0, 0.04]\n").unwrap();
    let (a, b) = (sweep.scenario(0).unwrap(), sweep.scenario(1).unwrap());
    let s = 0.04;
    assert_eq!(a, Scenario::prototype());
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
    assert!(close(b.geometry.rest_radius, a.geometry.rest_radius * s));
    assert!(close(b.geometry.length, a.geometry.length * s));
    assert!(close(
        b.material.strand_radius,
        a.material.strand_radius * s
    ));
    assert!(close(
        b.material.linear_density,
        a.material.linear_density * s * s
    ));
    assert!(close(
        b.material.hoop_mass,
        a.material.hoop_mass * s * s * s
    ));
    assert!(close(
        b.material.spring_stiffness,
        a.material.spring_stiffness * s
    ));
    let (va, vb) = (
        a.actuation.wave_speed.unwrap(),
        b.actuation.wave_speed.unwrap(),
    );
    assert!(close(vb, va * s));
    assert_eq!(b.geometry.alpha_deg, a.geometry.alpha_deg);
    assert_eq!(b.actuation.c_max, a.actuation.c_max);
    // Same cycle time: the wave is the same in body lengths.
    let (wa, wb) = (
        a.wave(a.body_length()).unwrap(),
        b.wave(b.body_length()).unwrap(),
    );
    assert!((wa.period() - wb.period()).abs() < 1e-9 * wa.period());
    // Out of range.
    let e = sweep_of("base = \"prototype\"\n[sweep]\nscale = [1.0, 0.0]\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("test.toml:3:15:") && e.contains("(0, 1000]"),
        "{e}"
    );
    // A scale that makes a length leave its range names the scale.
    let e = sweep_of("base = \"prototype\"\n[sweep]\nscale = [100.0]\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("test.toml:3:10:") && e.contains("rest_radius"),
        "{e}"
    );
}

#[test]
fn errors_point_at_the_value_with_range_and_reason() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "base = \"segmented_2d\"\n[sweep]\nalpha_deg = [50, 200]\n",
            "test.toml:3:18:",
            &[
                "variant 1",
                "geometry.alpha_deg = 200",
                // both rows of the key: (0, 179] and [10, 179]
                "[10, 179]",
                "braid angle",
            ],
        ),
        (
            "base = \"segmented_2d\"\n[sweep]\nc_max = [0.1,\n  1.2]\n",
            "test.toml:4:3:",
            &["actuation.c_max = 1.2", "[0, 0.95]", "locks the mesh"],
        ),
        (
            "base = \"segmented_2d\"\n[sweep]\nalph_deg = [50]\n",
            "test.toml:3:1:",
            &[
                "unknown scenario key `alph_deg`",
                "did you mean `geometry.alpha_deg`",
            ],
        ),
        (
            "base = \"segmented_2d\"\n[sweep]\ncells = [8.5]\n",
            "test.toml:3:10:",
            &[
                "geometry.cells = 8.5",
                "expected a whole number",
                "1..=1000",
            ],
        ),
        (
            "base = \"segmented_2d\"\n[sweep]\nwaves = 2\n",
            "test.toml:3:9:",
            &["must be a list of values"],
        ),
        (
            "base = \"segmented_2d\"\n[sweep]\nwaves = []\n",
            "test.toml:3:9:",
            &["empty"],
        ),
        (
            "base = \"segmented_2d\"\n[set]\ngeometry.cells = 0\n",
            "test.toml:3:18:",
            &["geometry.cells = 0", "1..=1000"],
        ),
        (
            "base = \"segmented_2d\"\n[set]\nground.friction = 0.5\n",
            "test.toml:3:8:",
            &["unknown scenario key `ground.friction`"],
        ),
        (
            "base = \"segmented_2d\"\nmode = \"zap\"\n",
            "test.toml:2:8:",
            &["cartesian", "zip"],
        ),
        (
            "base = \"segmented_2d\"\nrepeat = 0\n",
            "test.toml:2:10:",
            &["1..=10000"],
        ),
        (
            "base = \"segmented_2d\"\nsweeps = 1\n",
            "test.toml:2:1:",
            &["unknown key `sweeps`"],
        ),
        (
            "base = \"segmented_2d\"\n[sweep\n",
            "test.toml:2:7:",
            &["invalid sweep"],
        ),
        (
            "base = \"no/such/file.toml\"\n",
            "test.toml:1:8:",
            &["cannot read", "embedded scenario"],
        ),
        (
            "base = \"segmented_2d\"\n[sweep]\nalpha_deg = [50]\ngeometry.alpha_deg = [60]\n",
            "test.toml:4:10:",
            &["already sweeps"],
        ),
    ];
    for (text, location, parts) in cases {
        let e = sweep_of(text).expect_err(text);
        assert!(e.is_user_input(), "{e}");
        let msg = e.to_string();
        assert!(
            msg.starts_with(location),
            "{text}\n=> {msg}\n(expected {location})"
        );
        for p in *parts {
            assert!(msg.contains(p), "{text}\n=> {msg}\n(expected {p:?})");
        }
    }
    // A cross-key error in the base points into the base (embedded here).
    let e = sweep_of("base = \"segmented_2d\"\n[sweep]\nmu_static = [0.5]\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("segmented_2d.toml (embedded):")
            && e.contains("mu_kinetic")
            && e.contains("mu_static = 0.5"),
        "{e}"
    );
    // A bad value in a base file points into that file.
    let dir = fresh_dir("base-file");
    let base = EMBEDDED[2]
        .1
        .replace("alpha_deg = 60.0", "alpha_deg = 190.0");
    std::fs::write(dir.join("chain.toml"), &base).unwrap();
    let e = Sweep::from_toml_str("base = \"chain.toml\"\n", "s.toml", &dir)
        .unwrap_err()
        .to_string();
    let line = base
        .lines()
        .position(|l| l.starts_with("alpha_deg"))
        .unwrap()
        + 1;
    let expected = format!("{}:{line}:13:", dir.join("chain.toml").display());
    assert!(
        e.starts_with(&expected) && e.contains("[10, 179]"),
        "{e}\n{expected}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scenario_range_errors_carry_file_line_and_column() {
    let text = PROTOTYPE_TOML.replace("c_max = 0.15", "c_max = 1.5");
    let line = text.lines().position(|l| l.starts_with("c_max")).unwrap() + 1;
    let e = Scenario::from_toml_str(&text, "p.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!("p.toml:{line}:9:")) && e.contains("actuation.c_max"),
        "{e}"
    );
    // An override of another key leaves the file's location in place.
    let e = Scenario::from_toml_with_overrides(
        &text,
        "p.toml",
        &[("geometry.alpha_deg".into(), "45".into())],
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with(&format!("p.toml:{line}:9:")), "{e}");
    // An overridden key names the overrides.
    let e = Scenario::from_toml_with_overrides(
        PROTOTYPE_TOML,
        "p.toml",
        &[("actuation.c_max".into(), "1.5".into())],
    )
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("p.toml with --set overrides: "), "{e}");
}

#[test]
fn bad_sweep_files_exit_2_and_write_nothing() {
    let dir = fresh_dir("bad-cli");
    let cases = [
        (
            "base = \"segmented_2d\"\n[sweep]\nalpha_deg = [50, 200]\n",
            "bad.toml:3:18:",
        ),
        (
            "base = \"segmented_2d\"\nmode = \"zip\"\n[sweep]\nwaves = [1]\nalpha_deg = [50, 60]\n",
            "bad.toml:5:1:",
        ),
        (
            "base = \"segmented_2d\"\n[sweep]\nfriction = [0.5]\n",
            "bad.toml:3:1:",
        ),
        ("[sweep\n", "bad.toml:1:7:"),
    ];
    for (text, location) in cases {
        let file = dir.join("bad.toml");
        std::fs::write(&file, text).unwrap();
        let out = dir.join("out");
        let result = run(braidworm().current_dir(&dir).args([
            "sweep",
            "bad.toml",
            "--out",
            "out",
            "--backend",
            "cpu",
        ]));
        let line = result.refused();
        assert!(
            line.starts_with(&format!("error: {location}")),
            "{text}: {line}"
        );
        assert!(!out.exists(), "{text}: nothing may be written");
    }
    // Bad command-line values exit 2 too, before anything is written.
    std::fs::write(dir.join("ok.toml"), TINY).unwrap();
    for args in [
        vec!["--shard", "3/3"],
        vec!["--shard", "x"],
        vec!["--batch-size", "0"],
    ] {
        let result = run(braidworm()
            .current_dir(&dir)
            .args(["sweep", "ok.toml", "--out", "out", "--backend", "cpu"])
            .args(&args));
        assert_eq!(result.code(), Some(2), "{args:?}: {}", result.stderr);
        assert!(!dir.join("out").exists(), "{args:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_unstable_variant_fails_and_the_others_succeed() {
    let dir = fresh_dir("unstable");
    // A strand of rubber-band stiffness (E = 1 kPa) stretches far past the
    // 5 % bound under its own weight; the shipped chain's E = 2 GPa does not.
    let file = dir.join("unstable.toml");
    std::fs::write(
        &file,
        "base = \"segmented_2d\"\n[set]\nsolver.duration = 0.5\nsolver.warmup_cycles = 0\n\
         actuation.wave_speed = 3.0\n[sweep]\nyoungs_modulus = [2.0e9, 1.0e3, 1.0e9]\n",
    )
    .unwrap();
    let out = dir.join("out");
    // completed, a robot failed: exit code 3, every file written
    let result = support::cli::run_robot_failed(&mut sweep_cmd(&file, &out));
    let stdout = &result.stdout;
    assert!(stdout.contains("1 failed"), "{stdout}");
    assert!(
        result.stderr.contains("1 of 3 variants"),
        "{}",
        result.stderr
    );
    let (header, rows) = read_csv(&out.join("results.csv"));
    assert_eq!(rows.len(), 3);
    let status = column(&header, "status");
    let check = column(&header, "failure_check");
    let reason = column(&header, "failure_reason");
    let time = column(&header, "failure_time_s");
    let speed = column(&header, "speed_m_per_s");
    let strain = column(&header, "max_strand_strain");
    assert_eq!(rows[0][status], "ok");
    assert_eq!(rows[2][status], "ok");
    assert_eq!(rows[1][status], "failed");
    assert!(
        rows[1][check] == "overstretch" || rows[1][check] == "non-finite",
        "{:?}",
        rows[1]
    );
    assert!(!rows[1][reason].is_empty());
    assert!(rows[1][time].parse::<f64>().unwrap() > 0.0);
    assert_eq!(rows[1][speed], "", "no speed for a failed variant");
    assert!(rows[1][strain].parse::<f64>().unwrap() > 0.05 || rows[1][check] == "non-finite");
    for ok in [&rows[0], &rows[2]] {
        assert_eq!(ok[check], "");
        assert!(ok[speed].parse::<f64>().unwrap().is_finite());
    }
    let json = read_json(&out.join("results.json"));
    let variants = json["variants"].as_array().unwrap();
    assert_eq!(variants[1]["status"], "failed");
    assert!(variants[1]["failure"]["reason"].is_string());
    assert!(variants[1]["metrics"]["speed_m_per_s"].is_null());
    assert_eq!(variants[0]["failure"], serde_json::Value::Null);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn results_csv_has_units_and_quotes_lists() {
    let dir = fresh_dir("csv");
    let file = dir.join("lists.toml");
    std::fs::write(
        &file,
        "name = \"lists\"\nbase = \"segmented_2d\"\n[set]\nsolver.duration = 0.3\n\
         solver.warmup_cycles = 0\nactuation.wave_speed = 3.0\n[sweep]\n\
         failed_actuators = [[], [1, 2]]\nwaveform = [\"cam\", \"sine\"]\n",
    )
    .unwrap();
    let out = dir.join("out");
    run_ok(sweep_cmd(&file, &out).arg("--plot"));
    let text = read_text(&out.join("results.csv"));
    let header_line = text.lines().next().unwrap();
    assert!(header_line.starts_with("id,repeat,failed_actuators,waveform,speed_m_per_s,"));
    for col in [
        "speed_m_per_min",
        "body_lengths_per_cycle",
        "stride_per_cycle_m",
        "slip_ratio",
        "fitted_q",
        "cost_of_transport",
        "peak_cable_tension_n",
        "contact_fraction",
        "status",
        "failure_reason",
    ] {
        assert!(header_line.split(',').any(|h| h == col), "{col}");
    }
    assert!(text.contains(",\"[1, 2]\",sine,"), "{text}");
    let (header, rows) = read_csv(&out.join("results.csv"));
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[3][column(&header, "failed_actuators")], "[1, 2]");
    assert_eq!(rows[0][column(&header, "failed_actuators")], "[]");
    // Plots: each metric against each parameter, PNG files.
    let plots: Vec<String> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(plots.contains(&"speed_m_per_s_vs_failed_actuators.png".to_string()));
    assert!(plots.contains(&"cost_of_transport_vs_waveform.png".to_string()));
    // the 12 measured figures against both parameters; of the inputs only
    // those that vary along the axis (the waveform's strain and ideal
    // speed; the largest strand strain): no flat lines of mass or nodes
    assert_eq!(plots.len(), 2 * 12 + 4, "{plots:?}");
    assert!(!plots
        .iter()
        .any(|p| p.starts_with("mass_kg") || p.starts_with("nodes")));
    let png = std::fs::read(out.join("plots/speed_m_per_s_vs_waveform.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shipped_sweeps_and_the_cluster_example_are_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, variants) in [
        ("alpha_vs_waves", 9),
        ("friction", 6),
        ("actuator_count", 12),
    ] {
        let path = root.join(format!("assets/sweeps/{name}.toml"));
        let sweep = Sweep::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(sweep.name, name);
        assert_eq!(sweep.variants.len(), variants, "{name}");
        // Small enough for a few minutes on 2 CPU cores.
        let ids: Vec<usize> = (0..variants).collect();
        assert!(sweep.simulated_seconds(&ids) <= 100.0, "{name}");
    }
    // Every shipped sweep loads under its own name (the long ones, such as
    // elbow_cable_steered's 600 robot-s, are not run here).
    for entry in std::fs::read_dir(root.join("assets/sweeps")).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let sweep = Sweep::load(&path).unwrap_or_else(|e| panic!("{stem}: {e}"));
        assert_eq!(sweep.name, stem);
        assert!(!sweep.variants.is_empty(), "{stem}");
    }
    // The 10 000-variant sweep of docs/cluster.md.
    let doc = std::fs::read_to_string(root.join("docs/cluster.md")).unwrap();
    let start = doc.find("```toml\n").unwrap() + "```toml\n".len();
    let end = start + doc[start..].find("```").unwrap();
    let sweep = sweep_of(&doc[start..end]).unwrap();
    assert_eq!(sweep.variants.len(), 10_000);
}
