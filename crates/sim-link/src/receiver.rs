//! The receiver state machine: datagrams in, the held simulator state out.
//!
//! Every datagram is counted once as received and then either applied or dropped for exactly one
//! reason, so `received == applied + Σ dropped` always holds ([`Counters::balanced`]). Dropped
//! packets never change the state: the last good state is held. Sequence numbers are tracked per
//! stream (sender address, message kind, vehicle) with serial-number arithmetic (RFC 1982, 32 bit)
//! and a 64-packet window, so a duplicate and an out-of-order packet are told apart, and two
//! senders never share a stream.

use std::collections::{BTreeMap, HashMap};
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4};
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::DVec3;

use crate::protocol::{
    self, DecodeError, DetectedPoint, EyeFrame, FLAG_STREAM_RESET, FrameRequest, LampCommand,
    Message, MessageKind, OWN_VEHICLE, Packet, PixelChunk, VehiclePose,
};

/// Receiver settings.
#[derive(Clone, Debug)]
pub struct ReceiverConfig {
    /// Without a good packet for this long the state is stale (one warning per episode). A
    /// stream silent for this long also accepts an older sequence number as a restart (a sender
    /// that started again without the reset flag); a duplicate stays a duplicate.
    pub stale_after: Duration,
    /// Move each vehicle along its heading by `speed · Δt` between pose packets.
    pub extrapolate: bool,
    /// Extrapolate at most this far past the last pose packet.
    pub max_extrapolation: Duration,
    /// Most other vehicles tracked; poses for further ids are dropped (`too_many_vehicles`).
    pub max_other_vehicles: usize,
    /// Most sequence streams kept; past it the half heard from longest ago are forgotten (their
    /// next packet starts them afresh).
    pub max_streams: usize,
    /// A pixel frame not whole this long after its first chunk is abandoned.
    pub pixel_frame_timeout: Duration,
    /// Most pixel frames being reassembled at once (all lamps); a further one abandons the one
    /// started longest ago.
    pub max_partial_frames: usize,
    /// Most bytes of pixel frames being reassembled, all together (same rule).
    pub max_partial_bytes: usize,
}

impl Default for ReceiverConfig {
    fn default() -> Self {
        Self {
            stale_after: Duration::from_millis(500),
            extrapolate: false,
            max_extrapolation: Duration::from_millis(250),
            max_other_vehicles: 256,
            max_streams: 4096,
            pixel_frame_timeout: Duration::from_secs(1),
            max_partial_frames: 4,
            max_partial_bytes: 64 << 20,
        }
    }
}

/// Why a packet was dropped: a decode failure, or one of the receiver's own reasons.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DropReason {
    Truncated,
    BadMagic,
    UnknownVersion,
    LengthMismatch,
    BadChecksum,
    UnknownType,
    BadPayloadSize,
    InvalidValue,
    BadJson,
    Duplicate,
    OutOfOrder,
    /// A frame ack sent to the server (acks flow server → client only).
    UnexpectedAck,
    TooManyVehicles,
    /// Read from the socket while the server's queue was full (a flood, or frames far slower
    /// than the packets): counted, not looked at.
    QueueFull,
}

impl DropReason {
    pub const ALL: [DropReason; 14] = [
        DropReason::Truncated,
        DropReason::BadMagic,
        DropReason::UnknownVersion,
        DropReason::LengthMismatch,
        DropReason::BadChecksum,
        DropReason::UnknownType,
        DropReason::BadPayloadSize,
        DropReason::InvalidValue,
        DropReason::BadJson,
        DropReason::Duplicate,
        DropReason::OutOfOrder,
        DropReason::UnexpectedAck,
        DropReason::TooManyVehicles,
        DropReason::QueueFull,
    ];

    pub fn name(self) -> &'static str {
        match self {
            DropReason::Truncated => "truncated",
            DropReason::BadMagic => "bad_magic",
            DropReason::UnknownVersion => "unknown_version",
            DropReason::LengthMismatch => "length_mismatch",
            DropReason::BadChecksum => "bad_checksum",
            DropReason::UnknownType => "unknown_type",
            DropReason::BadPayloadSize => "bad_payload_size",
            DropReason::InvalidValue => "invalid_value",
            DropReason::BadJson => "bad_json",
            DropReason::Duplicate => "duplicate",
            DropReason::OutOfOrder => "out_of_order",
            DropReason::UnexpectedAck => "unexpected_ack",
            DropReason::TooManyVehicles => "too_many_vehicles",
            DropReason::QueueFull => "queue_full",
        }
    }

    /// Coarse classes: malformed, truncated, unknown version, out of order, duplicate, and
    /// overload (the server's own queue was full).
    pub fn class(self) -> &'static str {
        match self {
            DropReason::Truncated => "truncated",
            DropReason::UnknownVersion => "unknown_version",
            DropReason::Duplicate => "duplicate",
            DropReason::OutOfOrder => "out_of_order",
            DropReason::QueueFull => "overload",
            _ => "malformed",
        }
    }
}

impl From<&DecodeError> for DropReason {
    fn from(e: &DecodeError) -> Self {
        match e {
            DecodeError::Truncated { .. } => DropReason::Truncated,
            DecodeError::BadMagic { .. } => DropReason::BadMagic,
            DecodeError::UnknownVersion { .. } => DropReason::UnknownVersion,
            DecodeError::LengthMismatch { .. } => DropReason::LengthMismatch,
            DecodeError::BadChecksum { .. } => DropReason::BadChecksum,
            DecodeError::UnknownType { .. } | DecodeError::UnknownTypeName { .. } => {
                DropReason::UnknownType
            }
            DecodeError::BadPayloadSize { .. } => DropReason::BadPayloadSize,
            DecodeError::InvalidValue(_) => DropReason::InvalidValue,
            DecodeError::BadJson(_) => DropReason::BadJson,
        }
    }
}

/// Packet counters. `received == applied + dropped_total()` after every call.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    pub received: u64,
    pub applied: u64,
    /// Applied packets per message kind.
    pub applied_by_kind: BTreeMap<MessageKind, u64>,
    pub dropped: BTreeMap<DropReason, u64>,
    /// Pixel frames whose every chunk arrived (each applied as one image).
    pub pixel_frames_completed: u64,
    /// Pixel frames given up unfinished: replaced by a newer frame of their lamp, timed out, or
    /// pushed out by the reassembly bounds (their chunks were counted as applied).
    pub pixel_frames_abandoned: u64,
}

impl Counters {
    pub fn dropped_total(&self) -> u64 {
        self.dropped.values().sum()
    }
    pub fn dropped(&self, reason: DropReason) -> u64 {
        self.dropped.get(&reason).copied().unwrap_or(0)
    }
    /// Dropped per coarse class (see [`DropReason::class`]).
    pub fn dropped_by_class(&self) -> BTreeMap<&'static str, u64> {
        let mut out = BTreeMap::new();
        for (r, n) in &self.dropped {
            *out.entry(r.class()).or_insert(0) += n;
        }
        out
    }
    pub fn balanced(&self) -> bool {
        self.received == self.applied + self.dropped_total()
            && self.applied == self.applied_by_kind.values().sum::<u64>()
    }
}

/// Commanded state of one lamp. `dim` multiplies the lamp's own dim (the scene's), the aim
/// offsets are added to its mounted yaw and pitch. The default (on, undimmed, no offset, no
/// masking) is the state of a lamp without a scene of its own, as in the probe stand-in; a scene
/// lamp never commanded keeps the scene's state instead (`live_scene::sim::SimRig`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LampStatus {
    pub on: bool,
    pub dim: f64,
    pub aim_yaw_deg: f64,
    pub aim_pitch_deg: f64,
    pub segment_mask: u64,
}

impl Default for LampStatus {
    fn default() -> Self {
        Self {
            on: true,
            dim: 1.0,
            aim_yaw_deg: 0.0,
            aim_pitch_deg: 0.0,
            segment_mask: u64::MAX,
        }
    }
}

impl From<&LampCommand> for LampStatus {
    fn from(c: &LampCommand) -> Self {
        Self {
            on: c.on,
            dim: c.dim as f64,
            aim_yaw_deg: c.aim_yaw_deg as f64,
            aim_pitch_deg: c.aim_pitch_deg as f64,
            segment_mask: c.segment_mask,
        }
    }
}

/// Pose of a vehicle in the world frame (plain values; the CLI maps them onto the scene rig).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub position_m: DVec3,
    pub yaw_deg: f64,
    pub pitch_deg: f64,
    pub roll_deg: f64,
    pub speed_mps: f64,
    pub steering_deg: f64,
}

impl Default for Pose {
    fn default() -> Self {
        Self {
            position_m: DVec3::ZERO,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            speed_mps: 0.0,
            steering_deg: 0.0,
        }
    }
}

impl From<&VehiclePose> for Pose {
    fn from(p: &VehiclePose) -> Self {
        Self {
            position_m: DVec3::from_array(p.position_m),
            yaw_deg: p.yaw_deg as f64,
            pitch_deg: p.pitch_deg as f64,
            roll_deg: p.roll_deg as f64,
            speed_mps: p.speed_mps as f64,
            steering_deg: p.steering_deg as f64,
        }
    }
}

impl Pose {
    /// Rotation world_from_vehicle, `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (docs/conventions.md).
    pub fn world_from_vehicle_rotation(&self) -> glam::DMat3 {
        crate::rotation_zyx(self.yaw_deg, self.pitch_deg, self.roll_deg)
    }

    /// Full rigid transform world_from_vehicle.
    pub fn world_from_vehicle(&self) -> glam::DAffine3 {
        glam::DAffine3::from_mat3_translation(self.world_from_vehicle_rotation(), self.position_m)
    }

    /// The vehicle's x axis in the world: `R·(1,0,0) = (cos ψ cos θ, sin ψ cos θ, −sin θ)`.
    pub fn forward(&self) -> DVec3 {
        self.world_from_vehicle_rotation() * DVec3::X
    }

    /// This pose moved `dt_s` seconds along its heading at its speed.
    pub fn extrapolated(&self, dt_s: f64) -> Pose {
        Pose {
            position_m: self.position_m + self.forward() * (self.speed_mps * dt_s),
            ..*self
        }
    }
}

/// An adaptive lamp's command as received (version 2).
#[derive(Clone, Debug, PartialEq)]
pub enum AdaptiveCommand {
    /// One level per segment, in [0, 1].
    Levels(Arc<[f32]>),
    /// A whole pixel frame: `width` × `height` bytes, row 0 at the top, transmission = value / 255.
    Pixels {
        frame_id: u32,
        width: u16,
        height: u16,
        transmission: Arc<[u8]>,
    },
}

/// The last adaptive command of a lamp.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveStatus {
    pub command: AdaptiveCommand,
    /// Grows with every adaptive command the receiver applies (any lamp): a consumer that saw
    /// this generation has seen this command.
    pub generation: u64,
}

/// The latest detection list (version 2), for the own vehicle's glare-free high beam.
#[derive(Clone, Debug, PartialEq)]
pub struct DetectionList {
    /// World, or the own vehicle's frame.
    pub frame: EyeFrame,
    /// When the points were seen: receipt less the message's `age_us`.
    pub seen_at: Instant,
    pub points: Vec<DetectedPoint>,
    /// Grows with every list received.
    pub generation: u64,
}

/// State of one vehicle.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct VehicleState {
    /// `None` until the first pose packet.
    pub pose: Option<Pose>,
    /// Lamps by index (below [`protocol::MAX_LAMP_INDEX`]); a lamp never commanded is absent.
    pub lamps: BTreeMap<u16, LampStatus>,
    /// Adaptive commands by lamp index; a lamp never commanded so is absent.
    pub adaptive: BTreeMap<u16, AdaptiveStatus>,
    /// When the last pose packet was received (for extrapolation).
    pub pose_received_at: Option<Instant>,
}

impl VehicleState {
    /// Lamp `index` as commanded, or [`LampStatus::default`] if it never was.
    pub fn lamp(&self, index: u16) -> LampStatus {
        self.lamps.get(&index).copied().unwrap_or_default()
    }
}

/// Head / eye position as last received.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eye {
    pub frame: EyeFrame,
    pub position_m: DVec3,
}

/// Everything the simulator told us.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SimState {
    pub own: VehicleState,
    pub others: BTreeMap<u32, VehicleState>,
    pub eye: Option<Eye>,
    /// The latest detection list, None until one arrives.
    pub detections: Option<DetectionList>,
}

/// What an accepted packet asks of the caller.
#[derive(Clone, Debug, PartialEq)]
pub enum Accepted {
    /// State changed (pose, lamps, eye).
    State(MessageKind),
    /// A lock-step frame request: render, then acknowledge.
    FrameRequest(FrameRequest),
}

/// Staleness transitions, reported once each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Staleness {
    /// No good packet for `silent` (≥ the configured timeout); the held state is used.
    BecameStale { silent: Duration },
    /// Good packets arrive again after a stale period.
    Recovered,
}

#[derive(Clone, Copy, Debug)]
struct SeqWindow {
    newest: u32,
    /// Bit i set: sequence `newest − i` was seen.
    seen: u64,
    last_at: Instant,
    /// The packet that (re)started the stream carried the reset flag and nothing newer came
    /// since: the same packet again is a duplicate, not a second restart.
    started_by_reset: bool,
}

/// A stream: who sent it, and what it is about.
type StreamKey = (SocketAddr, MessageKind, u32);

/// The sender of datagrams given to [`Receiver::handle`] (no address): one sender.
pub const UNKNOWN_SENDER: SocketAddr = SocketAddr::V4(SocketAddrV4::new(Ipv4Addr::UNSPECIFIED, 0));

/// A pixel frame being reassembled.
#[derive(Debug)]
struct PartialFrame {
    frame_id: u32,
    width: u16,
    height: u16,
    chunk_px: u32,
    /// Bit i of word i / 64: chunk i arrived.
    have: Vec<u64>,
    missing: u32,
    data: Vec<u8>,
    started_at: Instant,
}

/// (vehicle id, lamp index).
type LampKey = (u32, u16);

/// The receiver state machine (no I/O; see [`crate::server`] for the UDP side).
#[derive(Debug)]
pub struct Receiver {
    config: ReceiverConfig,
    state: SimState,
    streams: HashMap<StreamKey, SeqWindow>,
    counters: Counters,
    last_good_at: Option<Instant>,
    stale: bool,
    recovered_pending: bool,
    /// Pixel frames being reassembled (at most `max_partial_frames`).
    partials: HashMap<LampKey, PartialFrame>,
    /// The newest frame id started per lamp (bounded by the vehicle and lamp-index caps).
    newest_frame: HashMap<LampKey, u32>,
    generation: u64,
}

impl Receiver {
    pub fn new(config: ReceiverConfig) -> Self {
        Self {
            config,
            state: SimState::default(),
            streams: HashMap::new(),
            counters: Counters::default(),
            last_good_at: None,
            stale: false,
            recovered_pending: false,
            partials: HashMap::new(),
            newest_frame: HashMap::new(),
            generation: 0,
        }
    }

    /// Bytes held by pixel frames being reassembled.
    pub fn partial_frame_bytes(&self) -> usize {
        self.partials.values().map(|p| p.data.len()).sum()
    }

    /// Pixel frames being reassembled.
    pub fn partial_frames(&self) -> usize {
        self.partials.len()
    }

    /// Abandons the pixel frames started more than the timeout before `now`.
    fn expire_partials(&mut self, now: Instant) {
        let timeout = self.config.pixel_frame_timeout;
        let before = self.partials.len();
        self.partials
            .retain(|_, p| now.saturating_duration_since(p.started_at) < timeout);
        self.counters.pixel_frames_abandoned += (before - self.partials.len()) as u64;
    }

    /// Takes one pixel chunk into its frame (module docs of [`protocol::PixelChunk`]): an older
    /// frame id than the lamp's newest is `out_of_order`, a chunk already taken (or one of a
    /// frame already finished) is `duplicate`, a chunk whose sizes differ from its frame's first
    /// is `invalid_value`. Returns the whole frame when this chunk completed it.
    fn take_chunk(
        &mut self,
        c: &PixelChunk,
        now: Instant,
    ) -> Result<Option<AdaptiveCommand>, DropReason> {
        self.expire_partials(now);
        let key = (c.vehicle, c.lamp);
        if let Some(&newest) = self.newest_frame.get(&key) {
            let d = c.frame_id.wrapping_sub(newest) as i32;
            if d < 0 {
                return Err(DropReason::OutOfOrder);
            }
            if d == 0 && !self.partials.contains_key(&key) {
                return Err(DropReason::Duplicate);
            }
        }
        if self
            .partials
            .get(&key)
            .is_some_and(|p| p.frame_id != c.frame_id)
        {
            self.partials.remove(&key);
            self.counters.pixel_frames_abandoned += 1;
        }
        if !self.partials.contains_key(&key) {
            let bytes = c.frame_px() as usize;
            if bytes > self.config.max_partial_bytes {
                return Err(DropReason::InvalidValue);
            }
            while !self.partials.is_empty()
                && (self.partials.len() >= self.config.max_partial_frames.max(1)
                    || self.partial_frame_bytes() + bytes > self.config.max_partial_bytes)
            {
                let oldest = self
                    .partials
                    .iter()
                    .min_by_key(|(_, p)| p.started_at)
                    .map(|(k, _)| *k);
                if let Some(k) = oldest {
                    self.partials.remove(&k);
                    self.counters.pixel_frames_abandoned += 1;
                }
            }
            self.newest_frame.insert(key, c.frame_id);
            self.partials.insert(
                key,
                PartialFrame {
                    frame_id: c.frame_id,
                    width: c.width,
                    height: c.height,
                    chunk_px: c.chunk_px,
                    have: vec![0; (c.chunk_count as usize).div_ceil(64)],
                    missing: c.chunk_count as u32,
                    data: vec![0; bytes],
                    started_at: now,
                },
            );
        }
        let Some(p) = self.partials.get_mut(&key) else {
            return Err(DropReason::InvalidValue);
        };
        if (p.width, p.height, p.chunk_px) != (c.width, c.height, c.chunk_px) {
            return Err(DropReason::InvalidValue);
        }
        let i = c.chunk_index as usize;
        let bit = 1u64 << (i % 64);
        if p.have[i / 64] & bit != 0 {
            return Err(DropReason::Duplicate);
        }
        p.have[i / 64] |= bit;
        p.missing -= 1;
        let start = i * p.chunk_px as usize;
        p.data[start..start + c.data.len()].copy_from_slice(&c.data);
        if p.missing > 0 {
            return Ok(None);
        }
        let Some(done) = self.partials.remove(&key) else {
            return Ok(None);
        };
        self.counters.pixel_frames_completed += 1;
        Ok(Some(AdaptiveCommand::Pixels {
            frame_id: done.frame_id,
            width: done.width,
            height: done.height,
            transmission: Arc::from(done.data),
        }))
    }

    pub fn config(&self) -> &ReceiverConfig {
        &self.config
    }

    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// The state as last received (no extrapolation).
    pub fn state(&self) -> &SimState {
        &self.state
    }

    /// The state at `now`: poses extrapolated by speed if configured.
    pub fn state_at(&self, now: Instant) -> SimState {
        let mut s = self.state.clone();
        if self.config.extrapolate {
            let max = self.config.max_extrapolation.as_secs_f64();
            let move_vehicle = |v: &mut VehicleState| {
                if let (Some(p), Some(at)) = (v.pose.as_mut(), v.pose_received_at) {
                    let dt = now.saturating_duration_since(at).as_secs_f64().min(max);
                    *p = p.extrapolated(dt);
                }
            };
            move_vehicle(&mut s.own);
            s.others.values_mut().for_each(move_vehicle);
        }
        s
    }

    /// Handles one datagram received at `now` from a sender without an address (one sender:
    /// recordings, tests, benchmarks).
    pub fn handle(&mut self, bytes: &[u8], now: Instant) -> Result<Accepted, DropReason> {
        self.handle_from(bytes, UNKNOWN_SENDER, now)
    }

    /// Handles one datagram received at `now` from `from`; its sequence streams are that
    /// sender's own.
    pub fn handle_from(
        &mut self,
        bytes: &[u8],
        from: SocketAddr,
        now: Instant,
    ) -> Result<Accepted, DropReason> {
        self.counters.received += 1;
        let result = protocol::decode_datagram(bytes)
            .map_err(|e| DropReason::from(&e))
            .and_then(|p| self.apply(p, from, now));
        match &result {
            Ok(a) => {
                self.counters.applied += 1;
                let kind = match a {
                    Accepted::State(k) => *k,
                    Accepted::FrameRequest(_) => MessageKind::FrameRequest,
                };
                *self.counters.applied_by_kind.entry(kind).or_insert(0) += 1;
                self.last_good_at = Some(now);
                if self.stale {
                    self.stale = false;
                    self.recovered_pending = true;
                }
            }
            Err(r) => *self.counters.dropped.entry(*r).or_insert(0) += 1,
        }
        result
    }

    /// Counts `n` datagrams as received and dropped for `reason` without looking at them (the
    /// server's queue was full when they were read).
    pub fn count_unread(&mut self, reason: DropReason, n: u64) {
        if n > 0 {
            self.counters.received += n;
            *self.counters.dropped.entry(reason).or_insert(0) += n;
        }
    }

    /// Staleness transition at `now`, if any (call once per frame).
    pub fn poll_staleness(&mut self, now: Instant) -> Option<Staleness> {
        self.expire_partials(now);
        if self.recovered_pending {
            self.recovered_pending = false;
            return Some(Staleness::Recovered);
        }
        let last = self.last_good_at?;
        let silent = now.saturating_duration_since(last);
        if !self.stale && silent >= self.config.stale_after {
            self.stale = true;
            return Some(Staleness::BecameStale { silent });
        }
        None
    }

    pub fn is_stale(&self) -> bool {
        self.stale
    }

    /// Accepts a packet that is newer than its stream's newest; refuses a repeat (`duplicate`)
    /// and anything older (`out_of_order`). A packet with the reset flag restarts its stream
    /// (unless it repeats the packet that started it); so does an older packet once the stream was
    /// silent for the stale timeout.
    fn check_sequence(
        &mut self,
        key: StreamKey,
        packet: &Packet,
        now: Instant,
    ) -> Result<(), DropReason> {
        let seq = packet.header.sequence;
        let reset = packet.header.flags & FLAG_STREAM_RESET != 0;
        let fresh = SeqWindow {
            newest: seq,
            seen: 1,
            last_at: now,
            started_by_reset: reset,
        };
        let silent_after = self.config.stale_after;
        let Some(w) = self.streams.get_mut(&key) else {
            self.forget_streams_if_full();
            self.streams.insert(key, fresh);
            return Ok(());
        };
        // RFC 1982 serial-number comparison on 32 bits.
        let d = seq.wrapping_sub(w.newest) as i32;
        if reset {
            if d == 0 && w.started_by_reset {
                return Err(DropReason::Duplicate);
            }
            *w = fresh;
            return Ok(());
        }
        if d > 0 {
            w.seen = if d >= 64 { 0 } else { w.seen << d };
            w.seen |= 1;
            w.newest = seq;
            w.last_at = now;
            w.started_by_reset = false;
            return Ok(());
        }
        let back = d.unsigned_abs();
        if back < 64 && w.seen & (1u64 << back) != 0 {
            return Err(DropReason::Duplicate);
        }
        if now.saturating_duration_since(w.last_at) >= silent_after {
            *w = fresh;
            return Ok(());
        }
        Err(DropReason::OutOfOrder)
    }

    /// Keeps the stream map within [`ReceiverConfig::max_streams`]: when full, forgets the half
    /// heard from longest ago (so a flood of new senders costs O(1) per packet on average).
    fn forget_streams_if_full(&mut self) {
        let max = self.config.max_streams.max(1);
        if self.streams.len() < max {
            return;
        }
        let mut times: Vec<Instant> = self.streams.values().map(|w| w.last_at).collect();
        let keep = max / 2;
        let cut = times.len() - keep.max(1);
        let (_, oldest_kept, _) = times.select_nth_unstable(cut);
        let oldest_kept = *oldest_kept;
        self.streams.retain(|_, w| w.last_at >= oldest_kept);
        // Equal times (one burst) can leave the map full: then forget them all.
        if self.streams.len() >= max {
            self.streams.clear();
        }
    }

    fn apply(
        &mut self,
        packet: Packet,
        from: SocketAddr,
        now: Instant,
    ) -> Result<Accepted, DropReason> {
        if matches!(packet.message, Message::FrameAck(_)) {
            return Err(DropReason::UnexpectedAck);
        }
        let vehicle = packet.message.vehicle();
        if vehicle != OWN_VEHICLE
            && !self.state.others.contains_key(&vehicle)
            && self.state.others.len() >= self.config.max_other_vehicles
        {
            return Err(DropReason::TooManyVehicles);
        }
        let key = (from, packet.message.kind(), vehicle);
        // Chunks are ordered by their frame id and chunk index instead (a frame's chunks may
        // arrive in any order).
        if !matches!(packet.message, Message::PixelChunk(_)) {
            self.check_sequence(key, &packet, now)?;
        }
        let kind = packet.message.kind();
        fn target(state: &mut SimState, vehicle: u32) -> &mut VehicleState {
            if vehicle == OWN_VEHICLE {
                &mut state.own
            } else {
                state.others.entry(vehicle).or_default()
            }
        }
        match packet.message {
            Message::SegmentLevels(l) => {
                self.generation += 1;
                let status = AdaptiveStatus {
                    command: AdaptiveCommand::Levels(Arc::from(l.levels)),
                    generation: self.generation,
                };
                target(&mut self.state, vehicle)
                    .adaptive
                    .insert(l.lamp, status);
            }
            Message::PixelChunk(c) => {
                let whole = self.take_chunk(&c, now)?;
                // Taken: its vehicle is tracked (so the vehicle cap bounds the frame ids kept).
                target(&mut self.state, vehicle);
                if let Some(command) = whole {
                    self.generation += 1;
                    let status = AdaptiveStatus {
                        command,
                        generation: self.generation,
                    };
                    target(&mut self.state, vehicle)
                        .adaptive
                        .insert(c.lamp, status);
                }
            }
            Message::Detections(d) => {
                self.generation += 1;
                self.state.detections = Some(DetectionList {
                    frame: d.frame,
                    seen_at: now
                        .checked_sub(Duration::from_micros(d.age_us as u64))
                        .unwrap_or(now),
                    points: d.points,
                    generation: self.generation,
                });
            }
            Message::VehiclePose(p) => {
                let v = target(&mut self.state, vehicle);
                v.pose = Some(Pose::from(&p));
                v.pose_received_at = Some(now);
            }
            Message::LampState(l) => {
                let v = target(&mut self.state, vehicle);
                for c in &l.lamps {
                    v.lamps.insert(c.index, LampStatus::from(c));
                }
            }
            Message::HeadPose(h) => {
                self.state.eye = Some(Eye {
                    frame: h.frame,
                    position_m: DVec3::from_array(h.position_m),
                })
            }
            Message::FrameRequest(r) => return Ok(Accepted::FrameRequest(r)),
            Message::FrameAck(_) => unreachable!("refused above"),
        }
        Ok(Accepted::State(kind))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{Header, LampState, encode, encode_json};

    fn pose(seq: u32, x: f64, speed: f32) -> Vec<u8> {
        let m = Message::VehiclePose(VehiclePose {
            vehicle: 0,
            position_m: [x, 0.0, 0.0],
            yaw_deg: 90.0,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            speed_mps: speed,
            steering_deg: 0.0,
        });
        encode(
            &Header {
                sequence: seq,
                timestamp_us: 0,
                flags: 0,
            },
            &m,
        )
        .unwrap()
    }

    #[test]
    fn duplicates_and_out_of_order_are_told_apart_and_state_is_held() {
        let t0 = Instant::now();
        let mut r = Receiver::new(ReceiverConfig::default());
        assert!(r.handle(&pose(10, 1.0, 0.0), t0).is_ok());
        assert!(r.handle(&pose(12, 3.0, 0.0), t0).is_ok());
        assert_eq!(
            r.handle(&pose(12, 99.0, 0.0), t0),
            Err(DropReason::Duplicate)
        );
        assert_eq!(
            r.handle(&pose(10, 99.0, 0.0), t0),
            Err(DropReason::Duplicate)
        );
        assert_eq!(
            r.handle(&pose(11, 99.0, 0.0), t0),
            Err(DropReason::OutOfOrder)
        );
        assert_eq!(r.handle(b"NDS", t0), Err(DropReason::Truncated));
        assert_eq!(r.state().own.pose.unwrap().position_m.x, 3.0);
        // Sequence numbers wrap (RFC 1982): u32::MAX → 0 → 1 is in order.
        let mut r2 = Receiver::new(ReceiverConfig::default());
        assert!(r2.handle(&pose(u32::MAX - 1, 1.0, 0.0), t0).is_ok());
        assert!(r2.handle(&pose(u32::MAX, 1.0, 0.0), t0).is_ok());
        assert!(r2.handle(&pose(0, 1.0, 0.0), t0).is_ok());
        assert_eq!(
            r2.handle(&pose(u32::MAX, 1.0, 0.0), t0),
            Err(DropReason::Duplicate)
        );
        let c = r.counters();
        assert_eq!((c.received, c.applied, c.dropped_total()), (6, 2, 4));
        assert!(c.balanced());
        assert_eq!(c.dropped_by_class()["duplicate"], 2);
    }

    #[test]
    fn streams_are_per_kind_and_vehicle_and_reset_restarts() {
        let t0 = Instant::now();
        let mut r = Receiver::new(ReceiverConfig::default());
        assert!(r.handle(&pose(100, 1.0, 0.0), t0).is_ok());
        let lamps = |seq, flags, vehicle| {
            let m = Message::LampState(LampState {
                vehicle,
                lamps: vec![LampCommand {
                    index: 1,
                    on: false,
                    dim: 0.25,
                    aim_yaw_deg: 0.0,
                    aim_pitch_deg: 2.0,
                    segment_mask: 3,
                }],
            });
            encode(
                &Header {
                    sequence: seq,
                    timestamp_us: 0,
                    flags,
                },
                &m,
            )
            .unwrap()
        };
        assert!(r.handle(&lamps(1, 0, 0), t0).is_ok());
        assert!(r.handle(&lamps(1, 0, 5), t0).is_ok());
        assert_eq!(r.handle(&lamps(1, 0, 0), t0), Err(DropReason::Duplicate));
        assert!(r.handle(&lamps(1, FLAG_STREAM_RESET, 0), t0).is_ok());
        // A sender that restarts without the flag is accepted once the stream was silent.
        let later = t0 + Duration::from_secs(2);
        assert!(r.handle(&pose(0, 7.0, 0.0), later).is_ok());
        let s = r.state();
        assert_eq!(s.own.lamp(1).dim, 0.25);
        assert!(!s.own.lamp(1).on);
        assert!(s.own.lamp(0).on, "never-commanded lamps default to on");
        assert_eq!(s.others[&5].lamp(1).aim_pitch_deg, 2.0);
        assert_eq!(s.own.pose.unwrap().position_m.x, 7.0);
    }

    fn request(seq: u32, flags: u8, request_id: u32) -> Vec<u8> {
        encode(
            &Header {
                sequence: seq,
                timestamp_us: 0,
                flags,
            },
            &Message::FrameRequest(FrameRequest { request_id }),
        )
        .unwrap()
    }

    /// Two senders with the same sequence numbers each have their own streams: neither's
    /// packets are taken for the other's duplicates, and a repeat from one is still refused.
    #[test]
    fn streams_are_per_sender() {
        let t0 = Instant::now();
        let mut r = Receiver::new(ReceiverConfig::default());
        let a: SocketAddr = "127.0.0.1:5001".parse().unwrap();
        let b: SocketAddr = "127.0.0.1:5002".parse().unwrap();
        for seq in 0..5 {
            let flags = if seq == 0 { FLAG_STREAM_RESET } else { 0 };
            for from in [a, b] {
                let got = r.handle_from(&request(seq, flags, seq), from, t0);
                assert_eq!(
                    got,
                    Ok(Accepted::FrameRequest(FrameRequest { request_id: seq })),
                    "{from} seq {seq}"
                );
            }
        }
        assert_eq!(
            r.handle_from(&request(4, 0, 4), b, t0),
            Err(DropReason::Duplicate)
        );
        assert_eq!(r.counters().applied, 10);
    }

    /// Silence does not turn a duplicate into a restart: after a pause longer than the stale
    /// timeout (a slow frame) a repeated packet is still a duplicate, while an older number is
    /// taken as a sender that started again; a repeated reset packet is a duplicate too.
    #[test]
    fn silence_restarts_only_older_sequence_numbers() {
        let t0 = Instant::now();
        let cfg = ReceiverConfig {
            stale_after: Duration::from_millis(100),
            ..Default::default()
        };
        let mut r = Receiver::new(cfg);
        assert!(r.handle(&pose(50, 1.0, 0.0), t0).is_ok());
        assert!(r.handle(&pose(51, 2.0, 0.0), t0).is_ok());
        let later = t0 + Duration::from_secs(1);
        assert_eq!(
            r.handle(&pose(51, 9.0, 0.0), later),
            Err(DropReason::Duplicate)
        );
        assert_eq!(
            r.handle(&pose(50, 9.0, 0.0), later),
            Err(DropReason::Duplicate)
        );
        assert_eq!(
            r.handle(&pose(20, 3.0, 0.0), t0 + Duration::from_millis(50)),
            Err(DropReason::OutOfOrder),
            "older and not silent: out of order"
        );
        assert!(r.handle(&pose(0, 4.0, 0.0), later).is_ok(), "a restart");
        assert!(r.handle(&pose(1, 5.0, 0.0), later).is_ok());
        assert_eq!(r.state().own.pose.unwrap().position_m.x, 5.0);
        assert!(r.handle(&request(0, FLAG_STREAM_RESET, 7), t0).is_ok());
        assert_eq!(
            r.handle(&request(0, FLAG_STREAM_RESET, 7), t0),
            Err(DropReason::Duplicate)
        );
        assert!(r.handle(&request(1, 0, 8), t0).is_ok());
        assert!(
            r.handle(&request(1, FLAG_STREAM_RESET, 9), t0).is_ok(),
            "a reset after newer packets restarts"
        );
    }

    /// The stream map stays within its bound however many senders there are, and a stream
    /// heard from recently survives the forgetting.
    #[test]
    fn streams_are_bounded() {
        let t0 = Instant::now();
        let cfg = ReceiverConfig {
            max_streams: 64,
            ..Default::default()
        };
        let mut r = Receiver::new(cfg);
        let keep: SocketAddr = "127.0.0.1:9".parse().unwrap();
        let mut t = t0;
        for port in 1000..3000u16 {
            t += Duration::from_micros(10);
            let from = SocketAddr::from(([127, 0, 0, 1], port));
            r.handle_from(&request(0, FLAG_STREAM_RESET, 0), from, t)
                .unwrap();
            if port % 16 == 0 {
                let seq = u32::from(port);
                r.handle_from(&request(seq, 0, 0), keep, t).unwrap();
                assert!(r.streams.len() <= 64, "{} streams", r.streams.len());
            }
        }
        assert!(r.streams.len() <= 64);
        // The sender heard from all along still has its stream: its last packet is a duplicate.
        assert_eq!(
            r.handle_from(&request(2992, 0, 0), keep, t),
            Err(DropReason::Duplicate)
        );
    }

    #[test]
    fn json_and_binary_feed_the_same_state() {
        let t0 = Instant::now();
        let mut r = Receiver::new(ReceiverConfig::default());
        let m = Message::HeadPose(crate::protocol::HeadPose {
            frame: EyeFrame::Room,
            position_m: [0.0, 0.1, 1.7],
        });
        let line = encode_json(
            &Header {
                sequence: 1,
                timestamp_us: 0,
                flags: 0,
            },
            &m,
        );
        assert!(r.handle(line.as_bytes(), t0).is_ok());
        assert_eq!(r.state().eye.unwrap().position_m.z, 1.7);
        let ack = Message::FrameAck(crate::protocol::FrameAck {
            request_id: 1,
            applied_count: 0,
            frame_index: 0,
            checksum: 0,
            latency_us: 0,
            dropped_count: 0,
        });
        let b = encode(&Header::default(), &ack).unwrap();
        assert_eq!(r.handle(&b, t0), Err(DropReason::UnexpectedAck));
    }

    #[test]
    fn staleness_is_reported_once_per_episode() {
        let t0 = Instant::now();
        let cfg = ReceiverConfig {
            stale_after: Duration::from_millis(100),
            ..Default::default()
        };
        let mut r = Receiver::new(cfg);
        assert_eq!(
            r.poll_staleness(t0),
            None,
            "nothing received yet: not stale"
        );
        r.handle(&pose(1, 0.0, 0.0), t0).unwrap();
        assert_eq!(r.poll_staleness(t0 + Duration::from_millis(50)), None);
        assert!(matches!(
            r.poll_staleness(t0 + Duration::from_millis(150)),
            Some(Staleness::BecameStale { .. })
        ));
        assert_eq!(r.poll_staleness(t0 + Duration::from_millis(300)), None);
        r.handle(&pose(2, 0.0, 0.0), t0 + Duration::from_millis(310))
            .unwrap();
        assert_eq!(
            r.poll_staleness(t0 + Duration::from_millis(311)),
            Some(Staleness::Recovered)
        );
        assert!(!r.is_stale());
    }

    /// Heading 90° (north) at 10 m/s for 0.1 s moves +1 m in y; capped at max_extrapolation.
    #[test]
    fn extrapolation_moves_along_heading_by_speed() {
        let t0 = Instant::now();
        let cfg = ReceiverConfig {
            extrapolate: true,
            max_extrapolation: Duration::from_millis(200),
            ..Default::default()
        };
        let mut r = Receiver::new(cfg);
        r.handle(&pose(1, 5.0, 10.0), t0).unwrap();
        let p = r
            .state_at(t0 + Duration::from_millis(100))
            .own
            .pose
            .unwrap();
        assert!(
            (p.position_m - DVec3::new(5.0, 1.0, 0.0)).length() < 1e-9,
            "{p:?}"
        );
        let p = r.state_at(t0 + Duration::from_secs(5)).own.pose.unwrap();
        assert!((p.position_m.y - 2.0).abs() < 1e-9);
        assert_eq!(
            r.state().own.pose.unwrap().position_m.y,
            0.0,
            "held state is not moved"
        );
    }

    #[test]
    fn other_vehicles_are_bounded() {
        let t0 = Instant::now();
        let cfg = ReceiverConfig {
            max_other_vehicles: 2,
            ..Default::default()
        };
        let mut r = Receiver::new(cfg);
        for id in 1..=3u32 {
            let m = Message::VehiclePose(VehiclePose {
                vehicle: id,
                position_m: [0.0; 3],
                yaw_deg: 0.0,
                pitch_deg: 0.0,
                roll_deg: 0.0,
                speed_mps: 0.0,
                steering_deg: 0.0,
            });
            let res = r.handle(&encode(&Header::default(), &m).unwrap(), t0);
            assert_eq!(res.is_ok(), id <= 2);
        }
        assert_eq!(r.counters().dropped(DropReason::TooManyVehicles), 1);
    }

    fn chunks(lamp: u16, frame_id: u32, w: u16, h: u16, value: u8, chunk_px: u32) -> Vec<Vec<u8>> {
        let pixels: Vec<u8> = (0..w as usize * h as usize)
            .map(|i| value.wrapping_add(i as u8))
            .collect();
        PixelChunk::split(0, lamp, frame_id, w, h, &pixels, chunk_px)
            .unwrap()
            .into_iter()
            .map(|c| encode(&Header::default(), &Message::PixelChunk(c)).unwrap())
            .collect()
    }

    fn pixels_of(r: &Receiver, lamp: u16) -> Option<(u32, Arc<[u8]>)> {
        match &r.state().own.adaptive.get(&lamp)?.command {
            AdaptiveCommand::Pixels {
                frame_id,
                transmission,
                ..
            } => Some((*frame_id, transmission.clone())),
            AdaptiveCommand::Levels(_) => None,
        }
    }

    /// A 1600 × 800 frame in 22 chunks, sent in reverse: applied once the last arrives, equal to
    /// what was split; a repeated chunk is a duplicate, a chunk of an older frame out of order,
    /// and a newer frame's chunk abandons the unfinished one.
    #[test]
    fn pixel_frames_are_reassembled_in_any_order() {
        let t0 = Instant::now();
        let mut r = Receiver::new(ReceiverConfig::default());
        let frame = chunks(2, 5, 1600, 800, 7, 60_000);
        assert_eq!(frame.len(), 22);
        for (k, c) in frame.iter().rev().enumerate() {
            assert_eq!(
                r.handle(c, t0),
                Ok(Accepted::State(MessageKind::PixelChunk))
            );
            assert_eq!(pixels_of(&r, 2).is_some(), k == 21, "after {k} chunks");
        }
        let (id, px) = pixels_of(&r, 2).unwrap();
        assert_eq!(id, 5);
        assert_eq!(px.len(), 1_280_000);
        assert!(
            px.iter()
                .enumerate()
                .all(|(i, &v)| v == 7u8.wrapping_add(i as u8))
        );
        assert_eq!(r.partial_frames(), 0);
        assert_eq!(r.counters().pixel_frames_completed, 1);
        // The finished frame's chunks again, then an older frame.
        assert_eq!(r.handle(&frame[3], t0), Err(DropReason::Duplicate));
        assert_eq!(
            r.handle(&chunks(2, 4, 1600, 800, 0, 60_000)[0], t0),
            Err(DropReason::OutOfOrder)
        );
        // Half of frame 6, a chunk twice, then frame 7 whole: 6 is abandoned, 7 applied.
        let six = chunks(2, 6, 1600, 800, 1, 60_000);
        for c in &six[..11] {
            assert!(r.handle(c, t0).is_ok());
        }
        assert_eq!(r.handle(&six[4], t0), Err(DropReason::Duplicate));
        assert_eq!(pixels_of(&r, 2).unwrap().0, 5);
        for c in &chunks(2, 7, 1600, 800, 2, 60_000) {
            assert!(r.handle(c, t0).is_ok());
        }
        assert_eq!(pixels_of(&r, 2).unwrap().0, 7);
        assert_eq!(r.counters().pixel_frames_abandoned, 1);
        assert_eq!(r.handle(&six[12], t0), Err(DropReason::OutOfOrder));
        assert!(r.counters().balanced());
        // A chunk of the same frame id with other sizes than its first.
        let a = chunks(3, 1, 16, 16, 0, 100);
        assert!(r.handle(&a[0], t0).is_ok());
        let b = chunks(3, 1, 16, 8, 0, 100);
        assert_eq!(r.handle(&b[1], t0), Err(DropReason::InvalidValue));
    }

    /// Unfinished frames are bounded in number and bytes and time out.
    #[test]
    fn pixel_reassembly_is_bounded() {
        let t0 = Instant::now();
        let config = ReceiverConfig {
            max_partial_frames: 3,
            max_partial_bytes: 3 * 64 * 64,
            ..ReceiverConfig::default()
        };
        let mut r = Receiver::new(config);
        // One chunk each of 10 lamps' frames: at most 3 held, the others abandoned.
        for lamp in 0..10 {
            assert!(r.handle(&chunks(lamp, 1, 64, 64, 0, 1000)[0], t0).is_ok());
            assert!(r.partial_frames() <= 3);
            assert!(r.partial_frame_bytes() <= 3 * 64 * 64);
        }
        assert_eq!(r.counters().pixel_frames_abandoned, 7);
        // A frame larger than all the bytes allowed is refused before anything is held.
        assert_eq!(
            r.handle(&chunks(20, 1, 128, 128, 0, 1000)[0], t0),
            Err(DropReason::InvalidValue)
        );
        // The timeout: one second after their first chunk they are gone.
        r.poll_staleness(t0 + Duration::from_millis(999));
        assert_eq!(r.partial_frames(), 3);
        r.poll_staleness(t0 + Duration::from_secs(1));
        assert_eq!(r.partial_frames(), 0);
        assert_eq!(r.counters().pixel_frames_abandoned, 10);
        assert!(r.counters().balanced());
    }

    #[test]
    fn segment_levels_and_detections_reach_the_state() {
        let t0 = Instant::now() + Duration::from_secs(1);
        let mut r = Receiver::new(ReceiverConfig::default());
        let levels = Message::SegmentLevels(protocol::SegmentLevels {
            vehicle: 0,
            lamp: 2,
            levels: vec![1.0, 0.0, 0.5],
        });
        assert!(
            r.handle(&encode(&Header::default(), &levels).unwrap(), t0)
                .is_ok()
        );
        let s = &r.state().own.adaptive[&2];
        assert_eq!(
            s.command,
            AdaptiveCommand::Levels(Arc::from(&[1.0, 0.0, 0.5][..]))
        );
        let g = s.generation;
        let det = Message::Detections(protocol::Detections {
            frame: EyeFrame::Vehicle,
            age_us: 100_000,
            points: vec![DetectedPoint {
                id: 4,
                position_m: [50.0, 1.75, 1.2],
            }],
        });
        let line = encode_json(&Header::default(), &det);
        assert!(r.handle(line.as_bytes(), t0).is_ok());
        let d = r.state().detections.as_ref().unwrap();
        assert_eq!(d.points[0].id, 4);
        assert_eq!(t0 - d.seen_at, Duration::from_millis(100));
        assert!(d.generation > g);
        assert_eq!(r.counters().applied_by_kind[&MessageKind::Detections], 1);
        assert_eq!(r.counters().applied_by_kind[&MessageKind::SegmentLevels], 1);
    }
}
