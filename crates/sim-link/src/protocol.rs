//! The nightdrive simulator protocol, versions 1 and 2: binary (little-endian, fixed header,
//! CRC-32 trailer) and a JSON-lines variant. Version 2 adds the adaptive-beam messages (segment
//! levels, pixel frames in chunks, detection lists) and leaves every version-1 message as it was. The byte table is in `docs/sim-protocol.md`; this module is
//! its one implementation in Rust (the Python client in `clients/python` is written independently
//! from the same table, and a test decodes its bytes here).
//!
//! Decoding never panics: every length is checked before it is read, and every failure is a
//! [`DecodeError`] that names why the bytes were refused.

use serde::{Deserialize, Serialize};

/// First four bytes of every binary packet: ASCII "NDSL".
pub const MAGIC: [u8; 4] = *b"NDSL";
/// The newest protocol version this crate reads; a message is written with the oldest version
/// that has it ([`MessageKind::version`]), so a version-1 message is the same bytes as ever.
pub const VERSION: u16 = 2;
/// The oldest version this crate reads.
pub const MIN_VERSION: u16 = 1;
/// Bytes in the fixed header.
pub const HEADER_LEN: usize = 24;
/// Bytes in the CRC-32 trailer.
pub const TRAILER_LEN: usize = 4;
/// Most lamps one lamp-state message may carry (keeps a packet well under 1500 bytes).
pub const MAX_LAMPS_PER_MESSAGE: usize = 48;
/// Lamp indices are below this (bounds the state a sender can make the receiver hold).
pub const MAX_LAMP_INDEX: u16 = 256;
/// Header flag bit 0: the sender (re)started its sequence numbering with this packet.
pub const FLAG_STREAM_RESET: u8 = 0x01;
/// Vehicle id of the own (ego) vehicle; any other id is another road user.
pub const OWN_VEHICLE: u32 = 0;
/// Most segment levels in one `segment_levels` message (the scene's limit of a module's segments).
pub const MAX_SEGMENTS: usize = 1024;
/// Most pixels per side of a pixel frame (the scene's limit of a pixel grid).
pub const MAX_PIXEL_SIDE: u16 = 8192;
/// Most pixels of one pixel frame (the scene's `max_pixels` default).
pub const MAX_PIXEL_FRAME_PX: u32 = 1 << 25;
/// Most pixels (bytes) one `pixel_chunk` carries: the datagram stays under the 65 507 bytes of a
/// UDP datagram over IPv4.
pub const MAX_PIXEL_CHUNK_PX: u32 = 65_000;
/// Most points in one `detections` message.
pub const MAX_DETECTION_POINTS: usize = 256;
/// Most a detection's `age_us` may be (10 s).
pub const MAX_DETECTION_AGE_US: u32 = 10_000_000;

/// Message type codes (header byte 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MessageKind {
    VehiclePose = 1,
    LampState = 2,
    HeadPose = 3,
    FrameRequest = 4,
    FrameAck = 5,
    SegmentLevels = 6,
    PixelChunk = 7,
    Detections = 8,
}

impl MessageKind {
    pub fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            1 => Self::VehiclePose,
            2 => Self::LampState,
            3 => Self::HeadPose,
            4 => Self::FrameRequest,
            5 => Self::FrameAck,
            6 => Self::SegmentLevels,
            7 => Self::PixelChunk,
            8 => Self::Detections,
            _ => return None,
        })
    }

    /// The type of `code` in a packet of `version`: a version-1 packet has no adaptive-beam
    /// messages.
    pub fn from_code_in(code: u8, version: u16) -> Option<Self> {
        Self::from_code(code).filter(|k| k.version() <= version)
    }

    pub fn code(self) -> u8 {
        self as u8
    }

    /// The protocol version that introduced this message (and that it is written with).
    pub fn version(self) -> u16 {
        match self {
            Self::SegmentLevels | Self::PixelChunk | Self::Detections => 2,
            _ => 1,
        }
    }

    /// Every message type, in code order.
    pub const ALL: [MessageKind; 8] = [
        Self::VehiclePose,
        Self::LampState,
        Self::HeadPose,
        Self::FrameRequest,
        Self::FrameAck,
        Self::SegmentLevels,
        Self::PixelChunk,
        Self::Detections,
    ];

    /// The type of a JSON message's `"type"` name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::VehiclePose => "vehicle_pose",
            Self::LampState => "lamp_state",
            Self::HeadPose => "head_pose",
            Self::FrameRequest => "frame_request",
            Self::FrameAck => "frame_ack",
            Self::SegmentLevels => "segment_levels",
            Self::PixelChunk => "pixel_chunk",
            Self::Detections => "detections",
        }
    }
}

/// Pose of a vehicle in the world frame (x east, y north, z up). The vehicle frame is ISO 8855
/// (x forward, y left, z up, origin on the ground below the middle of the front axle); angles are
/// Tait–Bryan z-y'-x'' as in `docs/conventions.md` (positive yaw turns left, positive pitch is
/// nose down, positive roll is right side down). Yaw 0 points the vehicle's x along world x.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct VehiclePose {
    /// 0 = own vehicle; others are other road users.
    pub vehicle: u32,
    pub position_m: [f64; 3],
    pub yaw_deg: f32,
    pub pitch_deg: f32,
    pub roll_deg: f32,
    /// Speed along the vehicle's x axis, m/s (used for extrapolation between packets).
    pub speed_mps: f32,
    /// Road-wheel steering angle, degrees, positive left (carried for adaptive lighting).
    pub steering_deg: f32,
}

/// State of one lamp of a vehicle, as the simulator commands it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LampCommand {
    /// Index of the lamp in the vehicle's lamp list (the scene file's order).
    pub index: u16,
    pub on: bool,
    /// Relative intensity factor in [0, 1] (1 = as measured).
    pub dim: f32,
    /// Aim offsets added to the lamp's mounted aim, degrees (positive yaw left, positive pitch down).
    pub aim_yaw_deg: f32,
    pub aim_pitch_deg: f32,
    /// Adaptive-beam segments, bit i = segment i lit (all ones = no masking).
    pub segment_mask: u64,
}

/// Lamp states of one vehicle; lamps not listed keep their previous state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LampState {
    pub vehicle: u32,
    pub lamps: Vec<LampCommand>,
}

/// Frame a head/eye position is given in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EyeFrame {
    World = 0,
    /// The own vehicle's frame (ISO 8855).
    Vehicle = 1,
    /// The tracked-room frame of a CAVE walls file.
    Room = 2,
}

impl EyeFrame {
    pub fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            0 => Self::World,
            1 => Self::Vehicle,
            2 => Self::Room,
            _ => return None,
        })
    }
}

/// Tracked head (cyclopean eye) position.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct HeadPose {
    pub frame: EyeFrame,
    pub position_m: [f64; 3],
}

/// Lock-step: "render a frame with everything received so far and acknowledge it".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameRequest {
    pub request_id: u32,
}

/// The server's answer to a [`FrameRequest`], sent after the frame is complete.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameAck {
    pub request_id: u32,
    /// Packets applied since the server started (all senders).
    pub applied_count: u32,
    pub frame_index: u64,
    /// Checksum of the rendered frame (the renderer's choice of hash; equal frames, equal sums).
    pub checksum: u64,
    /// From receipt of the request to completion of the frame, microseconds.
    pub latency_us: u32,
    /// Packets dropped since the server started (all reasons).
    pub dropped_count: u32,
}

/// Version 2: the levels of every segment of one matrix (segmented) lamp, in the module's
/// segment order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SegmentLevels {
    pub vehicle: u32,
    /// Lamp index in the vehicle's lamp list, below [`MAX_LAMP_INDEX`].
    pub lamp: u16,
    /// One level per segment, each in [0, 1] (1 to [`MAX_SEGMENTS`] of them).
    pub levels: Vec<f32>,
}

/// Version 2: one chunk of a pixel lamp's transmission image. The image (`width` × `height`
/// pixels, row 0 at the top, each one byte: transmission = value / 255) is cut into
/// `chunk_count` chunks of `chunk_px` pixels in row-major order, the last one shorter; chunk
/// `chunk_index` carries pixels `chunk_index · chunk_px …` of it. The receiver reassembles the
/// chunks of one `frame_id` ([`crate::receiver`]) and applies the image once it is whole.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PixelChunk {
    pub vehicle: u32,
    pub lamp: u16,
    /// 0: one byte per pixel, transmission = value / 255 (the only encoding so far).
    pub encoding: u8,
    /// Per lamp; a newer id (serial arithmetic, as sequence numbers) replaces an unfinished frame.
    pub frame_id: u32,
    pub width: u16,
    pub height: u16,
    pub chunk_px: u32,
    pub chunk_index: u16,
    pub chunk_count: u16,
    /// The chunk's pixels (base64 in the JSON form).
    #[serde(with = "base64_bytes")]
    pub data: Vec<u8>,
}

impl PixelChunk {
    /// Pixels in the whole frame.
    pub fn frame_px(&self) -> u64 {
        self.width as u64 * self.height as u64
    }

    /// The pixels chunk `index` of a frame of `frame_px` pixels in chunks of `chunk_px` carries.
    pub fn chunk_len(frame_px: u64, chunk_px: u32, index: u16) -> u64 {
        let start = index as u64 * chunk_px as u64;
        frame_px.saturating_sub(start).min(chunk_px as u64)
    }

    /// The chunks of one frame: `pixels` (row-major, `width` × `height` bytes) cut into chunks of
    /// `chunk_px` (at most [`MAX_PIXEL_CHUNK_PX`]). None when the sizes do not fit the format.
    pub fn split(
        vehicle: u32,
        lamp: u16,
        frame_id: u32,
        width: u16,
        height: u16,
        pixels: &[u8],
        chunk_px: u32,
    ) -> Option<Vec<PixelChunk>> {
        let n = width as usize * height as usize;
        if pixels.len() != n || n == 0 || chunk_px == 0 || chunk_px > MAX_PIXEL_CHUNK_PX {
            return None;
        }
        let count = u16::try_from(n.div_ceil(chunk_px as usize)).ok()?;
        Some(
            pixels
                .chunks(chunk_px as usize)
                .enumerate()
                .map(|(i, data)| PixelChunk {
                    vehicle,
                    lamp,
                    encoding: 0,
                    frame_id,
                    width,
                    height,
                    chunk_px,
                    chunk_index: i as u16,
                    chunk_count: count,
                    data: data.to_vec(),
                })
                .collect(),
        )
    }
}

/// One point of a detection list: a point of road user `id` to keep out of the beam.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DetectedPoint {
    /// Stable across messages for the same road user.
    pub id: u32,
    pub position_m: [f64; 3],
}

/// Version 2: the road users a detector sees now, as points to protect (eyes, mirrors, lamps),
/// for the own vehicle's glare-free high beam. Each message is one detector frame; the law holds
/// a road user for its hold time after its last detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Detections {
    /// [`EyeFrame::World`] or [`EyeFrame::Vehicle`] (the own vehicle's frame).
    pub frame: EyeFrame,
    /// How long before this message the points were seen, µs (the detector's latency).
    pub age_us: u32,
    pub points: Vec<DetectedPoint>,
}

/// One message of the protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Message {
    VehiclePose(VehiclePose),
    LampState(LampState),
    HeadPose(HeadPose),
    FrameRequest(FrameRequest),
    FrameAck(FrameAck),
    SegmentLevels(SegmentLevels),
    PixelChunk(PixelChunk),
    Detections(Detections),
}

/// Standard base64 (RFC 4648 §4, with padding) for the JSON form of [`PixelChunk::data`].
pub mod base64_bytes {
    use serde::{Deserialize, Deserializer, Serializer};

    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

    pub fn encode(bytes: &[u8]) -> String {
        let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
        for c in bytes.chunks(3) {
            let n = (c[0] as u32) << 16
                | (c.get(1).copied().unwrap_or(0) as u32) << 8
                | c.get(2).copied().unwrap_or(0) as u32;
            for i in 0..4 {
                if i <= c.len() {
                    out.push(ALPHABET[(n >> (18 - 6 * i)) as usize & 63] as char);
                } else {
                    out.push('=');
                }
            }
        }
        out
    }

    /// Refuses a length that is not a multiple of 4, a character outside the alphabet,
    /// padding anywhere but at the end, and non-zero bits under the padding (one text per
    /// byte string).
    pub fn decode(text: &str) -> Result<Vec<u8>, String> {
        let b = text.as_bytes();
        if !b.len().is_multiple_of(4) {
            return Err(format!(
                "base64 of {} characters (not a multiple of 4)",
                b.len()
            ));
        }
        let value = |c: u8| -> Option<u32> {
            Some(match c {
                b'A'..=b'Z' => c - b'A',
                b'a'..=b'z' => c - b'a' + 26,
                b'0'..=b'9' => c - b'0' + 52,
                b'+' => 62,
                b'/' => 63,
                _ => return None,
            } as u32)
        };
        let mut out = Vec::with_capacity(b.len() / 4 * 3);
        let quads = b.len() / 4;
        for (q, c) in b.chunks(4).enumerate() {
            let pad = c.iter().rev().take_while(|&&x| x == b'=').count();
            if pad > 2 || (pad > 0 && q + 1 != quads) {
                return Err("base64 padding in the middle or more than two `=`".into());
            }
            let mut n = 0u32;
            for &x in &c[..4 - pad] {
                n = n << 6 | value(x).ok_or_else(|| format!("{:?} is not base64", x as char))?;
            }
            n <<= 6 * pad as u32;
            let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
            if bytes[3 - pad..].iter().any(|&x| x != 0) {
                return Err("base64 with bits set under its padding".into());
            }
            out.extend_from_slice(&bytes[..3 - pad]);
        }
        Ok(out)
    }

    pub fn serialize<S: Serializer>(bytes: &[u8], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&encode(bytes))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<u8>, D::Error> {
        let text = <std::borrow::Cow<'de, str>>::deserialize(d)?;
        decode(&text).map_err(serde::de::Error::custom)
    }
}

impl Message {
    pub fn kind(&self) -> MessageKind {
        match self {
            Message::VehiclePose(_) => MessageKind::VehiclePose,
            Message::LampState(_) => MessageKind::LampState,
            Message::HeadPose(_) => MessageKind::HeadPose,
            Message::FrameRequest(_) => MessageKind::FrameRequest,
            Message::FrameAck(_) => MessageKind::FrameAck,
            Message::SegmentLevels(_) => MessageKind::SegmentLevels,
            Message::PixelChunk(_) => MessageKind::PixelChunk,
            Message::Detections(_) => MessageKind::Detections,
        }
    }

    /// The vehicle a message is about (sequence numbers are kept per kind and vehicle); a
    /// detection list is the own vehicle's.
    pub fn vehicle(&self) -> u32 {
        match self {
            Message::VehiclePose(p) => p.vehicle,
            Message::LampState(l) => l.vehicle,
            Message::SegmentLevels(l) => l.vehicle,
            Message::PixelChunk(c) => c.vehicle,
            _ => OWN_VEHICLE,
        }
    }
}

/// Header fields other than magic, version and lengths.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Header {
    /// Per stream (message kind, vehicle), incremented by one per packet, wrapping.
    pub sequence: u32,
    /// Sender's clock, microseconds (informational; the receiver times packets itself).
    pub timestamp_us: u64,
    /// [`FLAG_STREAM_RESET`] or 0.
    pub flags: u8,
}

/// A decoded packet.
#[derive(Clone, Debug, PartialEq)]
pub struct Packet {
    pub header: Header,
    pub message: Message,
}

/// Why bytes are not a valid packet. Each variant is one counter of the receiver.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DecodeError {
    #[error("truncated: {needed} bytes needed, {found} present")]
    Truncated { needed: usize, found: usize },
    #[error("bad magic {found:02x?} (expected \"NDSL\" or a JSON object)")]
    BadMagic { found: [u8; 4] },
    #[error(
        "unknown protocol version {found} (this build reads versions {MIN_VERSION} to {VERSION})"
    )]
    UnknownVersion { found: u16 },
    #[error("length mismatch: header says {declared} bytes in all, datagram has {found}")]
    LengthMismatch { declared: usize, found: usize },
    #[error("bad CRC-32: computed {computed:#010x}, packet says {stored:#010x}")]
    BadChecksum { computed: u32, stored: u32 },
    #[error("unknown message type {code} in a version-{version} packet")]
    UnknownType { code: u8, version: u16 },
    /// A JSON message whose `"type"` names no message.
    #[error("unknown message type {name:?}")]
    UnknownTypeName { name: String },
    #[error("{kind:?} payload of {found} bytes, expected {expected}")]
    BadPayloadSize {
        kind: MessageKind,
        expected: usize,
        found: usize,
    },
    #[error("invalid value: {0}")]
    InvalidValue(String),
    #[error("bad JSON message: {0}")]
    BadJson(String),
}

/// Stable names of the [`DecodeError`] variants (counter names in stats and docs).
impl DecodeError {
    pub fn reason(&self) -> &'static str {
        match self {
            DecodeError::Truncated { .. } => "truncated",
            DecodeError::BadMagic { .. } => "bad_magic",
            DecodeError::UnknownVersion { .. } => "unknown_version",
            DecodeError::LengthMismatch { .. } => "length_mismatch",
            DecodeError::BadChecksum { .. } => "bad_checksum",
            DecodeError::UnknownType { .. } | DecodeError::UnknownTypeName { .. } => "unknown_type",
            DecodeError::BadPayloadSize { .. } => "bad_payload_size",
            DecodeError::InvalidValue(_) => "invalid_value",
            DecodeError::BadJson(_) => "bad_json",
        }
    }
}

const VEHICLE_POSE_LEN: usize = 48;
const LAMP_STATE_HEAD_LEN: usize = 8;
const LAMP_LEN: usize = 24;
const HEAD_POSE_LEN: usize = 28;
const FRAME_REQUEST_LEN: usize = 4;
const FRAME_ACK_LEN: usize = 32;
const SEGMENT_LEVELS_HEAD_LEN: usize = 8;
const PIXEL_CHUNK_HEAD_LEN: usize = 24;
const DETECTIONS_HEAD_LEN: usize = 8;
const DETECTED_POINT_LEN: usize = 32;

// ---------------------------------------------------------------- encoding

/// Encodes a packet in the binary form, with the oldest version that has its message. Fails only
/// on values the format cannot carry (too many lamps, segments, points or pixels for their
/// fields); values are not otherwise validated here, so tests can build bad packets.
pub fn encode(header: &Header, message: &Message) -> Result<Vec<u8>, DecodeError> {
    let mut payload = Vec::with_capacity(64);
    match message {
        Message::VehiclePose(p) => {
            payload.extend_from_slice(&p.vehicle.to_le_bytes());
            for v in p.position_m {
                payload.extend_from_slice(&v.to_le_bytes());
            }
            for v in [
                p.yaw_deg,
                p.pitch_deg,
                p.roll_deg,
                p.speed_mps,
                p.steering_deg,
            ] {
                payload.extend_from_slice(&v.to_le_bytes());
            }
        }
        Message::LampState(l) => {
            if l.lamps.len() > MAX_LAMPS_PER_MESSAGE {
                return Err(DecodeError::InvalidValue(format!(
                    "{} lamps in one message (at most {MAX_LAMPS_PER_MESSAGE})",
                    l.lamps.len()
                )));
            }
            payload.extend_from_slice(&l.vehicle.to_le_bytes());
            payload.extend_from_slice(&(l.lamps.len() as u16).to_le_bytes());
            payload.extend_from_slice(&0u16.to_le_bytes());
            for lamp in &l.lamps {
                payload.extend_from_slice(&lamp.index.to_le_bytes());
                payload.push(lamp.on as u8);
                payload.push(0);
                for v in [lamp.dim, lamp.aim_yaw_deg, lamp.aim_pitch_deg] {
                    payload.extend_from_slice(&v.to_le_bytes());
                }
                payload.extend_from_slice(&lamp.segment_mask.to_le_bytes());
            }
        }
        Message::HeadPose(h) => {
            payload.push(h.frame as u8);
            payload.extend_from_slice(&[0, 0, 0]);
            for v in h.position_m {
                payload.extend_from_slice(&v.to_le_bytes());
            }
        }
        Message::FrameRequest(r) => payload.extend_from_slice(&r.request_id.to_le_bytes()),
        Message::FrameAck(a) => {
            payload.extend_from_slice(&a.request_id.to_le_bytes());
            payload.extend_from_slice(&a.applied_count.to_le_bytes());
            payload.extend_from_slice(&a.frame_index.to_le_bytes());
            payload.extend_from_slice(&a.checksum.to_le_bytes());
            payload.extend_from_slice(&a.latency_us.to_le_bytes());
            payload.extend_from_slice(&a.dropped_count.to_le_bytes());
        }
        Message::SegmentLevels(l) => {
            if l.levels.len() > MAX_SEGMENTS {
                return Err(DecodeError::InvalidValue(format!(
                    "{} segment levels in one message (at most {MAX_SEGMENTS})",
                    l.levels.len()
                )));
            }
            payload.extend_from_slice(&l.vehicle.to_le_bytes());
            payload.extend_from_slice(&l.lamp.to_le_bytes());
            payload.extend_from_slice(&(l.levels.len() as u16).to_le_bytes());
            for v in &l.levels {
                payload.extend_from_slice(&v.to_le_bytes());
            }
        }
        Message::PixelChunk(c) => {
            if c.data.len() > MAX_PIXEL_CHUNK_PX as usize {
                return Err(DecodeError::InvalidValue(format!(
                    "{} pixels in one chunk (at most {MAX_PIXEL_CHUNK_PX})",
                    c.data.len()
                )));
            }
            payload.extend_from_slice(&c.vehicle.to_le_bytes());
            payload.extend_from_slice(&c.lamp.to_le_bytes());
            payload.push(c.encoding);
            payload.push(0);
            payload.extend_from_slice(&c.frame_id.to_le_bytes());
            payload.extend_from_slice(&c.width.to_le_bytes());
            payload.extend_from_slice(&c.height.to_le_bytes());
            payload.extend_from_slice(&c.chunk_px.to_le_bytes());
            payload.extend_from_slice(&c.chunk_index.to_le_bytes());
            payload.extend_from_slice(&c.chunk_count.to_le_bytes());
            payload.extend_from_slice(&c.data);
        }
        Message::Detections(d) => {
            if d.points.len() > MAX_DETECTION_POINTS {
                return Err(DecodeError::InvalidValue(format!(
                    "{} detected points in one message (at most {MAX_DETECTION_POINTS})",
                    d.points.len()
                )));
            }
            payload.extend_from_slice(&(d.points.len() as u16).to_le_bytes());
            payload.push(d.frame as u8);
            payload.push(0);
            payload.extend_from_slice(&d.age_us.to_le_bytes());
            for p in &d.points {
                payload.extend_from_slice(&p.id.to_le_bytes());
                payload.extend_from_slice(&0u32.to_le_bytes());
                for v in p.position_m {
                    payload.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
    }
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len() + TRAILER_LEN);
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&message.kind().version().to_le_bytes());
    out.push(message.kind().code());
    out.push(header.flags);
    out.extend_from_slice(&header.sequence.to_le_bytes());
    out.extend_from_slice(&header.timestamp_us.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u16).to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&payload);
    let crc = crc32fast::hash(&out);
    out.extend_from_slice(&crc.to_le_bytes());
    Ok(out)
}

// ---------------------------------------------------------------- decoding

/// Little-endian reader over a slice whose length the caller has already checked.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        // Lengths are checked before a Reader is built; `get` keeps this panic-free regardless.
        if let Some(src) = self.bytes.get(self.at..self.at + N) {
            out.copy_from_slice(src);
        }
        self.at += N;
        out
    }
    fn u8(&mut self) -> u8 {
        self.take::<1>()[0]
    }
    fn u16(&mut self) -> u16 {
        u16::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
    fn f64(&mut self) -> f64 {
        f64::from_le_bytes(self.take())
    }
}

/// Decodes one datagram: binary if it starts with the magic, JSON if it starts with `{`
/// (after optional whitespace).
pub fn decode_datagram(bytes: &[u8]) -> Result<Packet, DecodeError> {
    let first = bytes.iter().position(|b| !b.is_ascii_whitespace());
    match first.map(|i| bytes[i]) {
        Some(b'{') => decode_json(bytes),
        _ => decode(bytes),
    }
}

/// Decodes one binary packet. The checks run in the order of the table in
/// `docs/sim-protocol.md` ("What the server does with bad input"); the first that fails names
/// the reason.
pub fn decode(bytes: &[u8]) -> Result<Packet, DecodeError> {
    let truncated = |needed: usize| DecodeError::Truncated {
        needed,
        found: bytes.len(),
    };
    // The bytes present must begin like the magic: junk of any length is `bad_magic`, a prefix
    // of a packet (`"ND"`, or nothing at all) is `truncated`.
    let head = &bytes[..bytes.len().min(MAGIC.len())];
    if head != &MAGIC[..head.len()] {
        let mut found = [0u8; 4];
        found[..head.len()].copy_from_slice(head);
        return Err(DecodeError::BadMagic { found });
    }
    if bytes.len() < 6 {
        return Err(truncated(HEADER_LEN + TRAILER_LEN));
    }
    let mut r = Reader { bytes, at: 4 };
    let version = r.u16();
    if !(MIN_VERSION..=VERSION).contains(&version) {
        return Err(DecodeError::UnknownVersion { found: version });
    }
    if bytes.len() < HEADER_LEN + TRAILER_LEN {
        return Err(truncated(HEADER_LEN + TRAILER_LEN));
    }
    let code = r.u8();
    let flags = r.u8();
    let sequence = r.u32();
    let timestamp_us = r.u64();
    let payload_len = r.u16() as usize;
    let reserved = r.u16();
    let total = HEADER_LEN + payload_len + TRAILER_LEN;
    if bytes.len() < total {
        return Err(truncated(total));
    }
    if bytes.len() > total {
        return Err(DecodeError::LengthMismatch {
            declared: total,
            found: bytes.len(),
        });
    }
    let body = &bytes[..total - TRAILER_LEN];
    let stored = u32::from_le_bytes([
        bytes[total - 4],
        bytes[total - 3],
        bytes[total - 2],
        bytes[total - 1],
    ]);
    let computed = crc32fast::hash(body);
    if computed != stored {
        return Err(DecodeError::BadChecksum { computed, stored });
    }
    let kind = MessageKind::from_code_in(code, version)
        .ok_or(DecodeError::UnknownType { code, version })?;
    let payload = &body[HEADER_LEN..];
    let expected = expected_payload_len(kind, payload);
    if payload.len() != expected {
        return Err(DecodeError::BadPayloadSize {
            kind,
            expected,
            found: payload.len(),
        });
    }
    if flags & !FLAG_STREAM_RESET != 0 {
        return Err(DecodeError::InvalidValue(format!(
            "reserved header flag bits set: {flags:#04x}"
        )));
    }
    if reserved != 0 {
        return Err(DecodeError::InvalidValue(
            "reserved header bytes 22-23 are not zero".into(),
        ));
    }
    let message = decode_payload(kind, payload)?;
    validate(&message)?;
    Ok(Packet {
        header: Header {
            sequence,
            timestamp_us,
            flags,
        },
        message,
    })
}

/// The payload length `kind` needs; a lamp state's depends on its lamp count (the 8-byte head
/// alone when even that is missing).
fn expected_payload_len(kind: MessageKind, payload: &[u8]) -> usize {
    match kind {
        MessageKind::VehiclePose => VEHICLE_POSE_LEN,
        MessageKind::LampState => match payload.get(4..6) {
            Some(n) => LAMP_STATE_HEAD_LEN + LAMP_LEN * u16::from_le_bytes([n[0], n[1]]) as usize,
            None => LAMP_STATE_HEAD_LEN,
        },
        MessageKind::HeadPose => HEAD_POSE_LEN,
        MessageKind::FrameRequest => FRAME_REQUEST_LEN,
        MessageKind::FrameAck => FRAME_ACK_LEN,
        MessageKind::SegmentLevels => match payload.get(6..8) {
            Some(n) => SEGMENT_LEVELS_HEAD_LEN + 4 * u16::from_le_bytes([n[0], n[1]]) as usize,
            None => SEGMENT_LEVELS_HEAD_LEN,
        },
        // The data's length is checked against the chunk's fields with the values.
        MessageKind::PixelChunk => payload.len().max(PIXEL_CHUNK_HEAD_LEN),
        MessageKind::Detections => match payload.get(0..2) {
            Some(n) => {
                DETECTIONS_HEAD_LEN + DETECTED_POINT_LEN * u16::from_le_bytes([n[0], n[1]]) as usize
            }
            None => DETECTIONS_HEAD_LEN,
        },
    }
}

/// Reads a payload whose length [`expected_payload_len`] has checked; refuses reserved bits and
/// bytes that are not zero.
fn decode_payload(kind: MessageKind, payload: &[u8]) -> Result<Message, DecodeError> {
    let mut r = Reader {
        bytes: payload,
        at: 0,
    };
    Ok(match kind {
        MessageKind::VehiclePose => Message::VehiclePose(VehiclePose {
            vehicle: r.u32(),
            position_m: [r.f64(), r.f64(), r.f64()],
            yaw_deg: r.f32(),
            pitch_deg: r.f32(),
            roll_deg: r.f32(),
            speed_mps: r.f32(),
            steering_deg: r.f32(),
        }),
        MessageKind::LampState => {
            let vehicle = r.u32();
            let count = r.u16() as usize;
            let reserved = r.u16();
            if reserved != 0 {
                return Err(DecodeError::InvalidValue(
                    "lamp-state reserved bytes are not zero".into(),
                ));
            }
            if count > MAX_LAMPS_PER_MESSAGE {
                return Err(DecodeError::InvalidValue(format!(
                    "{count} lamps in one message (at most {MAX_LAMPS_PER_MESSAGE})"
                )));
            }
            let mut lamps = Vec::with_capacity(count);
            for _ in 0..count {
                let index = r.u16();
                let flags = r.u8();
                let reserved = r.u8();
                if flags & !1 != 0 || reserved != 0 {
                    return Err(DecodeError::InvalidValue(format!(
                        "lamp {index}: reserved flag bits or byte set ({flags:#04x}, {reserved:#04x})"
                    )));
                }
                lamps.push(LampCommand {
                    index,
                    on: flags & 1 == 1,
                    dim: r.f32(),
                    aim_yaw_deg: r.f32(),
                    aim_pitch_deg: r.f32(),
                    segment_mask: r.u64(),
                });
            }
            Message::LampState(LampState { vehicle, lamps })
        }
        MessageKind::HeadPose => {
            let code = r.u8();
            let reserved: [u8; 3] = r.take();
            if reserved != [0; 3] {
                return Err(DecodeError::InvalidValue(format!(
                    "head-pose reserved bytes 1-3 are not zero ({reserved:02x?})"
                )));
            }
            let frame = EyeFrame::from_code(code).ok_or_else(|| {
                DecodeError::InvalidValue(format!("unknown eye frame code {code}"))
            })?;
            Message::HeadPose(HeadPose {
                frame,
                position_m: [r.f64(), r.f64(), r.f64()],
            })
        }
        MessageKind::FrameRequest => Message::FrameRequest(FrameRequest {
            request_id: r.u32(),
        }),
        MessageKind::FrameAck => Message::FrameAck(FrameAck {
            request_id: r.u32(),
            applied_count: r.u32(),
            frame_index: r.u64(),
            checksum: r.u64(),
            latency_us: r.u32(),
            dropped_count: r.u32(),
        }),
        MessageKind::SegmentLevels => {
            let vehicle = r.u32();
            let lamp = r.u16();
            let count = r.u16() as usize;
            if count > MAX_SEGMENTS {
                return Err(DecodeError::InvalidValue(format!(
                    "{count} segment levels in one message (at most {MAX_SEGMENTS})"
                )));
            }
            Message::SegmentLevels(SegmentLevels {
                vehicle,
                lamp,
                levels: (0..count).map(|_| r.f32()).collect(),
            })
        }
        MessageKind::PixelChunk => {
            let vehicle = r.u32();
            let lamp = r.u16();
            let encoding = r.u8();
            if r.u8() != 0 {
                return Err(DecodeError::InvalidValue(
                    "pixel-chunk reserved byte 7 is not zero".into(),
                ));
            }
            Message::PixelChunk(PixelChunk {
                vehicle,
                lamp,
                encoding,
                frame_id: r.u32(),
                width: r.u16(),
                height: r.u16(),
                chunk_px: r.u32(),
                chunk_index: r.u16(),
                chunk_count: r.u16(),
                data: payload.get(PIXEL_CHUNK_HEAD_LEN..).unwrap_or(&[]).to_vec(),
            })
        }
        MessageKind::Detections => {
            let count = r.u16() as usize;
            let code = r.u8();
            if r.u8() != 0 {
                return Err(DecodeError::InvalidValue(
                    "detections reserved byte 3 is not zero".into(),
                ));
            }
            let frame = EyeFrame::from_code(code).ok_or_else(|| {
                DecodeError::InvalidValue(format!("unknown detection frame code {code}"))
            })?;
            let age_us = r.u32();
            if count > MAX_DETECTION_POINTS {
                return Err(DecodeError::InvalidValue(format!(
                    "{count} detected points in one message (at most {MAX_DETECTION_POINTS})"
                )));
            }
            let mut points = Vec::with_capacity(count);
            for _ in 0..count {
                let id = r.u32();
                if r.u32() != 0 {
                    return Err(DecodeError::InvalidValue(format!(
                        "detected point of road user {id}: reserved bytes are not zero"
                    )));
                }
                points.push(DetectedPoint {
                    id,
                    position_m: [r.f64(), r.f64(), r.f64()],
                });
            }
            Message::Detections(Detections {
                frame,
                age_us,
                points,
            })
        }
    })
}

/// Range checks shared by the binary and JSON forms.
pub fn validate(message: &Message) -> Result<(), DecodeError> {
    fn finite(name: &str, v: f64) -> Result<(), DecodeError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(DecodeError::InvalidValue(format!("{name} is {v}")))
        }
    }
    /// Positions beyond 1000 km are a unit or encoding error, not a road.
    const MAX_ABS_POSITION_M: f64 = 1.0e6;
    fn position(name: &str, p: &[f64; 3]) -> Result<(), DecodeError> {
        for (axis, v) in ["x", "y", "z"].iter().zip(p) {
            // Formats only on failure: this runs for every packet.
            if !(v.abs() <= MAX_ABS_POSITION_M) {
                return Err(DecodeError::InvalidValue(format!(
                    "{name}.{axis} = {v} m is not a finite value within ±{MAX_ABS_POSITION_M} m"
                )));
            }
        }
        Ok(())
    }
    match message {
        Message::VehiclePose(p) => {
            position("position_m", &p.position_m)?;
            for (name, v) in [
                ("yaw_deg", p.yaw_deg),
                ("pitch_deg", p.pitch_deg),
                ("roll_deg", p.roll_deg),
                ("speed_mps", p.speed_mps),
                ("steering_deg", p.steering_deg),
            ] {
                finite(name, v as f64)?;
            }
            if p.pitch_deg.abs() > 90.0 || p.roll_deg.abs() > 180.0 || p.steering_deg.abs() > 90.0 {
                return Err(DecodeError::InvalidValue(
                    "pitch beyond ±90°, roll beyond ±180° or steering beyond ±90°".into(),
                ));
            }
            if p.speed_mps.abs() > 200.0 {
                return Err(DecodeError::InvalidValue(format!(
                    "speed {} m/s is beyond ±200 m/s",
                    p.speed_mps
                )));
            }
        }
        Message::LampState(l) => {
            if l.lamps.len() > MAX_LAMPS_PER_MESSAGE {
                return Err(DecodeError::InvalidValue(format!(
                    "{} lamps in one message (at most {MAX_LAMPS_PER_MESSAGE})",
                    l.lamps.len()
                )));
            }
            for (i, lamp) in l.lamps.iter().enumerate() {
                if l.lamps[..i].iter().any(|o| o.index == lamp.index) {
                    return Err(DecodeError::InvalidValue(format!(
                        "lamp index {} listed twice",
                        lamp.index
                    )));
                }
                if lamp.index >= MAX_LAMP_INDEX {
                    return Err(DecodeError::InvalidValue(format!(
                        "lamp index {} is not below {MAX_LAMP_INDEX}",
                        lamp.index
                    )));
                }
                if !(0.0..=1.0).contains(&lamp.dim) {
                    return Err(DecodeError::InvalidValue(format!(
                        "lamp {}: dim {} is outside [0, 1]",
                        lamp.index, lamp.dim
                    )));
                }
                for (name, v) in [
                    ("aim_yaw_deg", lamp.aim_yaw_deg),
                    ("aim_pitch_deg", lamp.aim_pitch_deg),
                ] {
                    if !v.is_finite() || v.abs() > 45.0 {
                        return Err(DecodeError::InvalidValue(format!(
                            "lamp {}: {name} {v} is not within ±45°",
                            lamp.index
                        )));
                    }
                }
            }
        }
        Message::HeadPose(h) => position("head position_m", &h.position_m)?,
        Message::FrameRequest(_) | Message::FrameAck(_) => {}
        Message::SegmentLevels(l) => {
            lamp_index(l.lamp)?;
            if l.levels.is_empty() || l.levels.len() > MAX_SEGMENTS {
                return Err(DecodeError::InvalidValue(format!(
                    "{} segment levels (1 to {MAX_SEGMENTS})",
                    l.levels.len()
                )));
            }
            if let Some(i) = l.levels.iter().position(|v| !(0.0..=1.0).contains(v)) {
                return Err(DecodeError::InvalidValue(format!(
                    "lamp {}: segment {i} level {} is outside [0, 1]",
                    l.lamp, l.levels[i]
                )));
            }
        }
        Message::PixelChunk(c) => {
            lamp_index(c.lamp)?;
            if c.encoding != 0 {
                return Err(DecodeError::InvalidValue(format!(
                    "pixel encoding {} (0 is the only one)",
                    c.encoding
                )));
            }
            let side = 1..=MAX_PIXEL_SIDE;
            if !side.contains(&c.width)
                || !side.contains(&c.height)
                || c.frame_px() > MAX_PIXEL_FRAME_PX as u64
            {
                return Err(DecodeError::InvalidValue(format!(
                    "pixel frame {} × {} (each side 1 … {MAX_PIXEL_SIDE}, at most {MAX_PIXEL_FRAME_PX} pixels)",
                    c.width, c.height
                )));
            }
            if !(1..=MAX_PIXEL_CHUNK_PX).contains(&c.chunk_px) {
                return Err(DecodeError::InvalidValue(format!(
                    "chunk_px {} (1 … {MAX_PIXEL_CHUNK_PX})",
                    c.chunk_px
                )));
            }
            let count = c.frame_px().div_ceil(c.chunk_px as u64);
            if c.chunk_count as u64 != count || c.chunk_index >= c.chunk_count {
                return Err(DecodeError::InvalidValue(format!(
                    "chunk {} of {}: a {} × {} frame in chunks of {} pixels has {count}",
                    c.chunk_index, c.chunk_count, c.width, c.height, c.chunk_px
                )));
            }
            let want = PixelChunk::chunk_len(c.frame_px(), c.chunk_px, c.chunk_index);
            if c.data.len() as u64 != want {
                return Err(DecodeError::InvalidValue(format!(
                    "chunk {} carries {} pixels, expected {want}",
                    c.chunk_index,
                    c.data.len()
                )));
            }
        }
        Message::Detections(d) => {
            if d.frame == EyeFrame::Room {
                return Err(DecodeError::InvalidValue(
                    "detections in the room frame (world or vehicle only)".into(),
                ));
            }
            if d.age_us > MAX_DETECTION_AGE_US {
                return Err(DecodeError::InvalidValue(format!(
                    "detection age {} µs is beyond {MAX_DETECTION_AGE_US} µs",
                    d.age_us
                )));
            }
            if d.points.len() > MAX_DETECTION_POINTS {
                return Err(DecodeError::InvalidValue(format!(
                    "{} detected points (at most {MAX_DETECTION_POINTS})",
                    d.points.len()
                )));
            }
            for p in &d.points {
                position("detected position_m", &p.position_m)?;
            }
        }
    }
    Ok(())
}

fn lamp_index(index: u16) -> Result<(), DecodeError> {
    if index >= MAX_LAMP_INDEX {
        return Err(DecodeError::InvalidValue(format!(
            "lamp index {index} is not below {MAX_LAMP_INDEX}"
        )));
    }
    Ok(())
}

// ---------------------------------------------------------------- JSON lines

/// The JSON-lines form: one object per line (or per datagram), the header fields beside the
/// message's own (`"type"` names the message).
#[derive(Serialize, Deserialize)]
struct JsonPacket {
    v: u16,
    seq: u32,
    #[serde(default)]
    t_us: u64,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    reset: bool,
    #[serde(flatten)]
    message: Message,
}

/// Encodes a packet as one line of JSON (no trailing newline).
pub fn encode_json(header: &Header, message: &Message) -> String {
    let p = JsonPacket {
        v: message.kind().version(),
        seq: header.sequence,
        t_us: header.timestamp_us,
        reset: header.flags & FLAG_STREAM_RESET != 0,
        message: message.clone(),
    };
    // Serialising these plain structs cannot fail (no maps with non-string keys).
    serde_json::to_string(&p).unwrap_or_default()
}

/// Header fields of the JSON form.
const JSON_HEADER_FIELDS: [&str; 5] = ["v", "seq", "t_us", "reset", "type"];
/// Fields of one lamp in a JSON `lamp_state`.
const JSON_LAMP_FIELDS: [&str; 6] = [
    "index",
    "on",
    "dim",
    "aim_yaw_deg",
    "aim_pitch_deg",
    "segment_mask",
];

/// Fields of one point in a JSON `detections`.
const JSON_POINT_FIELDS: [&str; 2] = ["id", "position_m"];

/// The payload fields of a JSON message of `kind` (the names of the byte tables).
fn json_payload_fields(kind: MessageKind) -> &'static [&'static str] {
    match kind {
        MessageKind::VehiclePose => &[
            "vehicle",
            "position_m",
            "yaw_deg",
            "pitch_deg",
            "roll_deg",
            "speed_mps",
            "steering_deg",
        ],
        MessageKind::LampState => &["vehicle", "lamps"],
        MessageKind::HeadPose => &["frame", "position_m"],
        MessageKind::FrameRequest => &["request_id"],
        MessageKind::FrameAck => &[
            "request_id",
            "applied_count",
            "frame_index",
            "checksum",
            "latency_us",
            "dropped_count",
        ],
        MessageKind::SegmentLevels => &["vehicle", "lamp", "levels"],
        MessageKind::PixelChunk => &[
            "vehicle",
            "lamp",
            "encoding",
            "frame_id",
            "width",
            "height",
            "chunk_px",
            "chunk_index",
            "chunk_count",
            "data",
        ],
        MessageKind::Detections => &["frame", "age_us", "points"],
    }
}

/// Decodes one JSON-lines message. In order: an object (else `bad_json`), `v` an integer
/// (`bad_json`) equal to 1 (`unknown_version`), `type` a string (`bad_json`) naming a message
/// (`unknown_type`), no field the message does not have and every field it has, of its type
/// (`bad_json`), then the value checks of the binary form (`invalid_value`).
pub fn decode_json(bytes: &[u8]) -> Result<Packet, DecodeError> {
    let bad = |m: String| DecodeError::BadJson(m);
    let text = std::str::from_utf8(bytes).map_err(|e| bad(e.to_string()))?;
    let value: serde_json::Value = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let object = value
        .as_object()
        .ok_or_else(|| bad("not a JSON object".into()))?;
    let version = object
        .get("v")
        .ok_or_else(|| bad("missing field `v`".into()))?
        .as_u64()
        .and_then(|v| u16::try_from(v).ok())
        .ok_or_else(|| bad("`v` is not an integer 0…65535".into()))?;
    if !(MIN_VERSION..=VERSION).contains(&version) {
        return Err(DecodeError::UnknownVersion { found: version });
    }
    let name = object
        .get("type")
        .ok_or_else(|| bad("missing field `type`".into()))?
        .as_str()
        .ok_or_else(|| bad("`type` is not a string".into()))?;
    let kind = MessageKind::from_name(name)
        .filter(|k| k.version() <= version)
        .ok_or_else(|| DecodeError::UnknownTypeName {
            name: name.chars().take(64).collect(),
        })?;
    let fields = json_payload_fields(kind);
    let unknown = |key: &String, place: &str| {
        bad(format!(
            "unknown field `{}` in {place}",
            key.chars().take(64).collect::<String>()
        ))
    };
    for key in object.keys() {
        if !JSON_HEADER_FIELDS.contains(&key.as_str()) && !fields.contains(&key.as_str()) {
            return Err(unknown(key, &format!("a {name} message")));
        }
    }
    for (list, allowed, place) in [
        ("lamps", &JSON_LAMP_FIELDS[..], "a lamp"),
        ("points", &JSON_POINT_FIELDS[..], "a detected point"),
    ] {
        if let Some(items) = object.get(list).and_then(|l| l.as_array()) {
            for item in items.iter().filter_map(|l| l.as_object()) {
                if let Some(key) = item.keys().find(|k| !allowed.contains(&k.as_str())) {
                    return Err(unknown(key, place));
                }
            }
        }
    }
    let p: JsonPacket = serde_json::from_value(value).map_err(|e| bad(e.to_string()))?;
    validate(&p.message)?;
    Ok(Packet {
        header: Header {
            sequence: p.seq,
            timestamp_us: p.t_us,
            flags: if p.reset { FLAG_STREAM_RESET } else { 0 },
        },
        message: p.message,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn sample_messages() -> Vec<Message> {
        vec![
            Message::VehiclePose(VehiclePose {
                vehicle: 0,
                position_m: [12.5, -3.25, 0.0],
                yaw_deg: 90.0,
                pitch_deg: -1.5,
                roll_deg: 0.25,
                speed_mps: 13.9,
                steering_deg: -4.0,
            }),
            Message::LampState(LampState {
                vehicle: 7,
                lamps: vec![
                    LampCommand {
                        index: 0,
                        on: true,
                        dim: 0.5,
                        aim_yaw_deg: 1.0,
                        aim_pitch_deg: 0.57,
                        segment_mask: u64::MAX,
                    },
                    LampCommand {
                        index: 3,
                        on: false,
                        dim: 1.0,
                        aim_yaw_deg: 0.0,
                        aim_pitch_deg: 0.0,
                        segment_mask: 0b1011,
                    },
                ],
            }),
            Message::HeadPose(HeadPose {
                frame: EyeFrame::Room,
                position_m: [0.1, 0.2, 1.2],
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
                levels: vec![1.0, 0.0, 0.25, 0.5],
            }),
            Message::PixelChunk(PixelChunk {
                vehicle: 0,
                lamp: 3,
                encoding: 0,
                frame_id: 17,
                width: 5,
                height: 3,
                chunk_px: 6,
                chunk_index: 2,
                chunk_count: 3,
                data: vec![0, 128, 255],
            }),
            Message::Detections(Detections {
                frame: EyeFrame::Vehicle,
                age_us: 50_000,
                points: vec![
                    DetectedPoint {
                        id: 1,
                        position_m: [100.0, 1.75, 1.2],
                    },
                    DetectedPoint {
                        id: 1,
                        position_m: [101.9, 2.1, 0.65],
                    },
                ],
            }),
        ]
    }

    fn fix_crc(b: &mut [u8]) {
        let n = b.len() - 4;
        let c = crc32fast::hash(&b[..n]);
        b[n..].copy_from_slice(&c.to_le_bytes());
    }

    /// A version-1 message is written as version 1, byte for byte as before version 2; the
    /// adaptive-beam messages as version 2. A version-1 packet or JSON line naming a version-2
    /// message is `unknown_type` (version 1 has no such type); version 3 is `unknown_version`.
    #[test]
    fn versions_one_and_two() {
        for m in sample_messages() {
            let b = encode(&Header::default(), &m).unwrap();
            let v = u16::from_le_bytes([b[4], b[5]]);
            assert_eq!(v, m.kind().version(), "{m:?}");
            let line = encode_json(&Header::default(), &m);
            assert!(line.starts_with(&format!("{{\"v\":{v},")), "{line}");
            if v == 2 {
                let mut old = b.clone();
                old[4] = 1;
                fix_crc(&mut old);
                assert_eq!(decode(&old).unwrap_err().reason(), "unknown_type");
                let old_line = line.replacen("\"v\":2", "\"v\":1", 1);
                assert_eq!(
                    decode_json(old_line.as_bytes()).unwrap_err().reason(),
                    "unknown_type"
                );
            } else {
                // A version-2 sender may write every message as version 2.
                let mut new = b.clone();
                new[4] = 2;
                fix_crc(&mut new);
                assert_eq!(decode(&new).unwrap().message, m);
            }
            let mut v3 = b.clone();
            v3[4] = 3;
            fix_crc(&mut v3);
            assert_eq!(decode(&v3).unwrap_err().reason(), "unknown_version");
        }
        // The segment_levels layout: vehicle, lamp, count, then f32 levels.
        let b = encode(&Header::default(), &sample_messages()[5]).unwrap();
        assert_eq!(b[6], 6);
        assert_eq!(b.len(), 24 + 8 + 4 * 4 + 4);
        assert_eq!(&b[24 + 4..24 + 8], &[2, 0, 4, 0]);
        assert_eq!(
            f32::from_le_bytes(b[24 + 16..24 + 20].try_into().unwrap()),
            0.25
        );
        // pixel_chunk: a 24-byte head, then the pixels.
        let b = encode(&Header::default(), &sample_messages()[6]).unwrap();
        assert_eq!(b.len(), 24 + 24 + 3 + 4);
        assert_eq!(&b[24 + 8..24 + 12], &17u32.to_le_bytes());
        assert_eq!(&b[24 + 16..24 + 24], &[6, 0, 0, 0, 2, 0, 3, 0]);
        assert_eq!(&b[48..51], &[0, 128, 255]);
        // detections: count, frame, reserved, age, then 32 bytes a point.
        let b = encode(&Header::default(), &sample_messages()[7]).unwrap();
        assert_eq!(b.len(), 24 + 8 + 2 * 32 + 4);
        assert_eq!(&b[24..28], &[2, 0, 1, 0]);
        assert_eq!(
            f64::from_le_bytes(b[24 + 8 + 32 + 8..24 + 8 + 32 + 16].try_into().unwrap()),
            101.9
        );
    }

    /// Split, then every chunk decodes and carries its part; sizes that disagree are refused.
    #[test]
    fn pixel_frames_split_into_chunks_that_check_their_sizes() {
        let pixels: Vec<u8> = (0..1600u32 * 800).map(|i| (i % 251) as u8).collect();
        let chunks = PixelChunk::split(0, 2, 9, 1600, 800, &pixels, 60_000).unwrap();
        assert_eq!(chunks.len(), 22);
        let mut joined = Vec::new();
        for c in &chunks {
            let b = encode(&Header::default(), &Message::PixelChunk(c.clone())).unwrap();
            assert!(b.len() <= 65_507);
            let Message::PixelChunk(back) = decode(&b).unwrap().message else {
                panic!("a chunk")
            };
            joined.extend_from_slice(&back.data);
        }
        assert_eq!(joined, pixels);
        assert_eq!(chunks[21].data.len(), 1_280_000 - 21 * 60_000);
        assert!(PixelChunk::split(0, 2, 9, 1600, 800, &pixels[1..], 60_000).is_none());
        assert!(PixelChunk::split(0, 2, 9, 1600, 800, &pixels, MAX_PIXEL_CHUNK_PX + 1).is_none());
        // 1.28 M pixels in chunks of 1: more than 65 535 chunks.
        assert!(PixelChunk::split(0, 2, 9, 1600, 800, &pixels, 1).is_none());

        let Message::PixelChunk(good) = sample_messages()[6].clone() else {
            panic!()
        };
        let reason = |c: PixelChunk| {
            decode(&encode(&Header::default(), &Message::PixelChunk(c)).unwrap())
                .unwrap_err()
                .reason()
        };
        for bad in [
            PixelChunk {
                data: vec![1, 2],
                ..good.clone()
            },
            PixelChunk {
                chunk_count: 4,
                ..good.clone()
            },
            PixelChunk {
                chunk_index: 3,
                ..good.clone()
            },
            PixelChunk {
                encoding: 1,
                ..good.clone()
            },
            PixelChunk {
                width: 0,
                ..good.clone()
            },
            PixelChunk {
                width: 8192,
                height: 8192,
                ..good.clone()
            },
            PixelChunk {
                chunk_px: 0,
                ..good.clone()
            },
            PixelChunk {
                lamp: MAX_LAMP_INDEX,
                ..good.clone()
            },
        ] {
            assert_eq!(reason(bad.clone()), "invalid_value", "{bad:?}");
        }
        let mut short = encode(&Header::default(), &Message::PixelChunk(good)).unwrap();
        short.truncate(24 + 16);
        short[20..22].copy_from_slice(&16u16.to_le_bytes());
        short.extend_from_slice(&[0; 4]);
        fix_crc(&mut short);
        assert_eq!(decode(&short).unwrap_err().reason(), "bad_payload_size");
    }

    #[test]
    fn levels_and_detections_are_range_checked() {
        let reason = |m: Message| {
            decode(&encode(&Header::default(), &m).unwrap())
                .unwrap_err()
                .reason()
        };
        let Message::SegmentLevels(l) = sample_messages()[5].clone() else {
            panic!()
        };
        for levels in [vec![], vec![1.5], vec![f32::NAN], vec![-0.1, 1.0]] {
            let m = Message::SegmentLevels(SegmentLevels {
                levels,
                ..l.clone()
            });
            assert_eq!(reason(m), "invalid_value");
        }
        let Message::Detections(d) = sample_messages()[7].clone() else {
            panic!()
        };
        let bad = [
            Detections {
                frame: EyeFrame::Room,
                ..d.clone()
            },
            Detections {
                age_us: MAX_DETECTION_AGE_US + 1,
                ..d.clone()
            },
            Detections {
                points: vec![DetectedPoint {
                    id: 1,
                    position_m: [f64::NAN, 0.0, 0.0],
                }],
                ..d.clone()
            },
        ];
        for b in bad {
            assert_eq!(reason(Message::Detections(b)), "invalid_value");
        }
        let too_many = Detections {
            points: vec![d.points[0]; MAX_DETECTION_POINTS + 1],
            ..d
        };
        assert!(encode(&Header::default(), &Message::Detections(too_many)).is_err());
        let doc = r#"{"v":2,"seq":3,"type":"detections","frame":"vehicle","age_us":0,"points":[{"id":1,"position_m":[50.0,1.75,1.2],"speed":1}]}"#;
        assert_eq!(
            decode_json(doc.as_bytes()).unwrap_err().reason(),
            "bad_json"
        );
        assert!(decode_json(doc.replace(r#","speed":1"#, "").as_bytes()).is_ok());
    }

    /// Every JSON example of docs/sim-protocol.md is a message this decoder accepts.
    #[test]
    fn the_documents_examples_decode() {
        let doc = std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/sim-protocol.md"),
        )
        .unwrap();
        let lines: Vec<&str> = doc.lines().filter(|l| l.starts_with("{\"v\":")).collect();
        assert!(lines.len() >= 7);
        let mut kinds = Vec::new();
        for l in lines {
            let p = decode_json(l.as_bytes()).unwrap_or_else(|e| panic!("{l}: {e}"));
            kinds.push(p.message.kind());
        }
        for k in [
            MessageKind::SegmentLevels,
            MessageKind::PixelChunk,
            MessageKind::Detections,
        ] {
            assert!(kinds.contains(&k), "no example of {k:?}");
        }
    }

    #[test]
    fn base64_round_trips_and_refuses_what_is_not_base64() {
        use super::base64_bytes::{decode, encode};
        for n in 0..8u8 {
            let bytes: Vec<u8> = (0..n)
                .map(|i| i.wrapping_mul(97).wrapping_add(200))
                .collect();
            assert_eq!(decode(&encode(&bytes)).unwrap(), bytes);
        }
        assert_eq!(encode(b"foobar"), "Zm9vYmFy");
        assert_eq!(encode(b"fo"), "Zm8=");
        for bad in ["Zm8", "Zm8=Zm8=", "Zm9=", "Z===", "Zm*v", "Zm8 "] {
            assert!(decode(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn binary_round_trip_every_message() {
        for (i, m) in sample_messages().into_iter().enumerate() {
            let h = Header {
                sequence: 1000 + i as u32,
                timestamp_us: 55,
                flags: FLAG_STREAM_RESET,
            };
            let bytes = encode(&h, &m).unwrap();
            let p = decode(&bytes).unwrap();
            assert_eq!(p.header, h);
            assert_eq!(p.message, m);
            assert_eq!(decode_datagram(&bytes).unwrap().message, m);
        }
    }

    #[test]
    fn json_round_trip_every_message() {
        for m in sample_messages() {
            let h = Header {
                sequence: 5,
                timestamp_us: 77,
                flags: 0,
            };
            let line = encode_json(&h, &m);
            assert!(!line.contains('\n'));
            let p = decode_datagram(line.as_bytes()).unwrap();
            assert_eq!(p.header, h);
            assert_eq!(p.message, m, "{line}");
        }
    }

    /// The header layout against the byte table in docs/sim-protocol.md, offset by offset.
    #[test]
    fn header_layout_matches_byte_table() {
        let h = Header {
            sequence: 0x0403_0201,
            timestamp_us: 0x0c0b_0a09_0807_0605,
            flags: 1,
        };
        let b = encode(
            &h,
            &Message::FrameRequest(FrameRequest {
                request_id: 0xaabb_ccdd,
            }),
        )
        .unwrap();
        assert_eq!(b.len(), 24 + 4 + 4);
        assert_eq!(&b[0..4], b"NDSL");
        assert_eq!(&b[4..6], &[1, 0]);
        assert_eq!(b[6], 4);
        assert_eq!(b[7], 1);
        assert_eq!(&b[8..12], &[1, 2, 3, 4]);
        assert_eq!(&b[12..20], &[5, 6, 7, 8, 9, 10, 11, 12]);
        assert_eq!(&b[20..22], &[4, 0]);
        assert_eq!(&b[22..24], &[0, 0]);
        assert_eq!(&b[24..28], &[0xdd, 0xcc, 0xbb, 0xaa]);
        // CRC-32/ISO-HDLC check value: crc("123456789") = 0xCBF43926 (the standard's check).
        assert_eq!(crc32fast::hash(b"123456789"), 0xCBF4_3926);
        assert_eq!(
            u32::from_le_bytes(b[28..32].try_into().unwrap()),
            crc32fast::hash(&b[..28])
        );
    }

    #[test]
    fn vehicle_pose_layout() {
        let m = &sample_messages()[0];
        let b = encode(&Header::default(), m).unwrap();
        assert_eq!(b.len(), 24 + 48 + 4);
        let p = &b[24..];
        assert_eq!(f64::from_le_bytes(p[4..12].try_into().unwrap()), 12.5);
        assert_eq!(f64::from_le_bytes(p[12..20].try_into().unwrap()), -3.25);
        assert_eq!(f32::from_le_bytes(p[28..32].try_into().unwrap()), 90.0);
        assert_eq!(f32::from_le_bytes(p[40..44].try_into().unwrap()), 13.9);
        assert_eq!(f32::from_le_bytes(p[44..48].try_into().unwrap()), -4.0);
    }

    #[test]
    fn every_error_kind_is_reachable() {
        let good = encode(&Header::default(), &sample_messages()[1]).unwrap();
        let reason = |b: &[u8]| decode_datagram(b).unwrap_err().reason();
        assert_eq!(reason(&good[..5]), "truncated");
        assert_eq!(reason(&good[..good.len() - 1]), "truncated");
        let mut b = good.clone();
        b[0] = b'X';
        assert_eq!(reason(&b), "bad_magic");
        let mut b = good.clone();
        b[4] = 3;
        assert_eq!(reason(&b), "unknown_version");
        let mut b = good.clone();
        b.push(0);
        assert_eq!(reason(&b), "length_mismatch");
        let mut b = good.clone();
        b[30] ^= 0x40;
        assert_eq!(reason(&b), "bad_checksum");
        let fix_crc = |b: &mut Vec<u8>| {
            let n = b.len() - 4;
            let c = crc32fast::hash(&b[..n]);
            b[n..].copy_from_slice(&c.to_le_bytes());
        };
        let mut b = good.clone();
        b[6] = 99;
        fix_crc(&mut b);
        assert_eq!(reason(&b), "unknown_type");
        let mut b = good.clone();
        b[6] = 1; // lamp-state payload read as a pose
        fix_crc(&mut b);
        assert_eq!(reason(&b), "bad_payload_size");
        let mut bad = sample_messages()[1].clone();
        if let Message::LampState(l) = &mut bad {
            l.lamps[0].dim = 1.5;
        }
        let b = encode(&Header::default(), &bad).unwrap();
        assert_eq!(reason(&b), "invalid_value");
        let mut bad = sample_messages()[1].clone();
        if let Message::LampState(l) = &mut bad {
            l.lamps[1].index = MAX_LAMP_INDEX;
        }
        assert_eq!(
            reason(&encode(&Header::default(), &bad).unwrap()),
            "invalid_value"
        );
        assert_eq!(
            reason(b"{\"v\":1,\"seq\":1,\"type\":\"warp_drive\"}"),
            "unknown_type"
        );
        assert_eq!(
            reason(b"{\"v\":9,\"seq\":1,\"type\":\"frame_request\",\"request_id\":1}"),
            "unknown_version"
        );
        assert_eq!(reason(b"{ not json"), "bad_json");
        assert_eq!(reason(b""), "truncated");
    }

    /// Deterministic: every single-byte change of a valid packet (each position, several XOR
    /// masks) is refused, never mis-decoded and never a panic. CRC-32 detects every burst error of
    /// at most 32 bits (Koopman), so no corruption of one byte can pass.
    #[test]
    fn every_single_byte_flip_is_refused() {
        for m in sample_messages() {
            let good = encode(
                &Header {
                    sequence: 3,
                    timestamp_us: 9,
                    flags: 0,
                },
                &m,
            )
            .unwrap();
            for pos in 0..good.len() {
                for mask in [0x01u8, 0x02, 0x10, 0x80, 0xff, 0x5a] {
                    let mut b = good.clone();
                    b[pos] ^= mask;
                    assert!(
                        decode_datagram(&b).is_err(),
                        "flip {mask:#x} at {pos} of {m:?} accepted"
                    );
                }
            }
            for cut in 0..good.len() {
                assert!(decode_datagram(&good[..cut]).is_err());
            }
        }
    }

    /// Short junk is classed by what its bytes are, whatever their number: bytes that cannot
    /// begin a packet are `bad_magic`, a prefix of one is `truncated`, a wrong version once the
    /// version bytes are there is `unknown_version`.
    #[test]
    fn short_datagrams_are_classed_by_their_bytes() {
        let good = encode(&Header::default(), &sample_messages()[3]).unwrap();
        let reason = |b: &[u8]| decode_datagram(b).unwrap_err().reason();
        for junk in [
            &b"x"[..],
            b"xyz",
            b"NDSX",
            b"garbage!",
            b"\x00\x00\x00",
            b"  ",
        ] {
            assert_eq!(reason(junk), "bad_magic", "{junk:?}");
        }
        for cut in 0..good.len() {
            assert_eq!(reason(&good[..cut]), "truncated", "first {cut} bytes");
        }
        let mut v3 = good.clone();
        v3[4] = 3;
        for cut in 6..=v3.len() {
            assert_eq!(reason(&v3[..cut]), "unknown_version", "first {cut} bytes");
        }
    }

    /// Reserved bytes are refused in every message that has them, also when the CRC is right.
    #[test]
    fn reserved_bytes_set_are_invalid() {
        let fix_crc = |b: &mut Vec<u8>| {
            let n = b.len() - 4;
            let c = crc32fast::hash(&b[..n]);
            b[n..].copy_from_slice(&c.to_le_bytes());
        };
        let head = encode(&Header::default(), &sample_messages()[2]).unwrap();
        let lamps = encode(&Header::default(), &sample_messages()[1]).unwrap();
        // (packet, offset of a reserved byte): head_pose bytes 1-3, lamp_state bytes 6-7 and
        // each lamp's byte 3, the header's bytes 22-23.
        for (good, at) in [
            (&head, 24 + 1),
            (&head, 24 + 2),
            (&head, 24 + 3),
            (&lamps, 24 + 6),
            (&lamps, 24 + 8 + 3),
            (&lamps, 24 + 8 + 24 + 3),
            (&head, 22),
            (&lamps, 23),
        ] {
            assert!(decode(good).is_ok());
            let mut b = good.clone();
            b[at] = 1;
            fix_crc(&mut b);
            let e = decode(&b).unwrap_err();
            assert_eq!(e.reason(), "invalid_value", "byte {at}: {e}");
        }
    }

    /// The JSON form has exactly the fields of the byte tables: an unknown `type` is
    /// `unknown_type`, a field no message of that type has is `bad_json`, as is a missing one
    /// or one of the wrong JSON type.
    #[test]
    fn json_fields_are_exact() {
        let reason = |t: &str| decode_datagram(t.as_bytes()).unwrap_err().reason();
        let ok = r#"{"v":1,"seq":9,"type":"frame_request","request_id":9}"#;
        assert!(decode_datagram(ok.as_bytes()).is_ok());
        assert_eq!(
            reason(r#"{"v":1,"seq":9,"type":"frame_requests","request_id":9}"#),
            "unknown_type"
        );
        assert_eq!(
            reason(r#"{"v":1,"seq":9,"type":"frame_request","request_id":9,"extra":0}"#),
            "bad_json"
        );
        assert_eq!(
            reason(r#"{"v":1,"seq":9,"type":"frame_request","request":9}"#),
            "bad_json"
        );
        assert_eq!(
            reason(r#"{"v":1,"seq":9,"type":"frame_request","request_id":9.5}"#),
            "bad_json"
        );
        assert_eq!(reason(r#"{"v":1,"seq":9,"request_id":9}"#), "bad_json");
        assert_eq!(
            reason(r#"{"v":1,"seq":9,"type":7,"request_id":9}"#),
            "bad_json"
        );
        assert_eq!(reason(r#"{"v":"1","seq":9}"#), "bad_json");
        assert_eq!(reason(r#"{"v":3,"type":"nonsense"}"#), "unknown_version");
        assert_eq!(reason("[1, 2]"), "bad_magic");
        // A lamp with a field of another message.
        let lamp = r#"{"v":1,"seq":4,"type":"lamp_state","vehicle":0,"lamps":[{"index":0,"on":true,"dim":1.0,"aim_yaw_deg":0.0,"aim_pitch_deg":0.0,"segment_mask":1,"yaw_deg":0.0}]}"#;
        assert_eq!(reason(lamp), "bad_json");
        assert!(decode_datagram(lamp.replace(r#","yaw_deg":0.0"#, "").as_bytes()).is_ok());
        // Every message the encoder writes names exactly the fields this decoder allows.
        for m in sample_messages() {
            let line = encode_json(&Header::default(), &m);
            let v: serde_json::Value = serde_json::from_str(&line).unwrap();
            let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
            let allowed = json_payload_fields(m.kind());
            for k in &keys {
                assert!(
                    JSON_HEADER_FIELDS.contains(&k.as_str()) || allowed.contains(&k.as_str()),
                    "{k} in {line}"
                );
            }
            for f in allowed {
                assert!(keys.iter().any(|k| k == f), "{f} missing from {line}");
            }
        }
    }

    proptest::proptest! {
        #[test]
        fn decode_never_panics_on_any_bytes(bytes in proptest::collection::vec(proptest::num::u8::ANY, 0..400)) {
            let _ = decode_datagram(&bytes);
            let _ = decode(&bytes);
            let _ = decode_json(&bytes);
        }

        #[test]
        fn decode_never_panics_on_mutated_packets(
            which in 0usize..8,
            edits in proptest::collection::vec((0usize..200, proptest::num::u8::ANY), 1..6),
            fix in proptest::bool::ANY,
        ) {
            let m = sample_messages()[which].clone();
            let mut b = encode(&Header::default(), &m).unwrap();
            for (pos, v) in edits {
                let n = b.len();
                b[pos % n] = v;
            }
            if fix && b.len() >= 4 {
                // Recompute the CRC so the payload decoder itself sees the garbage.
                let n = b.len() - 4;
                let c = crc32fast::hash(&b[..n]);
                b[n..].copy_from_slice(&c.to_le_bytes());
            }
            let _ = decode_datagram(&b);
        }

        #[test]
        fn json_decode_never_panics(text in "\\PC{0,200}") {
            let _ = decode_datagram(text.as_bytes());
            let _ = decode_json(format!("{{\"v\":1,{text}").as_bytes());
        }
    }
}
