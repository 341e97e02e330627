//! How OSI messages travel: one message per UDP datagram, esmini's chunked UDP, and
//! length-prefixed messages over TCP.
//!
//! - **Plain UDP**: one serialized message is one datagram (at most 65 507 bytes).
//! - **esmini UDP** (esmini `EnvironmentSimulator/Modules/ScenarioEngine/SourceFiles/
//!   OSIReporter.cpp`, `UpdateOSIGroundTruth`, and its receiver
//!   `EnvironmentSimulator/Applications/replayer/osi_receiver.cpp`): a message is cut into
//!   chunks of at most `OSI_MAX_UDP_DATA_SIZE` = 8192 bytes (8200 in older releases), each sent
//!   as one datagram of the C struct `{ int counter; unsigned int datasize; char data[]; }` cut to
//!   `8 + datasize` bytes, in the sender's byte order (little-endian on every platform esmini
//!   ships for):
//!
//!   | offset | size | type | field |
//!   |---|---|---|---|
//!   | 0 | 4 | i32 | `counter`: 1, 2, 3, … for the chunks of one message; the last one negated (`−n`); a message in one chunk is `−1` |
//!   | 4 | 4 | u32 | `datasize`: bytes of data that follow |
//!   | 8 | datasize | bytes | the chunk |
//!
//!   Releases before 2.x counted from 0 and sent `−1` for the last chunk whatever its place;
//!   the reassembler takes both ([`EsminiReassembler`]).
//! - **TCP**: each message is preceded by its length as a 4-byte little-endian unsigned
//!   integer, not counting the 4 bytes: the framing of OSI's binary `.osi` trace files
//!   (ASAM OSI 3.x, "OSI trace file formats"), which OSI senders over TCP use too
//!   ([`LengthPrefixed`]).
//!
//! Bounds: a message is at most [`FramingConfig::max_message_bytes`] (16 MiB by default); at
//! most [`FramingConfig::max_partial`] esmini messages are reassembled at once (one per sender;
//! a further sender abandons the one started longest ago), each abandoned
//! [`FramingConfig::timeout`] after its first chunk. Every bad datagram is a counted
//! [`FramingError`], never a panic.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::time::{Duration, Instant};

/// esmini's chunk header: `counter` (i32) and `datasize` (u32).
pub const ESMINI_HEADER_LEN: usize = 8;
/// esmini's `OSI_MAX_UDP_DATA_SIZE` (current releases).
pub const ESMINI_MAX_CHUNK: usize = 8192;
/// The largest UDP payload over IPv4.
pub const MAX_DATAGRAM: usize = 65_507;

/// Why framing refused bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FramingError {
    #[error("an esmini chunk shorter than its 8-byte header")]
    Truncated,
    #[error("esmini datasize {datasize} but {present} bytes follow the header")]
    SizeMismatch { datasize: u32, present: usize },
    #[error("esmini chunk {counter} where chunk {expected} was due")]
    OutOfSequence { counter: i32, expected: i32 },
    #[error("a message of {bytes} bytes, more than the {max} allowed")]
    TooLarge { bytes: usize, max: usize },
    #[error("an unfinished message was abandoned (timed out or pushed out)")]
    Abandoned,
}

/// The bounds of framing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FramingConfig {
    pub max_message_bytes: usize,
    pub max_partial: usize,
    pub timeout: Duration,
}

impl Default for FramingConfig {
    fn default() -> Self {
        Self {
            max_message_bytes: 16 << 20,
            max_partial: 8,
            timeout: Duration::from_secs(1),
        }
    }
}

/// How datagrams carry messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UdpFraming {
    /// One message per datagram.
    Plain,
    /// esmini's chunks.
    Esmini,
    /// esmini's chunks when the first 8 bytes read as a header whose `datasize` is exactly
    /// the rest of the datagram and whose counter is −1 … −65 536 or 0 … 65 536; one message
    /// per datagram otherwise. A serialized OSI message starts with a field key byte (field 1,
    /// `version`, gives `0x0a`), so for it to pass, bytes 4–7 would have to equal its length
    /// less 8 by chance.
    Auto,
}

#[derive(Debug)]
struct Partial {
    data: Vec<u8>,
    /// The counter of the next chunk.
    next: i32,
    /// Counting began at 0 (older esmini): the last chunk is −1.
    from_zero: bool,
    started_at: Instant,
}

/// Reassembles esmini's chunks, per sender.
#[derive(Debug)]
pub struct EsminiReassembler {
    config: FramingConfig,
    partial: HashMap<SocketAddr, Partial>,
    /// Messages abandoned since the last [`EsminiReassembler::take_abandoned`].
    abandoned: u64,
}

/// Splits a datagram into esmini's header fields and data, checking the size.
pub fn esmini_header(datagram: &[u8]) -> Result<(i32, &[u8]), FramingError> {
    if datagram.len() < ESMINI_HEADER_LEN {
        return Err(FramingError::Truncated);
    }
    let counter = i32::from_le_bytes([datagram[0], datagram[1], datagram[2], datagram[3]]);
    let datasize = u32::from_le_bytes([datagram[4], datagram[5], datagram[6], datagram[7]]);
    let data = &datagram[ESMINI_HEADER_LEN..];
    if datasize as usize != data.len() {
        return Err(FramingError::SizeMismatch {
            datasize,
            present: data.len(),
        });
    }
    Ok((counter, data))
}

impl EsminiReassembler {
    pub fn new(config: FramingConfig) -> Self {
        Self {
            config,
            partial: HashMap::new(),
            abandoned: 0,
        }
    }

    /// Messages being reassembled.
    pub fn partial_messages(&self) -> usize {
        self.partial.len()
    }

    /// Bytes held by messages being reassembled.
    pub fn partial_bytes(&self) -> usize {
        self.partial.values().map(|p| p.data.len()).sum()
    }

    /// Messages abandoned unfinished (timed out, pushed out, or cut short by a new first
    /// chunk) since the last call; each is a counted framing drop.
    pub fn take_abandoned(&mut self) -> u64 {
        std::mem::take(&mut self.abandoned)
    }

    /// Abandons messages started more than the timeout before `now`.
    pub fn expire(&mut self, now: Instant) {
        let timeout = self.config.timeout;
        let before = self.partial.len();
        self.partial
            .retain(|_, p| now.saturating_duration_since(p.started_at) < timeout);
        self.abandoned += (before - self.partial.len()) as u64;
    }

    /// One datagram from `from` at `now`: the whole message when this chunk completed one.
    pub fn push(
        &mut self,
        from: SocketAddr,
        datagram: &[u8],
        now: Instant,
    ) -> Result<Option<Vec<u8>>, FramingError> {
        self.expire(now);
        let (counter, data) = esmini_header(datagram)?;
        let max = self.config.max_message_bytes;
        let first = counter == 0 || counter == 1;
        let continues = self
            .partial
            .get(&from)
            .is_some_and(|p| p.next == counter && counter > 0);
        if first && !continues {
            if self.partial.remove(&from).is_some() {
                self.abandoned += 1;
            }
            if data.len() > max {
                return Err(FramingError::TooLarge {
                    bytes: data.len(),
                    max,
                });
            }
            self.make_room(now);
            self.partial.insert(
                from,
                Partial {
                    data: data.to_vec(),
                    next: counter + 1,
                    from_zero: counter == 0,
                    started_at: now,
                },
            );
            return Ok(None);
        }
        if counter == -1 && !self.partial.contains_key(&from) {
            // A message in one chunk.
            if data.len() > max {
                return Err(FramingError::TooLarge {
                    bytes: data.len(),
                    max,
                });
            }
            return Ok(Some(data.to_vec()));
        }
        let Some(p) = self.partial.get_mut(&from) else {
            return Err(FramingError::OutOfSequence {
                counter,
                expected: 1,
            });
        };
        let last = counter < 0;
        let in_sequence = if last {
            if p.from_zero {
                counter == -1
            } else {
                counter.checked_neg() == Some(p.next)
            }
        } else {
            counter == p.next
        };
        if !in_sequence {
            let expected = p.next;
            self.partial.remove(&from);
            self.abandoned += 1;
            return Err(FramingError::OutOfSequence { counter, expected });
        }
        if p.data.len() + data.len() > max {
            let bytes = p.data.len() + data.len();
            self.partial.remove(&from);
            self.abandoned += 1;
            return Err(FramingError::TooLarge { bytes, max });
        }
        p.data.extend_from_slice(data);
        if !last {
            p.next = p.next.saturating_add(1);
            return Ok(None);
        }
        Ok(self.partial.remove(&from).map(|p| p.data))
    }

    fn make_room(&mut self, _now: Instant) {
        while self.partial.len() >= self.config.max_partial.max(1) {
            let oldest = self
                .partial
                .iter()
                .min_by_key(|(_, p)| p.started_at)
                .map(|(k, _)| *k);
            match oldest {
                Some(k) => {
                    self.partial.remove(&k);
                    self.abandoned += 1;
                }
                None => break,
            }
        }
    }
}

/// Whether [`UdpFraming::Auto`] reads `datagram` as an esmini chunk.
pub fn looks_like_esmini(datagram: &[u8]) -> bool {
    match esmini_header(datagram) {
        Ok((counter, _)) => (-65_536..=65_536).contains(&counter),
        Err(_) => false,
    }
}

/// Datagrams in, whole messages out.
#[derive(Debug)]
pub struct UdpDeframer {
    mode: UdpFraming,
    config: FramingConfig,
    esmini: EsminiReassembler,
}

impl UdpDeframer {
    pub fn new(mode: UdpFraming, config: FramingConfig) -> Self {
        Self {
            mode,
            config,
            esmini: EsminiReassembler::new(config),
        }
    }

    pub fn reassembler(&self) -> &EsminiReassembler {
        &self.esmini
    }

    /// See [`EsminiReassembler::take_abandoned`].
    pub fn take_abandoned(&mut self) -> u64 {
        self.esmini.take_abandoned()
    }

    /// See [`EsminiReassembler::expire`].
    pub fn expire(&mut self, now: Instant) {
        self.esmini.expire(now);
    }

    pub fn push(
        &mut self,
        from: SocketAddr,
        datagram: &[u8],
        now: Instant,
    ) -> Result<Option<Vec<u8>>, FramingError> {
        let esmini = match self.mode {
            UdpFraming::Plain => false,
            UdpFraming::Esmini => true,
            UdpFraming::Auto => looks_like_esmini(datagram),
        };
        if esmini {
            return self.esmini.push(from, datagram, now);
        }
        let max = self.config.max_message_bytes;
        if datagram.len() > max {
            return Err(FramingError::TooLarge {
                bytes: datagram.len(),
                max,
            });
        }
        Ok(Some(datagram.to_vec()))
    }
}

/// esmini's chunks of `message` (counters 1, 2, …, the last negated), each at most
/// `max_chunk` bytes of data: what esmini sends, for tests and Rust senders.
pub fn esmini_chunks(message: &[u8], max_chunk: usize) -> Vec<Vec<u8>> {
    let max_chunk = max_chunk.max(1);
    let n = message.len().div_ceil(max_chunk).max(1);
    (0..n)
        .map(|k| {
            let data = &message
                [(k * max_chunk).min(message.len())..((k + 1) * max_chunk).min(message.len())];
            let counter = if k + 1 == n {
                -(k as i32 + 1)
            } else {
                k as i32 + 1
            };
            let mut d = Vec::with_capacity(ESMINI_HEADER_LEN + data.len());
            d.extend_from_slice(&counter.to_le_bytes());
            d.extend_from_slice(&(data.len() as u32).to_le_bytes());
            d.extend_from_slice(data);
            d
        })
        .collect()
}

/// `message` with its 4-byte little-endian length before it (TCP, `.osi` trace files).
pub fn length_prefixed(message: &[u8]) -> Vec<u8> {
    let mut v = Vec::with_capacity(4 + message.len());
    v.extend_from_slice(&(message.len() as u32).to_le_bytes());
    v.extend_from_slice(message);
    v
}

/// A byte stream (TCP) in, length-prefixed messages out. After an error the stream cannot be
/// resynchronised: close the connection.
#[derive(Debug)]
pub struct LengthPrefixed {
    buf: Vec<u8>,
    max_message_bytes: usize,
}

impl LengthPrefixed {
    pub fn new(max_message_bytes: usize) -> Self {
        Self {
            buf: Vec::new(),
            max_message_bytes,
        }
    }

    /// Bytes held (a partial message).
    pub fn buffered(&self) -> usize {
        self.buf.len()
    }

    /// The next whole message from what was pushed, if one is complete. Bytes are held only
    /// up to one message of the bound (a longer length prefix is an error at once).
    pub fn push(&mut self, bytes: &[u8]) -> Result<(), FramingError> {
        self.buf.extend_from_slice(bytes);
        self.check_head()
    }

    fn check_head(&self) -> Result<(), FramingError> {
        if self.buf.len() >= 4 {
            let n =
                u32::from_le_bytes([self.buf[0], self.buf[1], self.buf[2], self.buf[3]]) as usize;
            if n > self.max_message_bytes {
                return Err(FramingError::TooLarge {
                    bytes: n,
                    max: self.max_message_bytes,
                });
            }
        }
        Ok(())
    }

    /// Takes the next complete message.
    pub fn next_message(&mut self) -> Result<Option<Vec<u8>>, FramingError> {
        self.check_head()?;
        if self.buf.len() < 4 {
            return Ok(None);
        }
        let n = u32::from_le_bytes([self.buf[0], self.buf[1], self.buf[2], self.buf[3]]) as usize;
        if self.buf.len() < 4 + n {
            return Ok(None);
        }
        let message = self.buf[4..4 + n].to_vec();
        self.buf.drain(..4 + n);
        Ok(Some(message))
    }

    /// How many bytes the caller may read before the next [`LengthPrefixed::push`] without
    /// going past the bound: the rest of the current message, or a header.
    pub fn want(&self) -> usize {
        if self.buf.len() < 4 {
            return 4 - self.buf.len();
        }
        let n = u32::from_le_bytes([self.buf[0], self.buf[1], self.buf[2], self.buf[3]]) as usize;
        (4 + n).saturating_sub(self.buf.len()).max(4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::{Ipv4Addr, SocketAddrV4};

    fn addr(port: u16) -> SocketAddr {
        SocketAddr::V4(SocketAddrV4::new(Ipv4Addr::LOCALHOST, port))
    }

    fn message(n: usize) -> Vec<u8> {
        (0..n).map(|i| (i * 7 % 251) as u8).collect()
    }

    #[test]
    fn esmini_chunks_have_the_documented_header() {
        let c = esmini_chunks(&message(20_000), ESMINI_MAX_CHUNK);
        assert_eq!(c.len(), 3);
        assert_eq!(&c[0][..8], &[1, 0, 0, 0, 0x00, 0x20, 0, 0]);
        assert_eq!(&c[1][..4], &2i32.to_le_bytes());
        assert_eq!(&c[2][..4], &(-3i32).to_le_bytes());
        assert_eq!(&c[2][4..8], &(20_000u32 - 2 * 8192).to_le_bytes());
        let one = esmini_chunks(b"abc", ESMINI_MAX_CHUNK);
        assert_eq!(
            one,
            vec![vec![0xff, 0xff, 0xff, 0xff, 3, 0, 0, 0, b'a', b'b', b'c']]
        );
    }

    #[test]
    fn esmini_reassembles_both_counter_styles() {
        let t = Instant::now();
        let m = message(20_000);
        let mut r = EsminiReassembler::new(FramingConfig::default());
        let chunks = esmini_chunks(&m, ESMINI_MAX_CHUNK);
        assert_eq!(r.push(addr(1), &chunks[0], t), Ok(None));
        assert_eq!(r.push(addr(1), &chunks[1], t), Ok(None));
        assert_eq!(r.push(addr(1), &chunks[2], t), Ok(Some(m.clone())));
        assert_eq!(r.partial_messages(), 0);
        // Older esmini: 0, 1, −1.
        let mut old = esmini_chunks(&m, ESMINI_MAX_CHUNK);
        old[0][..4].copy_from_slice(&0i32.to_le_bytes());
        old[1][..4].copy_from_slice(&1i32.to_le_bytes());
        old[2][..4].copy_from_slice(&(-1i32).to_le_bytes());
        for c in &old[..2] {
            assert_eq!(r.push(addr(2), c, t), Ok(None));
        }
        assert_eq!(r.push(addr(2), &old[2], t), Ok(Some(m.clone())));
        // Two senders interleaved keep their own messages.
        let a = esmini_chunks(&message(10_000), 4096);
        let b = esmini_chunks(&message(9_000), 4096);
        let mut got = Vec::new();
        for i in 0..3 {
            got.extend(r.push(addr(3), &a[i], t).unwrap());
            got.extend(r.push(addr(4), &b[i], t).unwrap());
        }
        assert_eq!(got, vec![message(10_000), message(9_000)]);
        assert_eq!(r.take_abandoned(), 0);
    }

    #[test]
    fn esmini_errors_are_counted_not_panics() {
        let t = Instant::now();
        let m = message(20_000);
        let c = esmini_chunks(&m, ESMINI_MAX_CHUNK);
        let mut r = EsminiReassembler::new(FramingConfig::default());
        assert_eq!(r.push(addr(1), &c[0][..5], t), Err(FramingError::Truncated));
        assert!(matches!(
            r.push(addr(1), &c[0][..100], t),
            Err(FramingError::SizeMismatch {
                datasize: 8192,
                present: 92
            })
        ));
        // A lost middle chunk: the last one is out of sequence and the message abandoned.
        r.push(addr(1), &c[0], t).unwrap();
        assert_eq!(
            r.push(addr(1), &c[2], t),
            Err(FramingError::OutOfSequence {
                counter: -3,
                expected: 2
            })
        );
        assert_eq!(r.take_abandoned(), 1);
        assert_eq!(r.partial_messages(), 0);
        // A chunk with no first: out of sequence.
        assert!(matches!(
            r.push(addr(1), &c[1], t),
            Err(FramingError::OutOfSequence { .. })
        ));
        // Timeout: a message not finished within 1 s is abandoned.
        r.push(addr(1), &c[0], t).unwrap();
        r.expire(t + Duration::from_millis(1001));
        assert_eq!((r.partial_messages(), r.take_abandoned()), (0, 1));
    }

    #[test]
    fn esmini_memory_is_bounded() {
        let t = Instant::now();
        let config = FramingConfig {
            max_message_bytes: 10_000,
            max_partial: 2,
            timeout: Duration::from_secs(1),
        };
        let mut r = EsminiReassembler::new(config);
        let c = esmini_chunks(&message(20_000), 4000);
        r.push(addr(1), &c[0], t).unwrap();
        r.push(addr(1), &c[1], t).unwrap();
        assert!(matches!(
            r.push(addr(1), &c[2], t),
            Err(FramingError::TooLarge { .. })
        ));
        assert_eq!(r.partial_bytes(), 0);
        for port in 10..20 {
            r.push(addr(port), &c[0], t + Duration::from_millis(port as u64))
                .unwrap();
            assert!(r.partial_messages() <= 2);
        }
        assert!(r.partial_bytes() <= 2 * 4000);
    }

    #[test]
    fn auto_tells_esmini_from_plain_protobuf() {
        let t = Instant::now();
        let mut d = UdpDeframer::new(UdpFraming::Auto, FramingConfig::default());
        // A GroundTruth: field 1 (version) {1: 3, 2: 8}, field 3 (host id) {1: 7}.
        let gt = [0x0a, 0x04, 0x08, 0x03, 0x10, 0x08, 0x1a, 0x02, 0x08, 0x07];
        assert!(!looks_like_esmini(&gt));
        assert_eq!(d.push(addr(1), &gt, t), Ok(Some(gt.to_vec())));
        let chunked = esmini_chunks(&gt, 4);
        assert!(chunked.iter().all(|c| looks_like_esmini(c)));
        let mut out = Vec::new();
        for c in &chunked {
            out.extend(d.push(addr(1), c, t).unwrap());
        }
        assert_eq!(out, vec![gt.to_vec()]);
    }

    #[test]
    fn length_prefixed_stream_in_any_pieces() {
        let a = message(300);
        let b = message(5);
        let mut stream = length_prefixed(&a);
        stream.extend(length_prefixed(&b));
        stream.extend(length_prefixed(&[]));
        for piece in [1, 3, 7, 1000] {
            let mut d = LengthPrefixed::new(1 << 20);
            let mut got = Vec::new();
            for chunk in stream.chunks(piece) {
                d.push(chunk).unwrap();
                while let Some(m) = d.next_message().unwrap() {
                    got.push(m);
                }
            }
            assert_eq!(got, vec![a.clone(), b.clone(), Vec::new()]);
            assert_eq!(d.buffered(), 0);
        }
        let mut d = LengthPrefixed::new(1000);
        assert_eq!(
            d.push(&length_prefixed(&message(1001))[..4]),
            Err(FramingError::TooLarge {
                bytes: 1001,
                max: 1000
            })
        );
    }
}
