//! Adaptive lamps (`render_gpu::mask`) against the CPU model (`photometry::adaptive`): a pixel
//! lamp with a uniform base and a nearest checkerboard, a pixel lamp on a file with bilinear
//! stripes, and a 24-segment lamp cut from one file with some segments dimmed or off, evaluated
//! independently (E = I·cos α / r² with `AdaptiveSampler::intensity_cd`) at the G-buffer
//! positions read back from the GPU; then a second frame with new commands, set through the
//! per-frame upload.

use std::sync::Arc;

use crate::common;

use common::*;
use glam::DVec3;
use photometry::IntensityDistribution;
use photometry::adaptive::{
    AdaptiveModel, AdaptiveSampler, AdaptiveState, HvWindow, PixelBase, PixelFilter, PixelGrid,
    Segment,
};
use render_gpu::{
    GpuAdaptive, GpuMaterial, LampState, RenderConfig, Renderer, Variant, test_context,
};

/// A checkerboard of `check` × `check` pixels, phase-shifted by `phase` checks.
fn checkerboard(w: u32, h: u32, check: u32, phase: u32) -> AdaptiveState {
    let px = (0..h)
        .flat_map(|j| {
            (0..w).map(move |i| (i / check + j / check + phase).is_multiple_of(2) as u32 as f32)
        })
        .collect::<Vec<f32>>();
    AdaptiveState::Pixels(px.into())
}

/// Vertical stripes: columns of `width` pixels alternating between 1 and `low`.
fn stripes(w: u32, h: u32, width: u32, low: f32) -> AdaptiveState {
    let px = (0..h)
        .flat_map(|_| {
            (0..w).map(move |i| {
                if (i / width).is_multiple_of(2) {
                    1.0
                } else {
                    low
                }
            })
        })
        .collect::<Vec<f32>>();
    AdaptiveState::Pixels(px.into())
}

/// `columns` × `rows` windows tiling H `h` × V `v` of `file`.
fn matrix(file: &Arc<IntensityDistribution>, columns: usize, rows: usize) -> AdaptiveModel {
    let (h, v) = ([-12.0, 12.0], [-5.0, 5.0]);
    let segments = (0..rows)
        .flat_map(|r| (0..columns).map(move |c| (r, c)))
        .map(|(r, c)| {
            let at = |lim: [f64; 2], k: usize, n: usize| {
                lim[0] + (lim[1] - lim[0]) * k as f64 / n as f64
            };
            Segment {
                name: format!("r{r}c{c}"),
                distribution: file.clone(),
                window: Some(
                    HvWindow::new(
                        [at(h, c, columns), at(h, c + 1, columns)],
                        [at(v, r, rows), at(v, r + 1, rows)],
                    )
                    .unwrap(),
                ),
            }
        })
        .collect();
    AdaptiveModel::segmented(segments).unwrap()
}

struct Lamps {
    models: Vec<AdaptiveSampler>,
    profiles: Vec<IntensityDistribution>,
    masks: Vec<render_gpu::MaskShape>,
    states: Vec<LampState>,
}

fn lamps() -> Lamps {
    let file = Arc::new(photometry::synth::high_beam());
    let window = |h: f64, v: f64| HvWindow::new([-h, h], [-v, v]).unwrap();
    let models = [
        AdaptiveModel::pixel(
            PixelBase::UniformCd(20_000.0),
            PixelGrid::new(window(7.0, 3.5), 64, 32, PixelFilter::Nearest).unwrap(),
        )
        .unwrap(),
        AdaptiveModel::pixel(
            PixelBase::Distribution(file.clone()),
            PixelGrid::new(window(8.0, 4.0), 32, 16, PixelFilter::Bilinear).unwrap(),
        )
        .unwrap(),
        matrix(&file, 12, 2),
    ];
    let gpu: Vec<GpuAdaptive> = models
        .iter()
        .map(|m| GpuAdaptive::from_model(m).unwrap())
        .collect();
    // the file once (both lamps on it share the profile), then the uniform base
    assert!(Arc::ptr_eq(&gpu[1].base, &gpu[2].base));
    let profiles = vec![(*gpu[1].base).clone(), (*gpu[0].base).clone()];
    let mut states = vec![
        lamp(DVec3::new(0.0, 0.7, 0.65), 2.0, 3.0, 1, 1.0),
        lamp(DVec3::new(0.0, -0.7, 0.65), -3.0, 2.5, 0, 0.8),
        lamp(DVec3::new(0.0, 0.0, 0.7), 0.0, 2.0, 0, 1.0),
    ];
    for (k, s) in states.iter_mut().enumerate() {
        s.mask = Some(k);
    }
    Lamps {
        models: models.iter().map(|m| m.sampler()).collect(),
        profiles,
        masks: gpu.into_iter().map(|g| g.mask).collect(),
        states,
    }
}

/// E at `p` (normal `n`) from every lamp under `commands`, evaluated on the CPU model.
fn cpu_e(l: &Lamps, commands: &[AdaptiveState], p: DVec3, n: DVec3) -> f64 {
    let mut e = 0.0;
    for ((s, model), command) in l.states.iter().zip(&l.models).zip(commands) {
        let v = p - s.world_from_lamp.translation;
        let r2 = v.length_squared();
        let cos_a = -n.dot(v) / r2.sqrt();
        if cos_a <= 0.0 {
            continue;
        }
        let d = s.world_from_lamp.matrix3.inverse() * v;
        e += s.scale * model.intensity_cd(command, d) * cos_a / r2;
    }
    e
}

/// One frame's comparison: median and p99 of the relative difference over pixels the CPU lights
/// with ≥ 1 lx, and the pixel count; the pixels the GPU lights with ≥ 1 lx where the CPU gives
/// under half as much.
type FrameCheck = ((f64, f64, usize), usize);

/// [`FrameCheck`] per frame (two frames, commands changed between them).
fn check(variant: Variant) -> Option<Vec<FrameCheck>> {
    let ctx = test_context()?;
    let l = lamps();
    let cfg = RenderConfig {
        width: 320,
        height: 180,
        variant,
        shadows: false,
        ..Default::default()
    };
    let tris = ground(-5.0, 300.0, 60.0, 0);
    let mut r = Renderer::with_masks(
        &ctx,
        cfg,
        &tris,
        &[GpuMaterial::lambert(0.5)],
        &l.profiles,
        &l.masks,
        l.states.len(),
    )
    .unwrap();
    r.set_camera(driver_camera());
    r.set_lamps(&l.states).unwrap();
    let frames = [
        vec![
            checkerboard(64, 32, 4, 0),
            stripes(32, 16, 4, 0.2),
            AdaptiveState::Levels((0..24).map(|k| [1.0, 0.0, 0.3][k % 3]).collect()),
        ],
        vec![
            checkerboard(64, 32, 4, 1),
            stripes(32, 16, 2, 0.0),
            AdaptiveState::Levels((0..24).map(|k| [0.0, 1.0, 0.6, 1.0][k % 4]).collect()),
        ],
    ];
    let mut out = Vec::new();
    for commands in &frames {
        for (k, c) in commands.iter().enumerate() {
            r.set_adaptive_state(k, c).unwrap();
        }
        let img = r.render_and_read().unwrap();
        let full: Vec<AdaptiveState> = l.models.iter().map(|m| m.model().full_state()).collect();
        let (mut pairs, mut spurious, mut shaped) = (Vec::new(), 0, 0);
        for (i, p, n) in surface_pixels(&img) {
            let e = cpu_e(&l, commands, p, n);
            let g = img.illuminance_lx[i] as f64;
            if e >= 1.0 {
                pairs.push((g, e));
                // the commands matter here: the lamps fully on give another E
                if (cpu_e(&l, &full, p, n) - e).abs() > 0.1 * e {
                    shaped += 1;
                }
            }
            if g >= 1.0 && e < 0.5 * g {
                spurious += 1;
            }
        }
        let s = rel_stats(&pairs);
        eprintln!(
            "adaptive {}: median {:.2e} p99 {:.2e} over {} px ({shaped} shaped by the commands), \
             {spurious} px lit on the GPU only",
            variant.name(),
            s.0,
            s.1,
            s.2
        );
        assert!(
            shaped > s.2 / 5,
            "only {shaped} of {} px depend on the commands",
            s.2
        );
        out.push((s, spurious));
    }
    Some(out)
}

#[test]
fn direct_adaptive_lamps_match_the_cpu_model() {
    let Some(frames) = check(Variant::Direct) else {
        return;
    };
    for ((med, p99, n), spurious) in frames {
        assert!(n > 3000, "{n}");
        assert!(med < 1e-4 && p99 < 2e-3, "median {med} p99 {p99}");
        assert!(spurious <= n / 1000, "{spurious} of {n}");
    }
}

#[test]
fn map2d_adaptive_lamps_match_the_cpu_model() {
    let Some(frames) = check(Variant::Map2d) else {
        return;
    };
    for ((med, p99, n), spurious) in frames {
        assert!(n > 3000, "{n}");
        assert!(med < 0.01 && p99 < 0.05, "median {med} p99 {p99}");
        assert!(spurious <= n / 1000, "{spurious} of {n}");
    }
}

#[test]
fn volume3d_adaptive_lamps_match_the_cpu_model() {
    let Some(frames) = check(Variant::Volume3d) else {
        return;
    };
    for ((med, p99, n), spurious) in frames {
        assert!(n > 3000, "{n}");
        assert!(med < 0.01 && p99 < 0.05, "median {med} p99 {p99}");
        assert!(spurious <= n / 1000, "{spurious} of {n}");
    }
}

/// A command of the wrong kind or size, and a mask index past the renderer's, are errors.
#[test]
fn commands_that_do_not_fit_are_refused() {
    let Some(ctx) = test_context() else { return };
    let l = lamps();
    let mut r = Renderer::with_masks(
        &ctx,
        RenderConfig {
            width: 16,
            height: 16,
            ..Default::default()
        },
        &[],
        &[GpuMaterial::lambert(0.5)],
        &l.profiles,
        &l.masks,
        l.states.len(),
    )
    .unwrap();
    assert!(r.set_adaptive_state(0, &checkerboard(64, 32, 4, 0)).is_ok());
    assert!(
        r.set_adaptive_state(0, &checkerboard(32, 32, 4, 0))
            .is_err()
    );
    assert!(
        r.set_adaptive_state(2, &checkerboard(64, 32, 4, 0))
            .is_err()
    );
    assert!(
        r.set_adaptive_state(3, &AdaptiveState::Levels(vec![1.0; 24]))
            .is_err()
    );
    let mut states = l.states.clone();
    states[0].mask = Some(3);
    let e = r.set_lamps(&states).unwrap_err().to_string();
    assert!(e.contains("mask index 3"), "{e}");
}
