//! Lighting analysis for nightdrive: regulation test points and checks, virtual aiming, the 25 m
//! measuring screen, road isolux grids and plots.
//!
//! Angles follow the automotive H-V convention (docs/conventions.md): H plan-view, positive to
//! the right seen from the lamp; V elevation, positive up; degrees at every public boundary.
//!
//! - [`source`]: [`source::HvSource`] (intensity in H-V) and adapters (aim, mirror, scale, pair);
//! - [`regulation`]: the regulation tables (data files in `regulations/`, embedded);
//! - [`check`]: the check engine; [`aim`]: cut-off detection and virtual aiming;
//! - [`screen`]: the flat measuring screen.

#![forbid(unsafe_code)]

pub mod adb_photometry;
pub mod aim;
pub mod check;
pub mod compare;
pub mod glare;
pub mod installation;
pub mod isolux;
pub mod plot;
pub mod regulation;
pub mod report;
pub mod scene_source;
pub mod screen;
pub mod seeing;
pub mod sensitivity;
pub mod source;

pub use check::{AimReport, CheckReport, ItemResult};
pub use regulation::{Regulation, RegulationError};
pub use source::HvSource;
