//! live-scene's integration tests, one binary: the live path from scene to frame and the
//! simulator adapter. GPU tests use any adapter (lavapipe in CI) and skip loudly without one,
//! unless `NIGHTDRIVE_REQUIRE_ALL=1`.

mod adaptive;
mod golden;
mod lamp_lens;
mod live;
mod parity;
mod sim;

use std::path::PathBuf;

/// A file of the repository's `examples/` folder.
pub fn example(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(rel)
}
