//! ASAM OSI input (`crates/osi`): the bytes as a whole message through the mapper (as
//! GroundTruth, as SensorView, and as the extension when field 15000 names it), as esmini UDP
//! chunks through the reassembler (the datagram itself, and the bytes cut into chunks with
//! headers made to fit), and as a TCP stream through the length-prefix decoder. A GroundTruth
//! that decoded must encode and decode to itself. The seeds are built here ([`seeds`]).

use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4};
use std::time::{Duration, Instant};

use osi::ext::{LampCommand, LampCommands, VehicleLamps};
use osi::framing::{
    EsminiReassembler, FramingConfig, LengthPrefixed, UdpDeframer, UdpFraming, esmini_chunks,
    length_prefixed,
};
use osi::messages::*;
use osi::{IdMapping, LampGroups, Mapper, MapperConfig, OsiMessageKind};
use prost::Message as _;

pub fn osi(data: &[u8]) {
    let _ = parse(data);
}

fn mapper(message: OsiMessageKind) -> Mapper {
    let mut groups = LampGroups::new();
    groups.add(0, 0, "low-beam");
    groups.add(0, 1, "high-beam");
    groups.add(1, 0, "oncoming-low-beam");
    Mapper::new(MapperConfig {
        message,
        ids: IdMapping::ByOrder { others: 2 },
        host_id: None,
        geometry: Default::default(),
        groups,
    })
}

/// Small bounds, so the fuzzer reaches them.
fn framing() -> FramingConfig {
    FramingConfig {
        max_message_bytes: 1 << 16,
        max_partial: 2,
        timeout: Duration::from_millis(100),
    }
}

pub fn parse(data: &[u8]) -> Result<(), String> {
    let mut accepted = false;
    for kind in [OsiMessageKind::GroundTruth, OsiMessageKind::SensorView] {
        let mut m = mapper(kind);
        if let Ok(u) = m.handle(data) {
            accepted = true;
            let mut state = sim_link::SimState::default();
            u.apply(&mut state, Instant::now());
        }
        assert!(m.counters().balanced(), "{:?}", m.counters());
    }
    if let Ok(gt) = GroundTruth::decode(data) {
        let back = GroundTruth::decode(gt.encode_to_vec().as_slice())
            .unwrap_or_else(|e| panic!("a decoded GroundTruth, encoded again, fails: {e}"));
        assert_eq!(back, gt, "a decoded GroundTruth, encoded again, differs");
    }
    // esmini chunks: the datagram as it is, then the bytes cut in three with fitting headers,
    // with one of the senders' counters taken from the data (so sequences are fuzzed too).
    let t = Instant::now();
    let from = |p| SocketAddr::V4(SocketAddrV4::new(Ipv4Addr::LOCALHOST, p));
    let mut r = EsminiReassembler::new(framing());
    accepted |= matches!(r.push(from(1), data, t), Ok(Some(_)));
    let third = data.len().div_ceil(3).max(1);
    for (i, mut c) in esmini_chunks(data, third).into_iter().enumerate() {
        if i == 1 && data.len() >= 4 {
            c[..4].copy_from_slice(&data[..4]);
        }
        let when = t + Duration::from_millis(40 * i as u64);
        if let Ok(Some(m)) = r.push(from(2), &c, when) {
            accepted |= m == data;
        }
    }
    assert!(r.partial_messages() <= 2 && r.partial_bytes() <= 2 << 16);
    let mut d = UdpDeframer::new(UdpFraming::Auto, framing());
    let _ = d.push(from(3), data, t);
    // TCP: the bytes as a stream, and as one framed message.
    for (i, stream) in [data.to_vec(), length_prefixed(data)]
        .into_iter()
        .enumerate()
    {
        let mut l = LengthPrefixed::new(1 << 16);
        for piece in stream.chunks(7) {
            if l.push(piece).is_err() {
                break;
            }
            while let Ok(Some(m)) = l.next_message() {
                // A stream of whole messages that ends on a message boundary: the bytes as a
                // TCP stream were accepted.
                accepted |=
                    i == 0 && l.buffered() == 0 && GroundTruth::decode(m.as_slice()).is_ok();
            }
        }
        assert!(l.buffered() <= 4 + (1 << 16) + 7);
    }
    if accepted {
        Ok(())
    } else {
        Err("no OSI reader accepted the bytes".into())
    }
}

fn car(id: u64, x: f64, yaw: f64, head_light: GenericLightState) -> MovingObject {
    let v = |x, y, z| Some(Vector3d::from_dvec3(glam::DVec3::new(x, y, z)));
    MovingObject {
        id: Some(Identifier { value: Some(id) }),
        base: Some(BaseMoving {
            dimension: Some(Dimension3d {
                length: Some(4.6),
                width: Some(1.8),
                height: Some(1.4),
            }),
            position: v(x, -1.75, 0.7),
            orientation: Some(Orientation3d {
                roll: Some(0.0),
                pitch: Some(0.01),
                yaw: Some(yaw),
            }),
            velocity: v(20.0, 0.0, 0.0),
        }),
        r#type: Some(MovingObjectType::Vehicle as i32),
        vehicle_attributes: Some(VehicleAttributes {
            bbcenter_to_rear: v(-1.3, 0.0, -0.4),
            bbcenter_to_front: v(1.4, 0.0, -0.4),
            ..Default::default()
        }),
        vehicle_classification: Some(VehicleClassification {
            r#type: Some(4),
            light_state: Some(LightState {
                head_light: Some(head_light as i32),
                high_beam: Some(GenericLightState::Off as i32),
                brake_light_state: Some(BrakeLightState::Normal as i32),
                indicator_state: Some(IndicatorState::Left as i32),
                ..Default::default()
            }),
        }),
    }
}

/// A GroundTruth with two vehicles, the same in a SensorView, a lamp extension message, the
/// ground truth in esmini chunks and length-prefixed.
pub fn seeds() -> Vec<Vec<u8>> {
    let gt = GroundTruth {
        version: Some(InterfaceVersion::current()),
        timestamp: Some(Timestamp {
            seconds: Some(3),
            nanos: Some(250_000_000),
        }),
        host_vehicle_id: Some(Identifier { value: Some(1) }),
        moving_object: vec![
            car(1, 18.6, 0.0, GenericLightState::On),
            car(2, 121.4, std::f64::consts::PI, GenericLightState::Off),
        ],
    };
    let gt_bytes = gt.encode_to_vec();
    let sv = SensorView {
        version: Some(InterfaceVersion::current()),
        global_ground_truth: Some(gt.clone()),
        host_vehicle_id: Some(Identifier { value: Some(1) }),
        ..Default::default()
    };
    let mut cmd = LampCommands::new();
    cmd.vehicle.push(VehicleLamps {
        id: Some(Identifier { value: Some(1) }),
        lamp: vec![
            LampCommand {
                index: Some(0),
                on: Some(true),
                intensity_scale: Some(0.8),
                aim_yaw_rad: Some(0.0),
                aim_pitch_rad: Some(0.005),
                segment_level: vec![1.0, 0.5, 0.0],
                ..Default::default()
            },
            LampCommand {
                group: Some("high-beam".into()),
                on: Some(false),
                ..Default::default()
            },
        ],
    });
    let mut out = vec![gt_bytes.clone(), sv.encode_to_vec(), cmd.encode()];
    out.extend(esmini_chunks(&gt_bytes, 8192));
    out.push(length_prefixed(&gt_bytes));
    out
}
