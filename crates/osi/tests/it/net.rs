//! The listeners on loopback: plain UDP, esmini's chunks and length-prefixed TCP all deliver
//! the same ground truth; a connection that sends a length past the bound is closed and
//! counted.

use std::io::Write;
use std::net::{SocketAddr, TcpStream, UdpSocket};
use std::time::{Duration, Instant};

use osi::framing::{esmini_chunks, length_prefixed};
use osi::mapping::OsiDropReason;
use osi::net::{InputConfig, OsiInput};
use osi::{IdMapping, Mapper, Update};
use prost::Message as _;
use sim_link::SimState;

use crate::mapping::{check_two_vehicles, config, two_vehicles};

fn loopback() -> SocketAddr {
    "127.0.0.1:0".parse().unwrap()
}

/// Polls until `n` updates arrived or 5 s passed.
fn wait_for(input: &mut OsiInput, n: usize) -> Vec<Update> {
    let start = Instant::now();
    let mut got = Vec::new();
    while got.len() < n && start.elapsed() < Duration::from_secs(5) {
        got.extend(input.poll(Instant::now()));
        std::thread::sleep(Duration::from_millis(2));
    }
    got
}

#[test]
fn udp_plain_esmini_and_tcp_deliver_the_same_state() {
    let mapper = Mapper::new(config(IdMapping::ByOrder { others: 1 }));
    let mut input = OsiInput::bind(
        Some(loopback()),
        Some(loopback()),
        InputConfig::default(),
        mapper,
    )
    .unwrap();
    let bytes = two_vehicles().encode_to_vec();
    let tx = UdpSocket::bind(loopback()).unwrap();
    let to = input.udp_addr().unwrap();
    tx.send_to(&bytes, to).unwrap();
    for c in esmini_chunks(&bytes, 64) {
        tx.send_to(&c, to).unwrap();
    }
    let mut tcp = TcpStream::connect(input.tcp_addr().unwrap()).unwrap();
    let framed = length_prefixed(&bytes);
    // In two writes, split inside the length prefix.
    tcp.write_all(&framed[..2]).unwrap();
    tcp.flush().unwrap();
    std::thread::sleep(Duration::from_millis(20));
    tcp.write_all(&framed[2..]).unwrap();
    let updates = wait_for(&mut input, 3);
    assert_eq!(updates.len(), 3, "{:?}", input.mapper().counters());
    for u in &updates {
        let mut state = SimState::default();
        u.apply(&mut state, Instant::now());
        check_two_vehicles(&state);
    }
    assert!(bytes.len() > 64, "the esmini message took several chunks");
    let c = input.mapper().counters();
    assert!(c.balanced() && c.dropped_total() == 0, "{c:?}");
}

#[test]
fn oversize_tcp_length_closes_the_connection() {
    let mapper = Mapper::new(config(IdMapping::ByOrder { others: 1 }));
    let mut input = OsiInput::bind(None, Some(loopback()), InputConfig::default(), mapper).unwrap();
    let mut tcp = TcpStream::connect(input.tcp_addr().unwrap()).unwrap();
    tcp.write_all(&u32::MAX.to_le_bytes()).unwrap();
    let start = Instant::now();
    while input.mapper().counters().dropped(OsiDropReason::Framing) == 0
        && start.elapsed() < Duration::from_secs(5)
    {
        input.poll(Instant::now());
        std::thread::sleep(Duration::from_millis(2));
    }
    assert_eq!(input.mapper().counters().dropped(OsiDropReason::Framing), 1);
    assert_eq!(input.connections(), 0);
}
