//! Parity with the CPU reference (`render-cpu`) on the example scenes and on adaptive lamps (a
//! scene built in code, `adaptive::adaptive_scene`), same view and size:
//! median relative error ≤ 1 % and 99th percentile ≤ 5 % over pixels with E ≥ 1 lx away from
//! shadow edges, for illuminance and luminance, per lighting variant (volume3d on test-plane only;
//! on country-road it is reported, not asserted).
//!
//! Shadow edges: a pixel is left out when, for some lamp, the CPU's shadowed/unshadowed state
//! (per-lamp images with and without shadow rays) differs within 2 pixels of it. Silhouettes
//! (rasterised vs ray-cast pixel centres on different surfaces) are left out the same way where
//! the CPU image's hit/no-hit or material boundary passes through the neighbourhood.

use std::path::PathBuf;

use live_scene::headless::{FrameSettings, render_frame};
use render_cpu::render::{PreparedScene, RenderOptions};
use render_gpu::{Variant, test_context};

fn scene_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/scenes")
        .join(name)
}

struct Reference {
    w: usize,
    h: usize,
    e: Vec<f32>,
    l: Vec<f32>,
    keep: Vec<bool>,
}

fn reference(scene: &scene::Scene, view: &scene::View, w: u32, h: u32, shadows: bool) -> Reference {
    let prepared = PreparedScene::new(scene);
    let on = prepared.render(
        view,
        &RenderOptions {
            width: w,
            height: h,
            shadows,
            per_lamp: true,
        },
        None,
    );
    let off = prepared.render(
        view,
        &RenderOptions {
            width: w,
            height: h,
            shadows: false,
            per_lamp: true,
        },
        None,
    );
    let (w, h) = (w as usize, h as usize);
    // per lamp: shadowed where unshadowed light is there but the shadowed image has none
    let masks: Vec<Vec<bool>> = on
        .per_lamp
        .iter()
        .zip(&off.per_lamp)
        .map(|(a, b)| {
            a.illuminance_lx
                .iter()
                .zip(&b.illuminance_lx)
                .map(|(&s, &u)| u > 0.0 && s == 0.0)
                .collect()
        })
        .collect();
    let sky: Vec<bool> = off
        .illuminance_lx
        .iter()
        .zip(&off.luminance_cd_m2)
        .map(|(&e, &l)| e == 0.0 && l == scene.environment.sky_luminance_cd_m2 as f32)
        .collect();
    let mut keep = vec![true; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            'n: for dy in -2i32..=2 {
                for dx in -2i32..=2 {
                    let (xx, yy) = (x as i32 + dx, y as i32 + dy);
                    if xx < 0 || yy < 0 || xx >= w as i32 || yy >= h as i32 {
                        continue;
                    }
                    let j = yy as usize * w + xx as usize;
                    if masks.iter().any(|m| m[i] != m[j]) || sky[i] != sky[j] {
                        keep[i] = false;
                        break 'n;
                    }
                }
            }
        }
    }
    Reference {
        w,
        h,
        e: on.illuminance_lx,
        l: on.luminance_cd_m2,
        keep,
    }
}

fn stats(got: &[f32], want: &[f32], e_ref: &[f32], keep: &[bool]) -> (f64, f64, usize) {
    let mut r: Vec<f64> = (0..got.len())
        .filter(|&i| keep[i] && e_ref[i] >= 1.0 && want[i] > 0.0)
        .map(|i| ((got[i] as f64 - want[i] as f64) / want[i] as f64).abs())
        .collect();
    r.sort_by(|a, b| a.partial_cmp(b).unwrap());
    if r.is_empty() {
        return (f64::NAN, f64::NAN, 0);
    }
    let q = |p: f64| r[((r.len() - 1) as f64 * p).round() as usize];
    (q(0.5), q(0.99), r.len())
}

fn parity(file: &str, view_name: &str, variants: &[(Variant, bool)]) {
    let Some(ctx) = test_context() else { return };
    let scene = scene::load(&scene_path(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    parity_of(&ctx, file, &scene, view_name, variants);
}

/// [`parity`] on a scene given in memory (`file` names it in the messages).
fn parity_of(
    ctx: &render_gpu::GpuContext,
    file: &str,
    scene: &scene::Scene,
    view_name: &str,
    variants: &[(Variant, bool)],
) {
    let shadows = std::env::var("PARITY_NO_SHADOWS").is_err();
    let view = scene.view_by_name(view_name).unwrap().clone();
    let (w, h) = (320u32, 180u32);
    let reference = reference(scene, &view, w, h, shadows);
    for &(variant, assert) in variants {
        let img = render_frame(
            ctx,
            scene,
            &view,
            FrameSettings {
                width: w,
                height: h,
                shadows,
                variant,
            },
        )
        .unwrap();
        let l: Vec<f32> = img.luminance.iter().map(|p| p[3]).collect();
        if std::env::var("PARITY_DEBUG").is_ok() {
            for &(x, y) in &[(160usize, 170usize), (160, 120), (100, 150), (220, 150)] {
                let i = y * w as usize + x;
                eprintln!(
                    "px {x},{y}: gpu E {} L {} pos {:?} | cpu E {} L {}",
                    img.illuminance_lx[i], l[i], img.position_m[i], reference.e[i], reference.l[i]
                );
            }
            for (k, lamp) in live_scene::LiveScene::new(scene.clone())
                .lamp_states()
                .iter()
                .enumerate()
            {
                eprintln!("lamp {k}: {:?} scale {}", lamp.world_from_lamp, lamp.scale);
            }
        }
        let se = stats(
            &img.illuminance_lx,
            &reference.e,
            &reference.e,
            &reference.keep,
        );
        let sl = stats(&l, &reference.l, &reference.e, &reference.keep);
        eprintln!(
            "{file} {view_name} {:9} E: median {:.2e} p99 {:.2e} ({} px) | L: median {:.2e} p99 {:.2e} ({} px) of {}×{}",
            variant.name(),
            se.0,
            se.1,
            se.2,
            sl.0,
            sl.1,
            sl.2,
            reference.w,
            reference.h
        );
        assert!(
            se.2 > 500,
            "{}: only {} pixels compared",
            variant.name(),
            se.2
        );
        if assert {
            assert!(
                se.0 <= 0.01 && se.1 <= 0.05,
                "{} illuminance: median {} p99 {}",
                variant.name(),
                se.0,
                se.1
            );
            assert!(
                sl.0 <= 0.01 && sl.1 <= 0.05,
                "{} luminance: median {} p99 {}",
                variant.name(),
                sl.0,
                sl.1
            );
        }
    }
}

#[test]
fn test_plane_all_variants() {
    parity(
        "test-plane.toml",
        "overview",
        &[
            (Variant::Direct, true),
            (Variant::Map2d, true),
            (Variant::Volume3d, true),
        ],
    );
}

#[test]
fn country_road_direct_and_map2d() {
    parity(
        "country-road.toml",
        "driver",
        &[
            (Variant::Direct, true),
            (Variant::Map2d, true),
            (Variant::Volume3d, false),
        ],
    );
}

/// A 24-segment matrix lamp (segments dimmed and off) and a pixel lamp (a checkerboard) beside a
/// plain lamp, through `render` (headless), against the CPU reference.
#[test]
fn adaptive_lamps_all_variants() {
    let Some(ctx) = test_context() else { return };
    let mut scene = crate::adaptive::adaptive_scene();
    scene
        .set_lamp_adaptive_state(0, crate::adaptive::levels(&[1.0, 0.0, 0.4, 0.0, 1.0]))
        .unwrap();
    scene
        .set_lamp_adaptive_state(1, crate::adaptive::checkerboard(8, 0))
        .unwrap();
    parity_of(
        &ctx,
        "adaptive (in code)",
        &scene,
        "driver",
        &[
            (Variant::Direct, true),
            (Variant::Map2d, true),
            (Variant::Volume3d, true),
        ],
    );
}

/// A segmented lamp whose segments have files of their own (rendered one lamp per segment),
/// levels 1, 0.5 and 0.
#[test]
fn adaptive_segments_with_files_of_their_own() {
    let Some(ctx) = test_context() else { return };
    let mut scene = crate::adaptive::with_per_file_segments(crate::adaptive::adaptive_scene());
    scene
        .set_lamp_adaptive_state(
            2,
            photometry::adaptive::AdaptiveState::Levels(vec![1.0, 0.5, 0.0]),
        )
        .unwrap();
    parity_of(
        &ctx,
        "per-file segments (in code)",
        &scene,
        "driver",
        &[(Variant::Direct, true), (Variant::Map2d, true)],
    );
}

/// The bundled oncoming-traffic ADB scene (84-segment matrix high beams loaded from
/// examples/lamps/matrix-84.toml, low beams, an oncoming car) with a band of segments off and
/// others dimmed, as the example's law would command them.
#[test]
fn adb_oncoming_with_dimmed_segments() {
    let Some(ctx) = test_context() else { return };
    let file = "adb-oncoming.toml";
    let mut scene = scene::load(&scene_path(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    let adaptive: Vec<(usize, usize)> = scene
        .lamps
        .iter()
        .enumerate()
        .filter_map(|(i, l)| match l.adaptive()?.sampler.model() {
            photometry::adaptive::AdaptiveModel::Segmented(s) => Some((i, s.len())),
            _ => None,
        })
        .collect();
    assert_eq!(adaptive.len(), 2, "the pair of matrix lamps");
    for (i, n) in adaptive {
        // columns 12–17 of every row off, every fifth segment at 40 %
        let levels = (0..n)
            .map(|k| match (k % 28, k % 5) {
                (12..=17, _) => 0.0,
                (_, 0) => 0.4,
                _ => 1.0,
            })
            .collect();
        scene
            .set_lamp_adaptive_state(i, photometry::adaptive::AdaptiveState::Levels(levels))
            .unwrap();
    }
    parity_of(
        &ctx,
        file,
        &scene,
        "driver",
        &[
            (Variant::Direct, true),
            (Variant::Map2d, true),
            (Variant::Volume3d, false),
        ],
    );
}
