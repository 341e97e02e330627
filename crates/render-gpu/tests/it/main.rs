//! render-gpu's integration tests, one binary: the renderer on triangles and materials given
//! directly, against closed forms, an independent evaluation and the material port. GPU tests use
//! any adapter (lavapipe in CI) and skip loudly without one, unless `NIGHTDRIVE_REQUIRE_ALL=1`.

mod adaptive;
mod ceiling;
mod common;
mod display_specialisation;
mod independent;
mod lamps_and_shadows;
mod limits;
mod material_port;
mod wgsl_compile;

/// A file of the repository's `examples/` folder.
pub fn example(rel: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(rel)
}
