//! The WGSL modules, assembled from one prelude and the `.wgsl` files that stand beside the Rust
//! that feeds them. The prelude holds every record and shared constant, generated from Rust
//! (`records`, `wgsl_layout`); each pass adds its bindings, generated from its binding list
//! (`bindings`). WGSL declarations may come in any order, so a module is a concatenation: there
//! are no markers to splice at.

use crate::bindings;
use crate::map::MapSpec;

pub const GBUFFER_WGSL: &str = include_str!("gbuffer.wgsl");
pub const SHADOW_PASS_WGSL: &str = include_str!("shadow_pass.wgsl");
pub const SHADOW_LOOKUP_WGSL: &str = include_str!("shadow_lookup.wgsl");
pub const LAMP_LOOKUP_WGSL: &str = include_str!("lamp_lookup.wgsl");
pub const LIGHTING_WGSL: &str = include_str!("lighting.wgsl");
pub const MATERIALS_WGSL: &str = include_str!("materials.wgsl");
pub const FULLSCREEN_WGSL: &str = include_str!("fullscreen.wgsl");
pub const CEILING_WGSL: &str = include_str!("ceiling.wgsl");
pub const MASK_WGSL: &str = include_str!("mask.wgsl");

/// For shader development: with `NIGHTDRIVE_WGSL_DIR` set (for example to this crate's `src`),
/// the files are read from that folder at run time instead of the copies compiled in.
fn source(name: &str, built_in: &str) -> String {
    if let Some(dir) = std::env::var_os("NIGHTDRIVE_WGSL_DIR")
        && let Ok(text) = std::fs::read_to_string(std::path::Path::new(&dir).join(name))
    {
        return text;
    }
    built_in.to_string()
}

/// The shared constants and the given record structs (generated from Rust).
fn prelude(structs: String) -> String {
    let constants: String = crate::records::wgsl_constants()
        .iter()
        .map(|c| c.declaration())
        .collect();
    format!(
        "// Generated from render-gpu records.rs: shared constants and records.\n{constants}\n{structs}"
    )
}

/// The G-buffer module (gbuffer.wgsl and the full-screen triangle).
pub fn gbuffer_source() -> String {
    [
        prelude(crate::records::gbuffer_structs()),
        bindings::wgsl(&crate::gbuffer::bindings()),
        source("gbuffer.wgsl", GBUFFER_WGSL),
        source("fullscreen.wgsl", FULLSCREEN_WGSL),
    ]
    .join("\n")
}

/// The bare reference pass of `bench --ceiling` (ceiling.wgsl) for `lamps` lamps.
pub fn ceiling_source(lamps: usize) -> String {
    [
        prelude(crate::records::ceiling_structs()),
        bindings::wgsl(&crate::ceiling::bindings(lamps)),
        source("ceiling.wgsl", CEILING_WGSL),
    ]
    .join("\n")
}

/// The shadow-pass module.
pub fn shadow_source() -> String {
    [
        prelude(crate::records::shadow_structs()),
        bindings::wgsl(&crate::shadow_pass::bindings()),
        source("shadow_pass.wgsl", SHADOW_PASS_WGSL),
    ]
    .join("\n")
}

/// Where the lighting pass reads the lamps from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LampBinding {
    /// A uniform buffer of exactly this many lamps: loads of one lamp's data are the same for
    /// every pixel, which GPUs serve from a constant cache and a software rasteriser as scalar
    /// loads, where a storage buffer costs it a gather per pixel (measured effect:
    /// docs/performance.md).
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
}

/// The lighting module: the lamp lookup (with the map parameterisation of `map`), lamp masks,
/// shadow
/// lookup, material port, display mapping (colorimetry), the pass and the full-screen triangle.
/// The variant is a pipeline constant (`VARIANT`).
pub fn lighting_source(map: &MapSpec, lamps: LampBinding) -> String {
    [
        prelude(crate::records::lighting_structs()),
        bindings::wgsl(&crate::lighting::bindings(lamps)),
        crate::map::wgsl(map),
        source("lamp_lookup.wgsl", LAMP_LOOKUP_WGSL),
        source("mask.wgsl", MASK_WGSL),
        source("shadow_lookup.wgsl", SHADOW_LOOKUP_WGSL),
        source("materials.wgsl", MATERIALS_WGSL),
        colorimetry::display::DISPLAY_WGSL.to_string(),
        source("lighting.wgsl", LIGHTING_WGSL),
        source("fullscreen.wgsl", FULLSCREEN_WGSL),
    ]
    .join("\n")
}

pub(crate) fn module(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// A pipeline layout of one bind group.
pub(crate) fn pipeline_layout(
    device: &wgpu::Device,
    group: &wgpu::BindGroupLayout,
) -> wgpu::PipelineLayout {
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: None,
        bind_group_layouts: &[Some(group)],
        immediate_size: 0,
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
        ("ceiling", ceiling_source(8)),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(src: &str) -> naga::Module {
        naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)))
    }

    /// naga lays the generated WGSL structs out by WGSL's alignment rules; every member must sit
    /// at the offset Rust gives it, and the struct must be as large as the Rust one (so arrays of
    /// records have the same stride).
    #[test]
    fn generated_records_have_the_rust_layout() {
        let modules: Vec<naga::Module> = all_sources().iter().map(|(_, s)| parse(s)).collect();
        for (name, rust_size, fields) in crate::records::all_records() {
            let (module, handle, ty) = modules
                .iter()
                .find_map(|m| {
                    m.types
                        .iter()
                        .find(|(_, t)| t.name.as_deref() == Some(name))
                        .map(|(h, t)| (m, h, t))
                })
                .unwrap_or_else(|| panic!("struct {name} is in no module"));
            let mut layouter = naga::proc::Layouter::default();
            layouter.update(module.to_ctx()).expect("layout");
            let naga::TypeInner::Struct { members, span } = &ty.inner else {
                panic!("{name} is not a struct");
            };
            let wgsl: Vec<_> = fields.iter().filter(|f| !f.is_padding()).collect();
            assert_eq!(members.len(), wgsl.len(), "{name}: member count");
            for (m, f) in members.iter().zip(&wgsl) {
                assert_eq!(m.name.as_deref(), Some(f.name), "{name}: member order");
                assert_eq!(
                    m.offset as usize, f.offset,
                    "{name}.{}: WGSL offset {} but Rust offset {}",
                    f.name, m.offset, f.offset
                );
            }
            assert_eq!(
                *span as usize, rust_size,
                "{name}: WGSL size {span}, Rust {rust_size}"
            );
            assert_eq!(
                layouter[handle].size as usize, rust_size,
                "{name}: layout size"
            );
        }
    }

    /// Every record member is read by some shader: a field the renderer writes and no shader
    /// reads is derivable state or a leftover.
    #[test]
    fn every_record_member_is_read_by_a_shader() {
        let bodies = [
            GBUFFER_WGSL,
            SHADOW_PASS_WGSL,
            SHADOW_LOOKUP_WGSL,
            LAMP_LOOKUP_WGSL,
            MASK_WGSL,
            LIGHTING_WGSL,
            MATERIALS_WGSL,
            CEILING_WGSL,
            colorimetry::display::DISPLAY_WGSL,
        ]
        .concat();
        for (name, _, fields) in crate::records::all_records() {
            for f in fields.iter().filter(|f| !f.is_padding()) {
                assert!(
                    bodies.contains(&format!(".{}", f.name)),
                    "{name}.{} is never read by a shader",
                    f.name
                );
            }
        }
    }

    /// Every generated constant is used by some shader.
    #[test]
    fn every_generated_constant_is_used() {
        let bodies = [
            GBUFFER_WGSL,
            SHADOW_PASS_WGSL,
            SHADOW_LOOKUP_WGSL,
            LAMP_LOOKUP_WGSL,
            MASK_WGSL,
            LIGHTING_WGSL,
            MATERIALS_WGSL,
        ]
        .concat();
        for c in crate::records::wgsl_constants() {
            assert!(bodies.contains(c.name()), "{} is never used", c.name());
        }
    }
}
