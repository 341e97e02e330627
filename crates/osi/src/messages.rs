//! The OSI messages nightdrive reads, written from the published interface of OSI 3.8.0.
//!
//! Field numbers and types are interface facts, taken from the `.proto` files of
//! open-simulation-interface v3.8.0 (the descriptors of the `osi-python` 3.8.0 package, which
//! are generated from them): `osi_common.proto` (`Vector3d`, `Dimension3d`, `Orientation3d`,
//! `Timestamp`, `Identifier`, `BaseMoving`), `osi_version.proto` (`InterfaceVersion`),
//! `osi_object.proto` (`MovingObject` and its nested messages), `osi_groundtruth.proto`
//! (`GroundTruth`) and `osi_sensorview.proto` (`SensorView`). Only the fields nightdrive uses
//! are declared; every other field is skipped when decoding (protobuf's rule for unknown
//! fields), so a full OSI message from any 3.x sender decodes.
//!
//! OSI is proto2: every scalar is `optional`, so each is an `Option` here and "not set" is
//! told apart from zero.

/// `osi3.InterfaceVersion` (`osi_version.proto`): the OSI version a sender follows.
#[derive(Clone, PartialEq, prost::Message)]
pub struct InterfaceVersion {
    #[prost(uint32, optional, tag = "1")]
    pub version_major: Option<u32>,
    #[prost(uint32, optional, tag = "2")]
    pub version_minor: Option<u32>,
    #[prost(uint32, optional, tag = "3")]
    pub version_patch: Option<u32>,
}

/// `osi3.Timestamp` (`osi_common.proto`): seconds and nanoseconds since a zero the
/// simulation chooses.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Timestamp {
    #[prost(int64, optional, tag = "1")]
    pub seconds: Option<i64>,
    /// 0 … 999 999 999.
    #[prost(uint32, optional, tag = "2")]
    pub nanos: Option<u32>,
}

/// `osi3.Identifier` (`osi_common.proto`). `u64::MAX` is reserved for an invalid id.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Identifier {
    #[prost(uint64, optional, tag = "1")]
    pub value: Option<u64>,
}

/// `osi3.Vector3d` (`osi_common.proto`): right-handed, m, m/s or m/s².
#[derive(Clone, PartialEq, prost::Message)]
pub struct Vector3d {
    #[prost(double, optional, tag = "1")]
    pub x: Option<f64>,
    #[prost(double, optional, tag = "2")]
    pub y: Option<f64>,
    #[prost(double, optional, tag = "3")]
    pub z: Option<f64>,
}

/// `osi3.Orientation3d` (`osi_common.proto`): rad, right-hand rule, yaw about z first, then
/// pitch about the new y, then roll about the new x (z-y'-x'', DIN ISO 8855).
#[derive(Clone, PartialEq, prost::Message)]
pub struct Orientation3d {
    #[prost(double, optional, tag = "1")]
    pub roll: Option<f64>,
    #[prost(double, optional, tag = "2")]
    pub pitch: Option<f64>,
    #[prost(double, optional, tag = "3")]
    pub yaw: Option<f64>,
}

/// `osi3.Dimension3d` (`osi_common.proto`): a box's length (x), width (y) and height (z), m.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Dimension3d {
    #[prost(double, optional, tag = "1")]
    pub length: Option<f64>,
    #[prost(double, optional, tag = "2")]
    pub width: Option<f64>,
    #[prost(double, optional, tag = "3")]
    pub height: Option<f64>,
}

/// `osi3.BaseMoving` (`osi_common.proto`): `position` is the centre of the bounding box in the
/// parent (ground truth: world) frame, `orientation` the object frame's rotation.
#[derive(Clone, PartialEq, prost::Message)]
pub struct BaseMoving {
    #[prost(message, optional, tag = "1")]
    pub dimension: Option<Dimension3d>,
    #[prost(message, optional, tag = "2")]
    pub position: Option<Vector3d>,
    #[prost(message, optional, tag = "3")]
    pub orientation: Option<Orientation3d>,
    /// In the parent frame, m/s.
    #[prost(message, optional, tag = "4")]
    pub velocity: Option<Vector3d>,
}

/// `osi3.MovingObject.Type` (`osi_object.proto`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum MovingObjectType {
    Unknown = 0,
    Other = 1,
    Vehicle = 2,
    Pedestrian = 3,
    Animal = 4,
}

/// `osi3.MovingObject.VehicleAttributes` (`osi_object.proto`): offsets in the object frame
/// (origin the bounding-box centre, x forward, y left, z up), m.
#[derive(Clone, PartialEq, prost::Message)]
pub struct VehicleAttributes {
    /// Wheel radius, m.
    #[prost(double, optional, tag = "2")]
    pub radius_wheel: Option<f64>,
    #[prost(uint32, optional, tag = "3")]
    pub number_wheels: Option<u32>,
    /// From the bounding-box centre to the middle of the rear axle.
    #[prost(message, optional, tag = "4")]
    pub bbcenter_to_rear: Option<Vector3d>,
    /// From the bounding-box centre to the middle of the front axle.
    #[prost(message, optional, tag = "5")]
    pub bbcenter_to_front: Option<Vector3d>,
    /// Ground to the underbody, m.
    #[prost(double, optional, tag = "6")]
    pub ground_clearance: Option<f64>,
}

/// `osi3.MovingObject.VehicleClassification.LightState.GenericLightState`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum GenericLightState {
    Unknown = 0,
    Other = 1,
    Off = 2,
    On = 3,
    FlashingBlue = 4,
    FlashingBlueAndRed = 5,
    FlashingAmber = 6,
}

/// `osi3.MovingObject.VehicleClassification.LightState.IndicatorState`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum IndicatorState {
    Unknown = 0,
    Other = 1,
    Off = 2,
    Left = 3,
    Right = 4,
    Warning = 5,
}

/// `osi3.MovingObject.VehicleClassification.LightState.BrakeLightState`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum BrakeLightState {
    Unknown = 0,
    Other = 1,
    Off = 2,
    Normal = 3,
    Strong = 4,
}

/// `osi3.MovingObject.VehicleClassification.LightState` (`osi_object.proto`). Enum fields
/// hold the raw number: a value this version does not know decodes and reads as unknown.
#[derive(Clone, PartialEq, prost::Message)]
pub struct LightState {
    #[prost(enumeration = "IndicatorState", optional, tag = "1")]
    pub indicator_state: Option<i32>,
    #[prost(enumeration = "GenericLightState", optional, tag = "2")]
    pub front_fog_light: Option<i32>,
    #[prost(enumeration = "GenericLightState", optional, tag = "3")]
    pub rear_fog_light: Option<i32>,
    /// The dipped (low) beam.
    #[prost(enumeration = "GenericLightState", optional, tag = "4")]
    pub head_light: Option<i32>,
    #[prost(enumeration = "GenericLightState", optional, tag = "5")]
    pub high_beam: Option<i32>,
    #[prost(enumeration = "GenericLightState", optional, tag = "6")]
    pub reversing_light: Option<i32>,
    #[prost(enumeration = "BrakeLightState", optional, tag = "7")]
    pub brake_light_state: Option<i32>,
    #[prost(enumeration = "GenericLightState", optional, tag = "8")]
    pub license_plate_illumination_rear: Option<i32>,
    #[prost(enumeration = "GenericLightState", optional, tag = "9")]
    pub emergency_vehicle_illumination: Option<i32>,
    #[prost(enumeration = "GenericLightState", optional, tag = "10")]
    pub service_vehicle_illumination: Option<i32>,
    #[prost(enumeration = "GenericLightState", optional, tag = "11")]
    pub tail_light: Option<i32>,
}

/// `osi3.MovingObject.VehicleClassification` (`osi_object.proto`); `type` is the vehicle
/// type (`osi3.MovingObject.VehicleClassification.Type`, kept as its number).
#[derive(Clone, PartialEq, prost::Message)]
pub struct VehicleClassification {
    #[prost(int32, optional, tag = "1")]
    pub r#type: Option<i32>,
    #[prost(message, optional, tag = "2")]
    pub light_state: Option<LightState>,
}

/// `osi3.MovingObject` (`osi_object.proto`).
#[derive(Clone, PartialEq, prost::Message)]
pub struct MovingObject {
    #[prost(message, optional, tag = "1")]
    pub id: Option<Identifier>,
    #[prost(message, optional, tag = "2")]
    pub base: Option<BaseMoving>,
    #[prost(enumeration = "MovingObjectType", optional, tag = "3")]
    pub r#type: Option<i32>,
    #[prost(message, optional, tag = "5")]
    pub vehicle_attributes: Option<VehicleAttributes>,
    #[prost(message, optional, tag = "6")]
    pub vehicle_classification: Option<VehicleClassification>,
}

/// `osi3.GroundTruth` (`osi_groundtruth.proto`): what nightdrive reads of it.
#[derive(Clone, PartialEq, prost::Message)]
pub struct GroundTruth {
    #[prost(message, optional, tag = "1")]
    pub version: Option<InterfaceVersion>,
    #[prost(message, optional, tag = "2")]
    pub timestamp: Option<Timestamp>,
    #[prost(message, optional, tag = "3")]
    pub host_vehicle_id: Option<Identifier>,
    #[prost(message, repeated, tag = "5")]
    pub moving_object: Vec<MovingObject>,
}

/// `osi3.SensorView` (`osi_sensorview.proto`): what nightdrive reads of it.
#[derive(Clone, PartialEq, prost::Message)]
pub struct SensorView {
    #[prost(message, optional, tag = "1")]
    pub version: Option<InterfaceVersion>,
    #[prost(message, optional, tag = "2")]
    pub timestamp: Option<Timestamp>,
    #[prost(message, optional, tag = "3")]
    pub sensor_id: Option<Identifier>,
    #[prost(message, optional, tag = "7")]
    pub global_ground_truth: Option<GroundTruth>,
    #[prost(message, optional, tag = "8")]
    pub host_vehicle_id: Option<Identifier>,
}

/// The OSI version these definitions follow.
pub const OSI_VERSION: (u32, u32, u32) = (3, 8, 0);

impl InterfaceVersion {
    /// [`OSI_VERSION`].
    pub fn current() -> Self {
        Self {
            version_major: Some(OSI_VERSION.0),
            version_minor: Some(OSI_VERSION.1),
            version_patch: Some(OSI_VERSION.2),
        }
    }
}

impl Vector3d {
    /// Unset components read as 0 (proto2's default for `double`).
    pub fn to_dvec3(&self) -> glam::DVec3 {
        glam::DVec3::new(
            self.x.unwrap_or(0.0),
            self.y.unwrap_or(0.0),
            self.z.unwrap_or(0.0),
        )
    }
    pub fn from_dvec3(v: glam::DVec3) -> Self {
        Self {
            x: Some(v.x),
            y: Some(v.y),
            z: Some(v.z),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use prost::Message;

    #[test]
    fn ground_truth_round_trips() {
        let gt = GroundTruth {
            version: Some(InterfaceVersion::current()),
            timestamp: Some(Timestamp {
                seconds: Some(12),
                nanos: Some(500_000_000),
            }),
            host_vehicle_id: Some(Identifier { value: Some(7) }),
            moving_object: vec![MovingObject {
                id: Some(Identifier { value: Some(7) }),
                base: Some(BaseMoving {
                    dimension: Some(Dimension3d {
                        length: Some(4.5),
                        width: Some(1.8),
                        height: Some(1.4),
                    }),
                    position: Some(Vector3d::from_dvec3(glam::DVec3::new(1.0, -2.0, 0.7))),
                    orientation: Some(Orientation3d {
                        roll: Some(0.0),
                        pitch: Some(0.01),
                        yaw: Some(1.0),
                    }),
                    velocity: None,
                }),
                r#type: Some(MovingObjectType::Vehicle as i32),
                vehicle_attributes: None,
                vehicle_classification: Some(VehicleClassification {
                    r#type: Some(4),
                    light_state: Some(LightState {
                        head_light: Some(GenericLightState::On as i32),
                        ..Default::default()
                    }),
                }),
            }],
        };
        let bytes = gt.encode_to_vec();
        assert_eq!(GroundTruth::decode(bytes.as_slice()).unwrap(), gt);
        let sv = SensorView {
            global_ground_truth: Some(gt.clone()),
            host_vehicle_id: Some(Identifier { value: Some(7) }),
            ..Default::default()
        };
        let back = SensorView::decode(sv.encode_to_vec().as_slice()).unwrap();
        assert_eq!(back, sv);
    }

    /// Hand-encoded bytes (wire format, not prost's encoder): a GroundTruth with fields this
    /// crate does not declare (stationary_object = 4, a varint field 99, a fixed64 field 100)
    /// around a host id decodes, the unknown fields skipped.
    #[test]
    fn unknown_fields_are_skipped() {
        let mut b = Vec::new();
        // field 4 (stationary_object), length-delimited, 3 bytes of a message {1: {1: 5}}.
        b.extend_from_slice(&[0x22, 0x04, 0x0a, 0x02, 0x08, 0x05]);
        // field 3 (host_vehicle_id) = Identifier { value = 42 }.
        b.extend_from_slice(&[0x1a, 0x02, 0x08, 42]);
        // field 99, varint 300: key = 99 << 3 | 0 = 792 = 0x98 0x06.
        b.extend_from_slice(&[0x98, 0x06, 0xac, 0x02]);
        // field 100, fixed64: key = 100 << 3 | 1 = 801 = 0xa1 0x06.
        b.extend_from_slice(&[0xa1, 0x06, 1, 2, 3, 4, 5, 6, 7, 8]);
        let gt = GroundTruth::decode(b.as_slice()).unwrap();
        assert_eq!(gt.host_vehicle_id.and_then(|i| i.value), Some(42));
        assert!(gt.moving_object.is_empty());
        // A field of a known number with another wire type is an error, not a panic.
        assert!(GroundTruth::decode(&[0x18, 0x01][..]).is_err());
    }
}
