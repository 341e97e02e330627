//! The UDP side: a server that receives datagrams into a [`Receiver`], renders frames through a
//! renderer-agnostic [`FrameSink`] and acknowledges lock-step frame requests.
//!
//! A receiving thread reads the socket all the time, also while a frame renders: it timestamps
//! each datagram as it reads it (latencies start at receipt), appends it to the recording
//! (`serve --record`, flushed so a reader can follow it) and queues it, within a bound, for the
//! serve loop. Rendering never waits for the network: each loop turn waits at most until the next
//! frame is due, then applies what is queued in arrival order — at most
//! [`ServerConfig::max_drain`] datagrams, and never past a frame request, so that request's frame
//! holds exactly the packets received before it — and renders if a frame is due or was requested.

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, SyncSender, TryRecvError, TrySendError};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::cave::{Cave, WallView};
use crate::protocol::{self, FrameAck, FrameRequest, Header, Message};
use crate::receiver::{
    Accepted, Counters, DropReason, Pose, Receiver, ReceiverConfig, SimState, Staleness,
};
use crate::record::{Recorded, Recorder};

/// What a renderer is given for one frame.
pub struct FrameInput<'a> {
    pub frame_index: u64,
    /// State at render time (extrapolated if configured).
    pub state: &'a SimState,
    /// One off-axis view per CAVE wall; empty without a walls file (the renderer's own camera).
    pub views: &'a [WallView],
}

/// What a renderer gives back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameOutput {
    /// Hash of the frame's pixels (or of whatever the sink computes): equal frames, equal sums.
    pub checksum: u64,
}

pub type SinkError = Box<dyn std::error::Error + Send + Sync>;

/// What a sink did with the adaptive-beam state it was given (`serve --stats-json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SinkCounts {
    /// Segment-level and pixel-frame commands applied to a lamp.
    pub adaptive_applied: u64,
    /// Such commands that did not fit their lamp (not an adaptive lamp of that kind, another
    /// segment count or pixel size) and changed nothing.
    pub adaptive_refused: u64,
    /// Updates of the glare-free high-beam law (`serve --adb`).
    pub law_updates: u64,
}

/// A renderer as the serve loop sees it: apply the state, render, return a checksum.
pub trait FrameSink {
    fn render(&mut self, input: &FrameInput<'_>) -> Result<FrameOutput, SinkError>;

    /// What the sink did with the adaptive-beam state so far (none by default).
    fn counts(&self) -> SinkCounts {
        SinkCounts::default()
    }
}

/// Server settings.
#[derive(Clone, Debug)]
pub struct ServerConfig {
    pub receiver: ReceiverConfig,
    /// Requested SO_RCVBUF; the kernel may grant less (see [`Server::recv_buffer_bytes`]).
    pub recv_buffer_bytes: usize,
    /// Most datagrams applied per loop turn before a due frame is rendered.
    pub max_drain: usize,
    /// Most datagrams read but not yet applied; past it (or past `max_queued_bytes`) a datagram
    /// is counted as dropped (`queue_full`) and not looked at.
    pub max_queued_datagrams: usize,
    /// Most bytes of datagrams read but not yet applied.
    pub max_queued_bytes: usize,
}

impl Default for ServerConfig {
    fn default() -> Self {
        Self {
            receiver: ReceiverConfig::default(),
            recv_buffer_bytes: 8 << 20,
            max_drain: 4096,
            max_queued_datagrams: 8192,
            max_queued_bytes: 16 << 20,
        }
    }
}

/// Latency samples in microseconds (bounded: the first [`MAX_LATENCY_SAMPLES`] are kept).
#[derive(Clone, Debug, Default)]
pub struct LatencyStats {
    samples_us: Vec<u32>,
}

/// Most latency samples kept per statistic (4 MiB).
pub const MAX_LATENCY_SAMPLES: usize = 1 << 20;

/// Most applied state packets waiting for the frame that shows them whose receipt times are
/// kept for [`Server::state_latency`]; further ones in the same frame are not sampled.
pub const MAX_UNRENDERED_SAMPLES: usize = 1 << 16;

/// How often the receiving thread flushes the recording while datagrams arrive; it also flushes
/// whenever the socket has been quiet for this long.
const RECORDING_FLUSH_INTERVAL: Duration = Duration::from_millis(10);

impl LatencyStats {
    fn push(&mut self, d: Duration) {
        if self.samples_us.len() < MAX_LATENCY_SAMPLES {
            self.samples_us
                .push(d.as_micros().min(u32::MAX as u128) as u32);
        }
    }
    pub fn count(&self) -> usize {
        self.samples_us.len()
    }
    /// Quantile `q` in [0, 1] (nearest rank), microseconds.
    pub fn quantile_us(&self, q: f64) -> Option<u32> {
        if self.samples_us.is_empty() {
            return None;
        }
        let mut s = self.samples_us.clone();
        s.sort_unstable();
        let rank = ((q.clamp(0.0, 1.0) * s.len() as f64).ceil() as usize).clamp(1, s.len());
        Some(s[rank - 1])
    }
    pub fn samples_us(&self) -> &[u32] {
        &self.samples_us
    }
}

/// One rendered frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameReport {
    pub frame_index: u64,
    pub checksum: u64,
    pub acks_sent: usize,
}

/// Something the serve loop reports to its caller (the CLI prints these).
#[derive(Clone, Debug, PartialEq)]
pub enum ServeEvent {
    Staleness(Staleness),
    Frame(FrameReport),
    SinkError(String),
    /// The recording reached its size cap and stopped (bytes in the file).
    RecordingStopped {
        bytes: u64,
    },
    /// Free-running frames fell behind their schedule during the last second or more: the rate
    /// asked for and the rate reached over that time, frames/s. Sent at most once a second.
    RateBehind {
        target_fps: f64,
        achieved_fps: f64,
    },
}

struct PendingRequest {
    request: FrameRequest,
    from: SocketAddr,
    received_at: Instant,
}

/// A datagram as the receiving thread read it.
struct Queued {
    bytes: Vec<u8>,
    from: SocketAddr,
    received_at: Instant,
}

/// The recording, written by the receiving thread.
#[derive(Default)]
struct Recording {
    recorder: Option<Recorder>,
    /// Bytes in the file when it reached its cap, until the serve loop reports it.
    stopped: Option<u64>,
    /// Written since the last flush.
    dirty: bool,
}

/// What the receiving thread and the serve loop share.
struct Shared {
    stop: AtomicBool,
    /// Bytes of the datagrams in the queue.
    queued_bytes: AtomicUsize,
    /// Datagrams read while the queue was full, not yet counted by the receiver.
    overflow: AtomicU64,
    recording: Mutex<Recording>,
    /// Why the receiving thread stopped, if it failed.
    failure: Mutex<Option<io::Error>>,
}

/// Locks `m`, also after a panic elsewhere (the data are counters and a file, still usable).
fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// The receiving thread and its queue.
struct Reading {
    queue: mpsc::Receiver<Queued>,
    thread: Option<JoinHandle<()>>,
}

/// A bound UDP server.
pub struct Server {
    socket: UdpSocket,
    receiver: Receiver,
    config: ServerConfig,
    shared: Arc<Shared>,
    /// Started by the first [`Server::receive`], so a recorder set before it sees everything.
    reading: Option<Reading>,
    started: Instant,
    frame_index: u64,
    acks_sent: u64,
    /// The request whose frame is next (at most one: draining stops at a request).
    pending: Option<PendingRequest>,
    /// Receipt instants of applied state packets not yet in a rendered frame (bounded).
    unrendered: Vec<Instant>,
    state_latency: LatencyStats,
    request_latency: LatencyStats,
    recv_buffer_bytes: usize,
    ack_send_errors: u64,
    sink_errors: u64,
    default_pose: Pose,
}

impl Server {
    /// Binds a UDP socket with a large receive buffer.
    pub fn bind(addr: SocketAddr, config: ServerConfig) -> io::Result<Server> {
        let domain = socket2::Domain::for_address(addr);
        let socket =
            socket2::Socket::new(domain, socket2::Type::DGRAM, Some(socket2::Protocol::UDP))?;
        // Best effort: the kernel caps SO_RCVBUF at net.core.rmem_max; we report what we got.
        let _ = socket.set_recv_buffer_size(config.recv_buffer_bytes);
        socket.bind(&addr.into())?;
        let recv_buffer_bytes = socket.recv_buffer_size().unwrap_or(0);
        let socket: UdpSocket = socket.into();
        Ok(Server {
            socket,
            receiver: Receiver::new(config.receiver.clone()),
            config,
            shared: Arc::new(Shared {
                stop: AtomicBool::new(false),
                queued_bytes: AtomicUsize::new(0),
                overflow: AtomicU64::new(0),
                recording: Mutex::new(Recording::default()),
                failure: Mutex::new(None),
            }),
            reading: None,
            started: Instant::now(),
            frame_index: 0,
            acks_sent: 0,
            pending: None,
            unrendered: Vec::new(),
            state_latency: LatencyStats::default(),
            request_latency: LatencyStats::default(),
            recv_buffer_bytes,
            ack_send_errors: 0,
            sink_errors: 0,
            default_pose: Pose::default(),
        })
    }

    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// SO_RCVBUF as granted by the kernel (Linux reports twice the usable size).
    pub fn recv_buffer_bytes(&self) -> usize {
        self.recv_buffer_bytes
    }

    /// Pose of the own vehicle until the first pose packet (for CAVE views; the scene's own pose).
    pub fn set_default_pose(&mut self, pose: Pose) {
        self.default_pose = pose;
    }

    /// Records every datagram read from now on (flushed at least every
    /// `RECORDING_FLUSH_INTERVAL`, so the file can be read while the server runs).
    pub fn set_recorder(&mut self, recorder: Recorder) {
        lock(&self.shared.recording).recorder = Some(recorder);
    }

    pub fn counters(&self) -> &Counters {
        self.receiver.counters()
    }

    pub fn receiver(&self) -> &Receiver {
        &self.receiver
    }

    /// Receipt → completion of the first frame containing it, for applied state packets.
    pub fn state_latency(&self) -> &LatencyStats {
        &self.state_latency
    }

    /// Receipt of a frame request → completion of its frame.
    pub fn request_latency(&self) -> &LatencyStats {
        &self.request_latency
    }

    pub fn frames_rendered(&self) -> u64 {
        self.frame_index
    }

    pub fn ack_send_errors(&self) -> u64 {
        self.ack_send_errors
    }

    pub fn sink_errors(&self) -> u64 {
        self.sink_errors
    }

    /// Whether a lock-step frame request is waiting.
    pub fn frame_requested(&self) -> bool {
        self.pending.is_some()
    }

    /// Starts the receiving thread (once).
    fn start_reading(&mut self) -> io::Result<&Reading> {
        if self.reading.is_none() {
            let socket = self.socket.try_clone()?;
            // The thread wakes this often when nothing arrives, to flush and to see `stop`.
            socket.set_read_timeout(Some(RECORDING_FLUSH_INTERVAL))?;
            let (tx, queue) = mpsc::sync_channel(self.config.max_queued_datagrams.max(1));
            let shared = self.shared.clone();
            let (started, max_bytes) = (self.started, self.config.max_queued_bytes);
            let thread = std::thread::Builder::new()
                .name("nightdrive-udp-receive".into())
                .spawn(move || read_socket(&socket, &shared, &tx, started, max_bytes))?;
            self.reading = Some(Reading {
                queue,
                thread: Some(thread),
            });
        }
        Ok(self.reading.as_ref().expect("started above"))
    }

    /// Waits up to `wait` for a datagram, then applies what is queued in arrival order: at most
    /// [`ServerConfig::max_drain`] datagrams, and none after a frame request (nothing at all while
    /// a request waits for its frame). A zero `wait` never blocks. Returns the number of
    /// datagrams handled.
    pub fn receive(&mut self, wait: Duration) -> io::Result<usize> {
        let mut handled = 0;
        let result = self.drain(wait, &mut handled);
        let overflow = self.shared.overflow.swap(0, Ordering::Relaxed);
        self.receiver.count_unread(DropReason::QueueFull, overflow);
        result.map(|()| handled)
    }

    fn drain(&mut self, wait: Duration, handled: &mut usize) -> io::Result<()> {
        if self.pending.is_some() {
            return Ok(());
        }
        let max_drain = self.config.max_drain;
        let mut next = match self.start_reading()?.queue.recv_timeout(wait) {
            Ok(d) => Some(d),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => return Err(self.reading_failure()),
        };
        while let Some(d) = next {
            self.handle_datagram(d);
            *handled += 1;
            if self.pending.is_some() || *handled >= max_drain {
                break;
            }
            next = match self.reading.as_ref().map(|r| r.queue.try_recv()) {
                Some(Ok(d)) => Some(d),
                Some(Err(TryRecvError::Disconnected)) => return Err(self.reading_failure()),
                _ => None,
            };
        }
        Ok(())
    }

    /// Why the receiving thread stopped.
    fn reading_failure(&self) -> io::Error {
        lock(&self.shared.failure)
            .take()
            .unwrap_or_else(|| io::Error::other("the UDP receiving thread ended"))
    }

    fn handle_datagram(&mut self, d: Queued) {
        self.shared
            .queued_bytes
            .fetch_sub(d.bytes.len(), Ordering::Relaxed);
        match self.receiver.handle_from(&d.bytes, d.from, d.received_at) {
            Ok(Accepted::State(_)) => {
                if self.unrendered.len() < MAX_UNRENDERED_SAMPLES {
                    self.unrendered.push(d.received_at);
                }
            }
            Ok(Accepted::FrameRequest(request)) => {
                self.pending = Some(PendingRequest {
                    request,
                    from: d.from,
                    received_at: d.received_at,
                })
            }
            Err(_) => {}
        }
    }

    /// Bytes in the recording when it reached its cap, once.
    fn take_recording_stopped(&mut self) -> Option<u64> {
        lock(&self.shared.recording).stopped.take()
    }

    /// Renders one frame with the current state, then acknowledges the pending request.
    pub fn render(
        &mut self,
        sink: &mut dyn FrameSink,
        cave: Option<&Cave>,
    ) -> Result<FrameReport, SinkError> {
        let now = Instant::now();
        let state = self.receiver.state_at(now);
        let own_pose = state.own.pose.unwrap_or(self.default_pose);
        let views = match cave {
            Some(c) => c.views(&own_pose, state.eye.as_ref()),
            None => Vec::new(),
        };
        let input = FrameInput {
            frame_index: self.frame_index,
            state: &state,
            views: &views,
        };
        let out = match sink.render(&input) {
            Ok(o) => o,
            Err(e) => {
                self.sink_errors += 1;
                return Err(e);
            }
        };
        let done = Instant::now();
        for r in self.unrendered.drain(..) {
            self.state_latency.push(done.saturating_duration_since(r));
        }
        let counters = self.receiver.counters();
        // The ack's counters are modulo 2³² (docs/sim-protocol.md).
        let (applied, dropped) = (counters.applied as u32, counters.dropped_total() as u32);
        let mut acks_sent = 0;
        if let Some(p) = self.pending.take() {
            let latency = done.saturating_duration_since(p.received_at);
            self.request_latency.push(latency);
            let ack = Message::FrameAck(FrameAck {
                request_id: p.request.request_id,
                applied_count: applied,
                frame_index: self.frame_index,
                checksum: out.checksum,
                latency_us: latency.as_micros().min(u32::MAX as u128) as u32,
                dropped_count: dropped,
            });
            // One ack stream for all clients: the first ack has sequence 0 and the reset flag.
            let header = Header {
                sequence: self.acks_sent as u32,
                timestamp_us: done.saturating_duration_since(self.started).as_micros() as u64,
                flags: if self.acks_sent == 0 {
                    protocol::FLAG_STREAM_RESET
                } else {
                    0
                },
            };
            self.acks_sent += 1;
            let sent = protocol::encode(&header, &ack)
                .ok()
                .map(|b| self.socket.send_to(&b, p.from));
            match sent {
                Some(Ok(_)) => acks_sent += 1,
                _ => self.ack_send_errors += 1,
            }
        }
        let report = FrameReport {
            frame_index: self.frame_index,
            checksum: out.checksum,
            acks_sent,
        };
        self.frame_index += 1;
        Ok(report)
    }
}

impl Drop for Server {
    /// Stops the receiving thread (it sees `stop` within `RECORDING_FLUSH_INTERVAL`) and
    /// flushes the recording.
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.reading.as_mut().and_then(|r| r.thread.take()) {
            let _ = thread.join();
        }
        if let Some(rec) = lock(&self.shared.recording).recorder.as_mut() {
            let _ = rec.flush();
        }
    }
}

/// The receiving thread: read, timestamp, record, queue — until `stop`, the serve loop is gone,
/// or the socket or the recording fails (the failure is left in `shared.failure`).
fn read_socket(
    socket: &UdpSocket,
    shared: &Shared,
    queue: &SyncSender<Queued>,
    started: Instant,
    max_queued_bytes: usize,
) {
    let mut buf = vec![0u8; 65536];
    let mut last_flush = Instant::now();
    let fail = |e: io::Error| *lock(&shared.failure) = Some(e);
    while !shared.stop.load(Ordering::Relaxed) {
        let (n, from) = match socket.recv_from(&mut buf) {
            Ok(got) => got,
            Err(e) if is_timeout(&e) => {
                if let Err(e) = flush_recording(shared, &mut last_flush, Duration::ZERO) {
                    return fail(e);
                }
                continue;
            }
            Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => continue, // ICMP from an old ack
            Err(e) => return fail(e),
        };
        let received_at = Instant::now();
        let bytes = &buf[..n];
        if let Err(e) = record(
            shared,
            received_at.saturating_duration_since(started),
            bytes,
        )
        .and_then(|()| flush_recording(shared, &mut last_flush, RECORDING_FLUSH_INTERVAL))
        {
            return fail(e);
        }
        let queued = shared.queued_bytes.fetch_add(n, Ordering::Relaxed);
        let full = queued + n > max_queued_bytes;
        let sent = if full {
            Err(TrySendError::Full(()))
        } else {
            queue
                .try_send(Queued {
                    bytes: bytes.to_vec(),
                    from,
                    received_at,
                })
                .map_err(|e| match e {
                    TrySendError::Full(_) => TrySendError::Full(()),
                    TrySendError::Disconnected(_) => TrySendError::Disconnected(()),
                })
        };
        match sent {
            Ok(()) => {}
            Err(TrySendError::Full(())) => {
                shared.queued_bytes.fetch_sub(n, Ordering::Relaxed);
                shared.overflow.fetch_add(1, Ordering::Relaxed);
            }
            Err(TrySendError::Disconnected(())) => return,
        }
    }
    if let Err(e) = flush_recording(shared, &mut last_flush, Duration::ZERO) {
        fail(e);
    }
}

/// Appends one datagram to the recording, if there is one.
fn record(shared: &Shared, since_start: Duration, bytes: &[u8]) -> io::Result<()> {
    let mut rec = lock(&shared.recording);
    let Some(recorder) = rec.recorder.as_mut() else {
        return Ok(());
    };
    match recorder.write(since_start, bytes)? {
        Recorded::Written => rec.dirty = true,
        Recorded::Stopped => rec.stopped = Some(recorder.bytes_written()),
        Recorded::Off => {}
    }
    Ok(())
}

/// Flushes the recording if it has unflushed datagrams and `at_least` passed since the last
/// flush.
fn flush_recording(
    shared: &Shared,
    last_flush: &mut Instant,
    at_least: Duration,
) -> io::Result<()> {
    let mut rec = lock(&shared.recording);
    if !rec.dirty || last_flush.elapsed() < at_least {
        return Ok(());
    }
    *last_flush = Instant::now();
    rec.dirty = false;
    match rec.recorder.as_mut() {
        Some(r) => r.flush(),
        None => Ok(()),
    }
}

/// Nothing (more) to read now: the wait ran out, or a signal interrupted it (a receive with a
/// timeout is not restarted after a signal handler, even with SA_RESTART).
fn is_timeout(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut | io::ErrorKind::Interrupted
    )
}

/// How long and how often the serve loop renders.
#[derive(Clone, Debug, Default)]
pub struct ServeOptions {
    /// Free-running frame interval; `None` renders only on frame requests (lock-step).
    pub frame_interval: Option<Duration>,
    /// Stop after this many frames.
    pub max_frames: Option<u64>,
    /// Stop after this long.
    pub max_duration: Option<Duration>,
    /// Stop when set (another thread, a signal handler).
    pub stop: Option<Arc<AtomicBool>>,
}

/// The serve loop's state between turns: when the next free-running frame is due and when the
/// loop started. Shared by the blocking [`serve`] (headless) and event-loop drivers (a window
/// calls [`ServeLoop::turn`] with a zero wait from its event loop, so it never blocks on the
/// network).
#[derive(Clone, Debug)]
pub struct ServeLoop {
    options: ServeOptions,
    start: Instant,
    next_frame: Instant,
    rate: RateWindow,
}

/// The free-running frames of the current window of at least [`RateWindow::LENGTH`], for
/// [`ServeEvent::RateBehind`].
#[derive(Clone, Copy, Debug)]
struct RateWindow {
    start: Instant,
    frames: u64,
    /// A due frame came after the next one was already due: the schedule was not held.
    fell_behind: bool,
}

impl RateWindow {
    const LENGTH: Duration = Duration::from_secs(1);

    fn new(start: Instant) -> Self {
        Self {
            start,
            frames: 0,
            fell_behind: false,
        }
    }
}

/// What one [`ServeLoop::turn`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Turn {
    /// Datagrams handled.
    pub datagrams: usize,
    /// Whether a frame was rendered (successfully or not).
    pub rendered: bool,
}

impl ServeLoop {
    /// Longest single wait of [`serve`], so stop flags and staleness are looked at often.
    pub const MAX_WAIT: Duration = Duration::from_millis(20);

    pub fn new(options: ServeOptions) -> Self {
        let start = Instant::now();
        Self {
            options,
            start,
            next_frame: start,
            rate: RateWindow::new(start),
        }
    }

    pub fn options(&self) -> &ServeOptions {
        &self.options
    }

    /// Whether a stop condition holds (stop flag, duration, frame count).
    pub fn should_stop(&self, server: &Server) -> bool {
        self.options
            .stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
            || self
                .options
                .max_duration
                .is_some_and(|d| self.start.elapsed() >= d)
            || self
                .options
                .max_frames
                .is_some_and(|n| server.frames_rendered() >= n)
    }

    /// When the next free-running frame is due (`None` in lock-step).
    pub fn next_frame_due(&self) -> Option<Instant> {
        self.options.frame_interval.map(|_| self.next_frame)
    }

    /// One turn: receive (waiting at most `max_wait`, and never past the next due frame; a zero
    /// wait only drains what has already arrived), report a staleness change, and render if a
    /// free-running frame is due or a frame was requested.
    pub fn turn(
        &mut self,
        server: &mut Server,
        sink: &mut dyn FrameSink,
        cave: Option<&Cave>,
        max_wait: Duration,
        on_event: &mut dyn FnMut(ServeEvent),
    ) -> io::Result<Turn> {
        let mut turn = Turn::default();
        let now = Instant::now();
        let wait = match self.options.frame_interval {
            Some(_) => self.next_frame.saturating_duration_since(now).min(max_wait),
            None => max_wait,
        };
        if !server.frame_requested() {
            turn.datagrams = server.receive(wait)?;
        }
        let now = Instant::now();
        if let Some(s) = server.receiver.poll_staleness(now) {
            on_event(ServeEvent::Staleness(s));
        }
        if let Some(bytes) = server.take_recording_stopped() {
            on_event(ServeEvent::RecordingStopped { bytes });
        }
        let due = self.options.frame_interval.is_some() && now >= self.next_frame;
        if due || server.frame_requested() {
            turn.rendered = true;
            match server.render(sink, cave) {
                Ok(r) => on_event(ServeEvent::Frame(r)),
                Err(e) => on_event(ServeEvent::SinkError(e.to_string())),
            }
            if let Some(iv) = self.options.frame_interval
                && due
            {
                self.rate.frames += 1;
                self.next_frame += iv;
                if self.next_frame < now {
                    self.next_frame = now + iv; // fell behind: do not try to catch up
                    self.rate.fell_behind = true;
                }
            }
        }
        if let Some(iv) = self.options.frame_interval {
            let elapsed = now.saturating_duration_since(self.rate.start);
            if elapsed >= RateWindow::LENGTH {
                if self.rate.fell_behind {
                    on_event(ServeEvent::RateBehind {
                        target_fps: 1.0 / iv.as_secs_f64(),
                        achieved_fps: self.rate.frames as f64 / elapsed.as_secs_f64(),
                    });
                }
                self.rate = RateWindow::new(now);
            }
        }
        Ok(turn)
    }
}

/// Runs the serve loop until a stop condition; frame and staleness events go to `on_event`.
pub fn serve(
    server: &mut Server,
    sink: &mut dyn FrameSink,
    cave: Option<&Cave>,
    options: &ServeOptions,
    on_event: &mut dyn FnMut(ServeEvent),
) -> io::Result<()> {
    let mut lp = ServeLoop::new(options.clone());
    while !lp.should_stop(server) {
        lp.turn(server, sink, cave, ServeLoop::MAX_WAIT, on_event)?;
    }
    Ok(())
}
