//! The photometry subcommands end to end through the built binary: the JSON contracts of `info`,
//! `sample` and `lux`, `convert` round trips, and exit code 2 (never a panic) on bad input.

use std::path::{Path, PathBuf};

use crate::{nightdrive, root};

fn fixture(name: &str) -> PathBuf {
    root()
        .join("crates/photometry/tests/data/fixtures")
        .join(name)
}

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = nightdrive(args);
    assert_eq!(code, 0, "nightdrive {args:?} failed: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

#[test]
fn info_json_has_the_contract_keys_and_file_values() {
    // Cooper wall washer: LM-63-1995, multiplier 0.10, 635 rated lumens, 73 vertical x 9 horizontal, 0-180.
    let f = fixture("TzuChieh-Photon-v2__Resource_Test_IES_L1768-65BR30FL_FL55.ies");
    let v = json(&["info", f.to_str().unwrap(), "--json"]);
    for key in [
        "format",
        "version",
        "photometric_type",
        "lamps",
        "lumens_per_lamp",
        "candela_multiplier",
        "ballast_factor",
        "vertical_angle_count",
        "horizontal_angle_count",
        "symmetry",
        "max_candela",
        "flux_lm",
        "tilt",
        "warnings",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}: {v:#}");
    }
    assert!(v["tilt"].is_null(), "TILT=NONE: {}", v["tilt"]);
    assert_eq!(v["format"], "ies");
    assert_eq!(v["version"], "LM-63-1995");
    assert_eq!(v["photometric_type"], "C");
    assert_eq!(v["candela_multiplier"], 0.1);
    assert_eq!(v["lumens_per_lamp"], 635.0);
    assert_eq!(v["vertical_angle_count"], 73);
    assert_eq!(v["horizontal_angle_count"], 9);
    assert!(v["warnings"].is_array());
    // A downlight's flux cannot exceed its rated lamp lumens by much; it must be positive.
    let flux = v["flux_lm"].as_f64().unwrap();
    assert!(flux > 100.0 && flux < 700.0, "flux {flux}");

    // Absolute photometry: lumens_per_lamp is null.
    let f = fixture("dlippok-photometric-viewer__ies95_absolute_photometry_with_multiplier.ies");
    let v = json(&["info", f.to_str().unwrap(), "--json"]);
    assert!(v["lumens_per_lamp"].is_null(), "{v:#}");
    assert_eq!(v["candela_multiplier"], 1.5);

    let f = fixture("sammorrell-lidrs__eulumdat_example.ldt");
    let v = json(&["info", f.to_str().unwrap(), "--json"]);
    assert_eq!(v["format"], "ldt");
    assert_eq!(v["photometric_type"], "C");
}

#[test]
fn sample_json_matches_the_isotropic_fixture_everywhere() {
    // 0.5 cd everywhere in the measured range (gamma 0..90), so every sample is exactly 0.5 cd.
    let f = fixture("TzuChieh-Photon-v2__Resource_Test_IES_constant_point5_candela.IES");
    let v = json(&[
        "sample",
        f.to_str().unwrap(),
        "--at",
        "0,0",
        "--at",
        "37.5,45",
        "--at",
        "270,89",
        "--json",
    ]);
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        assert!((r["candela"].as_f64().unwrap() - 0.5).abs() < 1e-12, "{r}");
    }
    assert_eq!(rows[1]["a"], 37.5);
    assert_eq!(rows[1]["b"], 45.0);
}

#[test]
fn lux_applies_the_tilt_factor_of_a_tilt_include_file() {
    // The LM-63-2002 annex example (TILT=INCLUDE, factors 1, 0.95, 0.94, 0.90 at 0, 15, 30, 45°).
    // Hung straight down it reads the file; pitched 22.5° the same point in the lamp frame gets
    // 0.945 (halfway between 0.95 and 0.94). The point is placed so that its lamp-frame direction
    // is the same in both runs: 10 m along the lamp's own −z (nadir, I = 100000 cd), surface
    // facing the lamp, so E = f · 100000 / 100.
    let f = fixture("sammorrell-lidrs__iesna2002_example_typec.ies");
    let file = f.to_str().unwrap();
    let run = |pitch_deg: f64| {
        let p = pitch_deg.to_radians();
        // Lamp −z after Ry(pitch): (−sin p, 0, −cos p).
        let (x, z) = (-10.0 * p.sin(), -10.0 * p.cos());
        json(&[
            "lux",
            file,
            "--lamp-pos",
            "0,0,0",
            "--lamp-rot",
            &format!("0,{pitch_deg},0"),
            "--at",
            &format!("{x},0,{z}"),
            "--normal",
            &format!("{},0,{}", -x / 10.0, -z / 10.0),
            "--json",
        ])
    };
    let info = json(&["info", file, "--json"]);
    assert_eq!(info["tilt"]["geometry"], "Vertical");
    assert_eq!(info["tilt"]["multipliers"][3], 0.9);
    for (pitch_deg, factor) in [(0.0, 1.0), (22.5, 0.945)] {
        let v = run(pitch_deg);
        let (e, f) = (
            v["lux"].as_f64().unwrap(),
            v["tilt_factor"].as_f64().unwrap(),
        );
        assert!((f - factor).abs() < 1e-12, "tilt {pitch_deg}°: factor {f}");
        assert!(
            (e - factor * 1000.0).abs() < 1e-6,
            "tilt {pitch_deg}°: E {e}"
        );
    }
}

#[test]
fn lux_matches_inverse_square_cosine_law_by_hand() {
    // Bundled low beam at the origin, unrotated; a point 25 m ahead on a screen facing the lamp
    // at H = V = 0: E = I(HV) / 25². I(HV) comes from `sample` (Type A: H,V).
    let lamp = "examples/lamps/low-beam.ies";
    let i_hv = json(&["sample", lamp, "--at", "0,0", "--json"])[0]["candela"]
        .as_f64()
        .unwrap();
    let e = json(&[
        "lux",
        lamp,
        "--lamp-pos",
        "0,0,0",
        "--lamp-rot",
        "0,0,0",
        "--at",
        "25,0,0",
        "--normal",
        "-1,0,0",
        "--json",
    ])["lux"]
        .as_f64()
        .unwrap();
    assert!(
        (e - i_hv / 625.0).abs() <= 1e-9 * e.max(1.0),
        "E {e} vs {}",
        i_hv / 625.0
    );

    // A point on the road 50 m ahead, 0.65 m below the lamp, 1.75 m to the right (−y): the
    // direction in the lamp frame gives H = atan2(1.75, 50) right, V = −asin(0.65/r) ... and the
    // road normal +z gives cos α = 0.65/r.
    let (dx, dy, dz) = (50.0f64, -1.75f64, -0.65f64);
    let r = (dx * dx + dy * dy + dz * dz).sqrt();
    let h_deg = (-dy).atan2(dx).to_degrees();
    let v_deg = (dz / r).asin().to_degrees();
    let at = format!("{h_deg},{v_deg}");
    let i = json(&["sample", lamp, "--at", &at, "--json"])[0]["candela"]
        .as_f64()
        .unwrap();
    let expected = i * (0.65 / r) / (r * r);
    let point = format!("{dx},{dy},{}", dz + 0.65);
    let e = json(&[
        "lux",
        lamp,
        "--lamp-pos",
        "0,0,0.65",
        "--lamp-rot",
        "0,0,0",
        "--at",
        &point,
        "--normal",
        "0,0,1",
        "--json",
    ])["lux"]
        .as_f64()
        .unwrap();
    assert!(
        (e - expected).abs() <= 1e-9 * expected,
        "E {e} vs {expected}"
    );

    // Surface facing away: 0 lx.
    let e = json(&[
        "lux",
        lamp,
        "--lamp-pos",
        "0,0,0",
        "--lamp-rot",
        "0,0,0",
        "--at",
        "25,0,0",
        "--normal",
        "1,0,0",
        "--json",
    ])["lux"]
        .as_f64()
        .unwrap();
    assert_eq!(e, 0.0);
}

#[test]
fn convert_keeps_tilt_factors_in_ies_and_warns_for_eulumdat() {
    let dir = tempfile::tempdir().unwrap();
    let src = fixture("sammorrell-lidrs__iesna2002_example_typec.ies");
    let ies = dir.path().join("t.ies");
    let (code, _, err) = nightdrive(&["convert", src.to_str().unwrap(), ies.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (
        json(&["info", src.to_str().unwrap(), "--json"]),
        json(&["info", ies.to_str().unwrap(), "--json"]),
    );
    assert!(a["tilt"].is_object());
    assert_eq!(a["tilt"], b["tilt"]);
    assert!(
        std::fs::read_to_string(&ies)
            .unwrap()
            .contains("TILT=INCLUDE\n1\n13\n")
    );
    let ldt = dir.path().join("t.ldt");
    let (code, _, err) = nightdrive(&["convert", src.to_str().unwrap(), ldt.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("EULUMDAT has no tilt section"), "{err}");
}

#[test]
fn convert_round_trips_values_through_eulumdat_and_lm63_2019() {
    let dir = tempfile::tempdir().unwrap();
    let src = fixture("TzuChieh-Photon-v2__Resource_Test_IES_1.ies");
    let ldt = dir.path().join("a.ldt");
    let back = dir.path().join("b.ies");
    for (i, o) in [
        (src.as_path(), ldt.as_path()),
        (ldt.as_path(), back.as_path()),
    ] {
        let (code, _, err) = nightdrive(&["convert", i.to_str().unwrap(), o.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
    }
    let probe = |p: &Path| -> Vec<f64> {
        let v = json(&[
            "sample",
            p.to_str().unwrap(),
            "--at",
            "0,0",
            "--at",
            "30,45",
            "--at",
            "135,62.5",
            "--at",
            "300,80",
            "--json",
        ]);
        v.as_array()
            .unwrap()
            .iter()
            .map(|r| r["candela"].as_f64().unwrap())
            .collect()
    };
    let (a, b) = (probe(&src), probe(&back));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1.0), "{a:?} vs {b:?}");
    }
    let info = json(&["info", back.to_str().unwrap(), "--json"]);
    assert_eq!(info["version"], "LM-63-2019");
}

#[test]
fn bad_input_exits_2_with_a_located_message_and_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    // Header says 5 vertical angles x 3 horizontal, but the candela block is cut short.
    let bad = dir.path().join("short.ies");
    std::fs::write(
        &bad,
        "IESNA:LM-63-2002\n[TEST] cut short\nTILT=NONE\n1 -1 1 5 3 1 2 0 0 0\n1 1 0\n0 22.5 45 67.5 90\n0 45 90\n\
         100 90 80 70 60\n100 90 80\n",
    )
    .unwrap();
    let (code, _, err) = nightdrive(&["info", bad.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("short.ies"), "message names the file: {err}");
    // The values run out at the end of the file (line 10, column 1, after the last newline).
    assert!(
        err.contains("short.ies:10:1:"),
        "message names line and column: {err}"
    );
    assert!(
        err.contains("expected 15 candela values"),
        "says what was expected: {err}"
    );
    assert!(err.contains("found 8"), "says what was found: {err}");
    assert!(!err.contains("panicked"), "{err}");

    // Garbage, an empty file, a missing file, bad option values: 2, never 101.
    let garbage = dir.path().join("garbage.ldt");
    std::fs::write(&garbage, [0xffu8, 0xfe, 0x00, b'\n', b'1', b'\n']).unwrap();
    let empty = dir.path().join("empty.ies");
    std::fs::write(&empty, b"").unwrap();
    for args in [
        vec!["info", garbage.to_str().unwrap()],
        vec!["info", empty.to_str().unwrap()],
        vec!["info", "does/not/exist.ies"],
        vec!["sample", "examples/lamps/low-beam.ies", "--at", "x,1"],
        vec![
            "lux",
            "examples/lamps/low-beam.ies",
            "--lamp-pos",
            "0,0",
            "--lamp-rot",
            "0,0,0",
            "--at",
            "1,0,0",
            "--normal",
            "-1,0,0",
        ],
    ] {
        let (code, _, err) = nightdrive(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!err.is_empty(), "{args:?} printed no message");
    }
}

#[test]
fn convert_refuses_to_overwrite_its_input_and_leaves_good_files_alone() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path().join("lamp.ies");
    std::fs::copy(fixture("TzuChieh-Photon-v2__Resource_Test_IES_9.IES"), &src).unwrap();
    let before = std::fs::read(&src).unwrap();
    let (code, _, err) = nightdrive(&["convert", src.to_str().unwrap(), src.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(std::fs::read(&src).unwrap(), before);

    // A failing conversion (bad input) must not touch an existing output file.
    let out = dir.path().join("good.ldt");
    std::fs::write(&out, b"precious").unwrap();
    let bad = dir.path().join("bad.ies");
    std::fs::write(&bad, b"IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 five\n").unwrap();
    let (code, _, _) = nightdrive(&["convert", bad.to_str().unwrap(), out.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
}

/// Outputs never destroy data, for every command with outputs: an output that is an input (also
/// through `..` or a hard link) is refused with exit 2 and the input untouched; a device is
/// never replaced; with two outputs, a failure of the second leaves the first as it was.
#[test]
fn outputs_never_destroy_inputs_devices_or_good_files() {
    let dir = tempfile::tempdir().unwrap();
    // The test plane's scene and its lamp, copied (the scene names its lamp as ../lamps/…).
    let scenes = dir.path().join("scenes");
    let lamp_dir = dir.path().join("lamps");
    std::fs::create_dir(&scenes).unwrap();
    std::fs::create_dir(&lamp_dir).unwrap();
    let scene = scenes.join("test-plane.toml");
    std::fs::copy(root().join("examples/scenes/test-plane.toml"), &scene).unwrap();
    let lamp = lamp_dir.join("low-beam.ies");
    std::fs::copy(root().join("examples/lamps/low-beam.ies"), &lamp).unwrap();
    let before = (
        std::fs::read(&scene).unwrap(),
        std::fs::read(&lamp).unwrap(),
    );
    // A vehicle scene naming the same lamp: its outputs may not replace the lamp either.
    let car = scenes.join("car.toml");
    std::fs::write(
        &car,
        "[[vehicle]]\nname = \"ego\"\n[[vehicle.lamp]]\nname = \"low-beam\"\n\
         file = \"../lamps/low-beam.ies\"\nposition_m = [0.75, 0.62, 0.65]\npair = true\n",
    )
    .unwrap();
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let dotted = scenes.join("../lamps/low-beam.ies");
    for args in [
        vec![
            "render".into(),
            s(&scene),
            "--backend".into(),
            "cpu".into(),
            "-o".into(),
            s(&scene),
        ],
        vec!["report".into(), s(&lamp), "-o".into(), s(&dotted)],
        vec!["report".into(), s(&car), "-o".into(), s(&lamp)],
        vec![
            "isolux".into(),
            s(&car),
            "-o".into(),
            "x.png".into(),
            "--csv".into(),
            s(&dotted),
        ],
        vec!["screen".into(), s(&lamp), "-o".into(), s(&lamp)],
        vec![
            "plot".into(),
            s(&lamp),
            "-o".into(),
            "x.png".into(),
            "--svg".into(),
            s(&lamp),
        ],
        vec!["convert".into(), s(&lamp), s(&dotted)],
    ] {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = nightdrive(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(
            err.contains("refusing to overwrite an input"),
            "{args:?}: {err}"
        );
    }
    assert_eq!(
        (
            std::fs::read(&scene).unwrap(),
            std::fs::read(&lamp).unwrap()
        ),
        before
    );
    #[cfg(unix)]
    {
        let (code, _, err) = nightdrive(&["synth", "low-beam", "-o", "/dev/null"]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("refusing to replace"), "{err}");
        use std::os::unix::fs::FileTypeExt;
        assert!(
            std::fs::metadata("/dev/null")
                .unwrap()
                .file_type()
                .is_char_device()
        );
    }
    // Two outputs, the second impossible (its folder would be inside a file): neither is written.
    let png = dir.path().join("a.png");
    std::fs::write(&png, b"precious").unwrap();
    let exr = lamp.join("x.exr");
    let (code, _, err) = nightdrive(&[
        "render",
        &s(&scene),
        "--backend",
        "cpu",
        "--width",
        "32",
        "-o",
        &s(&png),
        "--exr",
        &s(&exr),
    ]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(
        std::fs::read(&png).unwrap(),
        b"precious",
        "the PNG was not replaced"
    );
}

/// A headless GPU command talks to no display server: with `XDG_RUNTIME_DIR` unset (as over ssh
/// or in a container) `render --backend gpu` prints no `XDG_RUNTIME_DIR is invalid` line (the
/// libwayland message Mesa's device-selection layer used to trigger) and nothing else but its
/// own summary on stdout.
#[test]
fn headless_gpu_render_prints_no_display_server_noise() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("plane.png");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_nightdrive"))
        .current_dir(root())
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .env_remove("DISPLAY")
        .args([
            "render",
            "examples/scenes/test-plane.toml",
            "--backend",
            "gpu",
            "--width",
            "32",
            "-o",
            png.to_str().unwrap(),
        ])
        .output()
        .expect("run nightdrive");
    let err = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(2) && err.contains("no GPU adapter") {
        assert!(
            std::env::var("NIGHTDRIVE_REQUIRE_ALL").as_deref() != Ok("1"),
            "NIGHTDRIVE_REQUIRE_ALL=1 but no GPU adapter: {err}"
        );
        eprintln!("\n!!!!!!!! SKIPPING GPU TEST: no GPU adapter ({err})\n");
        return;
    }
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    assert!(err.trim().is_empty(), "nothing on stderr: {err}");
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("wrote "));
    assert!(std::fs::read(&png).unwrap().starts_with(b"\x89PNG"));
}

/// Every command with outputs creates the folders they go into: each output here is in its own
/// folder that does not exist yet (two levels deep), and each command family is run once. The
/// files that come out are what their names say (PNG and EXR signatures, CSV headers, an IES or
/// EULUMDAT file that `info` reads back).
#[test]
fn every_command_creates_missing_output_folders() {
    let dir = tempfile::tempdir().unwrap();
    let out = |name: &str| -> String {
        let stem = name.replace('.', "-");
        let p = dir.path().join(format!("new-{stem}/deeper")).join(name);
        p.to_str().unwrap().to_string()
    };
    let points = dir.path().join("points.csv");
    std::fs::write(&points, "x,y,z,nx,ny,nz\n25,0,0,-1,0,0\n").unwrap();
    let lamp = "examples/lamps/low-beam.ies";
    let runs: Vec<Vec<String>> = vec![
        vec![
            "render",
            "examples/scenes/test-plane.toml",
            "--backend",
            "cpu",
            "--width",
            "32",
        ]
        .into_iter()
        .map(String::from)
        .chain([
            "-o".into(),
            out("render.png"),
            "--exr".into(),
            out("render.exr"),
        ])
        .collect(),
        ["screen", lamp, "--regulation", "r149-00-b", "--step", "0.5"]
            .into_iter()
            .map(String::from)
            .chain([
                "-o".into(),
                out("screen.png"),
                "--svg".into(),
                out("screen.svg"),
            ])
            .chain(["--csv".into(), out("screen.csv")])
            .collect(),
        ["isolux", "examples/scenes/country-road.toml", "--step", "1"]
            .into_iter()
            .map(String::from)
            .chain([
                "-o".into(),
                out("isolux.png"),
                "--csv".into(),
                out("isolux.csv"),
            ])
            .collect(),
        vec![
            "report".into(),
            lamp.into(),
            "-o".into(),
            out("report.html"),
        ],
        vec!["synth".into(), "fog".into(), "-o".into(), out("synth.ies")],
        vec!["convert".into(), lamp.into(), out("convert.ies")],
        vec![
            "plot".into(),
            lamp.into(),
            "-o".into(),
            out("plot.png"),
            "--svg".into(),
            out("plot.svg"),
        ],
        vec![
            "lux".into(),
            lamp.into(),
            "--points".into(),
            points.to_str().unwrap().into(),
            "-o".into(),
            out("lux.csv"),
        ],
        vec![
            "grid".into(),
            "examples/scenes/test-plane.toml".into(),
            "--plane".into(),
            "0,-5,0;20,0,0;0,10,0;5,5".into(),
            "--csv".into(),
            out("grid.csv"),
            "--npy".into(),
            out("grid.npy"),
        ],
    ];
    for args in &runs {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        for a in args.iter().filter(|a| a.contains("/deeper/")) {
            assert!(!Path::new(a).parent().unwrap().exists(), "{a}");
        }
        let (code, _, err) = nightdrive(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
    }
    let read = |name: &str| std::fs::read(out(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    for png in ["render.png", "screen.png", "isolux.png", "plot.png"] {
        assert!(read(png).starts_with(b"\x89PNG\r\n\x1a\n"), "{png}");
    }
    assert!(read("render.exr").starts_with(&[0x76, 0x2f, 0x31, 0x01]));
    for svg in ["screen.svg", "plot.svg"] {
        assert!(
            String::from_utf8(read(svg)).unwrap().contains("<svg"),
            "{svg}"
        );
    }
    assert!(read("report.html").starts_with(b"<!DOCTYPE html>"));
    assert!(read("grid.npy").starts_with(b"\x93NUMPY"));
    let lux = String::from_utf8(read("lux.csv")).unwrap();
    assert!(lux.starts_with("x,y,z,nx,ny,nz,lux\n"), "{lux}");
    for csv in ["screen.csv", "isolux.csv", "grid.csv"] {
        assert!(!read(csv).is_empty(), "{csv}");
    }
    for ies in ["synth.ies", "convert.ies"] {
        let v = json(&["info", &out(ies), "--json"]);
        assert_eq!(v["photometric_type"], "A", "{ies}");
    }
}

/// An IES file of photometric type `ty` (1 = C, 2 = B, 3 = A) with `I(a, b)` on `a`, `b` lists.
fn ies_text(ty: u8, h: &[f64], v: &[f64], cd: impl Fn(f64, f64) -> f64) -> String {
    let list = |x: &[f64]| {
        x.iter()
            .map(|a| format!("{a}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let mut s = format!(
        "IESNA:LM-63-2002\n[TEST] closed form\nTILT=NONE\n1 -1 1 {} {} {ty} 2 0 0 0\n1 1 0\n{}\n{}\n",
        v.len(),
        h.len(),
        list(v),
        list(h)
    );
    for &a in h {
        let row: Vec<f64> = v.iter().map(|&b| cd(a, b)).collect();
        s.push_str(&list(&row));
        s.push('\n');
    }
    s
}

/// `sample FILE --at a,b ...` → candela values.
fn sample_cd(file: &Path, at: &[(f64, f64)]) -> Vec<f64> {
    let mut args = vec!["sample".to_string(), file.to_str().unwrap().to_string()];
    for (a, b) in at {
        args.extend(["--at".to_string(), format!("{a},{b}")]);
    }
    args.push("--json".into());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    json(&args)
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["candela"].as_f64().unwrap())
        .collect()
}

/// `convert` writes EULUMDAT from a Type A file: at C = −H mod 360, γ = 90 + V the EULUMDAT file
/// holds the IES file's own numbers, read here from the IES text.
#[test]
fn convert_type_a_to_eulumdat_keeps_the_file_values_at_c_gamma_nodes() {
    let dir = tempfile::tempdir().unwrap();
    let src = root().join("examples/lamps/low-beam.ies");
    let ldt = dir.path().join("low-beam.ldt");
    let (code, _, err) = nightdrive(&["convert", src.to_str().unwrap(), ldt.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("resampled Type A onto Type C"), "{err}");
    // The IES text: after TILT=NONE, 10 numbers, 3 numbers, V list, H list, values per H.
    let text = std::fs::read_to_string(&src).unwrap();
    let nums: Vec<f64> = text
        .split("TILT=NONE")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    let (nv, nh, mult) = (nums[3] as usize, nums[4] as usize, nums[2]);
    let v = &nums[13..13 + nv];
    let h = &nums[13 + nv..13 + nv + nh];
    let value = |i: usize, j: usize| mult * nums[13 + nv + nh + i * nv + j];
    let mut at = Vec::new();
    let mut want = Vec::new();
    // Every 7th H and every 5th V node: the cut-off region, the sides and the poles.
    for i in (0..nh).step_by(7) {
        for j in (0..nv).step_by(5) {
            let c = if h[i] <= 0.0 { -h[i] } else { 360.0 - h[i] };
            at.push((c, 90.0 + v[j]));
            want.push(value(i, j));
        }
    }
    let got = sample_cd(&ldt, &at);
    for ((w, g), (c, gamma)) in want.iter().zip(&got).zip(&at) {
        assert!(
            (w - g).abs() <= 1e-9 * w.abs().max(1.0),
            "C {c}°, γ {gamma}°: EULUMDAT {g} cd, IES file {w} cd"
        );
    }
    // Behind the lamp (|H| > 90°), where the IES file has no data: 0 cd.
    assert_eq!(sample_cd(&ldt, &[(180.0, 90.0), (135.0, 60.0)]), [0.0, 0.0]);
    let info = json(&["info", ldt.to_str().unwrap(), "--json"]);
    assert_eq!(info["photometric_type"], "C");
}

/// `convert` resamples a closed-form lamp, I = 1000 cd · x (a cosine lamp facing forward, zero
/// behind), written as Type A and as Type B. In Type C it is 1000 sin γ cos C. Type A: between
/// nodes the EULUMDAT file is the bilinear interpolation in (H, V) of the four nodes around,
/// worked out here from the closed form. Type B: within the bilinear error of a cosine on a
/// 2.5° grid (twice 1000·h²/8·2 ≈ 1.9 cd: once in the IES grid, once in the Type C grid). Both
/// carry the closed-form flux π · 1000 lm to within the grid's integration error.
#[test]
fn convert_type_a_and_b_closed_form_lamp_to_eulumdat() {
    let dir = tempfile::tempdir().unwrap();
    let axis: Vec<f64> = (0..=72).map(|k| -90.0 + 2.5 * k as f64).collect();
    let lamp = |a: f64, b: f64| 1000.0 * (a.to_radians().cos() * b.to_radians().cos()).max(0.0);
    let closed_c = |c: f64, g: f64| 1000.0 * (g.to_radians().sin() * c.to_radians().cos()).max(0.0);
    for (ty, name) in [(3u8, "A"), (2, "B")] {
        let ies = dir.path().join(format!("cos-{name}.ies"));
        std::fs::write(&ies, ies_text(ty, &axis, &axis, lamp)).unwrap();
        let ldt = dir.path().join(format!("cos-{name}.ldt"));
        let (code, _, err) = nightdrive(&["convert", ies.to_str().unwrap(), ldt.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        assert!(
            err.contains(&format!("resampled Type {name} onto Type C")),
            "{err}"
        );
        let at = [
            (0.0, 90.0),
            (31.3, 61.7),
            (301.1, 118.9),
            (7.0, 171.0),
            (88.8, 45.0),
            (200.0, 100.0),
        ];
        let got = sample_cd(&ldt, &at);
        for ((c, g), e) in at.iter().zip(&got) {
            let want = if name == "A" {
                // H = −C (C ≤ 180) or 360 − C, V = γ − 90; bilinear over the 2.5° cell.
                let h = if *c <= 180.0 { -c } else { 360.0 - c };
                let v = g - 90.0;
                let (h0, v0) = ((h / 2.5).floor() * 2.5, (v / 2.5).floor() * 2.5);
                let (t, u) = ((h - h0) / 2.5, (v - v0) / 2.5);
                if h.abs() > 90.0 {
                    0.0
                } else {
                    (1.0 - t) * ((1.0 - u) * lamp(h0, v0) + u * lamp(h0, v0 + 2.5))
                        + t * ((1.0 - u) * lamp(h0 + 2.5, v0) + u * lamp(h0 + 2.5, v0 + 2.5))
                }
            } else {
                closed_c(*c, *g)
            };
            let tol = if name == "A" { 1e-6 } else { 1.9 };
            assert!(
                (e - want).abs() <= tol,
                "Type {name}, C {c}°, γ {g}°: EULUMDAT {e} cd, expected {want} cd"
            );
        }
        let flux = json(&["info", ldt.to_str().unwrap(), "--json"])["flux_lm"]
            .as_f64()
            .unwrap();
        let pi_klm = std::f64::consts::PI * 1000.0;
        assert!(
            (flux - pi_klm).abs() < 0.005 * pi_klm,
            "Type {name}: flux {flux} lm, closed form {pi_klm} lm"
        );
    }
}

/// The README's `convert` line runs as written (its output put in a temporary folder).
#[test]
fn readme_convert_example_works_as_written() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let line = readme
        .lines()
        .find(|l| l.starts_with("nightdrive convert "))
        .expect("a `nightdrive convert` line in the README");
    let words: Vec<&str> = line.split('#').next().unwrap().split_whitespace().collect();
    assert_eq!(words.len(), 4, "{line}");
    assert!(
        root().join(words[2]).is_file(),
        "{line}: {} is bundled",
        words[2]
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(words[3]);
    let (code, _, err) = nightdrive(&["convert", words[2], out.to_str().unwrap()]);
    assert_eq!(code, 0, "{line}: {err}");
    assert!(!err.contains("warning"), "{line}: {err}");
}

/// `info` shows the file's keywords (as written in the file) and where the maximum is: the node
/// with the largest value, found here in the IES text itself.
#[test]
fn info_shows_keywords_and_the_direction_of_the_maximum() {
    let lamp = root().join("examples/lamps/low-beam.ies");
    let text = std::fs::read_to_string(&lamp).unwrap();
    let nums: Vec<f64> = text
        .split("TILT=NONE")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    let (nv, nh) = (nums[3] as usize, nums[4] as usize);
    let values = &nums[13 + nv + nh..];
    let k = (0..values.len()).fold(0, |best, k| if values[k] > values[best] { k } else { best });
    let (h_max, v_max) = (nums[13 + nv + k / nv], nums[13 + k % nv]);

    let v = json(&["info", lamp.to_str().unwrap(), "--json"]);
    assert_eq!(v["max_candela"], values[k]);
    assert_eq!(v["max_at"]["a_deg"], h_max, "{:#}", v["max_at"]);
    assert_eq!(v["max_at"]["b_deg"], v_max, "{:#}", v["max_at"]);
    assert!((v["max_at"]["h_deg"].as_f64().unwrap() - h_max).abs() < 1e-12);
    assert!((v["max_at"]["v_deg"].as_f64().unwrap() - v_max).abs() < 1e-12);
    // Every [KEYWORD] line of the file, in order.
    let keywords: Vec<(String, String)> = text
        .lines()
        .take_while(|l| !l.starts_with("TILT"))
        .filter_map(|l| l.strip_prefix('['))
        .map(|l| {
            let (k, val) = l.split_once(']').unwrap();
            (k.to_string(), val.trim().to_string())
        })
        .collect();
    assert!(keywords.len() >= 5);
    let got: Vec<(String, String)> = v["keywords"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| {
            (
                k["name"].as_str().unwrap().to_string(),
                k["value"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(got, keywords);

    let (code, table, err) = nightdrive(&["info", lamp.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(
        table.contains(&format!("{:.1} cd at H {h_max}°, V {v_max}°", values[k])),
        "{table}"
    );
    for (name, value) in &keywords {
        assert!(
            table.contains(&format!("  [{name}] {value}\n")),
            "{name}: {table}"
        );
    }

    // A Type C file: its own angles, and the same direction in H-V. A [MORE] line continues its
    // keyword on the next line. Cooper wall washer: peak 5813 × 0.1 cd at C 0°, γ 7.5°.
    let f = fixture("TzuChieh-Photon-v2__Resource_Test_IES_L1768-65BR30FL_FL55.ies");
    let v = json(&["info", f.to_str().unwrap(), "--json"]);
    let at = &v["max_at"];
    assert_eq!(
        (at["a_deg"].as_f64(), at["b_deg"].as_f64()),
        (Some(0.0), Some(7.5))
    );
    assert!((at["v_deg"].as_f64().unwrap() + 82.5).abs() < 1e-9, "{at}");
    let lum = v["keywords"]
        .as_array()
        .unwrap()
        .iter()
        .find(|k| k["name"] == "LUMINAIRE")
        .unwrap();
    assert_eq!(
        lum["value"],
        "HALO 5 IN SCOOP WALL WASHER\nIN VERTICAL POSITION"
    );
}

/// `lux` prints one point to 4 significant digits (the JSON keeps the full f64): the printed
/// number is the JSON number rounded.
#[test]
fn lux_prints_four_significant_digits_and_json_keeps_all() {
    let args = [
        "lux",
        "examples/lamps/low-beam.ies",
        "--lamp-pos",
        "0,0,0.65",
        "--lamp-rot",
        "0,0.57,0",
        "--at",
        "50,-1.75,0",
        "--normal",
        "0,0,1",
    ];
    let (code, out, err) = nightdrive(&args);
    assert_eq!(code, 0, "{err}");
    let printed = out.trim().strip_suffix(" lx").unwrap();
    let mut with_json = args.to_vec();
    with_json.push("--json");
    let full = json(&with_json)["lux"].as_f64().unwrap();
    let digits = printed.trim_start_matches(['0', '.']).replace('.', "");
    assert_eq!(digits.len(), 4, "{printed}");
    let p: f64 = printed.parse().unwrap();
    assert!((p - full).abs() <= 0.5e-3 * full, "{printed} vs {full}");
    assert!(
        full.to_string().len() > 8,
        "JSON keeps the full value: {full}"
    );
}

/// `synth matrix` writes a module description and its photometry that a scene loads as the
/// segments it names, and refuses layouts it cannot make with exit 2.
#[test]
fn synth_matrix_writes_a_module_that_scenes_load() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m24.toml");
    let out_s = out.to_str().unwrap();
    let (code, _, err) = nightdrive(&["synth", "matrix", "--segments", "24", "-o", out_s]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("24 segments in 1 rows"), "{err}");
    let text = "[[luminaire]]\nname = \"m\"\nfile = \"m24.toml\"\nposition_m = [0.0, 0.0, 1.0]\n";
    let scene = scene::load_str(text, &dir.path().join("s.toml")).unwrap();
    let lamp = &scene.lamps[0];
    let Some(photometry::adaptive::AdaptiveModel::Segmented(segments)) =
        lamp.adaptive().map(|a| a.sampler.model())
    else {
        panic!("not a segmented lamp");
    };
    let names: Vec<&str> = segments.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names.len(), 24);
    assert_eq!((names[0], names[23]), ("c01", "c24"));
    let ies = photometry::load_file(&dir.path().join("m24.ies")).unwrap();
    assert_eq!(lamp.distribution.candela_cd, ies.distribution.candela_cd);
    for bad in [
        &["synth", "matrix", "--segments", "300", "-o", out_s][..],
        &[
            "synth",
            "matrix",
            "--segments",
            "84",
            "--rows",
            "4",
            "-o",
            out_s,
        ],
        &[
            "synth",
            "matrix",
            "--segments",
            "85",
            "--rows",
            "3",
            "-o",
            out_s,
        ],
        &["synth", "matrix", "-o", "x.ies"],
        &["synth", "matrix", "--lht", "-o", out_s],
        &["synth", "low-beam", "--segments", "24", "-o", "x.ies"],
    ] {
        let (code, _, err) = nightdrive(bad);
        assert_eq!(code, 2, "{bad:?}: {err}");
    }
}
