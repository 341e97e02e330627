//! The speed benchmark behind `nightdrive bench`: frames per second of whole frames (every lamp's
//! shadow map, G-buffer, lighting + display) per lighting variant, lamp count and number of
//! distinct photometry profiles, like the thesis' speed table.
//!
//! Scene (built in code and rendered through [`LiveScene`], as every front end renders): a
//! 400 m × 40 m road surface with 40 box obstacles (cars, posts, 480 triangles) and the
//! lamps in the two headlamp housings of a car (left and right at y = ±0.7 m, 0.62–0.66 m high,
//! 3 cm apart within a housing), aimed 1 % down with small yaw offsets. With the default shadow
//! cluster radius each housing has one shadow map; `shadow_cluster_m = 0` gives one per lamp.
//! Profiles are photometry's synthetic lamps (low beam, high beam, fog, each also
//! mirrored for left-hand traffic) and, past six, dimmed copies: distinct data per profile.
//! Each frame also changes every lamp's aim slightly (lamp parameters change per frame).
//! Only the profiles some lamp uses are uploaded (rows with more profiles than lamps hold as
//! many profiles as lamps). A frame is timed from the upload of the state to the end of its GPU work, without read-back.
//!
//! Adaptive rows ([`LampKind`]) put a pair of adaptive lamps in the two housings instead, both
//! on photometry's synthetic high beam: a matrix lamp of 28 × 3 = 84 segments (windows of
//! 1° × 2.33° over H ±14°, V ±3.5°) whose levels change every frame (a dark band of four
//! columns moving across), or a pixel lamp of 1600 × 800 pixels over H ±7°, V ±3.5° (nearest)
//! whose image changes every frame (a dark 160 × 200-pixel box at a new place; eight images
//! precomputed and cycled, so each frame uploads a new 5 MB image per lamp). Setting a command
//! (its check against the model) and its upload are inside the frame's time.

use std::sync::Arc;
use std::time::Instant;

use glam::{DMat4, DVec3};
use photometry::IntensityDistribution;
use photometry::adaptive::{
    AdaptiveError, AdaptiveModel, AdaptiveState, HvWindow, PixelBase, PixelFilter, PixelGrid,
    Segment,
};
use render_gpu::{Camera, CeilingLamp, CeilingPass, GpuContext, RenderConfig, Variant};
use scene::{Euler, LampInstance, Material, Mesh, PhotometricFrame, Scene};

use crate::{LiveError, LiveScene};

/// The kind of lamps a row renders (JSON `lamp_kind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LampKind {
    /// Plain lamps (a profile each).
    Plain,
    /// Matrix lamps of [`MATRIX_SEGMENTS`] segments cut from one synthetic high beam, their
    /// levels changing every frame.
    Segmented,
    /// Pixel lamps of [`PIXEL_GRID`] pixels over 14° × 7° on a synthetic high beam, their image
    /// changing every frame.
    Pixel,
}

impl LampKind {
    /// As JSON and the table spell it.
    pub fn name(self) -> &'static str {
        match self {
            LampKind::Plain => "plain",
            LampKind::Segmented => "segmented",
            LampKind::Pixel => "pixel",
        }
    }
}

/// Segments of the benchmark's matrix lamp: columns × rows over H ±14°, V −3.5…3.5°.
pub const MATRIX_SEGMENTS: [usize; 2] = [28, 3];
/// Pixels of the benchmark's pixel lamp: columns × rows over H ±7°, V ±3.5°.
pub const PIXEL_GRID: [u32; 2] = [1600, 800];
/// Pixel images the benchmark cycles through (precomputed, so a frame times their upload and
/// not their making; each frame's image differs from the last).
const PIXEL_FRAMES: usize = 8;

/// What one row measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchCase {
    /// Plain lamps, or an adaptive pair (then `lamps` is 2 and `profiles` 1).
    pub kind: LampKind,
    pub variant: Variant,
    pub lamps: usize,
    pub profiles: usize,
    pub width: u32,
    pub height: u32,
    pub shadows: bool,
    /// [`RenderConfig::shadow_cluster_m`].
    pub shadow_cluster_m: f64,
    /// Untimed frames before the timed ones.
    pub warmup: usize,
    /// Timed frames.
    pub frames: usize,
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchRow {
    pub kind: LampKind,
    pub variant: Variant,
    pub shadows: bool,
    pub lamps: usize,
    pub profiles: usize,
    pub width: u32,
    pub height: u32,
    /// Shadow maps rendered per frame (lamp clusters; 0 without shadows).
    pub shadow_maps: usize,
    /// 1000 / median frame time.
    pub fps: f64,
    pub frame_ms_median: f64,
    pub frame_ms_p90: f64,
    pub frames: usize,
    /// Every GPU resource the renderer allocated.
    pub memory_bytes: u64,
    /// The part of it holding lamp photometry (grids, maps or volume).
    pub light_data_bytes: u64,
    /// Median GPU time of the shadow passes, G-buffer and lighting (+ display) pass, ms, when the
    /// adapter has timestamp queries.
    pub pass_ms: Option<[f64; 3]>,
    /// Seconds to build the renderer (map / volume generation, upload, pipelines).
    pub setup_s: f64,
}

/// `count` distinct profiles (module doc).
pub fn bench_profiles(count: usize) -> Vec<IntensityDistribution> {
    use photometry::synth::Kind;
    let base: Vec<IntensityDistribution> = [false, true]
        .iter()
        .flat_map(|&lht| Kind::ALL.map(|k| k.build(lht)))
        .collect();
    (0..count.max(1))
        .map(|i| {
            let b = &base[i % base.len()];
            if i < base.len() {
                b.clone()
            } else {
                b.scaled(1.0 - 0.05 * (i / base.len()) as f64)
            }
        })
        .collect()
}

/// The benchmark scene (module doc): the road and obstacles in one diffuse material, and
/// `lamps` lamps over `profiles` distinct profiles, aimed as in frame 0.
pub fn bench_scene(lamps: usize, profiles: usize) -> Scene {
    let mut world = Mesh::new("road and obstacles", 0);
    world.push_quad(
        DVec3::new(-10.0, -20.0, 0.0),
        DVec3::new(390.0, -20.0, 0.0),
        DVec3::new(390.0, 20.0, 0.0),
        DVec3::new(-10.0, 20.0, 0.0),
    );
    for k in 0..40 {
        let x = 10.0 + 9.0 * k as f64;
        let y = [-6.0, -2.5, 2.5, 6.0][k % 4];
        let size = DVec3::new(1.8, 1.2, 0.8 + 0.1 * (k % 7) as f64);
        let centre = DVec3::new(x, y, 0.0) + size / 2.0;
        world.push_box(&DMat4::from_translation(centre), size / 2.0, false);
    }
    let profs: Vec<Arc<IntensityDistribution>> =
        bench_profiles(profiles).into_iter().map(Arc::new).collect();
    let mut scene = Scene {
        name: "bench".into(),
        meshes: vec![world],
        materials: vec![Material::diffuse("road", 0.1)],
        ..Default::default()
    };
    for i in 0..lamps {
        let (position_m, aim) = bench_lamp_pose(lamps, i, 0);
        scene.lamps.push(LampInstance::new(
            &format!("lamp {i}"),
            profs[i % profs.len()].clone(),
            position_m,
            aim,
            PhotometricFrame::default(),
            None,
            &DMat4::IDENTITY,
        ));
    }
    scene
}

/// `columns` × `rows` windows of `file` tiling H `h_deg` × V `v_deg`, named `r{row}c{column}`.
pub fn matrix_model(
    file: &Arc<IntensityDistribution>,
    [columns, rows]: [usize; 2],
    h_deg: [f64; 2],
    v_deg: [f64; 2],
) -> Result<AdaptiveModel, AdaptiveError> {
    let at = |lim: [f64; 2], k: usize, n: usize| lim[0] + (lim[1] - lim[0]) * k as f64 / n as f64;
    let mut segments = Vec::with_capacity(columns * rows);
    for r in 0..rows {
        for c in 0..columns {
            segments.push(Segment {
                name: format!("r{r}c{c}"),
                distribution: file.clone(),
                window: Some(HvWindow::new(
                    [at(h_deg, c, columns), at(h_deg, c + 1, columns)],
                    [at(v_deg, r, rows), at(v_deg, r + 1, rows)],
                )?),
            });
        }
    }
    AdaptiveModel::segmented(segments)
}

/// The benchmark scene with a pair of adaptive lamps of `kind` (module doc), one per housing.
pub fn adaptive_bench_scene(kind: LampKind) -> Result<Scene, LiveError> {
    let mut scene = bench_scene(2, 1);
    let file = Arc::new(photometry::synth::high_beam());
    let model = || -> Result<AdaptiveModel, AdaptiveError> {
        match kind {
            LampKind::Segmented => matrix_model(&file, MATRIX_SEGMENTS, [-14.0, 14.0], [-3.5, 3.5]),
            _ => AdaptiveModel::pixel(
                PixelBase::Distribution(file.clone()),
                PixelGrid::new(
                    HvWindow::new([-7.0, 7.0], [-3.5, 3.5])?,
                    PIXEL_GRID[0],
                    PIXEL_GRID[1],
                    PixelFilter::Nearest,
                )?,
            ),
        }
    };
    if kind != LampKind::Plain {
        for l in &mut scene.lamps {
            *l = LampInstance::new(
                &l.name,
                file.clone(),
                l.position_m(),
                l.aim(),
                PhotometricFrame::default(),
                None,
                &DMat4::IDENTITY,
            )
            .with_adaptive(model()?);
        }
    }
    Ok(scene)
}

/// The command of frame `frame` for the adaptive lamps of `kind`: a dark band of segments, or a
/// dark box in the pixel image (of `pixel_frames`), moving across the field frame by frame.
fn adaptive_command(
    kind: LampKind,
    frame: usize,
    pixel_frames: &[Arc<[f32]>],
) -> Option<AdaptiveState> {
    match kind {
        LampKind::Plain => None,
        LampKind::Segmented => {
            let [columns, rows] = MATRIX_SEGMENTS;
            let dark = frame % (columns - 3);
            Some(AdaptiveState::Levels(
                (0..rows * columns)
                    .map(|k| {
                        let c = k % columns;
                        if (dark..dark + 4).contains(&c) {
                            0.0
                        } else {
                            1.0
                        }
                    })
                    .collect(),
            ))
        }
        LampKind::Pixel => Some(AdaptiveState::Pixels(
            pixel_frames[frame % pixel_frames.len()].clone(),
        )),
    }
}

/// The pixel images the pixel rows cycle through: the field clear but for a dark box
/// (160 × 200 pixels, an oncoming car's cut-out) at a different place in each.
fn pixel_frames() -> Vec<Arc<[f32]>> {
    let [w, h] = PIXEL_GRID.map(|x| x as usize);
    (0..PIXEL_FRAMES)
        .map(|k| {
            let x0 = 100 + k * (w - 360) / PIXEL_FRAMES;
            let y0 = 300 + 20 * (k % 3);
            let mut px = vec![1.0f32; w * h];
            for row in px.chunks_mut(w).skip(y0).take(200) {
                row[x0..x0 + 160].fill(0.0);
            }
            px.into()
        })
        .collect()
}

/// Where lamp `i` of `count` stands and how it is aimed in frame `frame` (module doc): even
/// indices in the left housing, odd in the right, aimed 1 % down with a yaw that drifts.
pub fn bench_lamp_pose(count: usize, i: usize, frame: usize) -> (DVec3, Euler) {
    let per_housing = count.div_ceil(2).max(1);
    let (side, k) = (i % 2, i / 2);
    let y =
        if side == 0 { 0.7 } else { -0.7 } + 0.03 * (k as f64 - 0.5 * (per_housing as f64 - 1.0));
    let z = 0.62 + 0.04 * (k % 2) as f64;
    let yaw =
        (-3.0 + 6.0 * k as f64 / per_housing.max(2) as f64 + 0.5 * ((frame as f64) * 0.1).sin())
            .to_radians();
    (DVec3::new(0.0, y, z), Euler::new(yaw, 0.01f64.atan(), 0.0))
}

/// One row's scene and renderer, rendering its frames one at a time (what [`bench_row`] times;
/// frames of several rigs can be interleaved to compare them under the same load).
pub struct BenchRig {
    kind: LampKind,
    lamps: usize,
    profiles: usize,
    live: LiveScene,
    renderer: render_gpu::Renderer,
    /// The pixel images the pixel rows cycle through.
    images: Vec<Arc<[f32]>>,
    /// Whether the renderer times its passes.
    timing: bool,
    /// Seconds to build the scene and renderer and render frame 0.
    pub setup_s: f64,
}

/// Where one frame's time went, ms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTime {
    /// Setting the frame's lamp aims and commands (each checked against its model) and the
    /// upload of the state to the renderer (lamp records, changed masks).
    pub upload_ms: f64,
    /// The whole frame: the above, then the frame submitted and waited for.
    pub frame_ms: f64,
}

impl BenchRig {
    /// Builds the row's scene and renderer and renders frame 0.
    pub fn new(ctx: &GpuContext, case: &BenchCase) -> Result<Self, LiveError> {
        let t0 = Instant::now();
        let (lamps, profiles) = match case.kind {
            LampKind::Plain => (case.lamps, case.profiles),
            _ => (2, 1),
        };
        let live = LiveScene::new(match case.kind {
            LampKind::Plain => bench_scene(lamps, profiles),
            _ => adaptive_bench_scene(case.kind)?,
        });
        let images = if case.kind == LampKind::Pixel {
            pixel_frames()
        } else {
            Vec::new()
        };
        let cfg = RenderConfig {
            width: case.width,
            height: case.height,
            variant: case.variant,
            shadows: case.shadows,
            shadow_cluster_m: case.shadow_cluster_m,
            ..Default::default()
        };
        let mut renderer = live.renderer(ctx, cfg)?;
        renderer.set_camera(bench_camera(case.width, case.height));
        let timing = renderer.enable_pass_timing();
        let mut rig = Self {
            kind: case.kind,
            lamps,
            profiles,
            live,
            renderer,
            images,
            timing,
            setup_s: 0.0,
        };
        rig.frame(0)?;
        rig.setup_s = t0.elapsed().as_secs_f64();
        Ok(rig)
    }

    /// Renders frame `f`: every lamp's aim and command of that frame, the upload, the frame
    /// submitted and waited for.
    pub fn frame(&mut self, f: usize) -> Result<FrameTime, LiveError> {
        let t = Instant::now();
        for i in 0..self.lamps {
            self.live
                .set_lamp_aim(i, bench_lamp_pose(self.lamps, i, f).1);
            if let Some(c) = adaptive_command(self.kind, f, &self.images) {
                self.live.set_lamp_adaptive_state(i, c)?;
            }
        }
        self.live.upload(&mut self.renderer)?;
        let upload_ms = t.elapsed().as_secs_f64() * 1e3;
        self.renderer.render()?;
        self.renderer.wait()?;
        Ok(FrameTime {
            upload_ms,
            frame_ms: t.elapsed().as_secs_f64() * 1e3,
        })
    }
}

/// Runs one row: builds the renderer (timed as setup), renders `warmup` frames, then times
/// `frames` whole frames, each uploaded, submitted and waited for.
pub fn bench_row(ctx: &GpuContext, case: &BenchCase) -> Result<BenchRow, LiveError> {
    let BenchCase {
        kind,
        variant,
        width,
        height,
        shadows,
        warmup,
        frames,
        ..
    } = *case;
    let mut rig = BenchRig::new(ctx, case)?;
    let setup_s = rig.setup_s;
    for f in 0..warmup {
        rig.frame(f)?;
    }
    let mut ms = Vec::with_capacity(frames);
    let mut passes: [Vec<f64>; 3] = Default::default();
    for f in 0..frames {
        ms.push(rig.frame(warmup + f)?.frame_ms);
        if let Some(p) = rig.renderer.pass_times()? {
            passes[0].push(p.shadows_ms);
            passes[1].push(p.gbuffer_ms);
            passes[2].push(p.lighting_ms);
        }
    }
    let (timing, r, lamps, profiles) = (rig.timing, &rig.renderer, rig.lamps, rig.profiles);
    let med = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[v.len() / 2]
    };
    let pass_ms = (timing && !passes[0].is_empty()).then(|| {
        [
            med(&mut passes[0]),
            med(&mut passes[1]),
            med(&mut passes[2]),
        ]
    });
    let (median, p90) = median_and_p90(&mut ms);
    let mem = r.memory();
    Ok(BenchRow {
        kind,
        variant,
        shadows,
        lamps,
        profiles,
        width,
        height,
        shadow_maps: r.shadow_maps_rendered(),
        fps: 1e3 / median,
        frame_ms_median: median,
        frame_ms_p90: p90,
        frames,
        memory_bytes: mem.total(),
        light_data_bytes: mem.light_data,
        pass_ms,
        setup_s,
    })
}

/// The benchmark's camera: behind and above the car, looking down the road.
pub fn bench_camera(width: u32, height: u32) -> Camera {
    Camera::look(
        DVec3::new(-1.5, 0.35, 1.2),
        DVec3::new(1.0, 0.0, -0.03),
        DVec3::Z,
        40.0,
        width,
        height,
    )
}

/// Median and 90th percentile of `ms` (sorted in place; not empty).
fn median_and_p90(ms: &mut [f64]) -> (f64, f64) {
    ms.sort_by(|a, b| a.total_cmp(b));
    let q = |p: f64| ms[((ms.len() - 1) as f64 * p).round() as usize];
    (q(0.5), q(0.9))
}

/// The bare reference pass's timing at one size and lamp count (`render_gpu::ceiling`).
#[derive(Clone, Debug, PartialEq)]
pub struct CeilingRow {
    pub lamps: usize,
    pub width: u32,
    pub height: u32,
    pub frame_ms_median: f64,
    pub frame_ms_p90: f64,
    pub frames: usize,
    /// Seconds to build the pass's inputs and pipeline.
    pub setup_s: f64,
}

/// Times the bare pass as [`bench_row`] times a frame: the same camera and lamp poses (the
/// lamps' aim changing every frame), `warmup` untimed frames, then `frames` frames, each
/// uploaded, submitted and waited for.
pub fn ceiling_row(
    ctx: &GpuContext,
    lamps: usize,
    width: u32,
    height: u32,
    warmup: usize,
    frames: usize,
) -> Result<CeilingRow, LiveError> {
    let t0 = Instant::now();
    let mut pass = CeilingPass::new(ctx, width, height, &bench_camera(width, height), lamps)?;
    let poses = |f: usize| -> Vec<CeilingLamp> {
        (0..lamps)
            .map(|i| {
                let (position_m, aim) = bench_lamp_pose(lamps, i, f);
                CeilingLamp {
                    position_m,
                    world_from_lamp: aim.to_rotation(),
                }
            })
            .collect()
    };
    pass.render(&poses(0))?;
    let setup_s = t0.elapsed().as_secs_f64();
    for f in 0..warmup {
        pass.render(&poses(f))?;
    }
    let mut ms = Vec::with_capacity(frames);
    for f in 0..frames.max(1) {
        let t = Instant::now();
        pass.render(&poses(warmup + f))?;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let (median, p90) = median_and_p90(&mut ms);
    Ok(CeilingRow {
        lamps,
        width,
        height,
        frame_ms_median: median,
        frame_ms_p90: p90,
        frames: ms.len(),
        setup_s,
    })
}
