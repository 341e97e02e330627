//! Non-blocking listeners: OSI messages from a UDP socket and TCP connections into a
//! [`Mapper`], polled from the serve loop.
//!
//! One [`OsiInput::poll`] reads what is waiting, within a budget of
//! [`InputConfig::max_datagrams_per_poll`] datagrams and [`InputConfig::max_tcp_bytes_per_poll`]
//! bytes (so a flood cannot stall a frame), frames it ([`crate::framing`]) and returns the
//! [`Update`]s in arrival order. At most [`InputConfig::max_connections`] TCP connections are
//! held; a further one is refused (closed at once). A connection whose length prefix passes
//! the bound is closed, its message counted as a framing drop.

use std::io::{self, ErrorKind, Read};
use std::net::{SocketAddr, TcpListener, TcpStream, UdpSocket};
use std::time::Instant;

use crate::framing::{FramingConfig, LengthPrefixed, UdpDeframer, UdpFraming};
use crate::mapping::{Mapper, OsiDropReason, Update};

/// Listener settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InputConfig {
    pub udp_framing: UdpFraming,
    pub framing: FramingConfig,
    pub max_connections: usize,
    pub max_datagrams_per_poll: usize,
    pub max_tcp_bytes_per_poll: usize,
}

impl Default for InputConfig {
    fn default() -> Self {
        Self {
            udp_framing: UdpFraming::Auto,
            framing: FramingConfig::default(),
            max_connections: 8,
            max_datagrams_per_poll: 4096,
            max_tcp_bytes_per_poll: 32 << 20,
        }
    }
}

struct Connection {
    stream: TcpStream,
    decoder: LengthPrefixed,
}

/// UDP and TCP listeners on the addresses given, feeding one [`Mapper`].
pub struct OsiInput {
    config: InputConfig,
    udp: Option<UdpSocket>,
    tcp: Option<TcpListener>,
    connections: Vec<Connection>,
    deframer: UdpDeframer,
    mapper: Mapper,
    buf: Vec<u8>,
}

impl OsiInput {
    /// Binds a UDP socket on `udp` and a TCP listener on `tcp` (either may be absent), both
    /// non-blocking.
    pub fn bind(
        udp: Option<SocketAddr>,
        tcp: Option<SocketAddr>,
        config: InputConfig,
        mapper: Mapper,
    ) -> io::Result<Self> {
        let udp = udp.map(UdpSocket::bind).transpose()?;
        if let Some(s) = &udp {
            s.set_nonblocking(true)?;
        }
        let tcp = tcp.map(TcpListener::bind).transpose()?;
        if let Some(l) = &tcp {
            l.set_nonblocking(true)?;
        }
        Ok(Self {
            config,
            udp,
            tcp,
            connections: Vec::new(),
            deframer: UdpDeframer::new(config.udp_framing, config.framing),
            mapper,
            buf: vec![0; 65_536],
        })
    }

    pub fn udp_addr(&self) -> Option<SocketAddr> {
        self.udp.as_ref().and_then(|s| s.local_addr().ok())
    }

    pub fn tcp_addr(&self) -> Option<SocketAddr> {
        self.tcp.as_ref().and_then(|s| s.local_addr().ok())
    }

    pub fn mapper(&self) -> &Mapper {
        &self.mapper
    }

    /// TCP connections held.
    pub fn connections(&self) -> usize {
        self.connections.len()
    }

    fn handle(&mut self, message: &[u8], out: &mut Vec<Update>) {
        if let Ok(u) = self.mapper.handle(message) {
            out.push(u);
        }
    }

    fn count_abandoned(&mut self) {
        for _ in 0..self.deframer.take_abandoned() {
            self.mapper.count_dropped(OsiDropReason::Framing);
        }
    }

    /// Reads what is waiting now (never blocks) and returns the updates of the messages that
    /// applied, in arrival order. I/O errors other than "would block" on a connection close it.
    pub fn poll(&mut self, now: Instant) -> Vec<Update> {
        let mut out = Vec::new();
        self.deframer.expire(now);
        self.count_abandoned();
        if let Some(sock) = self.udp.take() {
            for _ in 0..self.config.max_datagrams_per_poll {
                match sock.recv_from(&mut self.buf) {
                    Ok((n, from)) => {
                        let datagram = self.buf[..n].to_vec();
                        match self.deframer.push(from, &datagram, now) {
                            Ok(Some(m)) => self.handle(&m, &mut out),
                            Ok(None) => {}
                            Err(_) => self.mapper.count_dropped(OsiDropReason::Framing),
                        }
                        self.count_abandoned();
                    }
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    Err(_) => break,
                }
            }
            self.udp = Some(sock);
        }
        self.accept();
        self.read_connections(&mut out);
        out
    }

    fn accept(&mut self) {
        let Some(l) = &self.tcp else { return };
        while let Ok((stream, _)) = l.accept() {
            if self.connections.len() >= self.config.max_connections
                || stream.set_nonblocking(true).is_err()
            {
                continue; // refused: dropping the stream closes it
            }
            let _ = stream.set_nodelay(true);
            self.connections.push(Connection {
                stream,
                decoder: LengthPrefixed::new(self.config.framing.max_message_bytes),
            });
        }
    }

    fn read_connections(&mut self, out: &mut Vec<Update>) {
        let mut budget = self.config.max_tcp_bytes_per_poll;
        let mut connections = std::mem::take(&mut self.connections);
        connections.retain_mut(|c| {
            let mut keep = true;
            while budget > 0 {
                let want = c.decoder.want().min(self.buf.len()).min(budget);
                match c.stream.read(&mut self.buf[..want]) {
                    Ok(0) => {
                        keep = false;
                        break;
                    }
                    Ok(n) => {
                        budget -= n;
                        if c.decoder.push(&self.buf[..n]).is_err() {
                            self.mapper.count_dropped(OsiDropReason::Framing);
                            keep = false;
                            break;
                        }
                        loop {
                            match c.decoder.next_message() {
                                Ok(Some(m)) => {
                                    if let Ok(u) = self.mapper.handle(&m) {
                                        out.push(u);
                                    }
                                }
                                Ok(None) => break,
                                Err(_) => {
                                    self.mapper.count_dropped(OsiDropReason::Framing);
                                    keep = false;
                                    break;
                                }
                            }
                        }
                        if !keep {
                            break;
                        }
                    }
                    Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                    Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                    Err(_) => {
                        keep = false;
                        break;
                    }
                }
            }
            keep
        });
        self.connections = connections;
    }
}
