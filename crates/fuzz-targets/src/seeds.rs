//! Where each target's runs start: the repository's own files (the bundled examples and the test
//! fixtures), and for the simulator protocol, whose packets no file holds, packets made with the
//! protocol's own encoders from one message of each kind.

use std::path::Path;

use sim_link::protocol::{
    DetectedPoint, Detections, EyeFrame, FLAG_STREAM_RESET, FrameAck, FrameRequest, HeadPose,
    Header, LampCommand, LampState, Message, PixelChunk, SegmentLevels, VehiclePose, encode,
    encode_json,
};

/// Largest seed file taken (larger lamps would make each run slow without reaching more code).
const MAX_SEED_BYTES: u64 = 64 << 10;

/// Files in `dir` (relative to the repository root) whose extension is one of `exts` (any case),
/// sorted, at most [`MAX_SEED_BYTES`] each.
fn files(dir: &str, exts: &[&str]) -> Vec<Vec<u8>> {
    named(dir, "", exts)
}

/// [`files`] whose name starts with `prefix`.
fn named(dir: &str, prefix: &str, exts: &[&str]) -> Vec<Vec<u8>> {
    let Ok(entries) = std::fs::read_dir(crate::repo_root().join(dir)) else {
        return Vec::new();
    };
    let mut paths: Vec<_> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
                && p.extension()
                    .is_some_and(|e| exts.iter().any(|x| e.eq_ignore_ascii_case(x)))
                && p.metadata()
                    .is_ok_and(|m| m.is_file() && m.len() <= MAX_SEED_BYTES)
        })
        .collect();
    paths.sort();
    paths.iter().filter_map(|p| std::fs::read(p).ok()).collect()
}

/// The photometry fixtures and the photometry regressions that must parse (`ok-*`).
pub fn ies() -> Vec<Vec<u8>> {
    let mut v = files("crates/photometry/tests/data/fixtures", &["ies"]);
    v.extend(named(
        "crates/photometry/tests/data/regressions",
        "ok-",
        &["ies"],
    ));
    v
}

pub fn ldt() -> Vec<Vec<u8>> {
    let mut v = files("crates/photometry/tests/data/fixtures", &["ldt"]);
    v.extend(named(
        "crates/photometry/tests/data/regressions",
        "ok-",
        &["ldt"],
    ));
    v
}

/// Each bundled scene with the first fragment it includes, that include renamed to
/// [`crate::scene::FRAGMENT`].
pub fn scene() -> Vec<Vec<u8>> {
    let dir = crate::repo_root().join("examples/scenes");
    let mut out = Vec::new();
    for top in files("examples/scenes", &["toml"]) {
        let text = String::from_utf8_lossy(&top).into_owned();
        let first_include = text.parse::<toml::Table>().ok().and_then(|t| {
            t.get("include")?
                .as_array()?
                .first()?
                .as_str()
                .map(String::from)
        });
        let (text, fragment) = match first_include {
            Some(inc) => match std::fs::read(dir.join(&inc)) {
                Ok(f) => (text.replace(&inc, crate::scene::FRAGMENT), f),
                Err(_) => (text, Vec::new()),
            },
            None => (text, Vec::new()),
        };
        out.push(crate::scene::join(text.as_bytes(), &fragment));
    }
    out.extend(adaptive_modules());
    out
}

/// The bundled adaptive modules as fragments that a luminaire pair names as its `file`, so that
/// the module text itself is mutated: paths point at the scratch folder's stand-in lamps, and
/// the pixel lamp is shrunk to the fuzz budget's `max_pixels`.
fn adaptive_modules() -> Vec<Vec<u8>> {
    let top = format!(
        "[[luminaire]]\nname = \"m\"\nfile = {:?}\nposition_m = [0.0, 0.5, 1.0]\npair = true\n",
        crate::scene::FRAGMENT
    );
    let lamps = crate::repo_root().join("examples/lamps");
    let mut out = Vec::new();
    for (file, from, to) in [
        (
            "matrix-84.toml",
            "\"matrix-84.ies\"",
            "\"../../lamps/matrix-84.ies\"",
        ),
        ("pixel-dmd.toml", "[1600, 800]", "[160, 80]"),
    ] {
        let Ok(text) = std::fs::read_to_string(lamps.join(file)) else {
            continue;
        };
        out.push(crate::scene::join(
            top.as_bytes(),
            text.replace(from, to).as_bytes(),
        ));
    }
    out
}

/// The bundled models, and the car again as a GLB (its base64 buffer as the binary chunk).
pub fn gltf() -> Vec<Vec<u8>> {
    let mut v = files("examples/models", &["gltf", "glb"]);
    if let Some(glb) = std::fs::read(crate::repo_root().join("examples/models/car.gltf"))
        .ok()
        .and_then(|t| glb_from_gltf(&t))
    {
        v.push(glb);
    }
    v
}

/// A GLB of a glTF whose single buffer is a base64 `data:` URI.
fn glb_from_gltf(text: &[u8]) -> Option<Vec<u8>> {
    let mut doc: serde_json::Value = serde_json::from_slice(text).ok()?;
    let buffer = doc.get_mut("buffers")?.get_mut(0)?.as_object_mut()?;
    let uri = buffer.remove("uri")?;
    let payload = uri.as_str()?.split_once(";base64,")?.1;
    let mut bin = scene::gltf_import::decode_base64(payload).ok()?;
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let mut json = serde_json::to_vec(&doc).ok()?;
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Some(out)
}

pub fn opendrive() -> Vec<Vec<u8>> {
    files("examples/scenes/parts", &["xodr"])
}

pub fn trajectory() -> Vec<Vec<u8>> {
    files("examples/cave", &["csv"])
}

/// One message of each kind (versions 1 and 2), with values inside every range the protocol
/// checks.
pub fn messages() -> Vec<Message> {
    let lamp = |index, on| LampCommand {
        index,
        on,
        dim: 0.5,
        aim_yaw_deg: -1.5,
        aim_pitch_deg: 0.57,
        segment_mask: u64::MAX,
    };
    vec![
        Message::VehiclePose(VehiclePose {
            vehicle: 0,
            position_m: [12.5, -3.25, 0.1],
            yaw_deg: 90.0,
            pitch_deg: -1.5,
            roll_deg: 0.25,
            speed_mps: 13.9,
            steering_deg: -4.0,
        }),
        Message::LampState(LampState {
            vehicle: 3,
            lamps: vec![lamp(0, true), lamp(1, false), lamp(7, true)],
        }),
        Message::HeadPose(HeadPose {
            frame: EyeFrame::Room,
            position_m: [0.1, -0.2, 1.2],
        }),
        Message::FrameRequest(FrameRequest { request_id: 42 }),
        Message::FrameAck(FrameAck {
            request_id: 42,
            applied_count: 9,
            frame_index: 1 << 40,
            checksum: 0xdead_beef_0123_4567,
            latency_us: 1234,
            dropped_count: 3,
        }),
        Message::SegmentLevels(SegmentLevels {
            vehicle: 0,
            lamp: 2,
            levels: vec![1.0, 0.75, 0.0, 0.0, 0.5, 1.0],
        }),
        // The middle chunk of a 24 × 10 frame in chunks of 100 pixels.
        Message::PixelChunk(PixelChunk {
            vehicle: 0,
            lamp: 4,
            encoding: 0,
            frame_id: 3,
            width: 24,
            height: 10,
            chunk_px: 100,
            chunk_index: 1,
            chunk_count: 3,
            data: (0..100).map(|i| (i * 5) as u8).collect(),
        }),
        Message::Detections(Detections {
            frame: EyeFrame::Vehicle,
            age_us: 50_000,
            points: vec![
                DetectedPoint {
                    id: 1,
                    position_m: [98.1, 2.12, 1.2],
                },
                DetectedPoint {
                    id: 2,
                    position_m: [60.0, -0.75, 0.8],
                },
            ],
        }),
    ]
}

fn header(i: usize) -> Header {
    Header {
        sequence: i as u32 * 1000 + 1,
        timestamp_us: 283_000 + i as u64,
        flags: if i.is_multiple_of(2) {
            FLAG_STREAM_RESET
        } else {
            0
        },
    }
}

pub fn protocol_binary() -> Vec<Vec<u8>> {
    messages()
        .iter()
        .enumerate()
        .filter_map(|(i, m)| encode(&header(i), m).ok())
        .collect()
}

/// The examples of `docs/sim-protocol.md` and one message of each kind.
pub fn protocol_json() -> Vec<Vec<u8>> {
    let doc = std::fs::read_to_string(crate::repo_root().join("docs/sim-protocol.md"));
    let mut v: Vec<Vec<u8>> = doc
        .iter()
        .flat_map(|d| d.lines())
        .filter(|l| l.starts_with("{\"v\":"))
        .map(|l| l.as_bytes().to_vec())
        .collect();
    v.extend(
        messages()
            .iter()
            .enumerate()
            .map(|(i, m)| encode_json(&header(i), m).into_bytes()),
    );
    v
}

/// Recordings written by the server's recorder: every binary and JSON seed packet, and one of
/// junk (a recording keeps bad packets too).
pub fn recording() -> Vec<Vec<u8>> {
    let mut datagrams = protocol_binary();
    datagrams.extend(protocol_json());
    datagrams.push(b"junk".to_vec());
    let Ok(dir) = tempfile::tempdir() else {
        return Vec::new();
    };
    let write = |name: &str, items: &[Vec<u8>]| -> Option<Vec<u8>> {
        let path = dir.path().join(name);
        record(&path, items).ok()?;
        std::fs::read(&path).ok()
    };
    [
        write("all.ndrec", &datagrams),
        write("one.ndrec", &datagrams[..1]),
    ]
    .into_iter()
    .flatten()
    .collect()
}

fn record(path: &Path, datagrams: &[Vec<u8>]) -> std::io::Result<()> {
    use sim_link::record::{DEFAULT_MAX_RECORDING_BYTES, Recorder};
    let mut r = Recorder::create(path, DEFAULT_MAX_RECORDING_BYTES)?;
    for (i, d) in datagrams.iter().enumerate() {
        r.write(std::time::Duration::from_micros(1000 * i as u64), d)?;
    }
    r.flush()
}
