//! ASAM OSI input against the official Python bindings (`osi-python`, module `osi3`): a
//! GroundTruth with two moving vehicles built by `osi3` decodes, and is sent to `osi::net`'s
//! listeners as a plain UDP datagram, as esmini's UDP chunks and length-prefixed over TCP; each
//! maps onto the same sim-link state as the same poses and lamp switches sent over nightdrive's
//! own protocol. The interpreter is `NIGHTDRIVE_PYTHON` (default `python3`); without `osi3`
//! the test skips through [`crate::skip`] (a failure under `NIGHTDRIVE_REQUIRE_ALL=1`).

use std::collections::BTreeMap;
use std::process::Command;
use std::time::{Duration, Instant};

use osi::frames::VehicleGeometryDefaults;
use osi::net::{InputConfig, OsiInput};
use osi::{IdMapping, LampGroups, Mapper, MapperConfig, OsiMessageKind};
use sim_link::protocol::{self, Header, LampCommand, LampState, Message, VehiclePose};
use sim_link::{Receiver, ReceiverConfig, SimState};

fn python() -> String {
    std::env::var("NIGHTDRIVE_PYTHON").unwrap_or_else(|_| "python3".into())
}

/// Builds the ground truth with `osi3`, prints it as hex, and sends it to the UDP port (plain
/// and in esmini chunks of 100 bytes) and the TCP port (length-prefixed) given.
const SCRIPT: &str = r#"
import math, socket, struct, sys
from osi3.osi_groundtruth_pb2 import GroundTruth
from osi3.osi_object_pb2 import MovingObject

LS = MovingObject.VehicleClassification.LightState
gt = GroundTruth()
gt.version.version_major, gt.version.version_minor, gt.version.version_patch = 3, 8, 0
gt.timestamp.seconds, gt.timestamp.nanos = 1, 0
gt.host_vehicle_id.value = 17
# Fields nightdrive does not read, so that skipping them is tested on real bytes.
gt.stationary_object.add().id.value = 5
gt.lane.add().id.value = 6
gt.proj_string = "+proj=utm +zone=32"

def car(oid, x, y, yaw, speed, head, high=None):
    o = gt.moving_object.add()
    o.id.value = oid
    o.type = MovingObject.TYPE_VEHICLE
    o.assigned_lane_id.add().value = 6
    b = o.base
    b.dimension.length, b.dimension.width, b.dimension.height = 4.6, 1.8, 1.4
    b.position.x, b.position.y, b.position.z = x, y, 0.7
    b.orientation.roll, b.orientation.pitch, b.orientation.yaw = 0.0, 0.0, yaw
    b.velocity.x, b.velocity.y, b.velocity.z = speed * math.cos(yaw), speed * math.sin(yaw), 0.0
    a = o.vehicle_attributes
    a.bbcenter_to_rear.x, a.bbcenter_to_rear.y, a.bbcenter_to_rear.z = -1.3, 0.0, -0.4
    a.bbcenter_to_front.x, a.bbcenter_to_front.y, a.bbcenter_to_front.z = 1.4, 0.0, -0.4
    a.number_wheels = 4
    c = o.vehicle_classification
    c.type = MovingObject.VehicleClassification.TYPE_MEDIUM_CAR
    c.light_state.head_light = LS.GENERIC_LIGHT_STATE_ON if head else LS.GENERIC_LIGHT_STATE_OFF
    if high is not None:
        c.light_state.high_beam = LS.GENERIC_LIGHT_STATE_ON if high else LS.GENERIC_LIGHT_STATE_OFF

car(17, 18.6, -1.75, 0.0, 25.0, True, False)
car(42, 121.4, 1.75, math.pi, 20.0, False)
data = gt.SerializeToString()
print(data.hex())

udp = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
to = ("127.0.0.1", int(sys.argv[1]))
udp.sendto(data, to)
chunks = [data[i:i + 100] for i in range(0, len(data), 100)]
for k, c in enumerate(chunks, start=1):
    counter = -k if k == len(chunks) else k
    udp.sendto(struct.pack("<iI", counter, len(c)) + c, to)
tcp = socket.create_connection(("127.0.0.1", int(sys.argv[2])))
tcp.sendall(struct.pack("<I", len(data)) + data)
tcp.close()
"#;

fn mapper() -> Mapper {
    let mut groups = LampGroups::new();
    for (i, g) in ["low-beam", "low-beam", "high-beam", "high-beam"]
        .iter()
        .enumerate()
    {
        groups.add(0, i as u16, g);
    }
    groups.add(1, 0, "oncoming-low-beam");
    groups.add(1, 1, "oncoming-low-beam");
    Mapper::new(MapperConfig {
        message: OsiMessageKind::GroundTruth,
        ids: IdMapping::ByOrder { others: 1 },
        host_id: None,
        geometry: VehicleGeometryDefaults::default(),
        groups,
    })
}

/// The same poses (vehicle origin: ground below the front axle's middle, 1.4 m ahead of the
/// box centre) and lamp switches, over nightdrive's own protocol.
fn own_protocol_state() -> SimState {
    let mut r = Receiver::new(ReceiverConfig::default());
    let now = Instant::now();
    let pose = |vehicle, x, y, yaw_deg, speed_mps| {
        Message::VehiclePose(VehiclePose {
            vehicle,
            position_m: [x, y, 0.0],
            yaw_deg,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            speed_mps,
            steering_deg: 0.0,
        })
    };
    let lamps = |vehicle, on: &[bool]| {
        Message::LampState(LampState {
            vehicle,
            lamps: on
                .iter()
                .enumerate()
                .map(|(i, &on)| LampCommand {
                    index: i as u16,
                    on,
                    dim: 1.0,
                    aim_yaw_deg: 0.0,
                    aim_pitch_deg: 0.0,
                    segment_mask: u64::MAX,
                })
                .collect(),
        })
    };
    let messages = [
        pose(0, 20.0, -1.75, 0.0, 25.0),
        pose(1, 120.0, 1.75, 180.0, 20.0),
        lamps(0, &[true, true, false, false]),
        lamps(1, &[false, false]),
    ];
    for (i, m) in messages.iter().enumerate() {
        let header = Header {
            sequence: i as u32,
            timestamp_us: 0,
            flags: 0,
        };
        let bytes = protocol::encode(&header, m).unwrap();
        r.handle(&bytes, now).unwrap();
    }
    r.state().clone()
}

/// Poses agree to 1e-6 (the own protocol's angles and speed are f32), lamps exactly.
fn assert_same(osi: &SimState, own: &SimState) {
    let vehicles = |s: &SimState| {
        let mut v = BTreeMap::from([(0u32, s.own.clone())]);
        v.extend(s.others.clone());
        v
    };
    let (a, b) = (vehicles(osi), vehicles(own));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (id, va) in &a {
        let vb = &b[id];
        let (pa, pb) = (va.pose.unwrap(), vb.pose.unwrap());
        let d = (pa.position_m - pb.position_m).length();
        let angles = (pa.yaw_deg - pb.yaw_deg).abs()
            + (pa.pitch_deg - pb.pitch_deg).abs()
            + (pa.roll_deg - pb.roll_deg).abs()
            + (pa.speed_mps - pb.speed_mps).abs();
        assert!(
            d < 1e-6 && angles < 1e-6,
            "vehicle {id}: OSI {pa:?}, own {pb:?}"
        );
        assert_eq!(va.lamps, vb.lamps, "vehicle {id}'s lamps");
    }
}

fn unhex(s: &str) -> Vec<u8> {
    (0..s.len() / 2)
        .map(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).unwrap())
        .collect()
}

#[test]
fn osi_python_ground_truth_maps_like_the_own_protocol() {
    let py = python();
    let probe = Command::new(&py)
        .args(["-c", "import osi3.osi_groundtruth_pb2"])
        .output();
    match probe {
        Ok(o) if o.status.success() => {}
        Ok(o) => {
            return crate::skip(
                "the osi-python test",
                &format!(
                    "{py} cannot import osi3 (pip install osi-python): {}",
                    String::from_utf8_lossy(&o.stderr)
                        .lines()
                        .last()
                        .unwrap_or("")
                ),
            );
        }
        Err(e) => return crate::skip("the osi-python test", &format!("no {py}: {e}")),
    }
    let loopback = "127.0.0.1:0".parse().ok();
    let mut input = OsiInput::bind(loopback, loopback, InputConfig::default(), mapper()).unwrap();
    let udp = input.udp_addr().unwrap().port().to_string();
    let tcp = input.tcp_addr().unwrap().port().to_string();
    let out = Command::new(&py)
        .args(["-c", SCRIPT, &udp, &tcp])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = unhex(String::from_utf8(out.stdout).unwrap().trim());
    let own = own_protocol_state();

    // The bytes as they are.
    let mut m = mapper();
    let mut state = SimState::default();
    m.handle(&bytes).unwrap().apply(&mut state, Instant::now());
    assert_same(&state, &own);
    assert_eq!(m.counters().objects_unmapped, 0);

    // The same over the three transports.
    let start = Instant::now();
    let mut updates = Vec::new();
    while updates.len() < 3 && start.elapsed() < Duration::from_secs(10) {
        updates.extend(input.poll(Instant::now()));
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(updates.len(), 3, "{:?}", input.mapper().counters());
    for u in updates {
        let mut state = SimState::default();
        u.apply(&mut state, Instant::now());
        assert_same(&state, &own);
    }
    let c = input.mapper().counters();
    assert!(c.balanced() && c.dropped_total() == 0, "{c:?}");
    assert!(bytes.len() > 100, "the esmini message took several chunks");
}
