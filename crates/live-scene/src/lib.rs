//! The live path from a scene to a frame: one place where a renderer is built from a
//! [`scene::Scene`], where the scene's per-frame state (vehicle poses, lamp on/dim/aim/colour,
//! the adaptive lamps' segment levels and pixel images) changes, and where a frame is rendered from a camera and read back.
//!
//! - [`LiveScene`]: a scene and what its renderers were built from; state setters; building a
//!   [`render_gpu::Renderer`] ([`LiveScene::renderer`]) and rendering a frame with the current
//!   state ([`LiveScene::render`]). A scene without lamps renders its environment (sky and
//!   ambient light), in every front end.
//! - [`headless`]: one frame of a scene view, as `nightdrive render --backend gpu` writes it.
//! - [`sim`]: the simulator adapter — a [`sim_link::receiver::SimState`] applied to the scene
//!   ([`sim::SimRig`]) and the frame sinks of `nightdrive serve` (GPU views and CAVE walls, or the
//!   probe-point stand-in).
//! - [`mod@bench`]: the speed benchmark behind `nightdrive bench`.
//!
//! What this crate never knows: command-line flags, terminals and exit codes (the binary's),
//! windows (the viewer's), the protocol's bytes (sim-link's), and how a pass is drawn
//! (render-gpu's).

#![forbid(unsafe_code)]

pub mod bench;
mod error;
pub mod headless;
mod live;
pub mod sim;

pub use error::LiveError;
pub use live::LiveScene;
pub use render_gpu::{Camera, FrameImages, Readback};
