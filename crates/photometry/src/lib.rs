//! Photometry for nightdrive: IES LM-63 (1986, 1991, 1995, 2002, 2019) and EULUMDAT files.
//!
//! Two phases, as in `docs/conventions.md`:
//! 1. a lossless parse ([`ies::IesFile`], [`ldt::LdtFile`]) that keeps every field, keyword and the
//!    position of every value, and collects [`Warning`]s instead of stopping;
//! 2. a named normalisation into one canonical [`IntensityDistribution`]: absolute candela on the
//!    file's own angle grid, symmetry expanded.
//!
//! On the distribution: symmetry-aware bilinear sampling ([`sample`]), zonal flux ([`flux`]),
//! resampling into GPU-ready candela maps ([`resample`]), Type A/B onto a Type C grid for EULUMDAT
//! ([`type_c`]), and synthetic automotive lamps ([`synth`]).
//! Tilt multiplying factors ([`tilt`]) come with the file and are applied by the scene.

#![forbid(unsafe_code)]

pub mod adaptive;
pub mod distribution;
pub mod error;
mod expand;
pub mod flux;
pub mod frame;
pub mod ies;
pub mod illuminance;
pub mod ldt;
mod lex;
mod load;
pub mod lux_meter;
pub mod resample;
pub mod rotation;
pub mod sample;
pub mod synth;
pub mod tilt;
pub mod type_c;

pub use distribution::{GridError, IntensityDistribution, PhotometricType, Symmetry};
pub use error::{PhotometryError, Pos, SourcePos, Warning};
pub use load::{FileFormat, LampFile, load_file, parse_bytes};
pub use tilt::{LampToLuminaire, TiltTable};
