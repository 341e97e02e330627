//! scene's integration tests, one binary: scene files, transforms, aim, tilt, materials, roads,
//! OpenDRIVE and views.

mod adaptive;
mod aim;
mod cutoff_aim;
mod materials;
mod opendrive;
mod road;
mod scenes;
mod tilt;
mod transforms;
mod views;

/// A file of the repository's `examples/` folder.
pub fn example(rel: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(rel)
}
