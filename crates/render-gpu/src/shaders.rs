//! WGSL sources (files beside this module) and how they are assembled.

use crate::map::MapSpec;

pub const GBUFFER_WGSL: &str = include_str!("shaders/gbuffer.wgsl");
pub const SHADOW_WGSL: &str = include_str!("shaders/shadow.wgsl");
pub const LIGHTING_WGSL: &str = include_str!("shaders/lighting.wgsl");
pub const MATERIALS_WGSL: &str = include_str!("shaders/materials.wgsl");
pub const FULLSCREEN_WGSL: &str = include_str!("shaders/fullscreen.wgsl");

/// For shader development: with `NIGHTDRIVE_WGSL_DIR` set, the files are read from that folder
/// at run time instead of the copies compiled in.
fn source(name: &str, built_in: &str) -> String {
    if let Some(dir) = std::env::var_os("NIGHTDRIVE_WGSL_DIR")
        && let Ok(text) = std::fs::read_to_string(std::path::Path::new(&dir).join(name))
    {
        return text;
    }
    built_in.to_string()
}

/// gbuffer.wgsl with the full-screen triangle (fullscreen.wgsl) appended.
pub fn gbuffer_source() -> String {
    source("gbuffer.wgsl", GBUFFER_WGSL) + &source("fullscreen.wgsl", FULLSCREEN_WGSL)
}

pub fn shadow_source() -> String {
    source("shadow.wgsl", SHADOW_WGSL)
}

/// Where the lighting pass reads the lamps from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LampBinding {
    /// A uniform buffer of exactly this many lamps: loads of one lamp's data are the same for
    /// every pixel, which GPUs (and the software driver, several times faster) serve from a
    /// constant cache instead of a gather per pixel.
    Uniform(usize),
    /// A storage buffer of any length, where the lamps do not fit a uniform binding.
    Storage,
}

impl LampBinding {
    /// Uniform when `count` lamps of `lamp_bytes` each fit `max_uniform_bytes`, else storage.
    pub fn for_count(count: usize, lamp_bytes: usize, max_uniform_bytes: u64) -> Self {
        if (count.max(1) * lamp_bytes) as u64 <= max_uniform_bytes {
            Self::Uniform(count.max(1))
        } else {
            Self::Storage
        }
    }

    fn wgsl(self) -> String {
        match self {
            Self::Uniform(n) => {
                format!("@group(0) @binding(1) var<uniform> lamps: array<Lamp, {n}>;")
            }
            Self::Storage => "@group(0) @binding(1) var<storage, read> lamps: array<Lamp>;".into(),
        }
    }
}

/// The lighting pass: lighting.wgsl with the lamp binding, the map parameterisation, the
/// material port and the display mapping spliced in at their markers, and the full-screen
/// triangle (fullscreen.wgsl) appended. The variant is a pipeline constant (`VARIANT`).
pub fn lighting_source(map: &MapSpec, lamps: LampBinding) -> String {
    source("lighting.wgsl", LIGHTING_WGSL)
        .replace("//LAMP_BINDING", &lamps.wgsl())
        .replace("//MAP_PARAMETERISATION", &crate::map::wgsl(map))
        .replace("//MATERIALS", &source("materials.wgsl", MATERIALS_WGSL))
        .replace("//DISPLAY", colorimetry::display::DISPLAY_WGSL)
        + &source("fullscreen.wgsl", FULLSCREEN_WGSL)
}

pub(crate) fn module(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// Every shader source the renderer compiles (for the naga compile check).
pub fn all_sources() -> Vec<(&'static str, String)> {
    vec![
        ("gbuffer", gbuffer_source()),
        ("shadow", shadow_source()),
        (
            "lighting (uniform lamps)",
            lighting_source(&MapSpec::default(), LampBinding::Uniform(8)),
        ),
        (
            "lighting (storage lamps)",
            lighting_source(&MapSpec::default(), LampBinding::Storage),
        ),
    ]
}

#[cfg(test)]
mod tests {
    #[test]
    fn vehicle_transform_arrays_match_the_rust_constant() {
        let decl = format!(
            "moved_from_built: array<mat4x4<f32>, {}>",
            crate::MAX_MOVING_VEHICLES
        );
        let guard = format!("vehicle < {}u", crate::MAX_MOVING_VEHICLES);
        for src in [super::GBUFFER_WGSL, super::SHADOW_WGSL] {
            assert!(src.contains(&decl) && src.contains(&guard));
        }
    }
}
