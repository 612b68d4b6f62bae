//! Scenario files: the shipped ones load; unknown keys, wrong types and
//! out-of-range values are errors that name the key, the value, the range.

use braidworm::scenario::{Scenario, WaveformKind, EMBEDDED};
use braidworm::Error;

#[test]
fn shipped_scenarios_load_and_build() {
    for (name, text) in EMBEDDED {
        let s = Scenario::from_toml_str(text, name).unwrap();
        let spec = s.robot_spec().unwrap();
        let model = braidworm::builder::build_batch(&[spec]);
        assert!(model.node_count() > 0, "{name}");
    }
    let p = Scenario::prototype();
    assert_eq!(p.geometry.rest_radius * 2.0, 0.25, "25 cm maximum diameter");
    let model = braidworm::builder::build_batch(&[p.robot_spec().unwrap()]);
    assert_eq!(model.hoops.len(), 10, "ten hoop actuators");
    assert_eq!(p.actuation.waves, 2.0);
}

fn error_of(overrides: &[(&str, &str)]) -> String {
    let o: Vec<(String, String)> = overrides
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let text = EMBEDDED[0].1;
    match Scenario::from_toml_with_overrides(text, "prototype.toml", &o) {
        Ok(_) => panic!("{overrides:?} should be refused"),
        Err(e) => {
            assert!(e.is_user_input(), "{e}");
            e.to_string()
        }
    }
}

#[test]
fn out_of_range_values_name_key_value_and_range() {
    let e = error_of(&[("actuation.c_max", "1.0")]);
    assert!(
        e.contains("actuation.c_max") && e.contains("= 1") && e.contains("locks the mesh"),
        "{e}"
    );
    // both rows of the key together (issue 14.7): 0 and 5 give one range
    let e = error_of(&[("geometry.alpha_deg", "0")]);
    assert!(
        e.contains("geometry.alpha_deg = 0") && e.contains("[10, 179]"),
        "{e}"
    );
    let e = error_of(&[("geometry.strands_per_family", "2")]);
    assert!(
        e.contains("strands_per_family") && e.contains("3..=64"),
        "{e}"
    );
    let e = error_of(&[("ground.mu_kinetic", "0.9")]);
    assert!(e.contains("mu_kinetic") && e.contains("mu_static"), "{e}");
    // (an explicit substep: "auto" divides any frame into whole substeps)
    let e = error_of(&[
        ("solver.substep", "1.25e-4"),
        ("solver.frame_dt", "0.01001"),
    ]);
    assert!(e.contains("whole number of substeps"), "{e}");
    let e = error_of(&[("actuation.waveform", "square")]);
    assert!(e.contains("cam, sine, table"), "{e}");
}

#[test]
fn unknown_keys_and_wrong_types_give_file_line_and_column() {
    let text = "[geometry]\nkind = \"braided_cylinder\"\nalpha_deg = \"sixty\"\n";
    let e = Scenario::from_toml_str(text, "my.toml").unwrap_err();
    let msg = e.to_string();
    // a wrong type is the error of its key: value, type and range
    assert!(
        matches!(&e, Error::InvalidScenario { key, .. } if key == "geometry.alpha_deg"),
        "{e:?}"
    );
    assert!(msg.starts_with("my.toml:3:"), "{msg}");
    assert!(
        msg.contains("geometry.alpha_deg = \"sixty\"")
            && msg.contains("expected a number")
            && msg.contains("[10, 179]"),
        "{msg}"
    );
    let text = "[geometry]\nkind = \"braided_cylinder\"\nalpha_deg = \n";
    let e = Scenario::from_toml_str(text, "my.toml").unwrap_err();
    assert!(matches!(e, Error::ScenarioSyntax { .. }), "{e:?}");
    let text = EMBEDDED[0]
        .1
        .replace("[ground]", "[ground]\nfriction = 0.5");
    let msg = Scenario::from_toml_str(&text, "p.toml")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("unknown field `friction`") && msg.contains("p.toml:"),
        "{msg}"
    );
}

#[test]
fn every_dotted_key_can_be_overridden() {
    let s = Scenario::from_toml_with_overrides(
        EMBEDDED[0].1,
        "prototype.toml",
        &[
            ("geometry.alpha_deg".into(), "45".into()),
            ("actuation.waveform".into(), "sine".into()),
            ("actuation.failed_actuators".into(), "[0, 9]".into()),
            ("ground.enabled".into(), "false".into()),
        ],
    )
    .unwrap();
    assert_eq!(s.geometry.alpha_deg, 45.0);
    assert_eq!(s.actuation.waveform, WaveformKind::Sine);
    assert_eq!(s.actuation.failed_actuators, vec![0, 9]);
    assert!(!s.ground.enabled);
}

/// `docs/scenario-keys.md` is what the key table renders; run with
/// `BRAIDWORM_BLESS=1` to rewrite it after changing the table.
#[test]
fn docs_key_list_is_rendered_from_the_table() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenario-keys.md");
    let rendered = braidworm::scenario::render_markdown();
    if std::env::var_os("BRAIDWORM_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, &rendered).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == rendered,
        "{} differs from scenario::render_markdown(); rewrite it with \
         BRAIDWORM_BLESS=1 cargo test --test scenario",
        path.display()
    );
}

/// Issue 14.7: a value of the wrong type for any key of the key table (a
/// table where a number, word or list belongs, or a list where a number
/// does) is the error of that key — its name, the value, what it takes
/// (exit 2 in the CLI) — in a scenario file and through `--set`, for
/// every section, the optional ones (`[pipe]`, `[volume]`) too.
#[test]
fn a_wrong_type_at_any_key_names_that_key() {
    use braidworm::scenario::KEYS;
    let mut failures = Vec::new();
    for entry in KEYS {
        for wrong in ["{ x = 1 }", "[[1], 2]"] {
            let e = Scenario::from_toml_with_overrides(
                EMBEDDED[0].1,
                "prototype.toml",
                &[(entry.key.to_string(), wrong.to_string())],
            );
            // a list is a fine value for a list key
            let list_key = wrong.starts_with('[')
                && matches!(&e, Err(Error::InvalidScenario { key, .. }) if key == entry.key);
            // the keys of a [[pipe.route]] section are fields of the list's
            // tables: a dotted override makes `pipe.route` a table, and the
            // error names the list
            let in_route_list = entry.key.starts_with("pipe.route.");
            match e {
                Err(Error::InvalidScenario { key, value, .. })
                    if key == entry.key && !value.is_empty() => {}
                Err(Error::InvalidScenario { key, value, .. })
                    if in_route_list && key == "pipe.route" && !value.is_empty() => {}
                Err(other) if list_key => failures.push(format!("{}: {other}", entry.key)),
                Err(other) => failures.push(format!("{} = {wrong}: {other}", entry.key)),
                Ok(_) if wrong.starts_with('[') => {}
                Ok(_) => failures.push(format!("{} = {wrong}: accepted", entry.key)),
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // a sweep resolves its variants from a table: the same key and value
    let sweep = "base = \"prototype\"\n[sweep]\nwaveform = [\"sine\", [[1], 2]]\n";
    let e = braidworm::sweep::Sweep::from_toml_str(sweep, "s.toml", std::path::Path::new("."))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("actuation.waveform = [[1], 2]") && e.contains("cam, sine, table"),
        "{e}"
    );
}
