//! Any number of lamps (1, 2, 8, 16, 64) with shadows, lamps changing per frame without
//! rebuilding, against an independent CPU evaluation: E = Σ s·I·cos α / r² at the read-back
//! G-buffer positions, with analytic segment–box occlusion. Pixels whose shadow ray passes within
//! a margin of a box's surface (shadow edges) are left out, as the parity rule says.

use crate::common;

use common::*;
use glam::DVec3;
use render_gpu::{GpuMaterial, LampState, RenderConfig, Renderer, Variant, test_context};

/// Segment p→q against an axis-aligned box grown by `grow` (negative shrinks): hit?
fn seg_box(p: DVec3, q: DVec3, min: DVec3, max: DVec3, grow: f64) -> bool {
    let (min, max) = (min - DVec3::splat(grow), max + DVec3::splat(grow));
    let d = q - p;
    let (mut t0, mut t1) = (1e-6, 1.0 - 1e-6);
    for k in 0..3 {
        if d[k].abs() < 1e-15 {
            if p[k] < min[k] || p[k] > max[k] {
                return false;
            }
            continue;
        }
        let (a, b) = ((min[k] - p[k]) / d[k], (max[k] - p[k]) / d[k]);
        let (a, b) = if a < b { (a, b) } else { (b, a) };
        t0 = f64::max(t0, a);
        t1 = f64::min(t1, b);
        if t0 > t1 {
            return false;
        }
    }
    true
}

struct Case {
    boxes: Vec<(DVec3, DVec3)>,
}

impl Case {
    fn new() -> Self {
        let mut boxes = Vec::new();
        for k in 0..6 {
            let x = 8.0 + 7.0 * k as f64;
            let y = if k % 2 == 0 { 1.5 } else { -2.0 };
            boxes.push((
                DVec3::new(x, y, 0.0),
                DVec3::new(x + 0.8, y + 0.8, 0.9 + 0.2 * k as f64),
            ));
        }
        Self { boxes }
    }

    fn triangles(&self) -> Vec<render_gpu::Triangle> {
        let mut t = ground(-5.0, 300.0, 60.0, 0);
        for (a, b) in &self.boxes {
            t.extend(boxed(*a, *b, 0));
        }
        t
    }

    /// (E, near an edge?) at p with normal n.
    fn cpu(
        &self,
        profiles: &[photometry::IntensityDistribution],
        lamps: &[LampState],
        p: DVec3,
        n: DVec3,
    ) -> (f64, bool) {
        let mut e = 0.0;
        let mut edge = false;
        for l in lamps {
            let pos = l.world_from_lamp.translation;
            let v = p - pos;
            let r2 = v.length_squared();
            let cos_a = -n.dot(v) / r2.sqrt();
            if cos_a <= 0.0 || l.scale == 0.0 {
                continue;
            }
            let de = l.scale
                * profiles[l.profile].intensity_cd(l.world_from_lamp.matrix3.inverse() * v)
                * cos_a
                / r2;
            if de == 0.0 {
                continue;
            }
            let margin = 0.05 + 0.01 * r2.sqrt();
            let mut hit = false;
            for (a, b) in &self.boxes {
                let grown = seg_box(p, pos, *a, *b, margin);
                let shrunk = seg_box(p, pos, *a, *b, -margin);
                if grown != shrunk {
                    edge = true;
                }
                hit |= shrunk;
            }
            if !hit {
                e += de;
            }
        }
        (e, edge)
    }
    /// A renderer of this case's triangles (one Lambertian material, ρ = 0.3) for `lamps` lamps,
    /// with the driver camera.
    fn renderer(
        &self,
        ctx: &render_gpu::GpuContext,
        cfg: RenderConfig,
        profiles: &[photometry::IntensityDistribution],
        lamps: usize,
    ) -> Renderer {
        let mut r = Renderer::new(
            ctx,
            cfg,
            &self.triangles(),
            &[GpuMaterial::lambert(0.3)],
            profiles,
            lamps,
        )
        .unwrap();
        r.set_camera(driver_camera());
        r
    }

    /// The renderer's E against [`Case::cpu`] over the image's surface pixels away from shadow
    /// edges: (GPU, CPU) pairs where the CPU E ≥ 1 lx, and how many CPU-dark pixels (E = 0) are
    /// dark (< 0.01 lx) on the GPU too.
    fn compare(
        &self,
        profiles: &[photometry::IntensityDistribution],
        lamps: &[LampState],
        img: &render_gpu::FrameImages,
    ) -> Comparison {
        let mut c = Comparison::default();
        for (i, p, n) in surface_pixels(img) {
            let (e, edge) = self.cpu(profiles, lamps, p, n);
            if edge {
                continue;
            }
            if e >= 1.0 {
                c.pairs.push((img.illuminance_lx[i] as f64, e));
            } else if e == 0.0 {
                c.dark += 1;
                c.dark_ok += usize::from(img.illuminance_lx[i] < 0.01);
            }
        }
        c
    }
}

#[derive(Default)]
struct Comparison {
    pairs: Vec<(f64, f64)>,
    dark: usize,
    dark_ok: usize,
}

fn lamp_row(count: usize, frame: usize) -> Vec<LampState> {
    (0..count)
        .map(|i| {
            let y = -1.2 + 2.4 * (i as f64 + 0.5) / count as f64;
            let z = 0.5 + 0.1 * (i % 4) as f64;
            let yaw = -4.0 + 8.0 * (i as f64 / count.max(2) as f64) + frame as f64 * 1.5;
            let scale = if (i + frame) % 7 == 6 {
                0.0
            } else {
                (1.0 - 0.3 * frame as f64) / count as f64
            };
            lamp(
                DVec3::new(0.0, y, z),
                yaw,
                0.6 + 0.2 * frame as f64,
                i % 2,
                scale * 2.0,
            )
        })
        .collect()
}

fn run(count: usize, variant: Variant, frames: usize) {
    let Some(ctx) = test_context() else { return };
    let case = Case::new();
    let profiles = [low_beam(40000.0), low_beam(25000.0)];
    let cfg = RenderConfig {
        width: 320,
        height: 180,
        variant,
        ..Default::default()
    };
    let mut r = case.renderer(&ctx, cfg, &profiles, count);
    assert_eq!(
        r.lamp_binding(),
        render_gpu::shaders::LampBinding::Uniform(count)
    );
    for frame in 0..frames {
        let lamps = lamp_row(count, frame);
        r.set_lamps(&lamps).unwrap();
        let img = r.render_and_read().unwrap();
        let Comparison {
            pairs,
            dark,
            dark_ok,
        } = case.compare(&profiles, &lamps, &img);
        let (med, p99, n) = rel_stats(&pairs);
        eprintln!(
            "{} lamps={count} frame={frame}: median {med:.1e} p99 {p99:.1e} over {n} px; fully shadowed {dark_ok}/{dark} dark",
            variant.name()
        );
        assert!(n > 1000, "{n}");
        assert!(med < 0.01 && p99 < 0.05, "median {med} p99 {p99}");
        // Partial shadows are in the E pairs above (the CPU reference casts shadow rays); the
        // pixels every lamp's shadow covers must be dark, and there must be some (with none, this
        // check would pass with the shadows gone).
        assert!(
            dark > 0 && dark_ok as f64 >= 0.99 * dark as f64,
            "shadowed pixels lit: {dark_ok}/{dark}"
        );
    }
}

#[test]
fn one_lamp() {
    run(1, Variant::Direct, 1);
}

#[test]
fn two_lamps_change_per_frame() {
    run(2, Variant::Map2d, 3);
}

#[test]
fn eight_lamps() {
    run(8, Variant::Map2d, 1);
}

#[test]
fn sixteen_lamps() {
    run(16, Variant::Direct, 2);
}

#[test]
fn sixty_four_lamps() {
    run(64, Variant::Map2d, 1);
}

/// Vehicle bodies move after the renderer is built (`Renderer::set_vehicle_transforms`): two boxes
/// belong to vehicles 0 and 1; vehicle 0 turns 90° about its own vertical axis and drives on,
/// vehicle 1 only drives sideways. Afterwards the G-buffer must show the boxes at their new places
/// (none left at the old ones) and the shadows must agree with the independent evaluation over the
/// moved boxes.
#[test]
fn vehicle_bodies_move_with_their_transforms() {
    use glam::{DAffine3, DMat3};
    let Some(ctx) = test_context() else { return };
    let built = Case {
        boxes: vec![
            (DVec3::new(10.0, -1.0, 0.0), DVec3::new(11.6, -0.2, 1.2)),
            (DVec3::new(18.0, 0.5, 0.0), DVec3::new(18.8, 1.3, 1.4)),
            (DVec3::new(24.0, -4.5, 0.0), DVec3::new(24.8, -3.7, 1.0)),
        ],
    };
    let mut tris = ground(-5.0, 300.0, 60.0, 0);
    for (k, (a, b)) in built.boxes.iter().enumerate() {
        for mut t in boxed(*a, *b, 0) {
            t.vehicle = (k < 2).then_some(k as u32);
            tris.push(t);
        }
    }
    // vehicle 0: yaw 90° about its centre (10.8, −0.6), then 4 m on and 1.5 m to the left
    let c0 = DVec3::new(10.8, -0.6, 0.0);
    let move0 = DAffine3::from_translation(c0 + DVec3::new(4.0, 1.5, 0.0))
        * DAffine3::from_mat3(DMat3::from_rotation_z(90f64.to_radians()))
        * DAffine3::from_translation(-c0);
    let move1 = DAffine3::from_translation(DVec3::new(0.0, -2.5, 0.0));
    // the same boxes, moved, as axis-aligned boxes (a 90° yaw swaps the footprint's sides)
    let moved = Case {
        boxes: vec![
            (DVec3::new(14.4, 0.1, 0.0), DVec3::new(15.2, 1.7, 1.2)),
            (DVec3::new(18.0, -2.0, 0.0), DVec3::new(18.8, -1.2, 1.4)),
            built.boxes[2],
        ],
    };
    for (k, m) in [move0, move1].iter().enumerate() {
        let (a, b) = built.boxes[k];
        let (p, q) = (m.transform_point3(a), m.transform_point3(b));
        let (ea, eb) = moved.boxes[k];
        assert!((p.min(q) - ea).length() < 1e-9 && (p.max(q) - eb).length() < 1e-9);
    }
    let profiles = [low_beam(40000.0)];
    let cfg = RenderConfig {
        width: 320,
        height: 180,
        variant: Variant::Map2d,
        ..Default::default()
    };
    let mut r =
        Renderer::new(&ctx, cfg, &tris, &[GpuMaterial::lambert(0.3)], &profiles, 2).unwrap();
    r.set_camera(driver_camera());
    let lamps = vec![
        lamp(DVec3::new(0.0, 0.6, 0.65), 1.0, 0.8, 0, 1.0),
        lamp(DVec3::new(0.0, -0.6, 0.65), -2.0, 0.8, 0, 1.0),
    ];
    r.set_lamps(&lamps).unwrap();
    assert!(r.set_vehicle_transforms(&[DAffine3::IDENTITY; 65]).is_err());
    for (case, transforms) in [(&built, vec![]), (&moved, vec![move0, move1])] {
        r.set_vehicle_transforms(&transforms).unwrap();
        let img = r.render_and_read().unwrap();
        let (mut pairs, mut on_box) = (Vec::new(), [0usize; 3]);
        for (i, p, n) in surface_pixels(&img) {
            for (k, (a, b)) in case.boxes.iter().enumerate() {
                let g = DVec3::splat(0.01);
                if p.cmpge(*a - g).all() && p.cmple(*b + g).all() && p.z > 0.05 {
                    on_box[k] += 1;
                }
            }
            let (e, edge) = case.cpu(&profiles, &lamps, p, n);
            if !edge && e >= 1.0 {
                pairs.push((img.illuminance_lx[i] as f64, e));
            }
        }
        // every visible body pixel lies on a box of this case (moved ones where they moved to)
        let body_px = img
            .position_m
            .iter()
            .filter(|p| !p[0].is_nan() && p[2] > 0.05)
            .count();
        let (med, p99, n) = rel_stats(&pairs);
        eprintln!(
            "moved={}: body px {body_px}, on boxes {on_box:?}; median {med:.1e} p99 {p99:.1e} over {n} px",
            !transforms.is_empty()
        );
        assert!(on_box.iter().all(|&c| c > 50), "{on_box:?}");
        assert_eq!(on_box.iter().sum::<usize>(), body_px);
        assert!(
            n > 1000 && med < 0.01 && p99 < 0.05,
            "median {med} p99 {p99} n {n}"
        );
    }
}

/// More lamps than fit a uniform binding (64 KiB / 240 B ≈ 273): the lamps go to a storage
/// buffer (`shaders::LampBinding::Storage`), with the same results as the independent evaluation.
#[test]
fn lamps_beyond_the_uniform_limit_use_a_storage_buffer() {
    let Some(ctx) = test_context() else { return };
    let count = 400;
    let case = Case { boxes: Vec::new() };
    let profiles = [low_beam(40000.0), low_beam(25000.0)];
    let cfg = RenderConfig {
        width: 160,
        height: 90,
        variant: Variant::Map2d,
        shadows: false,
        shadow_resolution: 16,
        ..Default::default()
    };
    let mut r = case.renderer(&ctx, cfg, &profiles, count);
    assert_eq!(r.lamp_binding(), render_gpu::shaders::LampBinding::Storage);
    let lamps = lamp_row(count, 0);
    r.set_lamps(&lamps).unwrap();
    let img = r.render_and_read().unwrap();
    let pairs = case.compare(&profiles, &lamps, &img).pairs;
    let (med, p99, n) = rel_stats(&pairs);
    eprintln!("{count} lamps (storage buffer): median {med:.1e} p99 {p99:.1e} over {n} px");
    assert!(
        n > 1000 && med < 0.01 && p99 < 0.05,
        "median {med} p99 {p99} n {n}"
    );
}

/// Lamps of one housing share a shadow map (`RenderConfig::shadow_cluster_m`, `shadow` module
/// doc): eight lamps in two housings 1.4 m apart, 4 cm apart within one, render two shadow maps
/// with the default radius and eight with radius 0. Both agree with the independent per-lamp
/// evaluation away from shadow edges, and with each other except near edges.
#[test]
fn lamps_of_one_housing_share_a_shadow_map() {
    let Some(ctx) = test_context() else { return };
    let case = Case::new();
    let profiles = [low_beam(40000.0), low_beam(25000.0)];
    let lamps: Vec<LampState> = (0..8)
        .map(|i| {
            let side = if i % 2 == 0 { 0.7 } else { -0.7 };
            let k = (i / 2) as f64;
            lamp(
                DVec3::new(0.02 * k, side + 0.04 * (k - 1.5), 0.62 + 0.03 * (k % 2.0)),
                -3.0 + 2.0 * k,
                0.6,
                i % 2,
                0.25,
            )
        })
        .collect();
    let renderer = |radius: f64| {
        let cfg = RenderConfig {
            width: 320,
            height: 180,
            variant: Variant::Map2d,
            shadow_cluster_m: radius,
            ..Default::default()
        };
        case.renderer(&ctx, cfg, &profiles, lamps.len())
    };
    // the frame's E against the independent per-lamp evaluation, away from shadow edges
    let check = |r: &mut Renderer, lamps: &[LampState], what: &str| {
        r.set_lamps(lamps).unwrap();
        let img = r.render_and_read().unwrap();
        let c = case.compare(&profiles, lamps, &img);
        let (med, p99, n) = rel_stats(&c.pairs);
        eprintln!(
            "{what}: {} shadow maps, lamp group {}: median {med:.1e} p99 {p99:.1e} over {n} px; shadowed {}/{} dark",
            r.shadow_maps_rendered(),
            r.lamp_group(),
            c.dark_ok,
            c.dark
        );
        assert!(
            n > 1000 && med < 0.01 && p99 < 0.05,
            "{what}: median {med} p99 {p99}"
        );
        assert!(
            c.dark > 0 && c.dark_ok as f64 >= 0.99 * c.dark as f64,
            "{what}: {}/{}",
            c.dark_ok,
            c.dark
        );
        img.illuminance_lx
    };
    let mut shared = renderer(RenderConfig::default().shadow_cluster_m);
    let mut per_lamp = renderer(0.0);
    // four lamps per housing: two maps and one shadow lookup per four lamps; radius 0: one each
    let e_shared = check(&mut shared, &lamps, "default radius");
    assert_eq!((shared.shadow_maps_rendered(), shared.lamp_group()), (2, 4));
    let e_exact = check(&mut per_lamp, &lamps, "radius 0");
    assert_eq!(
        (per_lamp.shadow_maps_rendered(), per_lamp.lamp_group()),
        (8, 1)
    );
    // one lamp off, next frame: housings of 4 and 3 lit lamps, one lookup per lamp (group 1)
    let mut off = lamps.clone();
    off[3].scale = 0.0;
    check(&mut shared, &off, "one lamp off");
    assert_eq!((shared.shadow_maps_rendered(), shared.lamp_group()), (2, 1));
    let images = [e_shared, e_exact];
    // the two differ only near shadow edges: a small share of the lit pixels
    let (lit, differ) = images[1]
        .iter()
        .zip(&images[0])
        .filter(|(exact, _)| **exact >= 1.0)
        .fold((0usize, 0usize), |(l, d), (exact, shared)| {
            (
                l + 1,
                d + usize::from(((shared - exact) / exact).abs() > 0.01),
            )
        });
    eprintln!("per-housing vs per-lamp maps: {differ} of {lit} lit px differ by > 1 %");
    assert!(
        lit > 1000 && (differ as f64) < 0.03 * lit as f64,
        "{differ}/{lit}"
    );
}
