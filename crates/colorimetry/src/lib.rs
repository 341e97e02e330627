//! # colorimetry — spectra, CIE 1931 colorimetry, RGB colour spaces and display mapping
//!
//! This crate owns everything between a physical spectrum and a pixel:
//!
//! | module | owns |
//! |---|---|
//! | [`spectrum`] | [`SampledSpectrum`] (CSV `wavelength_nm,value`), Planck's law, CIE 1931 2° CMFs, spectrum → XYZ, luminous efficacy |
//! | [`chroma`] | XYZ ↔ xyY, CIE 1960 uv, CIE 1976 u′v′, CCT → xy (Planck by integration, Kang 2002, CIE daylight), xy → CCT + Duv, McCamy |
//! | [`space`] | [`RgbSpace`] (primaries + white → normalised primary matrix), transfer functions, Bradford adaptation |
//! | [`lamp`] | [`lamp::LampColor`] and [`lamp::working_rgb`]: lamp colour as linear RGB with luminance Y = 1 |
//! | [`display`] | [`display::DisplayMapping`] (exposure, brightness range, tone curve, colour scaling, output space), [`display::FalseColor`], the WGSL mirror [`display::DISPLAY_WGSL`] |
//! | [`image_io`] | 8/16-bit PNG and OpenEXR (`Y` float channel, optional linear `R`,`G`,`B`) writers (atomic) and readers |
//! | [`data`] | the embedded CIE tables (see `data/PROVENANCE.md`) |
//!
//! ## Contract used by other crates
//!
//! * `RgbSpace::by_name("srgb" | "rec709" | "rec2020" | "display-p3" | "dci-p3" | "adobe-rgb" | "cie-rgb" | "acescg")`,
//!   then [`RgbSpace::xyz_from_rgb`] / [`RgbSpace::rgb_from_xyz`] (f64 3×3, row-major, `v' = M · v`) and
//!   [`RgbSpace::encode`] / [`RgbSpace::decode`] (the space's transfer function).
//! * `lamp::working_rgb(&LampColor, &RgbSpace) -> [f64; 3]`: linear RGB whose luminance
//!   `Y = xyz_from_rgb[1] · rgb` is exactly 1, so a lamp's colour never changes its lux.
//! * `display::DisplayMapping::map_rgb([f32; 3]) -> [f32; 3]` (scene-linear cd/m² or lx in the working space →
//!   display-encoded 0..1) and [`display::DisplayMapping::map_image_rgb8`] for a whole frame;
//!   [`display::DisplayMapping::to_gpu`] gives the `#[repr(C)]` [`display::DisplayParamsGpu`] for
//!   `nd_display_map` in [`display::DISPLAY_WGSL`].
//! * `display::FalseColor::map(value) -> [u8; 3]` and [`display::FalseColor::legend`].
//! * `image_io::{write_png8, write_png16, write_exr}` and readers.
//!
//! ## Example
//!
//! ```
//! use colorimetry::RgbSpace;
//! use colorimetry::display::{BrightnessScale, DisplayMapping, DisplaySettings, Exposure, ToneCurve};
//! use colorimetry::lamp::{LampColor, working_rgb};
//!
//! // A 3200 K halogen lamp in the renderer's working space (luminance 1: multiply by lux or cd/m²).
//! let srgb = RgbSpace::by_name("srgb").unwrap();
//! let lamp = working_rgb(&LampColor::Blackbody { kelvin: 3200.0 }, &srgb);
//! assert!((srgb.luminance_weights().iter().zip(lamp).map(|(w, c)| w * c).sum::<f64>() - 1.0).abs() < 1e-12);
//!
//! // Show 0.1–100 cd/m² logarithmically with a filmic curve on an sRGB display.
//! let display = DisplayMapping::new(DisplaySettings {
//!     exposure: Exposure::Range { min: 0.1, max: 100.0, scale: BrightnessScale::Log },
//!     tone_curve: ToneCurve::AcesFilmic { white: 1.0 },
//!     ..DisplaySettings::default()
//! })
//! .unwrap();
//! let pixel = display.map_rgb(lamp.map(|c| (c * 5.0) as f32)); // a surface at 5 cd/m²
//! assert!(pixel[0] > pixel[2]);
//! // The same mapping on the GPU: prepend `DISPLAY_WGSL` to the shader and bind `display.to_gpu()`
//! // (bytemuck::bytes_of) as `var<uniform> params: DisplayParams;`, then call `nd_display_map(rgb, params)`.
//! let _bytes: &[u8] = bytemuck::bytes_of(&display.to_gpu());
//! ```
//!
//! ## Symbols
//!
//! | symbol | name in code | unit |
//! |---|---|---|
//! | λ | `wavelength_nm` / `wavelength_m` | nm / m |
//! | T, CCT | `kelvin`, `cct_k` | K |
//! | L_λ | `planck_spectral_radiance` | W·sr⁻¹·m⁻²·m⁻¹ |
//! | x̄, ȳ, z̄ | `xbar`, `ybar`, `zbar` | 1 |
//! | X, Y, Z | `xyz` | relative (Y = 1 for a white) or physical |
//! | K_m | [`spectrum::KM_LM_PER_W`] | lm/W |
//! | L_v | `luminance_cd_m2` | cd/m² |
//! | E_v | `illuminance_lx` | lx |

#![warn(missing_docs)]
// `!(x > 0.0)` and `.max(0.0).min(1.0)` are deliberate: both send NaN to the safe side, which `x <= 0.0` and
// `clamp` do not.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::manual_clamp)]

pub mod chroma;
pub mod data;
pub mod display;
pub mod image_io;
pub mod lamp;
pub mod math;
pub mod report;
pub mod space;
pub mod spectrum;

mod font;

pub use space::{RgbSpace, TransferFunction};
pub use spectrum::SampledSpectrum;

/// Errors of this crate, grouped by fault.
#[derive(Debug, thiserror::Error)]
pub enum ColorError {
    /// A text file (spectrum CSV) could not be parsed: `source` names the file, `line` and `column` are 1-based.
    #[error("{source_name}:{line}:{column}: {message}")]
    Syntax {
        /// The file name (or a description of the text's origin).
        source_name: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (character) where the offending field starts.
        column: usize,
        /// What was found and what was expected.
        message: String,
    },
    /// A value is outside the domain of a function (e.g. a CCT outside a fit's validity range).
    #[error("{0}")]
    Invalid(String),
    /// Reading or writing a file failed (or the path names an input, a device, …).
    #[error(transparent)]
    File(#[from] user_files::FileError),
    /// An image could not be encoded or decoded.
    #[error("{path}: {message}")]
    Image {
        /// The file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// Result alias for this crate.
pub type Result<T> = std::result::Result<T, ColorError>;
