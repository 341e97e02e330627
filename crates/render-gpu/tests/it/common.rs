//! Small scenes built in code, and error statistics.
#![allow(dead_code)]

use glam::{DAffine3, DMat3, DVec3};
use photometry::{IntensityDistribution, PhotometricType, Symmetry};
use render_gpu::{Camera, LampState, Triangle};

/// A synthetic low-beam-like Type A distribution: smooth hot spot below H-V, a sharp cut-off
/// (intensity falls to 2 % over 0.5° above V = 0 on the left, 15° kink on the right),
/// zero outside H ±40°, V −25…+10.
pub fn low_beam(peak_cd: f64) -> IntensityDistribution {
    let h: Vec<f64> = (-40..=40).map(|x| x as f64).collect();
    let v: Vec<f64> = (-50..=20).map(|x| x as f64 * 0.5).collect();
    let mut cd = Vec::new();
    for &hh in &h {
        for &vv in &v {
            let cut = if hh < 0.0 {
                -0.57
            } else {
                -0.57 + hh.min(10.0) * 0.27
            };
            let body = (-(hh / 12.0).powi(2) - ((vv + 1.5) / 4.0).powi(2)).exp();
            let above = if vv > cut { 0.02 } else { 1.0 };
            let edge = if hh.abs() >= 40.0 || vv <= -25.0 || vv >= 10.0 {
                0.0
            } else {
                1.0
            };
            cd.push(peak_cd * body * above * edge);
        }
    }
    IntensityDistribution::new(PhotometricType::A, h, v, cd, Symmetry::None).unwrap()
}

/// A Type C distribution with a cosine-like lobe toward the nadir (street-light-like), full circle.
pub fn type_c_lobe(peak_cd: f64) -> IntensityDistribution {
    let c: Vec<f64> = (0..=24).map(|x| x as f64 * 15.0).collect();
    let g: Vec<f64> = (0..=36).map(|x| x as f64 * 5.0).collect();
    let mut cd = Vec::new();
    for &cc in &c {
        for &gg in &g {
            let lobe = (gg.to_radians().cos()).max(0.0).powf(1.5);
            cd.push(peak_cd * lobe * (1.0 + 0.3 * cc.to_radians().cos()));
        }
    }
    IntensityDistribution::new(PhotometricType::C, c, g, cd, Symmetry::None).unwrap()
}

pub fn quad(a: DVec3, b: DVec3, c: DVec3, d: DVec3, m: u32) -> [Triangle; 2] {
    [
        Triangle {
            v: [a, b, c],
            material: m,
            normals: None,
            vehicle: None,
        },
        Triangle {
            v: [a, c, d],
            material: m,
            normals: None,
            vehicle: None,
        },
    ]
}

/// Ground plane z = 0 over x ∈ [x0, x1], y ∈ [−w, w].
pub fn ground(x0: f64, x1: f64, w: f64, m: u32) -> Vec<Triangle> {
    quad(
        DVec3::new(x0, -w, 0.0),
        DVec3::new(x1, -w, 0.0),
        DVec3::new(x1, w, 0.0),
        DVec3::new(x0, w, 0.0),
        m,
    )
    .to_vec()
}

/// Axis-aligned box.
pub fn boxed(min: DVec3, max: DVec3, m: u32) -> Vec<Triangle> {
    let p = |x: bool, y: bool, z: bool| {
        DVec3::new(
            if x { max.x } else { min.x },
            if y { max.y } else { min.y },
            if z { max.z } else { min.z },
        )
    };
    let mut t = Vec::new();
    let faces = [
        [
            p(false, false, false),
            p(true, false, false),
            p(true, true, false),
            p(false, true, false),
        ],
        [
            p(false, false, true),
            p(true, false, true),
            p(true, true, true),
            p(false, true, true),
        ],
        [
            p(false, false, false),
            p(true, false, false),
            p(true, false, true),
            p(false, false, true),
        ],
        [
            p(false, true, false),
            p(true, true, false),
            p(true, true, true),
            p(false, true, true),
        ],
        [
            p(false, false, false),
            p(false, true, false),
            p(false, true, true),
            p(false, false, true),
        ],
        [
            p(true, false, false),
            p(true, true, false),
            p(true, true, true),
            p(true, false, true),
        ],
    ];
    for f in faces {
        t.extend(quad(f[0], f[1], f[2], f[3], m));
    }
    t
}

/// Lamp at `pos`, aimed with yaw/pitch (degrees, ISO 8855: positive pitch = down).
pub fn lamp(pos: DVec3, yaw_deg: f64, pitch_deg: f64, profile: usize, scale: f64) -> LampState {
    let r = DMat3::from_rotation_z(yaw_deg.to_radians())
        * DMat3::from_rotation_y(pitch_deg.to_radians());
    LampState {
        world_from_lamp: DAffine3::from_mat3_translation(r, pos),
        profile,
        rgb: [1.0; 3],
        scale,
        vehicle: None,
        mask: None,
    }
}

pub fn driver_camera() -> Camera {
    Camera::look(
        DVec3::new(-1.0, 0.0, 1.2),
        DVec3::new(1.0, 0.0, -0.06),
        DVec3::Z,
        40.0,
        320,
        180,
    )
}

/// Median and 99th percentile of |a − b| / b over the pairs.
pub fn rel_stats(pairs: &[(f64, f64)]) -> (f64, f64, usize) {
    let mut r: Vec<f64> = pairs.iter().map(|&(a, b)| ((a - b) / b).abs()).collect();
    r.sort_by(|a, b| a.partial_cmp(b).unwrap());
    if r.is_empty() {
        return (f64::NAN, f64::NAN, 0);
    }
    let q = |p: f64| r[((r.len() - 1) as f64 * p).round() as usize];
    (q(0.5), q(0.99), r.len())
}

/// The surface pixels of a read-back frame (background pixels have a NaN position): pixel index,
/// world position (m) and the normal, both as f64.
pub fn surface_pixels(
    img: &render_gpu::FrameImages,
) -> impl Iterator<Item = (usize, DVec3, DVec3)> + '_ {
    let f = |v: [f32; 3]| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64);
    (0..img.position_m.len())
        .filter(|&i| !img.position_m[i][0].is_nan())
        .map(move |i| (i, f(img.position_m[i]), f(img.normal[i])))
}
