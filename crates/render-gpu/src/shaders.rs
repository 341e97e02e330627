//! WGSL sources (files beside this module) and how they are assembled.

use crate::map::MapSpec;

pub const GBUFFER_WGSL: &str = include_str!("shaders/gbuffer.wgsl");
pub const SHADOW_WGSL: &str = include_str!("shaders/shadow.wgsl");
pub const LIGHTING_WGSL: &str = include_str!("shaders/lighting.wgsl");
pub const MATERIALS_WGSL: &str = include_str!("shaders/materials.wgsl");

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

pub fn gbuffer_source() -> String {
    source("gbuffer.wgsl", GBUFFER_WGSL)
}

pub fn shadow_source() -> String {
    source("shadow.wgsl", SHADOW_WGSL)
}

/// The lighting pass: lighting.wgsl with the map parameterisation, the material port and the
/// display mapping spliced in at their markers. The variant is a pipeline constant (`VARIANT`).
pub fn lighting_source(map: &MapSpec) -> String {
    source("lighting.wgsl", LIGHTING_WGSL)
        .replace("//MAP_PARAMETERISATION", &crate::map::wgsl(map))
        .replace("//MATERIALS", &source("materials.wgsl", MATERIALS_WGSL))
        .replace("//DISPLAY", colorimetry::display::DISPLAY_WGSL)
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
        ("lighting", lighting_source(&MapSpec::default())),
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
