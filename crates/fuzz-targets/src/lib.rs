//! Fuzz targets for every reader of user input, and a driver that runs them on stable Rust.
//!
//! Each target module has `pub fn <name>(data: &[u8])`, which feeds the bytes to a real reader
//! and must never panic, hang or allocate without bound, and `parse`, the same with whether the
//! reader accepted the bytes. The cargo-fuzz binaries in `fuzz/` call the former; the
//! [`driver`] calls the latter over each target's seeds ([`seeds`]) and inputs made from them by
//! the [`mutate`] module, for a bounded number of inputs and a bounded time, and replays the
//! saved crashes of `regressions/` ([`regressions`]). Numbers on the command line are covered by
//! the `nightdrive` crate's `cli_numbers` test, since the CLI's parsers live in its binary.

#![deny(unsafe_code)]

pub mod alloc;
pub mod capture;
pub mod driver;
pub mod gltf;
pub mod ies;
pub mod ldt;
pub mod mutate;
pub mod opendrive;
pub mod osi;
pub mod protocol_binary;
pub mod protocol_json;
pub mod recording;
pub mod regressions;
pub mod rng;
pub mod scene;
mod scratch;
pub mod seeds;
pub mod trajectory;

pub use gltf::gltf;
pub use ies::ies;
pub use ldt::ldt;
pub use opendrive::opendrive;
pub use osi::osi;
pub use protocol_binary::protocol_binary;
pub use protocol_json::protocol_json;
pub use recording::recording;
pub use scene::scene;
pub use trajectory::trajectory;

/// One fuzz target, as the driver sees it.
pub struct Target {
    /// The module, function, `seeds/`, `regressions/` and cargo-fuzz binary name.
    pub name: &'static str,
    /// Feeds the bytes to the reader: `Ok` when it accepted them, `Err` with its message when it
    /// refused them. Panics are bugs.
    pub parse: fn(&[u8]) -> Result<(), String>,
    /// The inputs a run starts from.
    pub seeds: fn() -> Vec<Vec<u8>>,
    /// File extension of a saved input.
    pub ext: &'static str,
}

/// Every target.
pub const TARGETS: &[Target] = &[
    Target {
        name: "ies",
        parse: ies::parse,
        seeds: seeds::ies,
        ext: "ies",
    },
    Target {
        name: "ldt",
        parse: ldt::parse,
        seeds: seeds::ldt,
        ext: "ldt",
    },
    Target {
        name: "scene",
        parse: scene::parse,
        seeds: seeds::scene,
        ext: "toml",
    },
    Target {
        name: "gltf",
        parse: gltf::parse,
        seeds: seeds::gltf,
        ext: "gltf",
    },
    Target {
        name: "opendrive",
        parse: opendrive::parse,
        seeds: seeds::opendrive,
        ext: "xodr",
    },
    Target {
        name: "trajectory",
        parse: trajectory::parse,
        seeds: seeds::trajectory,
        ext: "csv",
    },
    Target {
        name: "recording",
        parse: recording::parse,
        seeds: seeds::recording,
        ext: "ndrec",
    },
    Target {
        name: "protocol_binary",
        parse: protocol_binary::parse,
        seeds: seeds::protocol_binary,
        ext: "bin",
    },
    Target {
        name: "protocol_json",
        parse: protocol_json::parse,
        seeds: seeds::protocol_json,
        ext: "json",
    },
    Target {
        name: "osi",
        parse: osi::parse,
        seeds: osi::seeds,
        ext: "pb",
    },
];

/// The target called `name`.
pub fn target(name: &str) -> Option<&'static Target> {
    TARGETS.iter().find(|t| t.name == name)
}

/// The repository root (seeds are read from its `examples/` and `crates/*/tests/data/`).
pub fn repo_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// An error's message, for [`Target::parse`].
fn message(e: impl std::fmt::Display) -> String {
    e.to_string()
}
