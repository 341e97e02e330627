//! nightdrive's real-time renderer on wgpu (headless here; the window builds on it).
//!
//! Deferred pipeline per frame ([`Renderer::render`]):
//! 1. one depth map per lamp cluster — the lit lamps of one housing, within
//!    `RenderConfig::shadow_cluster_m` (0.25 m) of each other — rendered from the members'
//!    centroid (reversed infinite perspective, fitted to where their distributions are non-zero;
//!    [`shadow`], with the error bound at shadow edges);
//! 2. G-buffer: world position and camera-facing normal in `Rgba32Float`, material id;
//! 3. lighting + display in one full-screen pass: per pixel and lamp `E = I(d)·cos α / r²`
//!    (thesis eq. 9) times the shadow-map visibility (2×2 PCF), luminance with the port of
//!    `scene::material` (materials.wgsl), then the display mapping. Outputs: E in `R32Float` (lx),
//!    luminance in `Rgba32Float` (linear RGB cd/m² + Y), display in `Rgba8Unorm` (written through
//!    an `Rgba8UnormSrgb` view when the transfer is sRGB, so the target does the encode).
//!
//! Lighting variants ([`Variant`]): `direct` (bilinear in the file's own grid from storage
//! buffers; exact), `map2d` (candela maps over square-root-warped H-V angles, [`map`]), `volume3d`
//! (I/r² over (map s, map t, ln r), bounded distance range). Maps and volume slices are stored as
//! 2×2 footprints in `Rgba32Float` (each texel with its right, lower and diagonal neighbours), so
//! the f32-weighted bilinear lookup is one load (four times the memory of one channel;
//! [`MemoryReport::light_data`] counts it).
//!
//! What keeps the lighting pass fast (measured with `nightdrive bench` on the software driver,
//! where it mattered 2×; the same choices cost nothing on hardware):
//! - lamps live in a uniform buffer when they fit (`shaders::LampBinding`; ~370 lamps in the
//!   64 KiB default), so a lamp's data is one load for all pixels, not a gather per pixel;
//! - every per-frame constant choice is a pipeline constant — display mode, tone curve, transfer
//!   function, false-colour scale and map, shadows on/off, which material terms any material of
//!   the scene uses — so branches not taken are compiled out (a software rasteriser runs both
//!   sides of every branch); one pipeline pair per display setting, created when first used;
//! - the full-screen pass is split by the G-buffer depth into surface and background pixels, so
//!   the lamp loop never runs for the sky;
//! - lamps of one cluster share a shadow map (2 maps instead of 8 for two housings) and, in
//!   groups of 1/2/4/8 lamps (a pipeline constant, [`shadow::lamp_group`]), one shadow lookup;
//! - candela maps are square-root warped, so road pixels below the cut-off find neighbouring
//!   pixels' texels in cache ([`map`]);
//! - no colour clears: the G-buffer marks its background with a depth-1 full-screen triangle
//!   (depth test Equal), and the lighting pass's two pipelines write every pixel;
//! - a candela-map texel holds its whole 2×2 footprint, so a lookup is one load (map2d lighting
//!   7–12 % faster than two pair loads, volume3d 12–17 %);
//! - `direct` finds its cell through a bin table per angle axis instead of bisection (same cell,
//!   tested against the bisection; lighting 16 % faster).

pub mod bench;
pub mod context;
pub mod headless;
pub mod map;
pub mod materials;
pub mod readback;
pub mod renderer;
pub mod sample;
pub mod scene_input;
pub mod shaders;
pub mod shadow;

pub use context::{GpuContext, test_context};
pub use map::MapSpec;
pub use materials::GpuMaterial;
pub use renderer::{
    Camera, DisplaySettings, FrameImages, LampState, MAX_MOVING_VEHICLES, MemoryReport, PassTimes,
    PixelReading, RenderConfig, Renderer, Triangle,
};
pub use scene_input::{SceneInput, from_scene};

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

impl std::str::FromStr for Variant {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Variant::parse(s).ok_or_else(|| {
            format!("unknown lighting variant {s:?} (expected map2d, volume3d or direct)")
        })
    }
}

impl std::fmt::Display for Variant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
