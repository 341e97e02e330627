//! `nightdrive render SCENE -o OUT.png [--exr OUT.exr]`: one view of a scene, as a display-mapped
//! (or false-colour) PNG and optionally an EXR with the physical quantity in float32 channel `Y`.
//!
//! Backends: `cpu` (the reference ray caster, `render-cpu`) and `gpu` (`render-gpu`). The seam is
//! [`render_frame`]: parsed request in, [`RenderedImage`] out; `auto` tries the GPU and falls
//! back to the CPU with a notice when no adapter exists (`gpu` fails instead).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use colorimetry::display::{
    BrightnessScale, ColorMap, DisplayMapping, DisplaySettings, Exposure, FalseColor,
    PhotometricUnit,
};
use render_cpu::{PreparedScene, Quantity, RenderOptions};

use super::util::parse_floats;

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendChoice {
    /// The GPU where one is usable, else the CPU (with a notice).
    Auto,
    /// The wgpu real-time renderer.
    Gpu,
    /// The CPU reference ray caster.
    Cpu,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum QuantityArg {
    /// cd/m² toward the eye.
    Luminance,
    /// lx on the visible surface.
    Illuminance,
}

impl From<QuantityArg> for Quantity {
    fn from(q: QuantityArg) -> Self {
        match q {
            QuantityArg::Luminance => Quantity::Luminance,
            QuantityArg::Illuminance => Quantity::Illuminance,
        }
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML)
    pub scene: PathBuf,
    /// View name (default: "driver" when the scene has one, else its first view)
    #[arg(long)]
    pub view: Option<String>,
    /// Renderer
    #[arg(long, value_enum, default_value_t = BackendChoice::Auto)]
    pub backend: BackendChoice,
    /// Photometric quantity of the image (and of the EXR's Y channel)
    #[arg(long, value_enum, default_value_t = QuantityArg::Luminance)]
    pub quantity: QuantityArg,
    /// False colour with a legend strip below the image, instead of the display mapping
    #[arg(long)]
    pub false_color: bool,
    /// Brightness range MIN,MAX of the display mapping or false colour, in the quantity's unit,
    /// logarithmic (default 0.01,100 cd/m² for luminance, 0.1,1000 lx for illuminance)
    #[arg(long, value_name = "MIN,MAX")]
    pub range: Option<String>,
    /// Image width in pixels (default: the view's; alone, keeps the view's aspect)
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (default: the view's; alone, keeps the view's aspect)
    #[arg(long)]
    pub height: Option<u32>,
    /// Trace no shadow rays (every lamp reaches every surface it faces)
    #[arg(long)]
    pub no_shadows: bool,
    /// GPU lighting variant
    #[arg(long, value_enum, default_value_t = crate::cmd::util::Lighting::Map2d)]
    pub lighting: crate::cmd::util::Lighting,
    /// Output PNG
    #[arg(short = 'o', long = "output", value_name = "OUT.png")]
    pub output: PathBuf,
    /// Also write an OpenEXR with the quantity in float32 channel Y (and scene-linear R, G, B for luminance)
    #[arg(long, value_name = "OUT.exr")]
    pub exr: Option<PathBuf>,
    /// Apply the glare-free high beam (docs/adb.md, default law settings) before rendering: every
    /// vehicle with an adaptive (matrix or pixel) lamp dims it around the scene's other vehicles
    /// (their eyes, lamps and rear lamps)
    #[arg(long)]
    pub adb: bool,
    /// With --adb: the vehicles' speed for the law's speed gate, km/h (0 … 300; below 32 km/h the
    /// adaptive lamps are off)
    #[arg(
        long,
        value_name = "KMH",
        default_value_t = 80.0,
        allow_negative_numbers = true,
        requires = "adb"
    )]
    pub adb_speed_kmh: f64,
}

/// What to render, resolved from the arguments and the scene.
pub struct RenderRequest {
    pub scene: scene::Scene,
    pub view: scene::View,
    pub width: u32,
    pub height: u32,
    pub quantity: Quantity,
    pub shadows: bool,
    /// Lighting variant of the GPU backend.
    pub lighting: render_gpu::Variant,
}

/// A rendered image in physical units.
pub struct RenderedImage {
    pub width: u32,
    pub height: u32,
    /// The requested quantity, row-major from the top-left pixel (cd/m² or lx).
    pub values: Vec<f32>,
    /// Scene-linear working-space RGB of the luminance (for the display mapping).
    pub rgb: Vec<[f32; 3]>,
    /// Which backend made it ("cpu", "gpu").
    pub backend: &'static str,
    /// Wall time of the render itself, s.
    pub seconds: f64,
    /// Rays cast (primary + shadow), when the backend counts them.
    pub rays: Option<u64>,
    /// The GPU backend's start-up steps.
    pub startup: Option<live_scene::headless::Startup>,
}

/// The backend seam: renders `req` with `backend`.
pub fn render_frame(req: &RenderRequest, backend: BackendChoice) -> anyhow::Result<RenderedImage> {
    match backend {
        BackendChoice::Cpu => render_cpu(req),
        BackendChoice::Gpu => render_gpu_backend(req),
        BackendChoice::Auto => match render_gpu_backend(req) {
            Err(e)
                if matches!(
                    e.downcast_ref(),
                    Some(live_scene::LiveError::Gpu(render_gpu::GpuError::NoAdapter(
                        _
                    )))
                ) =>
            {
                eprintln!("notice: {e:#}; falling back to the CPU renderer");
                render_cpu(req)
            }
            other => other,
        },
    }
}

/// The wgpu renderer (`render-gpu`), headless: same quantities and RGB as the CPU backend.
pub fn render_gpu_backend(req: &RenderRequest) -> anyhow::Result<RenderedImage> {
    let img = live_scene::headless::render_view(
        &req.scene,
        &req.view,
        live_scene::headless::FrameSettings {
            width: req.width,
            height: req.height,
            shadows: req.shadows,
            variant: req.lighting,
        },
    )?;
    let values = match req.quantity {
        Quantity::Luminance => img.luminance_cd_m2,
        Quantity::Illuminance => img.illuminance_lx,
    };
    Ok(RenderedImage {
        width: img.width,
        height: img.height,
        values,
        rgb: img.rgb,
        backend: "gpu",
        seconds: img.seconds,
        rays: None,
        startup: Some(img.startup),
    })
}

/// The CPU reference renderer, with a progress bar on stderr once a render has run for a second.
pub fn render_cpu(req: &RenderRequest) -> anyhow::Result<RenderedImage> {
    let prepared = PreparedScene::new(&req.scene);
    let opts = RenderOptions {
        width: req.width,
        height: req.height,
        shadows: req.shadows,
        per_lamp: false,
    };
    let bar = super::progress::DelayedProgress::new(req.height as u64, "rendering", "rows");
    let progress = |rows: usize| bar.set(rows as u64);
    let frame = prepared.render(&req.view, &opts, Some(&progress));
    bar.finish();
    Ok(RenderedImage {
        width: frame.width,
        height: frame.height,
        values: frame.quantity(req.quantity).to_vec(),
        rgb: frame.rgb,
        backend: "cpu",
        seconds: frame.stats.seconds,
        rays: Some(frame.stats.primary_rays + frame.stats.shadow_rays),
        startup: None,
    })
}

/// Picks the view: the named one, else "driver", else the first.
pub fn pick_view<'a>(
    scene: &'a scene::Scene,
    name: Option<&str>,
) -> anyhow::Result<&'a scene::View> {
    let names = || scene.view_names().join(", ");
    match name {
        Some(n) => scene
            .view_by_name(n)
            .with_context(|| format!("the scene has no view named {n:?}; its views: {}", names())),
        None => scene
            .view_by_name("driver")
            .or_else(|| scene.views.first())
            .context("the scene defines no view; add one or pass a scene with views"),
    }
}

/// Image size from the flags and the view's default, keeping the view's aspect when only one is given.
pub fn image_size(
    view: &scene::View,
    width: Option<u32>,
    height: Option<u32>,
) -> anyhow::Result<(u32, u32)> {
    let [vw, vh] = view.image_size;
    let aspect = vw.max(1) as f64 / vh.max(1) as f64;
    let (w, h) = match (width, height) {
        (Some(w), Some(h)) => (w, h),
        (Some(w), None) => (w, ((w as f64 / aspect).round() as u32).max(1)),
        (None, Some(h)) => (((h as f64 * aspect).round() as u32).max(1), h),
        (None, None) => (vw, vh),
    };
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        bail!("image size {w}×{h} is out of range (1…16384 pixels per side)");
    }
    Ok((w, h))
}

/// PNG bytes (RGB8) and its height: display mapping, or false colour with a legend below.
fn to_png_rgb8(
    img: &RenderedImage,
    quantity: Quantity,
    false_color: bool,
    range: (f64, f64),
) -> anyhow::Result<(Vec<u8>, u32)> {
    let (min, max) = range;
    if false_color {
        let unit = match quantity {
            Quantity::Luminance => PhotometricUnit::CandelaPerSquareMetre,
            Quantity::Illuminance => PhotometricUnit::Lux,
        };
        let fc = FalseColor::new(min, max, BrightnessScale::Log, ColorMap::Turbo, unit)?;
        let mut rgb = fc.map_image(&img.values, img.width, img.height)?;
        let legend_h = 48.max(img.height / 12);
        match fc.legend(img.width, legend_h) {
            Ok(legend) => {
                rgb.extend_from_slice(&legend.image.data);
                Ok((rgb, img.height + legend.image.height))
            }
            // Too small an image for a legend: the image alone.
            Err(_) => Ok((rgb, img.height)),
        }
    } else {
        let settings = DisplaySettings {
            exposure: Exposure::Range {
                min,
                max,
                scale: BrightnessScale::Log,
            },
            ..DisplaySettings::default()
        };
        let mapping = DisplayMapping::new(settings)?;
        let pixels: Vec<[f32; 3]> = match quantity {
            Quantity::Luminance => img.rgb.clone(),
            Quantity::Illuminance => img.values.iter().map(|&e| [e; 3]).collect(),
        };
        Ok((mapping.map_image_rgb8(&pixels), img.height))
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut scene = scene::load(&args.scene)?;
    if args.adb {
        apply_adb(&mut scene, args.adb_speed_kmh)?;
    }
    let view = pick_view(&scene, args.view.as_deref())?.clone();
    let (width, height) = image_size(&view, args.width, args.height)?;
    let quantity: Quantity = args.quantity.into();
    let range = match &args.range {
        Some(text) => {
            let [a, b] = parse_floats::<2>(text, "--range")?;
            if !(a > 0.0 && b > a) {
                bail!("--range: expected 0 < MIN < MAX (logarithmic scale), got {a},{b}");
            }
            (a, b)
        }
        None => match quantity {
            Quantity::Luminance => (0.01, 100.0),
            Quantity::Illuminance => (0.1, 1000.0),
        },
    };
    let view_name = view.name.clone();
    let mut inputs = scene.files.clone();
    inputs.extend(scene.source.clone());
    // Refused before the render, not after it.
    user_files::refuse_inputs(
        std::iter::once(args.output.as_path()).chain(args.exr.as_deref()),
        &inputs,
    )?;
    let req = RenderRequest {
        scene,
        view,
        width,
        height,
        quantity,
        shadows: !args.no_shadows,
        lighting: args.lighting.into(),
    };
    let img = render_frame(&req, args.backend)?;

    let (png, png_h) = to_png_rgb8(&img, quantity, args.false_color, range)?;
    let png = colorimetry::image_io::encode_png8(img.width, png_h, &png)?;
    let exr = match &args.exr {
        Some(path) => {
            let rgb = (quantity == Quantity::Luminance).then_some(img.rgb.as_slice());
            let bytes = colorimetry::image_io::encode_exr(
                path,
                img.width,
                img.height,
                &img.values,
                rgb,
                quantity.unit(),
            )?;
            Some((path.as_path(), bytes))
        }
        None => None,
    };
    // Both files or neither.
    let mut outputs: Vec<(&Path, &[u8])> = vec![(&args.output, &png)];
    if let Some((path, bytes)) = &exr {
        outputs.push((path, bytes));
    }
    crate::cmd::util::write_outputs(&outputs, &inputs)?;
    let rays = img
        .rays
        .map(|r| format!(", {:.2} Mrays/s", r as f64 / img.seconds.max(1e-9) / 1e6))
        .unwrap_or_default();
    println!(
        "wrote {} ({}×{}, {} of view {:?}, {} backend, {:.2} s{rays})",
        args.output.display(),
        img.width,
        img.height,
        quantity.name(),
        view_name,
        img.backend,
        img.seconds
    );
    if let Some(st) = img.startup {
        let cache = match st.pipeline_cache_warm {
            Some(true) => "pipeline cache read from disk",
            Some(false) => "pipeline cache empty",
            None => "no pipeline cache",
        };
        println!(
            "start-up: device {:.2} s, renderer {:.2} s (data and pipelines; {cache}), frame and \
             read-back {:.2} s",
            st.device_s, st.build_s, st.frame_s
        );
    }
    if let Some((path, _)) = &exr {
        println!(
            "wrote {} (channel Y: {} in {})",
            path.display(),
            quantity.name(),
            quantity.unit()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `--adb`: the law on the scene's traffic, with a note on stderr of what it dimmed.
fn apply_adb(scene: &mut scene::Scene, speed_kmh: f64) -> anyhow::Result<()> {
    if !(speed_kmh.is_finite() && (0.0..=300.0).contains(&speed_kmh)) {
        bail!("--adb-speed-kmh {speed_kmh}: expected a speed from 0 to 300 km/h");
    }
    let drivers = live_scene::sim::adb::apply_to_scene(
        scene,
        live_scene::sim::adb::LawConfig::default(),
        speed_kmh,
    )
    .map_err(|e| anyhow::anyhow!("--adb: {e}"))?;
    if drivers.is_empty() {
        bail!("--adb: no vehicle of the scene has an adaptive (matrix or pixel) lamp");
    }
    for d in &drivers {
        for (&lamp, regions) in d.lamps().iter().zip(d.regions()) {
            let r: Vec<String> = regions
                .iter()
                .map(|r| {
                    format!(
                        "H {:.2}…{:.2}°, V {:.2}…{:.2}°",
                        r.h_deg[0], r.h_deg[1], r.v_deg[0], r.v_deg[1]
                    )
                })
                .collect();
            eprintln!(
                "adb: {} dims {}",
                scene.lamps[lamp].name,
                if r.is_empty() {
                    "nothing".to_string()
                } else {
                    r.join("; ")
                }
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_plane() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes/test-plane.toml")
    }

    /// End to end: the EXR's Y channel holds lux that match E = I·cos α / r² computed through the
    /// scene crate's own lamp function (not the renderer) at the ground point of each pixel.
    #[test]
    fn exr_holds_the_illuminance_in_lux() {
        let dir = tempfile::tempdir().unwrap();
        let (png, exr) = (dir.path().join("sub/top.png"), dir.path().join("top.exr"));
        let args = Args {
            scene: test_plane(),
            view: Some("top".into()),
            backend: BackendChoice::Cpu,
            quantity: QuantityArg::Illuminance,
            false_color: true,
            range: None,
            width: Some(160),
            height: None,
            no_shadows: false,
            lighting: crate::cmd::util::Lighting::Map2d,
            output: png.clone(),
            exr: Some(exr.clone()),
            adb: false,
            adb_speed_kmh: 80.0,
        };
        assert_eq!(run(args).unwrap(), ExitCode::SUCCESS);
        let img = colorimetry::image_io::read_png8(&png).unwrap();
        assert_eq!(img.width, 160);
        assert!(img.height > 96, "legend strip below the 160×96 image");
        let e = colorimetry::image_io::read_exr(&exr).unwrap();
        assert_eq!((e.width, e.height), (160, 96));
        let sc = scene::load(&test_plane()).unwrap();
        let mut view = sc.view_by_name("top").unwrap().clone();
        view.image_size = [160, 96];
        let lamp = &sc.lamps[0];
        let mut lit = 0;
        for y in 0..96 {
            for x in 0..160 {
                let (o, d) = view.ray(x as f64 + 0.5, y as f64 + 0.5);
                let p = o + d * (-o.z / d.z);
                // Only pixels that see the 40 m × 20 m plane (x 0…40, y −10…10), away from its edge.
                if !(p.x > 0.1 && p.x < 39.9 && p.y.abs() < 9.9) {
                    continue;
                }
                let v = p - lamp.world_position_m();
                let expected = lamp.intensity_cd(v) * (-v.z / v.length()) / v.length_squared();
                let got = e.y[y * 160 + x] as f64;
                assert!(
                    (got - expected).abs() <= 1e-5 * expected.abs() + 1e-9,
                    "pixel {x},{y} at {p}: {got} vs {expected}"
                );
                lit += (expected > 0.1) as usize;
            }
        }
        assert!(lit >= 100, "the beam should light many pixels: {lit}");
    }

    #[test]
    fn unknown_view_is_a_clear_error() {
        let dir = tempfile::tempdir().unwrap();
        let args = Args {
            scene: test_plane(),
            view: Some("nope".into()),
            backend: BackendChoice::Cpu,
            quantity: QuantityArg::Luminance,
            false_color: false,
            range: None,
            width: Some(16),
            height: Some(9),
            no_shadows: false,
            lighting: crate::cmd::util::Lighting::Map2d,
            output: dir.path().join("x.png"),
            exr: None,
            adb: false,
            adb_speed_kmh: 80.0,
        };
        let err = run(args).unwrap_err().to_string();
        assert!(err.contains("nope") && err.contains("overview"), "{err}");
        assert!(!dir.path().join("x.png").exists());
    }

    /// `--adb` on adb-oncoming.toml, read back from the CPU reference: a board where the
    /// oncoming driver's eye is (the oncoming car's body left out, so that nothing stands in
    /// front of it) gets only the low beams' light with the law on, while a board as far to the
    /// right of the ego's axis is lit as without it.
    #[test]
    fn adb_darkens_the_oncoming_drivers_eye() {
        let dir = tempfile::tempdir().unwrap();
        let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
        let abs = |p: &str| format!("{:?}", examples.join(p).display().to_string());
        let text = std::fs::read_to_string(examples.join("scenes/adb-oncoming.toml"))
            .unwrap()
            .replace(
                "\"parts/adb-ego-car.toml\"",
                &abs("scenes/parts/adb-ego-car.toml"),
            )
            .replace("\"../lamps/low-beam.ies\"", &abs("lamps/low-beam.ies"))
            .replace("[vehicle.body]\nmodel = \"../models/car.gltf\"\n", "");
        let base = dir.path().join("base.toml");
        std::fs::write(&base, &text).unwrap();
        let sc = scene::load(&base).unwrap();
        let ego = sc.vehicle_by_name("ego").unwrap();
        let on = sc.vehicle_by_name("oncoming").unwrap();
        assert!(!text.contains("car.gltf"), "the oncoming body is left out");
        let v = &sc.vehicles;
        let eye = v[on].world_from_vehicle.transform_point3(v[on].eye_m);
        let ego_from_world = v[ego].world_from_vehicle.inverse();
        let e = ego_from_world.transform_point3(eye);
        let mirror = v[ego]
            .world_from_vehicle
            .transform_point3(glam::DVec3::new(e.x, -e.y, e.z));
        let camera = v[ego]
            .world_from_vehicle
            .transform_point3(glam::DVec3::new(5.0, 0.0, 1.2));
        let lamps = v[ego]
            .world_from_vehicle
            .transform_point3(glam::DVec3::new(0.75, 0.0, 0.68));
        let mut scene_text = text;
        for (name, p) in [("eye", eye), ("mirror", mirror)] {
            scene_text += &format!(
                "\n[[object]]\nkind = \"board\"\nname = \"{name}-board\"\nposition_m = [{}, {}, 0.0]\n\
                 size_m = [0.4, 2.0]\nface_toward_m = [{}, {}, 0.0]\nreflectance = 0.5\n\
                 [[view]]\nname = \"{name}\"\nkind = \"free\"\nposition_m = [{}, {}, {}]\n\
                 look_at_m = [{}, {}, {}]\nvfov_deg = 0.5\nimage = [8, 8]\n",
                p.x, p.y, lamps.x, lamps.y, camera.x, camera.y, camera.z, p.x, p.y, p.z
            );
        }
        let path = dir.path().join("boards.toml");
        std::fs::write(&path, scene_text).unwrap();
        let centre_lx_on = |backend: BackendChoice, view: &str, adb: bool| {
            let exr = dir.path().join(format!("{view}-{adb}-{backend:?}.exr"));
            let args = Args {
                scene: path.clone(),
                view: Some(view.into()),
                backend,
                quantity: QuantityArg::Illuminance,
                false_color: false,
                range: None,
                width: None,
                height: None,
                no_shadows: true,
                lighting: crate::cmd::util::Lighting::Map2d,
                output: dir.path().join(format!("{view}-{adb}-{backend:?}.png")),
                exr: Some(exr.clone()),
                adb,
                adb_speed_kmh: 80.0,
            };
            assert_eq!(run(args).unwrap(), ExitCode::SUCCESS);
            let img = colorimetry::image_io::read_exr(&exr).unwrap();
            let c: Vec<f64> = [27, 28, 35, 36].iter().map(|&i| img.y[i] as f64).collect();
            c.iter().sum::<f64>() / 4.0
        };
        let centre_lx = |view: &str, adb: bool| centre_lx_on(BackendChoice::Cpu, view, adb);
        // What the low beams alone give the eye board, from the scene's own lamp function.
        let sc = scene::load(&path).unwrap();
        let board = sc
            .meshes
            .iter()
            .position(|m| m.name == "eye-board")
            .unwrap();
        let _ = board;
        let (eye_off, eye_on) = (centre_lx("eye", false), centre_lx("eye", true));
        let (mirror_off, mirror_on) = (centre_lx("mirror", false), centre_lx("mirror", true));
        assert!(
            eye_off > 1.0,
            "the high beam lights the eye board: {eye_off} lx"
        );
        assert!(
            eye_on < 0.1 * eye_off,
            "dimmed at the eye: {eye_on} lx with --adb, {eye_off} lx without"
        );
        assert!(
            (mirror_on - mirror_off).abs() <= 1e-6 * mirror_off && mirror_off > 1.0,
            "as far right: {mirror_on} vs {mirror_off} lx"
        );
        let low_lx: f64 = sc.vehicles[ego]
            .lamps
            .iter()
            .map(|&l| &sc.lamps[l])
            .filter(|l| l.adaptive().is_none())
            .map(|l| {
                let d = eye - l.world_position_m();
                let n = (lamps - eye).normalize();
                l.intensity_cd(d) * (-d.dot(n) / d.length()) / d.length_squared()
            })
            .sum();
        eprintln!(
            "eye board: {eye_off:.3} lx → {eye_on:.4} lx with --adb (low beams alone {low_lx:.4} \
             lx); mirrored board: {mirror_off:.3} → {mirror_on:.3} lx"
        );
        assert!(
            (eye_on - low_lx).abs() <= 0.05 * low_lx,
            "with --adb the eye gets the low beams' {low_lx} lx: {eye_on} lx"
        );
        // The GPU read-back (lavapipe in CI) shows the same.
        if render_gpu::test_context().is_some() {
            let g = |view, adb| centre_lx_on(BackendChoice::Gpu, view, adb);
            let (eye_off, eye_on) = (g("eye", false), g("eye", true));
            let (mirror_off, mirror_on) = (g("mirror", false), g("mirror", true));
            eprintln!(
                "GPU: eye board {eye_off:.3} → {eye_on:.4} lx; mirrored {mirror_off:.3} → \
                 {mirror_on:.3} lx"
            );
            assert!(
                eye_off > 1.0 && eye_on < 0.1 * eye_off,
                "{eye_on} vs {eye_off}"
            );
            assert!(
                (eye_on - low_lx).abs() <= 0.05 * low_lx,
                "{eye_on} vs {low_lx}"
            );
            assert!((mirror_on - mirror_off).abs() <= 1e-3 * mirror_off);
        }
    }
}
