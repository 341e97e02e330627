//! Adaptive driving beam (ADB): the glare-free high-beam control law ([`law`]) and the FMVSS 108
//! ADB virtual track test ([`track`]), with the rounding rule the test scores by ([`round`]) and a
//! built-in synthetic matrix-headlamp vehicle ([`synthetic`]).
//!
//! The law works on lamps as `photometry::adaptive` models them (segments or pixels over
//! automotive H-V windows of the lamp's photometric frame, `docs/conventions.md` §4); the track
//! test poses a `scene` vehicle and measures illuminance with `photometry::illuminance`. What the
//! test takes from which source, and how sure each figure is, is in `docs/adb.md`.

#![forbid(unsafe_code)]

pub mod law;
pub mod round;
pub mod synthetic;
pub mod track;
