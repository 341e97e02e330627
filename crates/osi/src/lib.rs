//! ASAM OSI input for nightdrive: ground truth from a driving simulator onto the scene.
//!
//! **OSI version followed: 3.8.0** (open-simulation-interface v3.8.0, as the `osi-python`
//! 3.8.0 bindings; [`messages::OSI_VERSION`]). The fields read exist unchanged since OSI 3.0,
//! so messages of any 3.x sender decode; unknown fields are skipped.
//!
//! - [`messages`]: `GroundTruth`, `SensorView`, `MovingObject` and the common messages, as
//!   `prost` structs written from the OSI `.proto` files (only the fields nightdrive reads);
//! - [`frames`]: OSI's bounding-box-centre object frame onto nightdrive's vehicle frame
//!   (`docs/conventions.md`, "ASAM OSI frames");
//! - [`lights`]: `LightState` onto the scene's lamp switching groups;
//! - [`ext`]: nightdrive's versioned extension messages (lamp intensity, aim, on/off, segment
//!   levels in; photometer illuminance out);
//! - [`mapping`]: OSI ids onto scene vehicles, and whole messages onto the state types of
//!   `sim_link::receiver`, so `serve` applies OSI and its own protocol alike;
//! - [`framing`]: one message per UDP datagram, esmini's chunked UDP, length-prefixed TCP,
//!   with bounded reassembly;
//! - [`net`]: non-blocking UDP and TCP listeners that feed a [`mapping::Mapper`].
//!
//! `docs/coupling.md` describes the whole for a simulator engineer.

#![forbid(unsafe_code)]

pub mod ext;
pub mod frames;
pub mod framing;
pub mod lights;
pub mod mapping;
pub mod messages;
pub mod net;

pub use mapping::{
    IdMapping, LampGroups, Mapper, MapperConfig, OsiCounters, OsiDropReason, OsiMessageKind, Update,
};
