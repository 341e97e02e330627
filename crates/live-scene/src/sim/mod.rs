//! The simulator adapter: what `sim-link` receives (a [`sim_link::receiver::SimState`]) applied
//! to the scene ([`SimRig`]), and the frame sinks `nightdrive serve` renders through —
//! [`GpuSink`] (one view, or the walls of a CAVE) and [`ProbeSink`] (illuminance at road probe
//! points, no image: a deterministic stand-in without a GPU); [`AdbDriver`], the glare-free high
//! beam that `serve --adb` and `render --adb` run on the scene.

pub mod adb;
mod gpu;
mod probe;
mod rig;

pub use adb::AdbDriver;
pub use gpu::{GpuSink, SinkOptions, ViewTarget, frame_path, wall_mapping};
pub use probe::ProbeSink;
pub use rig::{SimRig, adaptive_state, scene_pose};
