//! nightdrive's OSI extension: what OSI has no field for.
//!
//! OSI's `LightState` (`osi_object.proto`) says only whether a light is on. A light model needs
//! more: each lamp's intensity, aim and on/off, an adaptive driving beam's segment levels, and a
//! way back for what it measured. These two messages carry that, written in the manner of OSI's
//! own messages (proto2, `InterfaceVersion version = 1`, `Timestamp timestamp = 2`, OSI's
//! `Identifier` for objects, SI units with radians), so an OSI sender adds them with the same
//! protobuf tool chain. Their interface, as a `.proto` file (package `nightdrive.osi`):
//!
//! ```text
//! message LampCommands {                      // simulator → nightdrive
//!   optional osi3.InterfaceVersion version = 1;   // of this extension: 1.0.0
//!   optional osi3.Timestamp timestamp = 2;
//!   repeated VehicleLamps vehicle = 3;
//!   optional string nightdrive_extension = 15000; // always "nightdrive.osi.LampCommands"
//! }
//! message VehicleLamps {
//!   optional osi3.Identifier id = 1;          // the OSI moving object's id
//!   repeated LampCommand lamp = 2;
//! }
//! message LampCommand {
//!   optional uint32 index = 1;                // the lamp's index in its vehicle's lamp list, or
//!   optional string group = 2;                //   every lamp of a switching group (one of the two)
//!   optional bool on = 3;
//!   optional double intensity_scale = 4;      // 0 … 1, on the lamp's own dim
//!   optional double aim_yaw_rad = 5;          // added to the mounted yaw, positive left, ±π/4
//!   optional double aim_pitch_rad = 6;        // added to the mounted pitch, positive down, ±π/4
//!   repeated float segment_level = 7 [packed = true];  // a matrix lamp's levels, 0 … 1, ≤ 1024
//! }
//! message PhotometerReadings {                // nightdrive → simulator
//!   optional osi3.InterfaceVersion version = 1;
//!   optional osi3.Timestamp timestamp = 2;    // of the ground truth the frame showed
//!   repeated PhotometerReading reading = 3;
//!   optional string nightdrive_extension = 15000; // always "nightdrive.osi.PhotometerReadings"
//! }
//! message PhotometerReading {
//!   optional osi3.Identifier id = 1;          // the photometer's index in the scene
//!   optional string name = 2;
//!   optional osi3.Vector3d position = 3;      // world, m
//!   optional osi3.Vector3d normal = 4;        // world, unit
//!   optional double illuminance_lx = 5;
//! }
//! ```
//!
//! Field 15000 (`nightdrive_extension`) names the message. OSI's own messages do not use it,
//! so a listener that receives OSI ground truth tells an extension message apart by reading
//! that one field ([`extension_name`]); a field set that a message lacks is skipped by any
//! protobuf reader, so an OSI tool that reads these bytes as something else is not confused.
//! The version is [`EXTENSION_VERSION`]; a message of another major version is refused.
//! Fields not set leave the lamp's state as it was (the own protocol's `lamp_state` sets them
//! all).

use crate::messages::{Identifier, InterfaceVersion, Timestamp, Vector3d};

/// The version of the extension described in the module docs.
pub const EXTENSION_VERSION: (u32, u32, u32) = (1, 0, 0);

/// The field number that names an extension message.
pub const EXTENSION_NAME_FIELD: u32 = 15000;
pub const LAMP_COMMANDS_NAME: &str = "nightdrive.osi.LampCommands";
pub const PHOTOMETER_READINGS_NAME: &str = "nightdrive.osi.PhotometerReadings";

/// Most vehicles, lamps per vehicle and segment levels per lamp in one message.
pub const MAX_VEHICLES: usize = 257;
pub const MAX_LAMPS: usize = 256;
pub const MAX_SEGMENTS: usize = 1024;
/// The largest aim offset, as the own protocol's ±45°.
pub const MAX_AIM_RAD: f64 = std::f64::consts::FRAC_PI_4;

#[derive(Clone, PartialEq, prost::Message)]
pub struct LampCommands {
    #[prost(message, optional, tag = "1")]
    pub version: Option<InterfaceVersion>,
    #[prost(message, optional, tag = "2")]
    pub timestamp: Option<Timestamp>,
    #[prost(message, repeated, tag = "3")]
    pub vehicle: Vec<VehicleLamps>,
    #[prost(string, optional, tag = "15000")]
    pub nightdrive_extension: Option<String>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct VehicleLamps {
    #[prost(message, optional, tag = "1")]
    pub id: Option<Identifier>,
    #[prost(message, repeated, tag = "2")]
    pub lamp: Vec<LampCommand>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct LampCommand {
    #[prost(uint32, optional, tag = "1")]
    pub index: Option<u32>,
    #[prost(string, optional, tag = "2")]
    pub group: Option<String>,
    #[prost(bool, optional, tag = "3")]
    pub on: Option<bool>,
    #[prost(double, optional, tag = "4")]
    pub intensity_scale: Option<f64>,
    #[prost(double, optional, tag = "5")]
    pub aim_yaw_rad: Option<f64>,
    #[prost(double, optional, tag = "6")]
    pub aim_pitch_rad: Option<f64>,
    #[prost(float, repeated, packed = "true", tag = "7")]
    pub segment_level: Vec<f32>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct PhotometerReadings {
    #[prost(message, optional, tag = "1")]
    pub version: Option<InterfaceVersion>,
    #[prost(message, optional, tag = "2")]
    pub timestamp: Option<Timestamp>,
    #[prost(message, repeated, tag = "3")]
    pub reading: Vec<PhotometerReading>,
    #[prost(string, optional, tag = "15000")]
    pub nightdrive_extension: Option<String>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct PhotometerReading {
    #[prost(message, optional, tag = "1")]
    pub id: Option<Identifier>,
    #[prost(string, optional, tag = "2")]
    pub name: Option<String>,
    #[prost(message, optional, tag = "3")]
    pub position: Option<Vector3d>,
    #[prost(message, optional, tag = "4")]
    pub normal: Option<Vector3d>,
    #[prost(double, optional, tag = "5")]
    pub illuminance_lx: Option<f64>,
}

/// Only field 15000 of any message: decoding into it skips every other field.
#[derive(Clone, PartialEq, prost::Message)]
struct NameOnly {
    #[prost(string, optional, tag = "15000")]
    nightdrive_extension: Option<String>,
}

/// The extension name a message carries in field 15000, if it is well-formed protobuf and has
/// one.
pub fn extension_name(bytes: &[u8]) -> Option<String> {
    <NameOnly as prost::Message>::decode(bytes)
        .ok()
        .and_then(|n| n.nightdrive_extension)
}

/// Why an extension message was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExtensionError {
    #[error("not protobuf: {0}")]
    Decode(String),
    #[error("field 15000 names {found:?}, not {expected:?}")]
    WrongName {
        expected: &'static str,
        found: Option<String>,
    },
    #[error("extension version {0}.x; this reader knows {major}.x", major = EXTENSION_VERSION.0)]
    UnknownVersion(u32),
    #[error("{0}")]
    InvalidValue(String),
}

impl LampCommands {
    /// An empty message of the current version with its name set (`default()` has neither).
    #[allow(clippy::new_without_default)]
    pub fn new() -> Self {
        Self {
            version: Some(extension_version()),
            timestamp: None,
            vehicle: Vec::new(),
            nightdrive_extension: Some(LAMP_COMMANDS_NAME.to_string()),
        }
    }

    pub fn encode(&self) -> Vec<u8> {
        prost::Message::encode_to_vec(self)
    }

    /// Decodes and checks: the name, the major version (a message without a version is taken as
    /// version 1), the bounds of the module docs, every value finite.
    pub fn decode_checked(bytes: &[u8]) -> Result<Self, ExtensionError> {
        let m = <Self as prost::Message>::decode(bytes)
            .map_err(|e| ExtensionError::Decode(e.to_string()))?;
        if m.nightdrive_extension.as_deref() != Some(LAMP_COMMANDS_NAME) {
            return Err(ExtensionError::WrongName {
                expected: LAMP_COMMANDS_NAME,
                found: m.nightdrive_extension,
            });
        }
        check_version(m.version.as_ref())?;
        m.check()?;
        Ok(m)
    }

    fn check(&self) -> Result<(), ExtensionError> {
        let bad = |s: String| Err(ExtensionError::InvalidValue(s));
        if self.vehicle.len() > MAX_VEHICLES {
            return bad(format!(
                "{} vehicles (at most {MAX_VEHICLES})",
                self.vehicle.len()
            ));
        }
        for v in &self.vehicle {
            if v.id.as_ref().and_then(|i| i.value).is_none() {
                return bad("a vehicle without an id".into());
            }
            if v.lamp.len() > MAX_LAMPS {
                return bad(format!("{} lamps (at most {MAX_LAMPS})", v.lamp.len()));
            }
            for l in &v.lamp {
                match (l.index, &l.group) {
                    (Some(i), None) if (i as usize) < MAX_LAMPS => {}
                    (Some(i), None) => return bad(format!("lamp index {i} (below {MAX_LAMPS})")),
                    (None, Some(g)) if !g.is_empty() && g.len() <= 64 => {}
                    (None, Some(_)) => return bad("a lamp group of 1 to 64 bytes".into()),
                    _ => return bad("a lamp needs an index or a group, not both".into()),
                }
                if let Some(s) = l.intensity_scale
                    && !(0.0..=1.0).contains(&s)
                {
                    return bad(format!("intensity_scale {s} outside [0, 1]"));
                }
                for a in [l.aim_yaw_rad, l.aim_pitch_rad].into_iter().flatten() {
                    if !(a.abs() <= MAX_AIM_RAD) {
                        return bad(format!("aim {a} rad beyond ±π/4"));
                    }
                }
                if l.segment_level.len() > MAX_SEGMENTS {
                    return bad(format!(
                        "{} segment levels (at most {MAX_SEGMENTS})",
                        l.segment_level.len()
                    ));
                }
                if let Some(x) = l.segment_level.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                    return bad(format!("segment level {x} outside [0, 1]"));
                }
            }
        }
        Ok(())
    }
}

impl PhotometerReadings {
    /// Readings of the current version with its name set.
    pub fn new(timestamp: Option<Timestamp>, reading: Vec<PhotometerReading>) -> Self {
        Self {
            version: Some(extension_version()),
            timestamp,
            reading,
            nightdrive_extension: Some(PHOTOMETER_READINGS_NAME.to_string()),
        }
    }

    pub fn encode(&self) -> Vec<u8> {
        prost::Message::encode_to_vec(self)
    }

    /// Decodes and checks the name and major version (for a simulator written in Rust, and
    /// tests).
    pub fn decode_checked(bytes: &[u8]) -> Result<Self, ExtensionError> {
        let m = <Self as prost::Message>::decode(bytes)
            .map_err(|e| ExtensionError::Decode(e.to_string()))?;
        if m.nightdrive_extension.as_deref() != Some(PHOTOMETER_READINGS_NAME) {
            return Err(ExtensionError::WrongName {
                expected: PHOTOMETER_READINGS_NAME,
                found: m.nightdrive_extension,
            });
        }
        check_version(m.version.as_ref())?;
        Ok(m)
    }
}

fn extension_version() -> InterfaceVersion {
    InterfaceVersion {
        version_major: Some(EXTENSION_VERSION.0),
        version_minor: Some(EXTENSION_VERSION.1),
        version_patch: Some(EXTENSION_VERSION.2),
    }
}

fn check_version(v: Option<&InterfaceVersion>) -> Result<(), ExtensionError> {
    let major = v
        .and_then(|v| v.version_major)
        .unwrap_or(EXTENSION_VERSION.0);
    if major != EXTENSION_VERSION.0 {
        return Err(ExtensionError::UnknownVersion(major));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn commands() -> LampCommands {
        let mut m = LampCommands::new();
        m.timestamp = Some(Timestamp {
            seconds: Some(3),
            nanos: Some(1),
        });
        m.vehicle.push(VehicleLamps {
            id: Some(Identifier { value: Some(1001) }),
            lamp: vec![
                LampCommand {
                    index: Some(2),
                    on: Some(true),
                    intensity_scale: Some(0.5),
                    aim_yaw_rad: Some(0.01),
                    aim_pitch_rad: Some(-0.02),
                    segment_level: vec![1.0, 0.25, 0.0],
                    ..Default::default()
                },
                LampCommand {
                    group: Some("high-beam".into()),
                    on: Some(false),
                    ..Default::default()
                },
            ],
        });
        m
    }

    #[test]
    fn lamp_commands_round_trip() {
        let m = commands();
        let bytes = m.encode();
        assert_eq!(LampCommands::decode_checked(&bytes).unwrap(), m);
        assert_eq!(extension_name(&bytes).as_deref(), Some(LAMP_COMMANDS_NAME));
    }

    #[test]
    fn photometer_readings_round_trip() {
        let m = PhotometerReadings::new(
            None,
            vec![PhotometerReading {
                id: Some(Identifier { value: Some(0) }),
                name: Some("oncoming-eye".into()),
                position: Some(Vector3d::from_dvec3(glam::DVec3::new(100.0, 1.75, 1.2))),
                normal: Some(Vector3d::from_dvec3(glam::DVec3::NEG_X)),
                illuminance_lx: Some(0.83),
            }],
        );
        let bytes = m.encode();
        assert_eq!(PhotometerReadings::decode_checked(&bytes).unwrap(), m);
        assert!(
            LampCommands::decode_checked(&bytes).is_err(),
            "the name tells them apart"
        );
    }

    /// The packed levels are on the wire as the `.proto` says: field 7, wire type 2, 4 bytes a
    /// level, little-endian IEEE floats.
    #[test]
    fn segment_levels_are_packed() {
        let c = LampCommand {
            index: Some(0),
            segment_level: vec![0.5, 1.0],
            ..Default::default()
        };
        let b = prost::Message::encode_to_vec(&c);
        assert_eq!(&b[..2], &[0x08, 0x00]);
        assert_eq!(&b[2..4], &[0x3a, 8]);
        assert_eq!(&b[4..8], &0.5f32.to_le_bytes());
    }

    #[test]
    fn bad_values_are_refused() {
        let with = |f: &dyn Fn(&mut LampCommand)| {
            let mut m = commands();
            f(&mut m.vehicle[0].lamp[0]);
            LampCommands::decode_checked(&m.encode())
        };
        assert!(with(&|_| {}).is_ok());
        for bad in [
            with(&|l| l.intensity_scale = Some(1.5)),
            with(&|l| l.intensity_scale = Some(f64::NAN)),
            with(&|l| l.aim_pitch_rad = Some(1.0)),
            with(&|l| l.segment_level = vec![2.0]),
            with(&|l| l.group = Some("low-beam".into())),
            with(&|l| l.index = Some(300)),
        ] {
            assert!(
                matches!(bad, Err(ExtensionError::InvalidValue(_))),
                "{bad:?}"
            );
        }
        let mut m = commands();
        m.version.as_mut().unwrap().version_major = Some(2);
        assert_eq!(
            LampCommands::decode_checked(&m.encode()),
            Err(ExtensionError::UnknownVersion(2))
        );
        assert!(matches!(
            LampCommands::decode_checked(&[0xff, 0xff]),
            Err(ExtensionError::Decode(_))
        ));
    }
}
