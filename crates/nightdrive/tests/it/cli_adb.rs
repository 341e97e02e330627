//! `nightdrive adb-test`: the JSON document, exit codes and the HTML report, on the built-in
//! synthetic matrix vehicle.

use crate::nightdrive;

fn json(stdout: &str) -> serde_json::Value {
    // Exactly one document: serde_json refuses trailing text.
    serde_json::from_str(stdout)
        .unwrap_or_else(|e| panic!("not one JSON document ({e}):\n{stdout}"))
}

/// Recomputes the verdicts of an `adb-test --json` document from its parts and checks the
/// document and the exit code agree with them: each photometry item against its bounds, each
/// scenario's photometry from its items, a scenario's `pass` from its glare verdict (bins and
/// transition zone) and its photometry, the run's from its scenarios. Returns (glare pass,
/// photometry pass) of the run.
fn verdicts(doc: &serde_json::Value, code: i32) -> (bool, bool) {
    let (mut glare, mut phot) = (true, true);
    for s in doc["scenarios"].as_array().unwrap() {
        let bins_pass = s["bins"]
            .as_array()
            .unwrap()
            .iter()
            .all(|b| b["pass"] == true);
        let g = bins_pass && s["transition_zone"]["pass"] == true;
        assert_eq!(s["glare_pass"], g, "{}", s["number"]);
        let p = &s["photometry"];
        let mut all = true;
        for pt in p["points"].as_array().unwrap() {
            let m = pt["measured"].as_f64().unwrap();
            let strict = pt["strict"] == true;
            let ok_min = pt["required_min"]
                .as_f64()
                .is_none_or(|min| if strict { m > min } else { m >= min - 1e-9 });
            let ok_max = pt["required_max"]
                .as_f64()
                .is_none_or(|max| if strict { m < max } else { m <= max + 1e-9 });
            assert_eq!(pt["pass"], ok_min && ok_max, "{pt}");
            if pt["area"] == "dimmed" {
                assert!(pt["required_min"].is_null(), "dimmed: maxima only: {pt}");
            }
            if pt["area"] == "transition" {
                assert!(pt["required_min"].is_null(), "{pt}");
                assert_eq!(pt["required_max"], p["hv_max_cd"], "{pt}");
            }
            all &= ok_min && ok_max;
        }
        assert_eq!(p["pass"], all);
        assert_eq!(s["pass"], g && all);
        glare &= g;
        phot &= all;
    }
    assert_eq!(doc["glare_pass"], glare);
    assert_eq!(doc["photometry_pass"], phot);
    assert_eq!(doc["pass"], glare && phot);
    assert_eq!(code, if glare && phot { 0 } else { 1 });
    (glare, phot)
}

#[test]
fn adb_test_all_scenarios_pass_and_the_json_has_its_shape() {
    let (code, out, err) = nightdrive(&["adb-test", "--synthetic-ego", "--json"]);
    let doc = json(&out);
    let (glare, _) = verdicts(&doc, code);
    assert!(glare, "{err}");
    assert!(doc["photometry_pass"].is_boolean());
    let scenarios = doc["scenarios"].as_array().unwrap();
    assert_eq!(scenarios.len(), 8);
    for (i, s) in scenarios.iter().enumerate() {
        assert_eq!(s["number"], i as u64 + 1);
        assert!(s["name"].is_string() && s["pass"].is_boolean());
        let bins = s["bins"].as_array().unwrap();
        assert!(!bins.is_empty());
        for b in bins {
            for key in ["from_m", "to_m", "max_lx", "limit_lx"] {
                assert!(b[key].is_f64(), "{key}: {b}");
            }
            assert!(b["pass"].is_boolean());
            // max_lx is rounded to tenths.
            let m = b["max_lx"].as_f64().unwrap();
            assert!(((m * 10.0).round() - m * 10.0).abs() < 1e-9, "{m}");
        }
    }
    // Progress on stderr, one line per scenario.
    assert_eq!(err.matches("adb-test: scenario").count(), 8, "{err}");
    // The last bins are cut at each scenario's maximum range.
    let last_to: Vec<f64> = scenarios
        .iter()
        .map(|s| {
            s["bins"].as_array().unwrap().last().unwrap()["to_m"]
                .as_f64()
                .unwrap()
        })
        .collect();
    assert_eq!(
        last_to,
        vec![220.0, 60.0, 150.0, 220.0, 50.0, 70.0, 100.0, 100.0]
    );
}

#[test]
fn adb_test_a_lamp_that_never_dims_fails_scenario_1_with_exit_1() {
    let (code, out, err) = nightdrive(&[
        "adb-test",
        "--synthetic-ego",
        "--scenario",
        "1",
        "--no-dimming",
        "--json",
    ]);
    assert_eq!(code, 1, "{err}");
    let doc = json(&out);
    assert_eq!(doc["pass"], false);
    let s = doc["scenarios"].as_array().unwrap();
    assert_eq!(s.len(), 1);
    assert_eq!(s[0]["number"], 1);
    assert!(
        s[0]["bins"]
            .as_array()
            .unwrap()
            .iter()
            .all(|b| b["pass"] == false)
    );
}

#[test]
fn adb_test_half_a_second_of_latency_fails_near_and_passes_far() {
    let (code, out, err) = nightdrive(&[
        "adb-test",
        "--synthetic-ego",
        "--scenario",
        "1",
        "--latency-s",
        "0.5",
        "--no-predict",
        "--json",
    ]);
    assert_eq!(code, 1, "{err}");
    let doc = json(&out);
    assert!(!verdicts(&doc, code).0);
    let bins = doc["scenarios"][0]["bins"].as_array().unwrap().clone();
    assert_eq!(bins[0]["pass"], false, "{bins:?}");
    assert_eq!(bins[3]["pass"], true, "{bins:?}");
    assert_eq!(doc["law"]["latency_s"], 0.5);
}

/// The tables are chosen by option and reported; their verdicts are recomputed from the items.
#[test]
fn adb_test_photometry_tables_are_chosen_by_option() {
    let (code, out, err) = nightdrive(&[
        "adb-test",
        "--synthetic-ego",
        "--scenario",
        "7",
        "--upper-table",
        "fmvss108-ub2",
        "--lower-table",
        "fmvss108-lb2m",
        "--json",
    ]);
    let doc = json(&out);
    verdicts(&doc, code);
    let p = &doc["scenarios"][0]["photometry"];
    assert_eq!(p["upper_table"], "fmvss108-ub2", "{err}");
    assert_eq!(p["lower_table"], "fmvss108-lb2m");
    let tables: std::collections::BTreeSet<&str> = p["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|pt| pt["table"].as_str().unwrap())
        .collect();
    assert!(
        tables
            .iter()
            .all(|t| ["fmvss108-ub2", "fmvss108-lb2m"].contains(t)),
        "{tables:?}"
    );
    assert!(tables.contains("fmvss108-ub2"), "{tables:?}");
}

#[test]
fn adb_test_bad_input_exits_2() {
    for args in [
        vec!["adb-test", "--synthetic-ego", "--scenario", "9"],
        vec!["adb-test", "--synthetic-ego", "--latency-s", "-1"],
        vec!["adb-test", "--synthetic-ego", "--update-period-s", "0"],
        vec!["adb-test", "examples/scenes/no-such-scene.toml"],
        vec!["adb-test"],
        vec!["adb-test", "--synthetic-ego", "--vehicle", "nobody"],
        vec![
            "adb-test",
            "--synthetic-ego",
            "--upper-table",
            "fmvss108-lb1v",
        ],
        vec![
            "adb-test",
            "--synthetic-ego",
            "--lower-table",
            "fmvss108-ub1",
        ],
        vec![
            "adb-test",
            "--synthetic-ego",
            "--lower-table",
            "no-such-table",
        ],
    ] {
        let (code, out, err) = nightdrive(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: {out}");
        assert!(!err.is_empty());
    }
}

#[test]
fn adb_test_writes_an_html_report_with_a_plot_per_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("adb.html");
    let (code, _, err) = nightdrive(&["adb-test", "--synthetic-ego", "-o", out.to_str().unwrap()]);
    assert!(matches!(code, 0 | 1), "{err}");
    let html = std::fs::read_to_string(&out).unwrap();
    assert_eq!(html.matches("<svg").count(), 8);
    assert_eq!(html.matches("</svg>").count(), 8);
    for text in [
        "Scenario 1: oncoming, straight",
        "illuminance (lx, log scale)",
        "range from the ego's lamps to the photometer (m)",
        "driver's eye",
        "rear window",
        ">limit<",
        "S14.9.3.12",
        "Photometry:",
        "S9.4.1.6.4",
    ] {
        assert!(html.contains(text), "{text}");
    }
}

/// Every bundled `examples/scenes/adb-*.toml` passes the glare test of all eight scenarios;
/// its photometry verdict (the bundled lamps are synthetic) is recomputed from its items and
/// must agree with the document and the exit code; with its matrix beams left fully on,
/// scenario 1 fails its glare bins.
#[test]
fn adb_test_every_bundled_adb_scene_passes_all_eight() {
    let mut scenes: Vec<String> = std::fs::read_dir(crate::example("scenes"))
        .unwrap()
        .filter_map(|e| {
            let name = e.unwrap().file_name().into_string().unwrap();
            (name.starts_with("adb-") && name.ends_with(".toml"))
                .then(|| format!("examples/scenes/{name}"))
        })
        .collect();
    scenes.sort();
    assert!(!scenes.is_empty());
    for scene in &scenes {
        let (code, out, err) = nightdrive(&["adb-test", scene, "--scenario", "all", "--json"]);
        let doc = json(&out);
        assert_eq!(doc["scenarios"].as_array().unwrap().len(), 8);
        let (glare, _) = verdicts(&doc, code);
        assert!(glare, "{scene}: {err}");
        // The photometry judged something in every scenario, dimmed light included.
        for s in doc["scenarios"].as_array().unwrap() {
            assert!(
                s["photometry"]["evaluated"].as_u64().unwrap() > 0,
                "{scene}"
            );
        }
        assert!(
            doc["ego"]["adaptive_lamps"].as_u64().unwrap() > 0,
            "{scene}"
        );
        let (code, out, _) = nightdrive(&[
            "adb-test",
            scene,
            "--scenario",
            "1",
            "--no-dimming",
            "--json",
        ]);
        assert_eq!(code, 1, "{scene}");
        let doc = json(&out);
        assert!(!verdicts(&doc, code).0, "{scene}");
        assert!(
            doc["scenarios"][0]["bins"]
                .as_array()
                .unwrap()
                .iter()
                .all(|b| b["pass"] == false),
            "{scene}"
        );
    }
}

/// Hostile numbers in every numeric option end with exit 0, 1 or 2, never a panic (70) or a hang;
/// what is out of range is refused with exit 2 and names the setting.
#[test]
fn adb_test_hostile_numbers_end_cleanly() {
    let options = [
        "--margin-deg",
        "--transition-deg",
        "--hysteresis-deg",
        "--latency-s",
        "--rise-s",
        "--fall-s",
        "--update-period-s",
        "--sample-period-s",
        "--scenario",
    ];
    let values = [
        "nan",
        "inf",
        "-inf",
        "-0",
        "1e308",
        "-1e308",
        "1e-320",
        "18446744073709551616",
        "",
    ];
    for option in options {
        for value in values {
            let start = std::time::Instant::now();
            let (code, out, err) = nightdrive(&[
                "adb-test",
                "--synthetic-ego",
                "--scenario",
                "2",
                option,
                value,
                "--json",
            ]);
            let case = format!("{option} {value:?}: {code} {err}");
            assert!(matches!(code, 0..=2), "{case}");
            assert!(!err.contains("internal error"), "{case}");
            assert!(start.elapsed().as_secs() < 60, "{case}");
            if code == 2 {
                assert!(out.is_empty(), "{case}");
            } else {
                json(&out);
            }
        }
    }
    let (code, _, err) = nightdrive(&["adb-test", "--synthetic-ego", "--latency-s", "nan"]);
    assert_eq!(code, 2);
    assert!(err.contains("latency_s"), "{err}");
}

/// `--law FILE.toml` sets the law (here 0.5 s latency without prediction: scenario 1 fails near);
/// an option overrides the file; an unknown key or a bad value is refused with exit 2.
#[test]
fn adb_test_reads_law_settings_from_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let law = dir.path().join("law.toml");
    std::fs::write(&law, "latency_s = 0.5\npredict = false\nhold_s = 0.5\n").unwrap();
    let law_arg = law.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "adb-test",
            "--synthetic-ego",
            "--scenario",
            "1",
            "--json",
            "--law",
        ];
        args.push(law_arg);
        args.extend_from_slice(extra);
        nightdrive(&args)
    };
    let (code, out, err) = run(&[]);
    assert_eq!(code, 1, "{err}");
    let doc = json(&out);
    assert!(!verdicts(&doc, code).0, "{err}");
    assert_eq!(doc["law"]["latency_s"], 0.5);
    assert_eq!(doc["law"]["predict"], false);
    assert_eq!(doc["law"]["hold_s"], 0.5);
    assert_eq!(doc["law"]["margin_deg"], 1.0);
    let (code, out, err) = run(&["--latency-s", "0.1"]);
    assert!(verdicts(&json(&out), code).0, "{err}");
    assert_eq!(json(&out)["law"]["latency_s"], 0.1);
    for bad in [
        "latency = 0.5\n",
        "margin_deg = -1.0\n",
        "margin_deg = \"wide\"\n",
    ] {
        std::fs::write(&law, bad).unwrap();
        let (code, out, err) = run(&[]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(out.is_empty());
    }
}
