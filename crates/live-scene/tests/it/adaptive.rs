//! Adaptive lamps on the live path: a scene built in code with a 24-segment matrix lamp cut from
//! one file (some segments dimmed, some off) and a pixel lamp (a checkerboard), commanded through
//! `LiveScene::set_lamp_adaptive_state` and rendered on the GPU; the commands change between
//! frames of one renderer. Checked against the scene lamps' own intensity (`LampInstance::
//! intensity_cd`, the CPU model) at the read-back positions.

use std::sync::Arc;

use glam::{DMat4, DVec3};
use live_scene::{LiveScene, Readback};
use photometry::IntensityDistribution;
use photometry::adaptive::{
    AdaptiveModel, AdaptiveState, HvWindow, PixelBase, PixelFilter, PixelGrid, Segment,
};
use render_gpu::{Camera, RenderConfig, Variant, test_context};
use scene::{Euler, LampInstance, Material, Mesh, PhotometricFrame, Projection, Scene, View};

/// Pixel lamp size (columns × rows over 14° × 7°).
pub const PIXELS: [u32; 2] = [64, 32];
/// Segments of the matrix lamp: columns × rows over H ±12°, V ±5°.
pub const SEGMENTS: [usize; 2] = [12, 2];

/// A checkerboard of `check` × `check` pixels, shifted by `phase` checks.
pub fn checkerboard(check: u32, phase: u32) -> AdaptiveState {
    let [w, h] = PIXELS;
    let px: Vec<f32> = (0..h)
        .flat_map(|j| {
            (0..w).map(move |i| (i / check + j / check + phase).is_multiple_of(2) as u32 as f32)
        })
        .collect();
    AdaptiveState::Pixels(px.into())
}

/// Segment levels: `pattern` repeated over the segments.
pub fn levels(pattern: &[f32]) -> AdaptiveState {
    let n = SEGMENTS[0] * SEGMENTS[1];
    AdaptiveState::Levels((0..n).map(|k| pattern[k % pattern.len()]).collect())
}

fn matrix(file: &Arc<IntensityDistribution>) -> AdaptiveModel {
    let [columns, rows] = SEGMENTS;
    let at = |lim: [f64; 2], k: usize, n: usize| lim[0] + (lim[1] - lim[0]) * k as f64 / n as f64;
    let segments = (0..rows)
        .flat_map(|r| (0..columns).map(move |c| (r, c)))
        .map(|(r, c)| Segment {
            name: format!("r{r}c{c}"),
            distribution: file.clone(),
            window: Some(
                HvWindow::new(
                    [
                        at([-12.0, 12.0], c, columns),
                        at([-12.0, 12.0], c + 1, columns),
                    ],
                    [at([-5.0, 5.0], r, rows), at([-5.0, 5.0], r + 1, rows)],
                )
                .unwrap(),
            ),
        })
        .collect();
    AdaptiveModel::segmented(segments).unwrap()
}

/// A road plane with a box, lamp 0 the matrix lamp (left), lamp 1 the pixel lamp (right),
/// lamp 2 a plain low beam, dimmed; one free view named "driver".
pub fn adaptive_scene() -> Scene {
    let mut world = Mesh::new("road", 0);
    world.push_quad(
        DVec3::new(-5.0, -30.0, 0.0),
        DVec3::new(200.0, -30.0, 0.0),
        DVec3::new(200.0, 30.0, 0.0),
        DVec3::new(-5.0, 30.0, 0.0),
    );
    let size = DVec3::new(1.8, 1.5, 1.2);
    world.push_box(
        &DMat4::from_translation(DVec3::new(25.0, -3.0, 0.0) + size / 2.0),
        size / 2.0,
        false,
    );
    let file = Arc::new(photometry::synth::high_beam());
    let low = Arc::new(photometry::synth::low_beam());
    let pixel = AdaptiveModel::pixel(
        PixelBase::Distribution(file.clone()),
        PixelGrid::new(
            HvWindow::new([-7.0, 7.0], [-3.5, 3.5]).unwrap(),
            PIXELS[0],
            PIXELS[1],
            PixelFilter::Nearest,
        )
        .unwrap(),
    )
    .unwrap();
    let lamp =
        |name: &str, d: &Arc<IntensityDistribution>, y: f64, yaw_deg: f64, pitch_deg: f64| {
            LampInstance::new(
                name,
                d.clone(),
                DVec3::new(0.0, y, 0.65),
                Euler::from_deg(yaw_deg, pitch_deg, 0.0),
                PhotometricFrame::default(),
                None,
                &DMat4::IDENTITY,
            )
        };
    let mut dimmed = lamp("low beam", &low, 0.0, 0.0, 0.57);
    dimmed.dim = 0.3;
    let eye = DVec3::new(-1.0, 0.0, 1.2);
    let world_from_camera = scene::view::look_at(eye, DVec3::new(30.0, 0.0, 0.0), DVec3::Z);
    Scene {
        name: "adaptive".into(),
        meshes: vec![world],
        materials: vec![Material::diffuse("road", 0.3)],
        lamps: vec![
            lamp("matrix", &file, 0.7, 1.0, 2.5).with_adaptive(matrix(&file)),
            lamp("pixel", &file, -0.7, -2.0, 2.5).with_adaptive(pixel),
            dimmed,
        ],
        views: vec![View {
            name: "driver".into(),
            kind: scene::ViewKind::Free,
            projection: Projection::Perspective {
                vertical_fov_rad: 40f64.to_radians(),
            },
            image_size: [320, 180],
            vehicle: None,
            parent_from_camera: world_from_camera,
            world_from_camera,
        }],
        ..Default::default()
    }
}

/// Per frame: (median, p99) of |E_gpu − E| / E over pixels with E ≥ 1 lx, the pixel count, and
/// the pixels the GPU lights (≥ 1 lx) where E is under half of it.
fn compare(live: &LiveScene, img: &render_gpu::FrameImages) -> ((f64, f64), usize, usize) {
    let f = |v: [f32; 3]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
    let (mut r, mut spurious) = (Vec::new(), 0);
    for i in (0..img.position_m.len()).filter(|&i| !img.position_m[i][0].is_nan()) {
        let (p, n) = (f(img.position_m[i]), f(img.normal[i]));
        let e: f64 = live
            .scene()
            .lamps
            .iter()
            .map(|l| {
                let v = p - l.world_from_lamp().w_axis.truncate();
                let cos_a = (-n.dot(v) / v.length()).max(0.0);
                l.intensity_cd(v) * cos_a / v.length_squared()
            })
            .sum();
        let g = img.illuminance_lx[i] as f64;
        if e >= 1.0 {
            r.push(((g - e) / e).abs());
        }
        if g >= 1.0 && e < 0.5 * g {
            spurious += 1;
        }
    }
    r.sort_by(f64::total_cmp);
    let q = |p: f64| r[((r.len() - 1) as f64 * p).round() as usize];
    ((q(0.5), q(0.99)), r.len(), spurious)
}

#[test]
fn commands_reach_the_gpu_through_the_live_scene_every_frame() {
    let Some(ctx) = test_context() else { return };
    let mut live = LiveScene::new(adaptive_scene());
    // the matrix and the pixel lamp share the high beam as their base; the low beam is the other
    assert_eq!(live.profiles().len(), 2);
    let states = live.lamp_states();
    assert_eq!(
        states.iter().map(|s| s.mask).collect::<Vec<_>>(),
        [Some(0), Some(1), None]
    );
    let cfg = RenderConfig {
        width: 320,
        height: 180,
        variant: Variant::Map2d,
        shadows: false,
        ..Default::default()
    };
    let mut r = live.renderer(&ctx, cfg).unwrap();
    let camera = Camera::from_view(&live.scene().views[0], 320, 180);
    let commands = [
        (levels(&[1.0, 0.0, 0.4]), checkerboard(8, 0)),
        (levels(&[0.0, 1.0, 1.0, 0.7]), checkerboard(8, 1)),
        (levels(&[1.0]), checkerboard(4, 0)),
    ];
    let mut previous: Option<Vec<f32>> = None;
    for (segments, pixels) in commands {
        live.set_lamp_adaptive_state(0, segments).unwrap();
        live.set_lamp_adaptive_state(1, pixels).unwrap();
        let img = live.render(&mut r, camera, Readback::Full).unwrap();
        let ((med, p99), n, spurious) = compare(&live, &img);
        eprintln!(
            "live adaptive map2d: median {med:.2e} p99 {p99:.2e} over {n} px, {spurious} px lit \
             on the GPU only"
        );
        assert!(n > 3000, "{n} px");
        assert!(med < 0.01 && p99 < 0.05, "median {med} p99 {p99}");
        assert!(spurious <= n / 1000, "{spurious} of {n}");
        // each new command changes the frame
        if let Some(prev) = &previous {
            let changed = prev
                .iter()
                .zip(&img.illuminance_lx)
                .filter(|(a, b)| (*a - *b).abs() > 0.1 * a.max(**b) && a.max(**b) > 1.0)
                .count();
            assert!(changed > 1000, "only {changed} px changed with the command");
        }
        previous = Some(img.illuminance_lx);
    }
    // a plain lamp takes no command, and a command must fit its lamp
    assert!(live.set_lamp_adaptive_state(2, levels(&[1.0])).is_err());
    assert!(live.set_lamp_adaptive_state(0, checkerboard(8, 0)).is_err());
}

/// `scene` with lamp 2 replaced by a segmented lamp whose segments have files of their own: a
/// low beam windowed to H < 0, a high beam windowed to H ≥ 0, a whole fog lamp.
pub fn with_per_file_segments(mut scene: Scene) -> Scene {
    let seg = |name: &str, d: IntensityDistribution, w: Option<([f64; 2], [f64; 2])>| Segment {
        name: name.into(),
        distribution: Arc::new(d),
        window: w.map(|(h, v)| HvWindow::new(h, v).unwrap()),
    };
    let model = AdaptiveModel::segmented(vec![
        seg(
            "left",
            photometry::synth::low_beam(),
            Some(([-30.0, 0.0], [-10.0, 5.0])),
        ),
        seg(
            "right",
            photometry::synth::high_beam(),
            Some(([0.0, 20.0], [-5.0, 5.0])),
        ),
        seg("fog", photometry::synth::fog(), None),
    ])
    .unwrap();
    let l = scene.lamps.remove(2);
    scene.lamps.push(l.with_adaptive(model));
    scene
}

/// A segmented lamp whose segments have files of their own (a windowed low beam, a windowed
/// high beam, a whole fog lamp) renders as one renderer lamp per segment, each scaled by its
/// level, in direct and map2d; new levels reach the next frame.
#[test]
fn segments_with_files_of_their_own_render_one_lamp_each() {
    let Some(ctx) = test_context() else { return };
    let mut live = LiveScene::new(with_per_file_segments(adaptive_scene()));
    let states = live.lamp_states();
    assert_eq!(
        states.len(),
        5,
        "three scene lamps, two of them further segments"
    );
    for variant in [Variant::Direct, Variant::Map2d] {
        let cfg = RenderConfig {
            width: 320,
            height: 180,
            variant,
            shadows: false,
            ..Default::default()
        };
        let mut r = live.renderer(&ctx, cfg).unwrap();
        let camera = Camera::from_view(&live.scene().views[0], 320, 180);
        for levels in [vec![1.0, 0.5, 0.0], vec![0.2, 1.0, 1.0]] {
            live.set_lamp_adaptive_state(2, AdaptiveState::Levels(levels))
                .unwrap();
            let img = live.render(&mut r, camera, Readback::Full).unwrap();
            let ((med, p99), n, spurious) = compare(&live, &img);
            eprintln!(
                "per-segment lamps {}: median {med:.2e} p99 {p99:.2e} over {n} px, {spurious} px \
                 lit on the GPU only",
                variant.name()
            );
            assert!(n > 3000, "{n} px");
            assert!(med < 0.01 && p99 < 0.05, "median {med} p99 {p99}");
            assert!(spurious <= n / 1000, "{spurious} of {n}");
        }
    }
}

/// The benchmark's adaptive pairs: 84 segments and 1600 × 800 pixels per lamp, commanded every
/// frame; each row is a lamp pair on one profile, and the pixel row holds both images on the GPU.
#[test]
fn bench_rows_of_adaptive_pairs() {
    use live_scene::bench::{BenchCase, LampKind, MATRIX_SEGMENTS, PIXEL_GRID, bench_row};
    let Some(ctx) = test_context() else { return };
    let [columns, rows] = MATRIX_SEGMENTS;
    assert_eq!(columns * rows, 84);
    let mut light_bytes = Vec::new();
    for kind in [LampKind::Plain, LampKind::Segmented, LampKind::Pixel] {
        let case = BenchCase {
            kind,
            variant: Variant::Map2d,
            lamps: 2,
            profiles: 1,
            width: 160,
            height: 90,
            shadows: true,
            shadow_cluster_m: 0.25,
            warmup: 1,
            frames: 3,
        };
        let row = bench_row(&ctx, &case).unwrap();
        eprintln!(
            "{}: {:.1} ms, light data {} B",
            kind.name(),
            row.frame_ms_median,
            row.light_data_bytes
        );
        assert_eq!((row.kind, row.lamps, row.profiles), (kind, 2, 1));
        assert!(row.frame_ms_median > 0.0);
        light_bytes.push(row.light_data_bytes);
    }
    // the same profile in all three; the pixel pair adds its two images, the matrix pair its cells
    let images = 2 * PIXEL_GRID[0] as u64 * PIXEL_GRID[1] as u64 * 4;
    assert!(light_bytes[2] - light_bytes[0] >= images, "{light_bytes:?}");
    assert!(light_bytes[1] - light_bytes[0] < 4096, "{light_bytes:?}");
    let scene = live_scene::bench::adaptive_bench_scene(LampKind::Segmented).unwrap();
    assert!(scene.lamps.iter().all(|l| l.adaptive().is_some()));
}
