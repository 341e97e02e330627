//! Adaptive lamps in scene files: the bundled matrix and pixel modules load as their models say,
//! segments from their own files sum as the model does, transmission images (PNG 8/16-bit, EXR)
//! become the initial state, and bad modules give located errors within the scene's budget.

use std::path::Path;
use std::sync::Arc;

use photometry::adaptive::{AdaptiveModel, AdaptiveState, PixelBase, PixelFilter};
use photometry::frame::direction_from_hv_deg;
use photometry::{IntensityDistribution, PhotometricType, Symmetry};
use scene::{Scene, SceneError, load, load_str};

use crate::example;

/// A scene with one luminaire at the origin, aimed along +x, whose `file` is `lamp`; loaded as if
/// it were `dir/scene.toml` (so `lamp` is relative to `dir`).
fn luminaire_scene(dir: &Path, lamp: &str, extra: &str) -> Result<Scene, SceneError> {
    let text = format!(
        "{extra}\n[[luminaire]]\nname = \"m\"\nfile = {lamp:?}\nposition_m = [0.0, 0.0, 1.0]\n"
    );
    load_str(&text, &dir.join("scene.toml"))
}

/// A Type A distribution of `cd(h, v)` on 1° steps over H −20…20°, V −10…10°.
fn type_a(cd: impl Fn(f64, f64) -> f64) -> IntensityDistribution {
    let h: Vec<f64> = (-20..=20).map(f64::from).collect();
    let v: Vec<f64> = (-10..=10).map(f64::from).collect();
    let cd = &cd;
    let values = h
        .iter()
        .flat_map(|&h| v.iter().map(move |&v| cd(h, v)))
        .collect();
    IntensityDistribution::new(PhotometricType::A, h, v, values, Symmetry::None).unwrap()
}

fn write_ies(path: &Path, d: &IntensityDistribution) {
    std::fs::write(path, photometry::ies::write_lm63_2019(d, &[])).unwrap();
}

fn message(e: &SceneError) -> String {
    e.to_string()
}

#[test]
fn the_bundled_matrix_module_is_its_file_fully_on() {
    let scene = load(&example("scenes/adb-oncoming.toml")).unwrap();
    let file = photometry::load_file(&example("lamps/matrix-84.ies")).unwrap();
    let lamps: Vec<_> = scene
        .lamps
        .iter()
        .filter(|l| l.name.starts_with("ego/matrix-high-beam"))
        .collect();
    assert_eq!(lamps.len(), 2);
    for l in lamps {
        let a = l.adaptive().expect("an adaptive lamp");
        let AdaptiveModel::Segmented(segments) = a.sampler.model() else {
            panic!("{}: not segmented", l.name);
        };
        assert_eq!(segments.len(), 84);
        assert_eq!(a.state, AdaptiveState::Levels(vec![1.0; 84]));
        // The windows tile the file, so the lamp's plain distribution is the file itself.
        assert_eq!(l.distribution.candela_cd, file.distribution.candela_cd);
        assert_eq!(l.group, "high-beam");
        // Fully on, the model is the file wherever it is sampled, edges of windows included.
        for (h, v) in [
            (0.0, 0.0),
            (-25.035, 1.0),
            (3.3, -0.99),
            (30.0, 10.0),
            (-30.0, -10.0),
        ] {
            let d = direction_from_hv_deg(h, v);
            let plain = file.distribution.intensity_cd(d);
            let lamp = a.sampler.intensity_cd(&a.state, d);
            assert!(
                (lamp - plain).abs() <= 1e-9 * plain.max(1.0),
                "H {h} V {v}: {lamp} vs {plain}"
            );
        }
    }
    // Both lamps of the pair share one prepared model.
    let ptrs: Vec<_> = scene
        .lamps
        .iter()
        .filter_map(|l| l.adaptive().map(|a| Arc::as_ptr(&a.sampler)))
        .collect();
    assert_eq!(ptrs.len(), 2);
    assert_eq!(ptrs[0], ptrs[1]);
}

#[test]
fn the_bundled_pixel_module_is_a_uniform_rectangle() {
    let scene = luminaire_scene(&example("scenes"), "../lamps/pixel-dmd.toml", "").unwrap();
    let l = &scene.lamps[0];
    let a = l.adaptive().unwrap();
    let AdaptiveModel::Pixel { base, grid } = a.sampler.model() else {
        panic!("not a pixel lamp");
    };
    assert_eq!((grid.width, grid.height), (1600, 800));
    assert_eq!(grid.filter, PixelFilter::Nearest);
    assert!(matches!(base, PixelBase::UniformCd(cd) if *cd == 50_000.0));
    // Fully on: 50 000 cd inside the window, nothing outside, in the model and in the plain table.
    for (h, v, want) in [
        (0.0, 0.0, 50_000.0),
        (-6.999, -3.499, 50_000.0),
        (6.99, 3.49, 50_000.0),
        (7.01, 0.0, 0.0),
        (0.0, -3.51, 0.0),
    ] {
        let d = direction_from_hv_deg(h, v);
        let model = a.sampler.intensity_cd(&a.state, d);
        let table = l.distribution.intensity_cd(d);
        assert!((model - want).abs() < 1e-6, "model at H {h} V {v}: {model}");
        assert!((table - want).abs() < 1e-6, "table at H {h} V {v}: {table}");
    }
    // Flux of the table: 50 000 cd over the window's solid angle, ∫cos V dV dH.
    let omega_sr = 14f64.to_radians() * (3.5f64.to_radians().sin() - (-3.5f64).to_radians().sin());
    let flux = l.flux_lm.unwrap();
    assert!(
        (flux - 50_000.0 * omega_sr).abs() < 1e-3 * flux,
        "{flux} lm vs {}",
        50_000.0 * omega_sr
    );
}

#[test]
fn segments_from_their_own_files_sum_as_the_model() {
    let dir = tempfile::tempdir().unwrap();
    write_ies(
        &dir.path().join("left.ies"),
        &type_a(|h, _| if h <= 0.0 { 1000.0 } else { 0.0 }),
    );
    write_ies(
        &dir.path().join("right.ies"),
        &type_a(|h, v| 2000.0 + 10.0 * h + v),
    );
    std::fs::write(
        dir.path().join("two.toml"),
        "[adaptive]\nkind = \"segmented\"\n\n[[segment]]\nname = \"l\"\nfile = \"left.ies\"\n\n\
         [[segment]]\nname = \"r\"\nfile = \"right.ies\"\nh_deg = [0.0, 20.0]\nlevel = 0.5\n",
    )
    .unwrap();
    let scene = luminaire_scene(dir.path(), "two.toml", "").unwrap();
    let l = &scene.lamps[0];
    let a = l.adaptive().unwrap();
    assert_eq!(a.state, AdaptiveState::Levels(vec![1.0, 0.5]));
    // Initial state: left segment 1000 cd on its own side (and its ramp to 0 at H 0…1°), the
    // right one at half inside its window only.
    let at = |h: f64, v: f64| {
        a.sampler
            .intensity_cd(&a.state, direction_from_hv_deg(h, v))
    };
    assert!((at(-5.0, 2.0) - 1000.0).abs() < 1e-6, "{}", at(-5.0, 2.0));
    assert!(
        (at(5.0, 2.0) - 0.5 * (2000.0 + 50.0 + 2.0)).abs() < 1e-6,
        "{}",
        at(5.0, 2.0)
    );
    // The plain distribution is the module fully on: 1000 + (2000 + 10 H + V) right of V-V.
    for (h, v) in [(-10.0, 0.0), (4.0, -3.0), (12.5, 6.25)] {
        let want = if h <= 0.0 { 1000.0 } else { 0.0 }
            + if h >= 0.0 { 2000.0 + 10.0 * h + v } else { 0.0 };
        let got = l.distribution.intensity_at_hv(h, v);
        assert!((got - want).abs() < 1e-6, "H {h} V {v}: {got} vs {want}");
    }
    assert!(scene.files.iter().any(|f| f.ends_with("left.ies")));
}

#[test]
fn transmission_images_set_the_initial_state() {
    let dir = tempfile::tempdir().unwrap();
    let module = |image: &str| {
        format!(
            "[adaptive]\nkind = \"pixel\"\nuniform_cd = 1000.0\nh_deg = [-2.0, 2.0]\n\
             v_deg = [-1.0, 1.0]\npixels = [4, 2]\nimage = {image:?}\n"
        )
    };
    // 8-bit grey: 0, 51, 102, 153 / 204, 255, 0, 255 → /255.
    let grey8: Vec<u8> = vec![0, 51, 102, 153, 204, 255, 0, 255];
    image::GrayImage::from_raw(4, 2, grey8.clone())
        .unwrap()
        .save(dir.path().join("m8.png"))
        .unwrap();
    std::fs::write(dir.path().join("p8.toml"), module("m8.png")).unwrap();
    let s = luminaire_scene(dir.path(), "p8.toml", "").unwrap();
    let a = s.lamps[0].adaptive().unwrap();
    let want: Vec<f32> = grey8.iter().map(|&v| v as f32 / 255.0).collect();
    assert_eq!(a.state, AdaptiveState::Pixels(want.into()));
    // Pixel (1, 0) is H −1…0°, V 0…1° (row 0 at the top): 51/255 of 1000 cd.
    let i = a
        .sampler
        .intensity_cd(&a.state, direction_from_hv_deg(-0.5, 0.5));
    assert!((i - 1000.0 * 51.0 / 255.0).abs() < 1e-3, "{i}");

    // 16-bit grey.
    let grey16: Vec<u16> = vec![0, 65535, 32768, 1, 2, 3, 4, 65535];
    image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(4, 2, grey16.clone())
        .unwrap()
        .save(dir.path().join("m16.png"))
        .unwrap();
    std::fs::write(dir.path().join("p16.toml"), module("m16.png")).unwrap();
    let s = luminaire_scene(dir.path(), "p16.toml", "").unwrap();
    let want: Vec<f32> = grey16.iter().map(|&v| v as f32 / 65535.0).collect();
    assert_eq!(
        s.lamps[0].adaptive().unwrap().state,
        AdaptiveState::Pixels(want.into())
    );

    // EXR, channel Y.
    let y: Vec<f32> = vec![0.0, 0.125, 0.25, 0.5, 0.75, 1.0, 0.0, 1.0];
    colorimetry::image_io::write_exr(&dir.path().join("m.exr"), 4, 2, &y, None, "1").unwrap();
    std::fs::write(dir.path().join("pe.toml"), module("m.exr")).unwrap();
    let s = luminaire_scene(dir.path(), "pe.toml", "").unwrap();
    assert_eq!(
        s.lamps[0].adaptive().unwrap().state,
        AdaptiveState::Pixels(y.into())
    );

    // An EXR value above 1 is refused at the image key, naming the pixel.
    let bad: Vec<f32> = vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.5, 0.0];
    colorimetry::image_io::write_exr(&dir.path().join("bad.exr"), 4, 2, &bad, None, "1").unwrap();
    std::fs::write(dir.path().join("pb.toml"), module("bad.exr")).unwrap();
    let e = message(&luminaire_scene(dir.path(), "pb.toml", "").unwrap_err());
    assert!(
        e.contains("pb.toml:7:9") && e.contains("column 2, row 1"),
        "{e}"
    );

    // Wrong size and an RGB PNG are refused before anything is used.
    image::GrayImage::from_raw(3, 2, vec![0; 6])
        .unwrap()
        .save(dir.path().join("small.png"))
        .unwrap();
    std::fs::write(dir.path().join("ps.toml"), module("small.png")).unwrap();
    let e = message(&luminaire_scene(dir.path(), "ps.toml", "").unwrap_err());
    assert!(e.contains("3 × 2") && e.contains("4 × 2"), "{e}");
    image::RgbImage::from_raw(4, 2, vec![0; 24])
        .unwrap()
        .save(dir.path().join("rgb.png"))
        .unwrap();
    std::fs::write(dir.path().join("pr.toml"), module("rgb.png")).unwrap();
    let e = message(&luminaire_scene(dir.path(), "pr.toml", "").unwrap_err());
    assert!(e.contains("greyscale"), "{e}");
}

#[test]
fn bad_modules_give_located_errors() {
    let dir = tempfile::tempdir().unwrap();
    write_ies(&dir.path().join("a.ies"), &type_a(|_, _| 100.0));
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "[adaptive]\nkind = \"segmented\"\nfile = \"a.ies\"\n\n[[segment]]\nname = \"s\"\nh_degs = [0.0, 1.0]\n",
            "7:1",
            &["h_degs", "h_deg"],
        ),
        ("[adaptive]\nkind = \"segmnted\"\n", "2:8", &["segmented"]),
        (
            "[adaptive]\nkind = \"segmented\"\nfile = \"a.ies\"\n\n[[segment]]\nname = \"s\"\n",
            "5:1",
            &["window"],
        ),
        (
            "[adaptive]\nkind = \"segmented\"\nfile = \"a.ies\"\n\n[[segment]]\nname = \"s\"\nh_deg = [1.0, 0.0]\n",
            "7:9",
            &["h_min < h_max"],
        ),
        (
            "[adaptive]\nkind = \"segmented\"\nfile = \"a.ies\"\n\n[[segment]]\nname = \"s\"\nh_deg = [0.0, 1.0, 2.0]\n",
            "7:9",
            &["expected 2 numbers"],
        ),
        (
            "[adaptive]\nkind = \"segmented\"\nfile = \"a.ies\"\n\n[[segment]]\nname = \"s\"\nh_deg = [0.0, 1.0]\nlevel = 2.0\n",
            "8:9",
            &["0…1"],
        ),
        (
            "[adaptive]\nkind = \"segmented\"\nfile = \"missing.ies\"\n\n[[segment]]\nname = \"s\"\nh_deg = [0.0, 1.0]\n",
            "3:8",
            &["missing.ies"],
        ),
        (
            "[adaptive]\nkind = \"pixel\"\nuniform_cd = 10.0\nh_deg = [-1.0, 1.0]\nv_deg = [-1.0, 1.0]\npixels = [0, 4]\n",
            "6:10",
            &["empty"],
        ),
        (
            "[adaptive]\nkind = \"pixel\"\nh_deg = [-1.0, 1.0]\nv_deg = [-1.0, 1.0]\npixels = [4, 4]\n",
            "1:1",
            &["uniform_cd"],
        ),
        (
            "[adaptive]\nkind = \"pixel\"\nuniform_cd = nan\nh_deg = [-1.0, 1.0]\nv_deg = [-1.0, 1.0]\npixels = [4, 4]\n",
            "3:14",
            &["finite"],
        ),
        (
            "[adaptive]\nkind = \"pixel\"\nuniform_cd = 1.0\nfile = \"a.ies\"\nh_deg = [-1.0, 1.0]\nv_deg = [-1.0, 1.0]\npixels = [4, 4]\n",
            "3:14",
            &["not both"],
        ),
        (
            "[adaptive]\nkind = \"pixel\"\nuniform_cd = 1.0\nh_deg = [-1.0, 1.0]\nv_deg = [-1.0, 1.0]\npixels = [4, 4]\nimage = \"x.jpg\"\n",
            "7:9",
            &[".png"],
        ),
    ];
    for (i, (text, at, words)) in cases.iter().enumerate() {
        let name = format!("m{i}.toml");
        std::fs::write(dir.path().join(&name), text).unwrap();
        let e = message(&luminaire_scene(dir.path(), &name, "").unwrap_err());
        assert!(
            e.contains(&format!("{name}:{at}")) && words.iter().all(|w| e.contains(w)),
            "case {i}: {e}"
        );
    }
}

#[test]
fn pixel_lamps_count_against_the_budget() {
    let scenes = example("scenes");
    let e = message(
        &luminaire_scene(
            &scenes,
            "../lamps/pixel-dmd.toml",
            "[limits]\nmax_pixels = 1000000\n",
        )
        .unwrap_err(),
    );
    assert!(e.contains("max_pixels") && e.contains("1280000"), "{e}");
    // One lamp fits 1.5 M; a pair (two images) does not.
    let pair = "[limits]\nmax_pixels = 1500000\n\n[[luminaire]]\nname = \"p\"\n\
                file = \"../lamps/pixel-dmd.toml\"\nposition_m = [0.0, 0.5, 1.0]\npair = true\n";
    let e = message(&load_str(pair, &scenes.join("scene.toml")).unwrap_err());
    assert!(
        e.contains("every pixel lamp together") && e.contains("2560000"),
        "{e}"
    );
    assert!(
        load_str(
            &pair.replace("1500000", "2560000"),
            &scenes.join("scene.toml")
        )
        .is_ok()
    );
}

#[test]
fn windows_that_leave_gaps_are_tabulated_not_the_file() {
    let dir = tempfile::tempdir().unwrap();
    write_ies(&dir.path().join("a.ies"), &type_a(|h, _| 1000.0 + 10.0 * h));
    std::fs::write(
        dir.path().join("gap.toml"),
        "[adaptive]\nkind = \"segmented\"\nfile = \"a.ies\"\n\n[[segment]]\nname = \"l\"\n\
         h_deg = [-20.0, -1.0]\n\n[[segment]]\nname = \"r\"\nh_deg = [1.0, 21.0]\n",
    )
    .unwrap();
    let s = luminaire_scene(dir.path(), "gap.toml", "").unwrap();
    let d = &s.lamps[0].distribution;
    // Dark in the 2° gap, the file's values either side, the edges sharp to 1e-6°.
    assert_eq!(d.intensity_at_hv(0.0, 0.0), 0.0);
    assert!((d.intensity_at_hv(-5.0, 3.0) - 950.0).abs() < 1e-9);
    assert!((d.intensity_at_hv(1.0, 3.0) - 1010.0).abs() < 1e-9);
    assert_eq!(d.intensity_at_hv(0.999_99, 3.0), 0.0);
    assert!((d.intensity_at_hv(-1.000_01, 3.0) - 989.9999).abs() < 1e-3);
}

#[test]
fn many_distinct_edges_are_left_out_of_the_fully_on_table() {
    // 1024 windows 1/128° wide (exact in binary, so neighbours share their edges) over H −4…4°:
    // with a node either side of every edge the table would cost about 10⁹ window tests; the
    // loader keeps the plain 0.25° grid (361 H nodes) instead.
    let dir = tempfile::tempdir().unwrap();
    write_ies(&dir.path().join("a.ies"), &type_a(|_, _| 500.0));
    let mut text = String::from("[adaptive]\nkind = \"segmented\"\nfile = \"a.ies\"\n");
    for k in 0..1024 {
        let h0 = -4.0 + k as f64 / 128.0;
        text += &format!(
            "\n[[segment]]\nname = \"s{k}\"\nh_deg = [{h0:?}, {:?}]\nv_deg = [-10.0, 10.0]\n",
            h0 + 1.0 / 128.0
        );
    }
    std::fs::write(dir.path().join("many.toml"), text).unwrap();
    let s = luminaire_scene(dir.path(), "many.toml", "").unwrap();
    let d = &s.lamps[0].distribution;
    assert_eq!(d.horizontal_deg.len(), 361);
    assert!((d.intensity_at_hv(0.0, 0.0) - 500.0).abs() < 1e-9);
    assert_eq!(d.intensity_at_hv(10.0, 0.0), 0.0);
    // One more segment is refused.
    let more = std::fs::read_to_string(dir.path().join("many.toml")).unwrap()
        + "\n[[segment]]\nname = \"extra\"\nh_deg = [6.0, 7.0]\n";
    std::fs::write(dir.path().join("more.toml"), more).unwrap();
    let e = message(&luminaire_scene(dir.path(), "more.toml", "").unwrap_err());
    assert!(e.contains("at most 1024"), "{e}");
}
