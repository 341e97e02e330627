//! Materials in the layout the lighting shader reads (`shaders/materials.wgsl`).

use bytemuck::{Pod, Zeroable};

/// `p0 = (ρ_d, F0, a, R_L)`, `p1 = (R_A, α_ref, α_w, cos β_ref)`, `p2 = (m, emitted L, lens lamp,
/// 0)`, `tint = (rgb, 0)`, `emission = (rgb, 0)`; units as in `scene::material`. `lens lamp` is
/// the lamp index + 1 of a lamp lens (`scene::Material::emission_lamp`, 0 for none): the renderer
/// reads it once and rewrites `emitted L` each frame as the base luminance × the lamp's scale; the
/// shader does not read it.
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
    /// The lamp a lens material follows (`p2.z − 1`), None for other materials.
    pub fn lens_lamp(&self) -> Option<usize> {
        (self.p2[2] >= 1.0).then(|| self.p2[2] as usize - 1)
    }

    /// Byte offset of `emitted L` (`p2.y`) in one record.
    pub const EMITTED_OFFSET: u64 = 36;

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
                m.emission_lamp.map_or(0.0, |k| (k + 1) as f32),
                0.0,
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
