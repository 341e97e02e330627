//! [`GpuSink`]: the GPU renderer as the serve loop's frame sink, on one scene view or on the
//! walls of a CAVE (one renderer per wall, one scene, one eye).

use std::path::{Path, PathBuf};

use render_gpu::{Camera, DisplaySettings, FrameImages, GpuContext, Readback, RenderConfig};
use sim_link::cave::{Cave, DisplayCalibration, WallFrame, WallOutput, WallView};
use sim_link::server::{FrameInput, FrameOutput, FrameSink, SinkError};

use super::SimRig;
use crate::LiveError;

/// How the sink renders without CAVE walls, and whether it writes image walls' frames.
#[derive(Clone, Debug, PartialEq)]
pub struct SinkOptions {
    /// Image size of the single view, px.
    pub size: [u32; 2],
    /// Scene view to render (default: the first view riding on the own vehicle, else the first).
    pub view: Option<String>,
    /// Write each frame of walls whose output is `images` (PNG).
    pub save_frames: bool,
}

/// One renderer and what it shows.
pub struct ViewTarget {
    renderer: render_gpu::Renderer,
    /// Image size, px.
    pub size: [u32; 2],
    /// Display mapping: from the wall's calibration, or colorimetry's default for a single view.
    display: DisplaySettings,
    /// Where an `images` wall's frames go (`{frame}` in the name: the frame index).
    save: Option<PathBuf>,
}

/// The GPU frame sink.
pub struct GpuSink {
    rig: SimRig,
    views: Vec<ViewTarget>,
    /// The scene view rendered without walls.
    single_view: Option<usize>,
    save_frames: bool,
    /// Vehicle the wall cameras do not see (the mock-up the CAVE viewer sits in).
    hidden_vehicle: Option<u32>,
    /// Keep the last frame's images (windows, tests).
    pub keep_images: bool,
    /// Read every target back (tests); otherwise only the display image, all that the frame
    /// checksum, the saved frames and a window use.
    pub full_readback: bool,
    last_images: Vec<FrameImages>,
}

/// The wall's calibration as a display mapping: linear from its black to its white luminance and
/// clipped, so a drive level n shows `L_black + n · (L_white − L_black)` = the scene luminance
/// (the same mapping as [`DisplayCalibration::drive_level`]).
pub fn wall_mapping(
    cal: &DisplayCalibration,
) -> Result<colorimetry::display::DisplayMapping, LiveError> {
    use colorimetry::display::{
        BrightnessScale, DisplayMapping, DisplaySettings, Exposure, ToneCurve,
    };
    let settings = DisplaySettings {
        exposure: Exposure::Range {
            min: cal.black_luminance_cd_m2,
            max: cal.white_luminance_cd_m2,
            scale: BrightnessScale::Linear,
        },
        tone_curve: ToneCurve::Clip,
        ..Default::default()
    };
    DisplayMapping::new(settings).map_err(|e| LiveError::WallDisplay(e.to_string()))
}

/// The camera of one wall. When the walls ride with the own vehicle (the viewer sits in its
/// mock-up), its body is hidden, as for a driver's view.
fn wall_camera(v: &WallView, hidden_vehicle: Option<u32>) -> Camera {
    Camera {
        clip_from_world: v.clip_from_world(render_gpu::NEAR_M, render_gpu::FAR_M),
        eye_m: v.eye_m,
        toward_eye: None,
        hidden_vehicle,
    }
}

/// The own vehicle's id when the walls are fixed to it (directly or through a room placed in it).
fn walls_ride_on_vehicle(cave: &Cave, own: usize) -> Option<u32> {
    let rides = match (cave.frame, &cave.room) {
        (WallFrame::Vehicle, _) => true,
        (WallFrame::Room, Some(room)) => room.parent == WallFrame::Vehicle,
        _ => false,
    };
    rides.then_some(own as u32)
}

/// `pattern` with `{frame}` replaced by the zero-padded frame index.
pub fn frame_path(pattern: &Path, frame: u64) -> PathBuf {
    PathBuf::from(
        pattern
            .to_string_lossy()
            .replace("{frame}", &format!("{frame:06}")),
    )
}

impl GpuSink {
    /// One renderer per wall of `cave`, or one for the single view of `options`.
    pub fn new(
        ctx: &GpuContext,
        rig: SimRig,
        options: &SinkOptions,
        cave: Option<&Cave>,
    ) -> Result<Self, LiveError> {
        let live = rig.live();
        let target = |size: [u32; 2], display, save| -> Result<ViewTarget, LiveError> {
            let cfg = RenderConfig {
                width: size[0],
                height: size[1],
                ..Default::default()
            };
            Ok(ViewTarget {
                renderer: live.renderer(ctx, cfg)?,
                size,
                display,
                save,
            })
        };
        let mut views = Vec::new();
        let mut single_view = None;
        match cave {
            Some(c) => {
                for w in &c.walls {
                    let save = match &w.output {
                        WallOutput::Images { path } => Some(c.base_dir.join(path)),
                        WallOutput::Window { .. } => None,
                    };
                    let display = DisplaySettings::Mapped(wall_mapping(&w.calibration)?.to_gpu());
                    views.push(target(w.resolution, display, save)?);
                }
            }
            None => {
                let scene = live.scene();
                let idx = match &options.view {
                    Some(name) => scene
                        .views
                        .iter()
                        .position(|v| &v.name == name)
                        .ok_or_else(|| LiveError::UnknownView {
                            name: name.clone(),
                            known: scene.views.iter().map(|v| v.name.clone()).collect(),
                        })?,
                    None => scene
                        .views
                        .iter()
                        .position(|v| v.vehicle == Some(rig.own()))
                        .or((!scene.views.is_empty()).then_some(0))
                        .ok_or(LiveError::NoView)?,
                };
                single_view = Some(idx);
                views.push(target(options.size, DisplaySettings::default(), None)?);
            }
        }
        Ok(GpuSink {
            hidden_vehicle: cave.and_then(|c| walls_ride_on_vehicle(c, rig.own())),
            rig,
            views,
            single_view,
            save_frames: options.save_frames,
            keep_images: false,
            full_readback: false,
            last_images: Vec::new(),
        })
    }

    /// The rig (its live scene has the state of the last frame).
    pub fn rig(&self) -> &SimRig {
        &self.rig
    }

    /// The renderers, one per wall (or one for the single view).
    pub fn views(&self) -> &[ViewTarget] {
        &self.views
    }

    /// The last frame's images, one per view, when [`Self::keep_images`] is set.
    pub fn last_images(&self) -> &[FrameImages] {
        &self.last_images
    }

    fn render_views(&mut self, input: &FrameInput<'_>) -> Result<u64, LiveError> {
        self.rig.apply(input.state);
        let live = self.rig.live();
        let readback = if self.full_readback {
            Readback::Full
        } else {
            Readback::Display
        };
        // FNV-1a over every view's display bytes: the frame ack's checksum.
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        let mut kept = Vec::new();
        for (i, view) in self.views.iter_mut().enumerate() {
            let camera = match (self.single_view, input.views.get(i)) {
                (Some(vi), _) => {
                    Camera::from_view(&live.scene().views[vi], view.size[0], view.size[1])
                }
                (None, Some(w)) => wall_camera(w, self.hidden_vehicle),
                (None, None) => return Err(LiveError::NoWallView),
            };
            view.renderer.set_display(view.display);
            let img = live.render(&mut view.renderer, camera, readback)?;
            for px in &img.display_rgba8 {
                for b in px {
                    hash ^= *b as u64;
                    hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
                }
            }
            if let (true, Some(pattern)) = (self.save_frames, &view.save) {
                let path = frame_path(pattern, input.frame_index);
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir).map_err(|source| LiveError::CreateDir {
                        path: dir.to_path_buf(),
                        source,
                    })?;
                }
                let rgb: Vec<u8> = img
                    .display_rgba8
                    .iter()
                    .flat_map(|p| [p[0], p[1], p[2]])
                    .collect();
                colorimetry::image_io::write_png8(&path, img.width, img.height, &rgb)
                    .map_err(|source| LiveError::Write { path, source })?;
            }
            if self.keep_images {
                kept.push(img);
            }
        }
        if self.keep_images {
            self.last_images = kept;
        }
        Ok(hash)
    }
}

impl FrameSink for GpuSink {
    fn render(&mut self, input: &FrameInput<'_>) -> Result<FrameOutput, SinkError> {
        let checksum = self.render_views(input)?;
        Ok(FrameOutput { checksum })
    }

    fn counts(&self) -> sim_link::server::SinkCounts {
        self.rig.counts()
    }
}
