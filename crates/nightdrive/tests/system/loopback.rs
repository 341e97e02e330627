//! End to end on loopback (127.0.0.1 only, bounded in packets and time): a headless server with
//! the probe stand-in renderer in a thread, a client in the test.
//!
//! 1. Poses and lamp changes are sent in lock-step; after each ack, the illuminance the server
//!    computed at road probe points is compared with a closed form written here from the
//!    geometry alone (so "the lamps moved as sent" is checked physically, not by checksum alone).
//! 2. 10 000 bad packets, of known kinds, mixed with good ones and paced by frame acks: nothing
//!    crashes, every good packet is applied, and each drop counter equals what was sent.

//! 3. Lock-step as documented, with a slow stand-in renderer: a frame per request holding exactly
//!    the packets before it, latency from receipt, two clients answered alike, a recording that
//!    can be followed while the server runs, and a burst beyond the bounded queue counted.
//!
//! Latency (receipt → frame completion) is printed; run with `--nocapture` to see it.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use glam::DVec3;
use sim_link::client::Client;
use sim_link::probe::{Probe, ProbeFrame, ProbeLamp, ProbeSink, linear_test_lamp};
use sim_link::protocol::{
    self, EyeFrame, FrameAck, HeadPose, Header, LampCommand, LampState, Message, VehiclePose,
};
use sim_link::receiver::{DropReason, ReceiverConfig, Staleness};
use sim_link::server::{self, ServeEvent, ServeOptions, Server, ServerConfig};

const I0: f64 = 20_000.0;
const DH: f64 = 100.0;
const DV: f64 = 300.0;
const LIMIT_DEG: f64 = 40.0;
const LAMP_Y: [f64; 2] = [0.7, -0.7];
const LAMP_Z: f64 = 0.65;
const ACK_TIMEOUT: Duration = Duration::from_secs(10);

fn probes() -> Vec<Probe> {
    [(15.0, 0.0), (25.0, 2.0), (40.0, -3.0), (10.0, 5.0)]
        .into_iter()
        .map(|(x, y)| Probe {
            position_m: DVec3::new(x, y, 0.0),
            normal: DVec3::Z,
        })
        .collect()
}

struct Running {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    last: Arc<std::sync::Mutex<ProbeFrame>>,
    handle: std::thread::JoinHandle<Server>,
}

fn start() -> Running {
    let lamps = LAMP_Y
        .iter()
        .enumerate()
        .map(|(i, y)| ProbeLamp {
            name: format!("lamp{i}"),
            position_m: DVec3::new(0.0, *y, LAMP_Z),
            aim_deg: [0.0; 3],
            distribution: linear_test_lamp(I0, DH, DV, LIMIT_DEG),
        })
        .collect();
    let mut sink = ProbeSink::new(lamps, probes());
    let last = sink.last_frame();
    let mut server = Server::bind("127.0.0.1:0".parse().unwrap(), ServerConfig::default()).unwrap();
    let addr = server.local_addr().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let options = ServeOptions {
        frame_interval: None, // lock-step
        max_duration: Some(Duration::from_secs(120)),
        stop: Some(stop.clone()),
        ..Default::default()
    };
    let handle = std::thread::spawn(move || {
        server::serve(&mut server, &mut sink, None, &options, &mut |_| {}).unwrap();
        server
    });
    Running {
        addr,
        stop,
        last,
        handle,
    }
}

/// Closed form for the linear test lamp: a lamp at `lamp_w` (world) whose frame is the vehicle's
/// rotated by yaw `yaw_deg` then pitched by `pitch_deg`: H, V of the probe from plain
/// trigonometry, `I = I0 + DH·H + DV·V` inside ±LIMIT, `E = dim · I · cos α / r²`.
fn expected_lux(lamp_w: DVec3, yaw_deg: f64, pitch_deg: f64, dim: f64, probe: DVec3) -> f64 {
    let to = probe - lamp_w;
    let r = to.length();
    // Undo the yaw (about z), then the pitch (about the lamp's y).
    let (sy, cy) = yaw_deg.to_radians().sin_cos();
    let fwd = DVec3::new(to.x * cy + to.y * sy, -to.x * sy + to.y * cy, to.z);
    let (sp, cp) = pitch_deg.to_radians().sin_cos();
    let d = DVec3::new(fwd.x * cp - fwd.z * sp, fwd.y, fwd.x * sp + fwd.z * cp) / r;
    let h = (-d.y).atan2(d.x).to_degrees();
    let v = d.z.asin().to_degrees();
    if h.abs() > LIMIT_DEG || v.abs() > LIMIT_DEG {
        return 0.0;
    }
    let cos_incidence = -to.z / r;
    dim * (I0 + DH * h + DV * v) * cos_incidence / (r * r)
}

fn pose(x: f64, y: f64, yaw_deg: f32) -> Message {
    Message::VehiclePose(VehiclePose {
        vehicle: 0,
        position_m: [x, y, 0.0],
        yaw_deg,
        pitch_deg: 0.0,
        roll_deg: 0.0,
        speed_mps: 0.0,
        steering_deg: 0.0,
    })
}

fn lamp(index: u16, on: bool, dim: f32, aim_pitch_deg: f32) -> LampCommand {
    LampCommand {
        index,
        on,
        dim,
        aim_yaw_deg: 0.0,
        aim_pitch_deg,
        segment_mask: u64::MAX,
    }
}

fn ack(c: &mut Client) -> FrameAck {
    c.request_frame(ACK_TIMEOUT)
        .unwrap()
        .expect("frame ack within the timeout")
}

#[test]
fn lamps_move_as_sent_and_bad_packets_are_counted_and_dropped() {
    let run = start();
    let mut c = Client::connect(run.addr).unwrap();

    // ---- 1. the lamps move as sent
    struct Case {
        x: f64,
        y: f64,
        yaw: f64,
        lamps: [(bool, f64, f64); 2], // on, dim, aim pitch
    }
    let cases = [
        Case {
            x: 0.0,
            y: 0.0,
            yaw: 0.0,
            lamps: [(true, 1.0, 0.0), (true, 1.0, 0.0)],
        },
        Case {
            x: 3.0,
            y: -1.0,
            yaw: 0.0,
            lamps: [(true, 1.0, 0.0), (true, 1.0, 0.0)],
        },
        Case {
            x: 3.0,
            y: -1.0,
            yaw: 10.0,
            lamps: [(true, 0.5, 0.0), (false, 1.0, 0.0)],
        },
        Case {
            x: 0.0,
            y: 0.0,
            yaw: 0.0,
            lamps: [(true, 1.0, 1.5), (true, 0.25, -2.0)],
        },
        Case {
            x: 0.0,
            y: 0.0,
            yaw: 180.0,
            lamps: [(true, 1.0, 0.0), (true, 1.0, 0.0)],
        },
    ];
    let mut checksums = Vec::new();
    for (k, case) in cases.iter().enumerate() {
        c.send(&pose(case.x, case.y, case.yaw as f32)).unwrap();
        let cmds = (0..2).map(|i| {
            lamp(
                i as u16,
                case.lamps[i].0,
                case.lamps[i].1 as f32,
                case.lamps[i].2 as f32,
            )
        });
        c.send(&Message::LampState(LampState {
            vehicle: 0,
            lamps: cmds.collect(),
        }))
        .unwrap();
        let a = ack(&mut c);
        let frame = run.last.lock().unwrap().clone();
        assert_eq!(
            a.checksum,
            sim_link::probe::checksum(&frame),
            "ack checksum is the frame's"
        );
        assert_eq!(
            a.applied_count as usize,
            3 * (k + 1),
            "pose + lamps + request per case"
        );
        let (sy, cy) = case.yaw.to_radians().sin_cos();
        for (li, (on, dim, pitch)) in case.lamps.iter().enumerate() {
            let lamp_w = DVec3::new(case.x - LAMP_Y[li] * sy, case.y + LAMP_Y[li] * cy, LAMP_Z);
            for (pi, p) in probes().iter().enumerate() {
                let want = if *on {
                    expected_lux(lamp_w, case.yaw, *pitch, *dim, p.position_m)
                } else {
                    0.0
                };
                let got = frame[li][pi];
                assert!(
                    (got - want).abs() <= 1e-9 * want.abs().max(1e-3),
                    "case {k} lamp {li} probe {pi}: {got} lx vs {want} lx"
                );
            }
        }
        checksums.push(a.checksum);
    }
    // Turned around, the probes ahead are outside both beams.
    assert!(run.last.lock().unwrap().iter().flatten().all(|e| *e == 0.0));
    assert!(
        expected_lux(
            DVec3::new(0.0, 0.7, LAMP_Z),
            0.0,
            0.0,
            1.0,
            DVec3::new(15.0, 0.0, 0.0)
        ) > 1.0
    );
    assert_eq!(
        checksums
            .iter()
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        checksums.len()
    );

    // ---- 2. 10 000 bad packets of known kinds mixed with good ones
    let mut expected: std::collections::BTreeMap<DropReason, u64> = Default::default();
    let mut good_sent = 0u64;
    let mut rng = 0x1234_5678_9abc_def0u64;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let fix_crc = |b: &mut Vec<u8>| {
        let n = b.len() - 4;
        let crc = crc32(&b[..n]);
        b[n..].copy_from_slice(&crc.to_le_bytes());
    };
    let (rounds, bad_per_round) = (100, 100);
    let mut request_latency_us = Vec::new();
    let mut last_pose = (0.0, 0.0, 0.0f64);
    for round in 0..rounds {
        // Good: a pose (binary), lamps (JSON every other round), a head pose.
        let x = round as f64 * 0.5;
        let yaw = (round % 7) as f64 * 2.0 - 6.0;
        last_pose = (x, 0.3, yaw);
        let h = c.next_header(&pose(x, 0.3, yaw as f32));
        let good_pose = protocol::encode(&h, &pose(x, 0.3, yaw as f32)).unwrap();
        c.send_raw(&good_pose).unwrap();
        c.set_json(round % 2 == 1);
        c.send(&Message::LampState(LampState {
            vehicle: 0,
            lamps: vec![lamp(0, true, 0.8, 0.0), lamp(1, true, 0.8, 0.5)],
        }))
        .unwrap();
        c.send(&Message::HeadPose(HeadPose {
            frame: EyeFrame::Vehicle,
            position_m: [-1.5, 0.35, 1.2],
        }))
        .unwrap();
        c.set_json(false);
        good_sent += 3;
        for i in 0..bad_per_round {
            let kind = (i + round) % 12;
            let mut b = good_pose.clone();
            let reason = match kind {
                0 => {
                    let cut = (next() as usize) % b.len();
                    b.truncate(cut);
                    DropReason::Truncated
                }
                1 => {
                    b[(next() % 4) as usize] ^= 0x20;
                    DropReason::BadMagic
                }
                2 => {
                    b[4] = 3 + (next() % 200) as u8;
                    DropReason::UnknownVersion
                }
                3 => {
                    b.extend_from_slice(&[0u8; 3]);
                    DropReason::LengthMismatch
                }
                4 => {
                    let pos = 24 + (next() as usize) % (b.len() - 28);
                    b[pos] ^= 1 << (next() % 8);
                    DropReason::BadChecksum
                }
                5 => {
                    b[6] = 6 + (next() % 200) as u8;
                    fix_crc(&mut b);
                    DropReason::UnknownType
                }
                6 => {
                    let hdr = Header {
                        sequence: h.sequence.wrapping_add(1_000_000),
                        timestamp_us: 0,
                        flags: 0,
                    };
                    b = protocol::encode(
                        &hdr,
                        &Message::LampState(LampState {
                            vehicle: 0,
                            lamps: vec![lamp(0, true, 2.0, 0.0)],
                        }),
                    )
                    .unwrap();
                    DropReason::InvalidValue
                }
                7 => {
                    b = br#"{"v":1,"seq":1,"type":"vehicle_pose","vehicle":0}"#.to_vec();
                    DropReason::BadJson
                }
                8 => DropReason::Duplicate, // the good pose again, same sequence number
                9 => {
                    let hdr = Header {
                        sequence: h.sequence.wrapping_sub(100),
                        timestamp_us: 0,
                        flags: 0,
                    };
                    b = protocol::encode(&hdr, &pose(-999.0, 0.0, 0.0)).unwrap();
                    DropReason::OutOfOrder
                }
                10 => {
                    b = (0..8 + next() % 100)
                        .map(|_| (next() % 256) as u8)
                        .collect();
                    b[0] = b'#';
                    DropReason::BadMagic
                }
                _ => {
                    b = br#"{"v":3,"seq":9,"type":"frame_request","request_id":1}"#.to_vec();
                    DropReason::UnknownVersion
                }
            };
            c.send_raw(&b).unwrap();
            *expected.entry(reason).or_insert(0) += 1;
        }
        let a = ack(&mut c);
        request_latency_us.push(a.latency_us);
    }
    let total_bad: u64 = expected.values().sum();
    assert_eq!(total_bad, 10_000);

    // The state is the last good one, whatever came after it.
    let frame = run.last.lock().unwrap().clone();
    let (x, y, yaw) = last_pose;
    let (sy, cy) = yaw.to_radians().sin_cos();
    for (li, pitch) in [0.0, 0.5].into_iter().enumerate() {
        let lamp_w = DVec3::new(x - LAMP_Y[li] * sy, y + LAMP_Y[li] * cy, LAMP_Z);
        for (pi, p) in probes().iter().enumerate() {
            let want = expected_lux(lamp_w, yaw, pitch, 0.8, p.position_m);
            assert!((frame[li][pi] - want).abs() <= 1e-9 * want.abs().max(1e-3));
        }
    }

    run.stop.store(true, Ordering::Relaxed);
    let server = run.handle.join().expect("server thread did not panic");
    let counters = server.counters();
    let requests = cases.len() as u64 + rounds as u64;
    let good_total = 2 * cases.len() as u64 + good_sent + requests;
    let sent_total = good_total + total_bad;
    println!("counters: {counters:#?}");
    assert_eq!(
        counters.received, sent_total,
        "every datagram arrived (large receive buffer, paced)"
    );
    assert_eq!(
        counters.applied, good_total,
        "every good packet was applied"
    );
    for reason in DropReason::ALL {
        assert_eq!(
            counters.dropped(reason),
            expected.get(&reason).copied().unwrap_or(0),
            "{reason:?}"
        );
    }
    assert!(counters.balanced());
    assert_eq!(server.frames_rendered(), requests);
    assert_eq!(server.ack_send_errors(), 0);

    let q = |s: &sim_link::server::LatencyStats, p| s.quantile_us(p).unwrap();
    let st = server.state_latency();
    let rq = server.request_latency();
    println!(
        "latency receipt → frame complete, headless probe sink, loopback: state packets n={} median {} µs p99 {} µs; \
         frame requests n={} median {} µs p99 {} µs; SO_RCVBUF granted {} B",
        st.count(),
        q(st, 0.5),
        q(st, 0.99),
        rq.count(),
        q(rq, 0.5),
        q(rq, 0.99),
        server.recv_buffer_bytes()
    );
    assert_eq!(rq.count() as u64, requests);
    assert_eq!(request_latency_us.len(), rounds);
}

/// CRC-32 (IEEE 802.3, reflected, poly 0xEDB88320) written out, to fix up test packets
/// independently of the crate's own encoder.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xedb8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn staleness_and_free_running_frames() {
    // Free-running at 200 Hz for a bounded time; silence must not stall rendering, and the held
    // state goes stale once after the configured timeout.
    let mut sink = ProbeSink::new(Vec::new(), Vec::new());
    let config = ServerConfig {
        receiver: ReceiverConfig {
            stale_after: Duration::from_millis(100),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut server = Server::bind("127.0.0.1:0".parse().unwrap(), config).unwrap();
    let mut c = Client::connect(server.local_addr().unwrap()).unwrap();
    c.send(&pose(1.0, 2.0, 0.0)).unwrap();
    assert_eq!(server.receive(Duration::from_secs(5)).unwrap(), 1);
    let options = ServeOptions {
        frame_interval: Some(Duration::from_millis(5)),
        max_duration: Some(Duration::from_millis(400)),
        ..Default::default()
    };
    let (mut frames, mut events) = (0, Vec::new());
    server::serve(&mut server, &mut sink, None, &options, &mut |e| match e {
        ServeEvent::Frame(_) => frames += 1,
        other => events.push(other),
    })
    .unwrap();
    assert!(frames >= 20, "only {frames} frames in 400 ms at 200 Hz");
    let stale = events
        .iter()
        .filter(|e| matches!(e, ServeEvent::Staleness(Staleness::BecameStale { .. })))
        .count();
    assert_eq!(stale, 1, "{events:?}");
    assert_eq!(
        server.receiver().state().own.pose.unwrap().position_m,
        DVec3::new(1.0, 2.0, 0.0),
        "held"
    );
}

/// A stand-in renderer that takes `delay` per frame and keeps the own vehicle's x of each frame,
/// so a test can see which packets a frame held and let packets queue during a render.
struct SlowSink {
    delay: Duration,
    own_x: Arc<std::sync::Mutex<Vec<Option<f64>>>>,
}

impl server::FrameSink for SlowSink {
    fn render(
        &mut self,
        input: &server::FrameInput<'_>,
    ) -> Result<server::FrameOutput, server::SinkError> {
        std::thread::sleep(self.delay);
        let x = input.state.own.pose.map(|p| p.position_m.x);
        self.own_x.lock().unwrap().push(x);
        Ok(server::FrameOutput {
            checksum: input.frame_index,
        })
    }
}

struct SlowRunning {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    own_x: Arc<std::sync::Mutex<Vec<Option<f64>>>>,
    handle: std::thread::JoinHandle<Server>,
}

fn start_slow(
    delay: Duration,
    config: ServerConfig,
    recording: Option<&std::path::Path>,
) -> SlowRunning {
    let own_x = Arc::new(std::sync::Mutex::new(Vec::new()));
    let mut sink = SlowSink {
        delay,
        own_x: own_x.clone(),
    };
    let mut server = Server::bind("127.0.0.1:0".parse().unwrap(), config).unwrap();
    if let Some(path) = recording {
        server.set_recorder(sim_link::record::Recorder::create(path, 1 << 20).unwrap());
    }
    let addr = server.local_addr().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let options = ServeOptions {
        max_duration: Some(Duration::from_secs(60)),
        stop: Some(stop.clone()),
        ..Default::default()
    };
    let handle = std::thread::spawn(move || {
        server::serve(&mut server, &mut sink, None, &options, &mut |_| {}).unwrap();
        server
    });
    SlowRunning {
        addr,
        stop,
        own_x,
        handle,
    }
}

fn request(c: &mut Client, request_id: u32) {
    c.send(&Message::FrameRequest(protocol::FrameRequest {
        request_id,
    }))
    .unwrap();
}

fn wait_ack(c: &mut Client, request_id: u32) -> FrameAck {
    c.wait_ack(request_id, ACK_TIMEOUT)
        .unwrap()
        .unwrap_or_else(|| panic!("no ack for request {request_id}"))
}

/// Packets queued while a frame renders: each frame request gets a frame of its own holding
/// exactly the packets received before it (from its applied count and the pose it shows), and
/// its `latency_us` runs from its receipt, so it covers the wait for the render in progress
/// (within a few ms of what the client measures) and not just its own frame.
#[test]
fn each_request_gets_its_own_frame_timed_from_receipt() {
    let delay = Duration::from_millis(150);
    let run = start_slow(delay, ServerConfig::default(), None);
    let mut c = Client::connect(run.addr).unwrap();
    let first = c
        .request_frame(ACK_TIMEOUT)
        .unwrap()
        .expect("the server answers");
    assert_eq!(first.applied_count, 1);
    request(&mut c, 10);
    std::thread::sleep(Duration::from_millis(30)); // frame of request 10 in progress
    c.send(&pose(1.0, 0.0, 0.0)).unwrap();
    let sent_11 = std::time::Instant::now();
    request(&mut c, 11);
    c.send(&pose(2.0, 0.0, 0.0)).unwrap();
    request(&mut c, 12);
    let a10 = wait_ack(&mut c, 10);
    let a11 = wait_ack(&mut c, 11);
    let waited_11 = sent_11.elapsed();
    let a12 = wait_ack(&mut c, 12);
    run.stop.store(true, Ordering::Relaxed);
    run.handle.join().unwrap();
    let own_x = run.own_x.lock().unwrap().clone();
    let frames: Vec<u64> = [a10, a11, a12].iter().map(|a| a.frame_index).collect();
    assert_eq!(frames, [1, 2, 3], "one frame per request");
    assert_eq!(
        [a10.applied_count, a11.applied_count, a12.applied_count],
        [2, 4, 6],
        "each frame holds the packets before its request and none after"
    );
    assert_eq!(own_x[1], None);
    assert_eq!(own_x[2], Some(1.0));
    assert_eq!(own_x[3], Some(2.0));
    let latency = Duration::from_micros(a11.latency_us as u64);
    println!(
        "request 11: server latency {latency:?}, client waited {waited_11:?}, render {delay:?}"
    );
    assert!(latency <= waited_11, "{latency:?} > {waited_11:?}");
    assert!(
        waited_11 - latency < Duration::from_millis(80),
        "latency {latency:?} misses the wait for the frame in progress (client waited {waited_11:?})"
    );
}

/// Two clients in lock-step with the same sequence numbers are both answered, every time (their
/// streams are their own); a repeated request datagram is dropped as a duplicate and, as
/// documented, gets no reply.
#[test]
fn two_clients_in_lock_step_are_both_answered() {
    let run = start_slow(Duration::from_millis(1), ServerConfig::default(), None);
    let mut a = Client::connect(run.addr).unwrap();
    let mut b = Client::connect(run.addr).unwrap();
    for round in 0..5 {
        for (name, c) in [("a", &mut a), ("b", &mut b)] {
            let ack = c.request_frame(Duration::from_secs(5)).unwrap();
            assert!(ack.is_some(), "client {name}, round {round}: no ack");
        }
    }
    let h = Header {
        sequence: 100,
        timestamp_us: 0,
        flags: 0,
    };
    let bytes = protocol::encode(
        &h,
        &Message::FrameRequest(protocol::FrameRequest { request_id: 99 }),
    )
    .unwrap();
    a.send_raw(&bytes).unwrap();
    assert!(a.wait_ack(99, ACK_TIMEOUT).unwrap().is_some());
    a.send_raw(&bytes).unwrap();
    assert!(
        a.wait_ack(99, Duration::from_millis(300))
            .unwrap()
            .is_none(),
        "a dropped request is not answered"
    );
    run.stop.store(true, Ordering::Relaxed);
    let server = run.handle.join().unwrap();
    assert_eq!(server.counters().dropped(DropReason::Duplicate), 1);
    assert_eq!(server.counters().applied, 11);
}

/// `serve --record` can be followed while the server runs: every datagram (good or bad) is in
/// the file, in order, soon after it arrived, with no frame rendered in between.
#[test]
fn a_recording_can_be_read_while_the_server_runs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("live.ndrec");
    let run = start_slow(
        Duration::from_millis(1),
        ServerConfig::default(),
        Some(&path),
    );
    let mut c = Client::connect(run.addr).unwrap();
    let mut sent = Vec::new();
    for k in 0..20 {
        let m = pose(k as f64, 0.0, 0.0);
        let h = c.next_header(&m);
        sent.push(protocol::encode(&h, &m).unwrap());
        c.send_raw(sent.last().unwrap()).unwrap();
    }
    sent.push(b"not a packet".to_vec());
    c.send_raw(sent.last().unwrap()).unwrap();
    let t0 = std::time::Instant::now();
    let got = loop {
        let got = sim_link::record::read_recording(&path).map(|r| r.len());
        if got.as_ref().is_ok_and(|n| *n == sent.len()) || t0.elapsed() > Duration::from_secs(3) {
            break sim_link::record::read_recording(&path);
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let followed_in = t0.elapsed();
    let frames = run.own_x.lock().unwrap().len();
    run.stop.store(true, Ordering::Relaxed);
    run.handle.join().unwrap();
    let got = got.expect("the recording is readable while serve runs");
    println!("recording complete {followed_in:?} after the last datagram was sent");
    assert_eq!(frames, 0, "no frame was rendered, so no frame flushed it");
    let bytes: Vec<Vec<u8>> = got.into_iter().map(|d| d.bytes).collect();
    assert_eq!(bytes, sent);
}

/// The queue between the receiving thread and the serve loop is bounded: a burst sent while a
/// frame renders fills it, the rest are counted as `queue_full` (received, dropped, balanced),
/// and the server goes on answering.
#[test]
fn a_burst_beyond_the_queue_is_counted_and_dropped() {
    let config = ServerConfig {
        max_queued_datagrams: 8,
        ..Default::default()
    };
    let run = start_slow(Duration::from_millis(300), config, None);
    let mut c = Client::connect(run.addr).unwrap();
    request(&mut c, 1);
    std::thread::sleep(Duration::from_millis(50)); // its frame renders for 300 ms
    let burst = 200;
    for k in 0..burst {
        c.send(&pose(k as f64, 0.0, 0.0)).unwrap();
    }
    wait_ack(&mut c, 1);
    let last = c
        .request_frame(ACK_TIMEOUT)
        .unwrap()
        .expect("still answering");
    run.stop.store(true, Ordering::Relaxed);
    let server = run.handle.join().unwrap();
    let counters = server.counters();
    println!("counters after a burst of {burst}: {counters:#?}");
    let full = counters.dropped(DropReason::QueueFull);
    assert_eq!(counters.received, burst + 2);
    assert!(counters.balanced());
    assert!(
        full >= burst - 8 - 8 && full <= burst - 8,
        "{full} of {burst} dropped as queue_full with a queue of 8"
    );
    assert_eq!(counters.applied, burst + 2 - full);
    assert_eq!(last.dropped_count as u64, full);
}

/// A frame request sent as JSON is answered with a binary `frame_ack`, as documented.
#[test]
fn a_json_request_is_answered_in_binary() {
    let run = start_slow(Duration::from_millis(1), ServerConfig::default(), None);
    let socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    socket.set_read_timeout(Some(ACK_TIMEOUT)).unwrap();
    let line = br#"{"v":1,"seq":0,"reset":true,"type":"frame_request","request_id":77}"#;
    socket.send_to(line, run.addr).unwrap();
    let mut buf = [0u8; 2048];
    let (n, _) = socket.recv_from(&mut buf).expect("an ack");
    run.stop.store(true, Ordering::Relaxed);
    run.handle.join().unwrap();
    assert_eq!(
        &buf[..4],
        b"NDSL",
        "{:?}",
        String::from_utf8_lossy(&buf[..n])
    );
    let p = protocol::decode(&buf[..n]).unwrap();
    let Message::FrameAck(a) = p.message else {
        panic!("{:?}", p.message)
    };
    assert_eq!(a.request_id, 77);
    assert_eq!(
        (p.header.sequence, p.header.flags),
        (0, protocol::FLAG_STREAM_RESET),
        "the first ack starts the server's ack stream"
    );
}

#[test]
fn a_free_running_rate_that_cannot_be_held_is_reported_each_second() {
    // 200 frames/s asked, 25 ms per frame: at most 40 frames/s are possible.
    let run = |delay_ms: u64, interval_ms: u64| {
        let mut sink = SlowSink {
            delay: Duration::from_millis(delay_ms),
            own_x: Default::default(),
        };
        let mut server =
            Server::bind("127.0.0.1:0".parse().unwrap(), ServerConfig::default()).unwrap();
        let options = ServeOptions {
            frame_interval: Some(Duration::from_millis(interval_ms)),
            max_duration: Some(Duration::from_millis(2500)),
            ..Default::default()
        };
        let mut behind = Vec::new();
        server::serve(&mut server, &mut sink, None, &options, &mut |e| {
            if let ServeEvent::RateBehind {
                target_fps,
                achieved_fps,
            } = e
            {
                behind.push((target_fps, achieved_fps));
            }
        })
        .unwrap();
        behind
    };
    let behind = run(25, 5);
    assert_eq!(behind.len(), 2, "once per second over 2.5 s: {behind:?}");
    for (target, achieved) in behind {
        assert!((target - 200.0).abs() < 1e-9, "{target}");
        // At most 40 frames/s, give or take the frame at the window's edge.
        assert!(achieved > 5.0 && achieved <= 42.0, "{achieved}");
    }
    // 10 frames/s asked of a sink that needs nothing: the schedule holds, nothing is reported.
    assert!(run(0, 100).is_empty());
}
