//! The Python client (clients/python, standard library only) against this crate: its own unit
//! tests run here so CI exercises them, and bytes cross the language boundary both ways.
//! Skipped through [`crate::skip`] where `python3` is not installed.

use std::path::PathBuf;
use std::process::Command;

use sim_link::protocol::{self, EyeFrame, FrameAck, Header, Message};

fn client_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../clients/python")
}

fn python() -> Option<Command> {
    let ok = Command::new("python3")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        crate::skip("the Python client tests", "python3 is not installed");
        return None;
    }
    let mut c = Command::new("python3");
    c.current_dir(client_dir())
        .env("PYTHONDONTWRITEBYTECODE", "1");
    Some(c)
}

#[test]
fn python_unit_tests_pass() {
    let Some(mut py) = python() else { return };
    let out = py.args(["-m", "unittest", "-v"]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "python3 -m unittest failed:\n{text}");
    assert!(text.contains("OK"), "{text}");
}

fn unhex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap())
        .collect()
}

#[test]
fn rust_decodes_what_python_encodes() {
    let Some(mut py) = python() else { return };
    let script = r#"
import nightdrive_sim as nd
print(nd.pack(nd.VEHICLE_POSE, nd.pose_payload(3, 1234.5, -77.25, 0.5, 91.5, 1.25, -0.5, 27.75, -3.0), 41, 99, 1).hex())
print(nd.pack(nd.LAMP_STATE, nd.lamps_payload(0, [nd.Lamp(0, True, 0.75, 1.5, -0.25), nd.Lamp(5, False, 1.0, 0.0, 0.0, 0b1010)]), 7).hex())
print(nd.pack(nd.HEAD_POSE, nd.head_payload(nd.FRAME_ROOM, 0.125, -0.5, 1.75), 2).hex())
print(nd.pack(nd.FRAME_REQUEST, nd.request_payload(123456), 3).hex())
"#;
    let out = py.args(["-c", script]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<Vec<u8>> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(unhex)
        .collect();
    assert_eq!(lines.len(), 4);

    let p = protocol::decode(&lines[0]).unwrap();
    assert_eq!(
        (p.header.sequence, p.header.timestamp_us, p.header.flags),
        (41, 99, 1)
    );
    let Message::VehiclePose(v) = p.message else {
        panic!("{:?}", p.message)
    };
    assert_eq!(v.vehicle, 3);
    assert_eq!(v.position_m, [1234.5, -77.25, 0.5]);
    assert_eq!(
        (
            v.yaw_deg,
            v.pitch_deg,
            v.roll_deg,
            v.speed_mps,
            v.steering_deg
        ),
        (91.5, 1.25, -0.5, 27.75, -3.0)
    );

    let Message::LampState(l) = protocol::decode(&lines[1]).unwrap().message else {
        panic!()
    };
    assert_eq!(l.lamps.len(), 2);
    assert!(
        l.lamps[0].on
            && l.lamps[0].dim == 0.75
            && l.lamps[0].aim_yaw_deg == 1.5
            && l.lamps[0].aim_pitch_deg == -0.25
    );
    assert_eq!(l.lamps[0].segment_mask, u64::MAX);
    assert!(!l.lamps[1].on && l.lamps[1].index == 5 && l.lamps[1].segment_mask == 0b1010);

    let Message::HeadPose(h) = protocol::decode(&lines[2]).unwrap().message else {
        panic!()
    };
    assert_eq!(
        (h.frame, h.position_m),
        (EyeFrame::Room, [0.125, -0.5, 1.75])
    );

    let Message::FrameRequest(r) = protocol::decode(&lines[3]).unwrap().message else {
        panic!()
    };
    assert_eq!(r.request_id, 123456);
}

#[test]
fn python_decodes_what_rust_encodes() {
    let Some(mut py) = python() else { return };
    let ack = FrameAck {
        request_id: 77,
        applied_count: 1_000_001,
        frame_index: 1 << 33,
        checksum: 0x0123_4567_89ab_cdef,
        latency_us: 4321,
        dropped_count: 10_000,
    };
    let bytes = protocol::encode(
        &Header {
            sequence: 5,
            timestamp_us: 6,
            flags: 0,
        },
        &Message::FrameAck(ack),
    )
    .unwrap();
    let hex: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    let script = format!(
        "import nightdrive_sim as nd\na = nd.decode_ack(bytes.fromhex('{hex}'))\n\
         print(a.request_id, a.applied_count, a.frame_index, a.checksum, a.latency_us, a.dropped_count)"
    );
    let out = py.args(["-c", &script]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let want = format!(
        "77 1000001 {} {} 4321 10000\n",
        1u64 << 33,
        0x0123_4567_89ab_cdefu64
    );
    assert_eq!(String::from_utf8(out.stdout).unwrap(), want);
}

/// The JSON the Python client sends (json_lines=True) is what the Rust decoder accepts, field
/// for field (it refuses unknown fields), with the values and the stream-reset flag as sent.
#[test]
fn rust_decodes_the_json_python_sends() {
    let Some(mut py) = python() else { return };
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    socket
        .set_read_timeout(Some(std::time::Duration::from_secs(10)))
        .unwrap();
    let port = socket.local_addr().unwrap().port();
    let script = format!(
        r#"
import nightdrive_sim as nd
c = nd.Client(("127.0.0.1", {port}), json_lines=True)
c.send_pose(1234.5, -77.25, 0.5, 91.5, 1.25, -0.5, 27.75, -3.0, vehicle=3)
c.send_lamps([nd.Lamp(0, True, 0.75, 1.5, -0.25), nd.Lamp(5, False, 1.0, 0.0, 0.0, 0b1010)])
c.send_head(0.125, -0.5, 1.75, frame=nd.FRAME_ROOM)
c.send_request(123456)
c.send_request(123457)
"#
    );
    let out = py.args(["-c", &script]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut buf = [0u8; 2048];
    let mut packets = Vec::new();
    for _ in 0..5 {
        let (n, _) = socket.recv_from(&mut buf).expect("a datagram from Python");
        assert_eq!(buf[0], b'{', "JSON: {}", String::from_utf8_lossy(&buf[..n]));
        let p = protocol::decode_datagram(&buf[..n])
            .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&buf[..n])));
        packets.push(p);
    }
    for p in &packets[..4] {
        assert_eq!(
            (p.header.sequence, p.header.flags),
            (0, protocol::FLAG_STREAM_RESET)
        );
    }
    assert_eq!(
        (packets[4].header.sequence, packets[4].header.flags),
        (1, 0)
    );
    let Message::VehiclePose(v) = &packets[0].message else {
        panic!("{:?}", packets[0].message)
    };
    assert_eq!((v.vehicle, v.position_m), (3, [1234.5, -77.25, 0.5]));
    assert_eq!(
        [
            v.yaw_deg,
            v.pitch_deg,
            v.roll_deg,
            v.speed_mps,
            v.steering_deg
        ],
        [91.5, 1.25, -0.5, 27.75, -3.0]
    );
    let Message::LampState(l) = &packets[1].message else {
        panic!("{:?}", packets[1].message)
    };
    assert_eq!(l.lamps.len(), 2);
    assert!(l.lamps[0].on && l.lamps[0].dim == 0.75 && l.lamps[0].aim_pitch_deg == -0.25);
    assert_eq!(l.lamps[0].segment_mask, u64::MAX);
    assert!(!l.lamps[1].on && l.lamps[1].index == 5 && l.lamps[1].segment_mask == 0b1010);
    let Message::HeadPose(h) = &packets[2].message else {
        panic!("{:?}", packets[2].message)
    };
    assert_eq!(
        (h.frame, h.position_m),
        (EyeFrame::Room, [0.125, -0.5, 1.75])
    );
    for (p, id) in packets[3..].iter().zip([123456, 123457]) {
        assert_eq!(
            p.message,
            Message::FrameRequest(protocol::FrameRequest { request_id: id })
        );
    }
}

/// Version 2 across the language boundary: a pixel frame the Python client sends in chunks
/// (binary, then JSON with base64 data), its segment levels and detections reach a Rust
/// receiver, which reassembles the frame byte for byte.
#[test]
fn rust_reassembles_what_python_sends_in_version_2() {
    use sim_link::receiver::{AdaptiveCommand, Receiver, ReceiverConfig};
    let Some(mut py) = python() else { return };
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    socket
        .set_read_timeout(Some(std::time::Duration::from_secs(10)))
        .unwrap();
    let port = socket.local_addr().unwrap().port();
    let script = format!(
        r#"
import nightdrive_sim as nd
px = nd.transmission_bytes([(i % 7) / 6.0 for i in range(64 * 32)])
for json_lines in (False, True):
    c = nd.Client(("127.0.0.1", {port}), json_lines=json_lines)
    c.send_pixel_frame(4, 64, 32, px, chunk_px=500, frame_id=11 + json_lines)
    c.send_segment_levels(2, [1.0, 0.0, 0.5])
    c.send_detections([(7, 50.0, 1.75, 1.2), (7, 48.1, 2.1, 0.65)], frame=nd.FRAME_VEHICLE, age_us=20000)
"#
    );
    let out = py.args(["-c", &script]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let want: Vec<u8> = (0..64 * 32)
        .map(|i| ((i % 7) as f64 / 6.0 * 255.0 + 0.5) as u8)
        .collect();
    let mut buf = vec![0u8; 65536];
    for (round, json) in [(0u32, false), (1, true)] {
        let mut r = Receiver::new(ReceiverConfig::default());
        let now = std::time::Instant::now();
        // 5 chunks, the levels, the detections.
        for _ in 0..7 {
            let (n, from) = socket.recv_from(&mut buf).expect("a datagram from Python");
            assert_eq!(buf[0] == b'{', json);
            r.handle_from(&buf[..n], from, now).unwrap_or_else(|e| {
                panic!("{e:?}: {}", String::from_utf8_lossy(&buf[..n.min(200)]))
            });
        }
        let s = r.state();
        let AdaptiveCommand::Pixels {
            frame_id,
            width,
            height,
            transmission,
        } = &s.own.adaptive[&4].command
        else {
            panic!("no pixel frame")
        };
        assert_eq!((*frame_id, *width, *height), (11 + round, 64, 32));
        assert_eq!(&transmission[..], &want[..]);
        assert_eq!(
            s.own.adaptive[&2].command,
            AdaptiveCommand::Levels(std::sync::Arc::from(&[1.0, 0.0, 0.5][..]))
        );
        let d = s.detections.as_ref().unwrap();
        assert_eq!((d.frame, d.points.len()), (EyeFrame::Vehicle, 2));
        assert_eq!(d.points[1].position_m, [48.1, 2.1, 0.65]);
        assert_eq!(r.counters().pixel_frames_completed, 1);
    }
}
