//! `nightdrive scene check` end to end: every bundled scene validates, the summary's numbers come
//! from the lamp files (flux via photometry), and a bad key is a located error with a suggestion.

use crate::{nightdrive, root};

#[test]
fn every_example_scene_checks_ok() {
    let dir = root().join("examples/scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let rel = path
                .strip_prefix(root())
                .unwrap()
                .to_str()
                .unwrap()
                .to_owned();
            let (code, out, err) = nightdrive(&["scene", "check", &rel]);
            assert_eq!(code, 0, "{rel}: {err}");
            assert!(out.contains("OK"), "{rel}: {out}");
            n += 1;
        }
    }
    assert!(n >= 3, "expected the contract scenes, found {n}");
}

#[test]
fn summary_lamp_flux_equals_the_lamp_file_flux() {
    let (code, out, err) = nightdrive(&[
        "scene",
        "check",
        "examples/scenes/test-plane.toml",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let scene: serde_json::Value = serde_json::from_str(&out).unwrap();
    let lamp = &scene["lamps"][0];
    let (code, out, err) = nightdrive(&["info", "examples/lamps/low-beam.ies", "--json"]);
    assert_eq!(code, 0, "{err}");
    let info: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (a, b) = (
        lamp["flux_lm"].as_f64().unwrap(),
        info["flux_lm"].as_f64().unwrap(),
    );
    // The summary rounds to 0.01 lm.
    assert!((a - b).abs() <= 0.006, "scene {a} lm vs file {b} lm");
    // Aim 1 % down = atan(0.01) = 0.5729°.
    assert!((lamp["aim_pitch_deg"].as_f64().unwrap() - 0.01f64.atan().to_degrees()).abs() < 1e-3);
}

#[test]
fn unknown_key_is_a_located_error_with_a_suggestion() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[scene]\nnmae = \"x\"\n").unwrap();
    let (code, _, err) = nightdrive(&["scene", "check", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("bad.toml:2:1"), "{err}");
    assert!(err.contains("did you mean `name`"), "{err}");
}

/// `scene check` reports each vehicle lamp's mounting height and installed cut-off, and warns
/// (saying the range) when a dipped beam is outside UN R48's initial aim for its height.
#[test]
fn installed_cut_off_and_r48_initial_aim() {
    let (code, out, err) = nightdrive(&[
        "scene",
        "check",
        "examples/scenes/country-road.toml",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let lamp = |n: &str| {
        v["lamps"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["name"] == n)
            .unwrap()
            .clone()
    };
    for n in [
        "ego/low-beam-left",
        "ego/low-beam-right",
        "oncoming/low-beam-left",
    ] {
        let l = lamp(n);
        // The example mounts them 0.65 m up with the cut-off 1.2 % down (its own words).
        assert_eq!(l["mounting_height_m"], 0.65, "{n}");
        let p = l["cutoff"]["inclination_percent"].as_f64().unwrap();
        assert!((p + 1.2).abs() < 1e-3, "{n}: {p}");
        let r48 = &l["r48_initial_aim"];
        assert_eq!(r48["height_band"], "h < 0.8 m");
        assert_eq!(r48["ranges_percent"], serde_json::json!([[-1.0, -1.5]]));
        assert_eq!(r48["inside"], true);
    }
    // The high beam has no cut-off and is no dipped beam.
    let hb = lamp("ego/high-beam-left");
    assert!(hb["cutoff"].is_null() && hb["r48_initial_aim"].is_null());
    assert_eq!(hb["mounting_height_m"], 0.68);
    assert!(
        v["warnings"].as_array().unwrap().is_empty(),
        "{}",
        v["warnings"]
    );

    // The old example aimed the lamp twice: 1 % down on a file whose cut-off is at 0.57° down,
    // so the cut-off sits at 100·tan(−(0.57° + atan 1 %)) = −1.995 % (to half the file's 0.1°
    // grid cell, 0.05° = 0.09 %), outside −1.0…−1.5 %. Mounted at 0.9 m, −1.995 % is inside the
    // second option (−1.5…−2.0 %); at 1.1 m, −1.2 % is above −1.5…−2.0 %.
    let dir = tempfile::tempdir().unwrap();
    let lamps = crate::root().join("examples/lamps/low-beam.ies");
    let cases = [
        (
            0.65,
            "pitch_percent = 1.0",
            Some("h < 0.8 m: -1.0 to -1.5 %"),
        ),
        (0.9, "pitch_percent = 1.0", None),
        (
            1.1,
            "cutoff_percent = -1.2",
            Some("h > 1.0 m: -1.5 to -2.0 %"),
        ),
    ];
    for (height, aim, warning) in cases {
        let path = dir.path().join("car.toml");
        std::fs::write(
            &path,
            format!(
                "[[vehicle]]\nname = \"car\"\n[[vehicle.lamp]]\nname = \"lb\"\ngroup = \"low-beam\"\n\
                 file = {:?}\nposition_m = [0.75, 0.62, {height}]\n{aim}\npair = true\n",
                lamps.to_str().unwrap()
            ),
        )
        .unwrap();
        let (code, out, err) = nightdrive(&["scene", "check", path.to_str().unwrap(), "--json"]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let l = &v["lamps"][0];
        let p = l["cutoff"]["inclination_percent"].as_f64().unwrap();
        let want = if aim.starts_with("pitch") {
            -100.0 * (0.57f64.to_radians() + 0.01f64.atan()).tan()
        } else {
            -1.2
        };
        assert!((p - want).abs() < 0.09, "{height} m, {aim}: {p} vs {want}");
        let warnings = v["warnings"].to_string();
        match warning {
            Some(w) => {
                assert_eq!(l["r48_initial_aim"]["inside"], false);
                assert!(
                    warnings.contains("car/lb-left") && warnings.contains(w),
                    "{height} m: {warnings}"
                );
            }
            None => {
                assert_eq!(l["r48_initial_aim"]["inside"], true, "{height} m");
                assert_eq!(v["warnings"], serde_json::json!([]), "{height} m");
            }
        }
        if height == 0.65 {
            let (_, text, _) = nightdrive(&["scene", "check", path.to_str().unwrap()]);
            assert!(
                text.contains("mounted 0.65 m high") && text.contains("OUTSIDE"),
                "{text}"
            );
        }
    }
}

/// `cutoff_percent` with a pitch, or on a lamp without a cut-off: exit 2, located at the value.
#[test]
fn cutoff_aim_errors_are_located() {
    let dir = tempfile::tempdir().unwrap();
    let lamps = crate::root().join("examples/lamps");
    for (file, aim, want) in [
        (
            "low-beam.ies",
            "pitch_deg = 0.5\ncutoff_percent = -1.2",
            "not both",
        ),
        (
            "high-beam.ies",
            "cutoff_percent = -1.2",
            "cannot be aimed by its cut-off",
        ),
    ] {
        let path = dir.path().join("bad.toml");
        std::fs::write(
            &path,
            format!(
                "[[vehicle]]\nname = \"car\"\n[[vehicle.lamp]]\nname = \"lb\"\nfile = {:?}\n\
                 position_m = [0.75, 0.62, 0.65]\n{aim}\n",
                lamps.join(file).to_str().unwrap()
            ),
        )
        .unwrap();
        let line = 6 + aim.lines().count();
        for cmd in [
            &["scene", "check"][..],
            &["check", "--regulation", "r149-00-b"][..],
        ] {
            let mut args = cmd.to_vec();
            args.push(path.to_str().unwrap());
            let (code, _, err) = nightdrive(&args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(
                err.contains(&format!("bad.toml:{line}:18")) && err.contains(want),
                "{args:?}: {err}"
            );
        }
    }
}

/// An adaptive lamp's summary names its model and state, in the text and in `--json`.
#[test]
fn check_describes_matrix_lamps() {
    let (code, out, err) = nightdrive(&["scene", "check", "examples/scenes/adb-oncoming.toml"]);
    assert_eq!(code, 0, "{err}");
    let lines = out
        .lines()
        .filter(|l| l.contains("segmented: 84 segments (84 at level 1, 0 off, 0 between)"))
        .count();
    assert_eq!(lines, 2, "{out}");
    let (code, out, err) = nightdrive(&[
        "scene",
        "check",
        "examples/scenes/adb-oncoming.toml",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let lamps = v["lamps"].as_array().unwrap();
    let matrix: Vec<_> = lamps
        .iter()
        .filter(|l| l["lamp_kind"] == "segmented")
        .collect();
    assert_eq!(matrix.len(), 2, "{out}");
    assert!(
        matrix
            .iter()
            .all(|l| l["segments"] == 84 && l["pixels"].is_null())
    );
    let plain = lamps.iter().filter(|l| l["lamp_kind"] == "plain").count();
    assert_eq!(plain, 4, "{out}");
}
