//! Materials in the layout the lighting shader reads (`shaders/materials.wgsl`).

use bytemuck::{Pod, Zeroable};

/// `p0 = (ρ_d, F0, a, R_L)`, `p1 = (R_A, α_ref, α_w, cos β_ref)`, `p2 = (m, emitted L, lens lamp,
/// lens area)`, `tint = (rgb, 0)`, `emission = (rgb, 0)`; units as in `scene::material`. For a lamp
/// lens (`scene::LampLens`) `lens lamp` is the lamp index + 1 (0 for other materials) and
/// `lens area` its area in m²: the renderer rewrites `emitted L` each frame as `s·I(d)/A` toward
/// the eye and `emission` as the lamp's colour, and the shader divides by `cos θ`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct GpuMaterial {
    pub p0: [f32; 4],
    pub p1: [f32; 4],
    pub p2: [f32; 4],
    pub tint: [f32; 4],
    pub emission: [f32; 4],
}

impl GpuMaterial {
    /// Lambertian, white tint, reflectance `rho`.
    pub fn lambert(rho: f32) -> Self {
        Self {
            p0: [rho, 0.0, 1.0, 0.0],
            p1: [0.0, 0.0, 1.0, 1.0],
            p2: [0.0, 0.0, 0.0, 0.0],
            tint: [1.0, 1.0, 1.0, 0.0],
            emission: [1.0, 1.0, 1.0, 0.0],
        }
    }
}

impl GpuMaterial {
    /// A lamp lens's (lamp index, area m²) (`p2.z − 1`, `p2.w`), None for other materials.
    pub fn lens(&self) -> Option<(usize, f32)> {
        (self.p2[2] >= 1.0).then(|| (self.p2[2] as usize - 1, self.p2[3]))
    }

    /// The GPU record of a scene material (all parameters carried; the shader evaluates the same
    /// formula as `scene::Material::luminance_cd_m2`).
    pub fn from_scene(m: &scene::Material) -> Self {
        let f = |x: f64| x as f32;
        Self {
            p0: [
                f(m.diffuse_reflectance),
                f(m.gloss_f0),
                f(m.gloss_roughness),
                f(m.retro_rl_cd_m2_lx),
            ],
            p1: [
                f(m.retro_ra_cd_lx_m2),
                f(m.retro_observation_ref_rad),
                f(m.retro_observation_width_rad),
                f(m.retro_entrance_ref_rad.cos()),
            ],
            p2: [
                f(m.retro_entrance_exponent),
                f(m.emitted_luminance_cd_m2),
                m.lens.map_or(0.0, |l| (l.lamp + 1) as f32),
                m.lens.map_or(0.0, |l| l.area_m2 as f32),
            ],
            tint: [f(m.tint_rgb[0]), f(m.tint_rgb[1]), f(m.tint_rgb[2]), 0.0],
            emission: [
                f(m.emission_rgb[0]),
                f(m.emission_rgb[1]),
                f(m.emission_rgb[2]),
                0.0,
            ],
        }
    }
}
