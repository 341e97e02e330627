//! Integration tests of the osi crate: whole messages onto sim-link's state, and the
//! listeners on loopback.

mod mapping;
mod net;
