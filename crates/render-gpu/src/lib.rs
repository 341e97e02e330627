//! nightdrive's real-time renderer on wgpu (headless; a window presents its display target).
//!
//! Deferred pipeline per frame ([`Renderer::render`]), one module per pass with its WGSL beside
//! it:
//! 1. `shadow_pass`: one depth map per lamp cluster — the lit lamps of one housing, within
//!    `RenderConfig::shadow_cluster_m` of each other — rendered from the members' centroid
//!    (reversed infinite perspective fitted to where their distributions are non-zero; [`shadow`]
//!    has the clusters, the projection and the error bound at shadow edges);
//! 2. `gbuffer`: world position and camera-facing normals in `Rgba32Float`, material id;
//! 3. `lighting`: lighting + display in one full-screen pass: per pixel and lamp
//!    `E = I(d)·cos α / r²` times the shadow-map visibility (2×2 PCF), luminance with the port of
//!    `scene::material` (materials.wgsl), then the display mapping. Outputs (`targets`): E in
//!    `R32Float` (lx), luminance in `Rgba32Float` (linear RGB cd/m² + Y), display in `Rgba8Unorm`.
//!
//! Lighting variants ([`Variant`], `light_data`, lamp_lookup.wgsl): `direct` (bilinear in the
//! file's own grid from storage buffers; exact), `map2d` (candela maps over square-root-warped H-V
//! angles, [`map`]), `volume3d` (I/r² over (map s, map t, ln r), bounded distance range).
//! Adaptive lamps (matrix and pixel headlamps) multiply their profile lookup by a transmission
//! mask over an H-V window of the photometric frame ([`mask`]), in every variant.
//!
//! Every record the shaders read is declared once in Rust ([`records`]) and its WGSL struct is
//! generated ([`wgsl_layout`]); binding numbers come from one list per pass (`bindings`). The
//! renderer knows triangles, materials, profiles and lamp states, not scene files: building one
//! from a scene is the `live-scene` crate's job. Measured speeds are in `docs/performance.md`.

#![deny(unsafe_code)]

mod bindings;
mod camera;
pub mod ceiling;
mod config;
pub mod context;
mod gbuffer;
mod geometry;
mod light_data;
mod lighting;
pub mod map;
pub mod mask;
pub mod materials;
pub mod pipeline_cache;
pub mod readback;
pub mod records;
mod renderer;
pub mod shaders;
pub mod shadow;
mod shadow_pass;
mod targets;
mod timing;
mod upload;
pub mod wgsl_layout;

pub use camera::{Camera, FAR_M, NEAR_M};
pub use ceiling::{CeilingLamp, CeilingPass};
pub use config::{DisplaySettings, RenderConfig};
pub use context::{GpuContext, test_context};
pub use geometry::Triangle;
pub use light_data::build_maps;
pub use map::MapSpec;
pub use mask::{GpuAdaptive, MaskShape, SegmentLamp};
pub use materials::GpuMaterial;
pub use records::MAX_MOVING_VEHICLES;
pub use renderer::{LampState, MemoryReport, Renderer};
pub use targets::{FrameImages, PixelReading, Readback};
pub use timing::PassTimes;

/// Which intensity lookup the lighting pass uses (`--lighting`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// 2D candela map per lamp in one texture array (default).
    Map2d,
    /// Precomputed I/r² volume per lamp.
    Volume3d,
    /// Bilinear lookup in the raw angle grid (storage buffer).
    Direct,
}

impl Variant {
    pub const ALL: [Variant; 3] = [Variant::Map2d, Variant::Volume3d, Variant::Direct];

    /// Name as the CLI spells it.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Map2d => "map2d",
            Variant::Volume3d => "volume3d",
            Variant::Direct => "direct",
        }
    }

    /// Parses a CLI name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == s)
    }

    /// Value of the shader's `VARIANT` pipeline constant.
    pub(crate) fn index(self) -> u32 {
        match self {
            Variant::Direct => 0,
            Variant::Map2d => 1,
            Variant::Volume3d => 2,
        }
    }
}

/// Why the GPU renderer cannot run.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found ({0}); install a Vulkan driver (for example mesa-vulkan-drivers) or use the CPU backend"
    )]
    NoAdapter(String),
    #[error("GPU device error: {0}")]
    Device(String),
    #[error("{0}")]
    Config(String),
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
