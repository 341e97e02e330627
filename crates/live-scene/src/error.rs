//! What can go wrong on the live path.

/// Errors of the live path.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    #[error(transparent)]
    Gpu(#[from] render_gpu::GpuError),
    #[error("adaptive lamp: {0}")]
    Adaptive(#[from] photometry::adaptive::AdaptiveError),
    #[error("scene {scene:?} has no vehicle for the simulator to drive")]
    NoVehicle { scene: String },
    #[error("no vehicle {name:?} in the scene; its vehicles are {known:?}")]
    UnknownVehicle { name: String, known: Vec<String> },
    #[error("no view {name:?} in the scene; its views are {known:?}")]
    UnknownView { name: String, known: Vec<String> },
    #[error("the scene has no view to render; give it a [[view]] or use CAVE walls")]
    NoView,
    #[error("a CAVE wall has no view this frame")]
    NoWallView,
    #[error("the display mapping of a wall's calibration: {0}")]
    WallDisplay(String),
    #[error("writing {path}: {source}")]
    Write {
        path: std::path::PathBuf,
        #[source]
        source: colorimetry::ColorError,
    },
    #[error("creating {path}: {source}")]
    CreateDir {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
}
