//! Everything the viewer shows, without a window: the live scene and its own car, its
//! renderer, the camera modes, display settings and the last frame's 32-bit targets.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant, SystemTime};

use anyhow::Context;
use colorimetry::display::{
    BrightnessScale, ColorMap, DisplayMapping, DisplaySettings as Colour, Exposure, FalseColor,
    PhotometricUnit, ToneCurve,
};
use glam::{DVec2, DVec3};
use live_scene::{LiveScene, Readback};
use render_gpu::{
    Camera, DisplaySettings, FrameImages, GpuContext, RenderConfig, Renderer, Variant,
};
use scene::Scene;

use crate::drive::{Drive, DriveInput};

/// Camera modes (keys 1–5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraMode {
    Driver,
    BirdsEye,
    Chase,
    /// At the midpoint of the own car's low-beam photometric centres, looking along the car's
    /// axis with a narrow field: what a 25 m aiming screen sees of the beam.
    Screen25m,
    FreeFly,
}

impl CameraMode {
    pub const ALL: [CameraMode; 5] = [
        CameraMode::Driver,
        CameraMode::BirdsEye,
        CameraMode::Chase,
        CameraMode::Screen25m,
        CameraMode::FreeFly,
    ];

    pub fn name(self) -> &'static str {
        match self {
            CameraMode::Driver => "driver",
            CameraMode::BirdsEye => "bird's-eye",
            CameraMode::Chase => "chase",
            CameraMode::Screen25m => "25 m screen",
            CameraMode::FreeFly => "free fly",
        }
    }
}

/// Free-fly camera: position and yaw/pitch (rad, yaw from +x positive left, pitch positive up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeCam {
    pub eye_m: DVec3,
    pub yaw_rad: f64,
    pub pitch_rad: f64,
}

impl FreeCam {
    pub fn forward(&self) -> DVec3 {
        DVec3::new(
            self.yaw_rad.cos() * self.pitch_rad.cos(),
            self.yaw_rad.sin() * self.pitch_rad.cos(),
            self.pitch_rad.sin(),
        )
    }
}

/// What the display target shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShowMode {
    Mapped,
    FalseLuminance,
    FalseIlluminance,
}

/// Display controls (panel).
#[derive(Clone, Debug, PartialEq)]
pub struct DisplayControls {
    pub show: ShowMode,
    /// Exposure by EV instead of a brightness range.
    pub use_ev: bool,
    pub ev: f64,
    pub range_cd_m2: [f64; 2],
    pub log: bool,
    /// 0 clip, 1 Reinhard extended, 2 ACES filmic.
    pub tone: usize,
    pub white: f64,
    /// Output colour space name (`colorimetry::RgbSpace::by_name`).
    pub profile: String,
    pub false_range: [f64; 2],
    pub false_log: bool,
    pub turbo: bool,
}

impl Default for DisplayControls {
    fn default() -> Self {
        Self {
            show: ShowMode::Mapped,
            use_ev: false,
            ev: -4.0,
            range_cd_m2: [0.01, 100.0],
            log: true,
            tone: 0,
            white: 4.0,
            profile: "srgb".into(),
            false_range: [0.1, 100.0],
            false_log: true,
            turbo: true,
        }
    }
}

impl DisplayControls {
    fn scale(log: bool) -> BrightnessScale {
        if log {
            BrightnessScale::Log
        } else {
            BrightnessScale::Linear
        }
    }

    /// The false-colour scale of the current controls (for the legend too).
    pub fn false_color(&self) -> anyhow::Result<FalseColor> {
        let unit = match self.show {
            ShowMode::FalseIlluminance => PhotometricUnit::Lux,
            _ => PhotometricUnit::CandelaPerSquareMetre,
        };
        let map = if self.turbo {
            ColorMap::Turbo
        } else {
            ColorMap::Viridis
        };
        Ok(FalseColor::new(
            self.false_range[0],
            self.false_range[1],
            Self::scale(self.false_log),
            map,
            unit,
        )?)
    }

    /// render-gpu's display settings; an invalid combination is an error to show in the panel.
    pub fn to_gpu(&self) -> anyhow::Result<DisplaySettings> {
        Ok(match self.show {
            ShowMode::Mapped => {
                let output = colorimetry::RgbSpace::by_name(&self.profile)
                    .with_context(|| format!("unknown colour profile {:?}", self.profile))?;
                let settings = Colour {
                    exposure: if self.use_ev {
                        Exposure::Ev(self.ev)
                    } else {
                        Exposure::Range {
                            min: self.range_cd_m2[0],
                            max: self.range_cd_m2[1],
                            scale: Self::scale(self.log),
                        }
                    },
                    tone_curve: match self.tone {
                        1 => ToneCurve::ReinhardExtended {
                            white: self.white.max(1.0),
                        },
                        2 => ToneCurve::AcesFilmic {
                            white: self.white.max(0.01),
                        },
                        _ => ToneCurve::Clip,
                    },
                    output_space: output,
                    ..Default::default()
                };
                DisplaySettings::Mapped(DisplayMapping::new(settings)?.to_gpu())
            }
            ShowMode::FalseLuminance => {
                DisplaySettings::FalseColorLuminance(self.false_color()?.to_gpu())
            }
            ShowMode::FalseIlluminance => {
                DisplaySettings::FalseColorIlluminance(self.false_color()?.to_gpu())
            }
        })
    }
}

/// A lux-meter reading at one pixel (from the 32-bit targets).
#[derive(Clone, Debug, PartialEq)]
pub struct MeterReading {
    pub pixel: [u32; 2],
    pub illuminance_lx: f32,
    /// Photopic luminance Y, cd/m².
    pub luminance_cd_m2: f32,
    /// Surface point, m (None: the sky).
    pub point_m: Option<DVec3>,
    /// (lamp name, [H, V] deg, distance m) for every lamp.
    pub lamps: Vec<(String, [f64; 2], f64)>,
}

/// Watches files' modification times (polled once a second).
pub struct Watch {
    files: Vec<(PathBuf, Option<SystemTime>)>,
    last_poll: Instant,
}

impl Watch {
    pub fn new(files: &[PathBuf]) -> Self {
        Self {
            files: files.iter().map(|f| (f.clone(), mtime(f))).collect(),
            last_poll: Instant::now(),
        }
    }

    /// True when a file's mtime changed since the last call (at most one check a second).
    pub fn changed(&mut self) -> bool {
        if self.last_poll.elapsed() < Duration::from_secs(1) {
            return false;
        }
        self.last_poll = Instant::now();
        let mut any = false;
        for (f, t) in &mut self.files {
            let now = mtime(f);
            if now != *t {
                *t = now;
                any = true;
            }
        }
        any
    }
}

fn mtime(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// Options fixed at start.
#[derive(Clone, Debug)]
pub struct EngineOptions {
    pub scene_path: PathBuf,
    pub view: Option<String>,
    pub variant: Variant,
    /// Render-target size, px (the window scales it to fit).
    pub size: [u32; 2],
}

/// The viewer without its window.
pub struct Engine {
    pub opts: EngineOptions,
    /// The scene and its state (poses, lamps), and what its renderer was built from.
    live: LiveScene,
    /// Vehicle the keys drive (the one the start view rides on, else "ego", else the first).
    pub ego: Option<usize>,
    pub drive: Drive,
    pub input: DriveInput,
    pub mode: CameraMode,
    pub free: FreeCam,
    /// Scene view used for the driver mode when the scene has one on the own car.
    pub driver_view: Option<usize>,
    pub display: DisplayControls,
    pub display_error: Option<String>,
    pub variant: Variant,
    pub shadows: bool,
    renderer: Renderer,
    pub adapter_name: String,
    pub timing_on: bool,
    /// The last frame's images: the display image only, unless `full_readback` is set.
    pub last: Option<FrameImages>,
    /// Read every target back each frame (tests, tools); off for the window, which needs only the
    /// display image (the lux meter reads its pixel from the float targets on its own).
    pub full_readback: bool,
    pub cpu_frame_ms: f64,
    pub gpu_passes: Option<render_gpu::PassTimes>,
    pub meter: Option<MeterReading>,
    meter_pixel: Option<[u32; 2]>,
    watch: Watch,
    /// Message of the last reload (error kept until a good one).
    pub reload_message: Option<String>,
    pub reload_error: bool,
    pub frames: u64,
    /// The glare-free high beam on the driven car's adaptive lamps (key B), on the scene's other
    /// vehicles; None: off, the lamps as the scene has them.
    adb: Option<live_scene::sim::AdbDriver>,
    /// The law's clock, s (the frames' time steps since it was switched on).
    adb_time_s: f64,
    /// Why the law could not be switched on, until the next try.
    pub adb_message: Option<String>,
}

fn build_renderer(
    ctx: &GpuContext,
    live: &LiveScene,
    variant: Variant,
    shadows: bool,
    size: [u32; 2],
) -> anyhow::Result<Renderer> {
    let cfg = RenderConfig {
        width: size[0],
        height: size[1],
        variant,
        shadows,
        ..Default::default()
    };
    Ok(live.renderer(ctx, cfg)?)
}

impl Engine {
    pub fn new(ctx: &GpuContext, opts: EngineOptions) -> anyhow::Result<Self> {
        let scene = scene::load(&opts.scene_path)
            .with_context(|| format!("loading scene {}", opts.scene_path.display()))?;
        let start_view = match &opts.view {
            Some(name) => Some(
                scene
                    .views
                    .iter()
                    .position(|v| &v.name == name)
                    .with_context(|| {
                        format!(
                            "no view {name:?} in the scene; its views are {:?}",
                            scene.view_names()
                        )
                    })?,
            ),
            None => None,
        };
        let ego = start_view
            .and_then(|i| scene.views[i].vehicle)
            .or_else(|| scene.vehicle_by_name("ego"))
            .or(if scene.vehicles.is_empty() {
                None
            } else {
                Some(0)
            });
        let pose = ego.map(|v| scene.vehicles[v].pose).unwrap_or_default();
        let drive = Drive::new(pose, scene.road.as_ref());
        let driver_view = match start_view {
            Some(i) if scene.views[i].kind == scene::ViewKind::Driver => Some(i),
            _ => scene.views.iter().position(|v| {
                v.kind == scene::ViewKind::Driver && v.vehicle == ego && ego.is_some()
            }),
        };
        let mode = match start_view.map(|i| scene.views[i].kind) {
            Some(scene::ViewKind::BirdsEye) => CameraMode::BirdsEye,
            Some(scene::ViewKind::Chase) => CameraMode::Chase,
            Some(scene::ViewKind::Lamp) => CameraMode::Screen25m,
            Some(scene::ViewKind::Free) => CameraMode::FreeFly,
            _ => CameraMode::Driver,
        };
        let free = match start_view.map(|i| &scene.views[i]) {
            Some(v) if v.kind == scene::ViewKind::Free => {
                let f = v.world_from_camera.x_axis.truncate().normalize();
                FreeCam {
                    eye_m: v.eye_m(),
                    yaw_rad: f.y.atan2(f.x),
                    pitch_rad: f.z.asin(),
                }
            }
            _ => FreeCam {
                eye_m: pose.position_m + DVec3::new(-10.0, 0.0, 4.0),
                yaw_rad: pose.attitude.yaw_rad,
                pitch_rad: -0.15,
            },
        };
        let live = LiveScene::new(scene);
        let mut renderer = build_renderer(ctx, &live, opts.variant, true, opts.size)?;
        let timing_on = renderer.enable_pass_timing();
        let watch = Watch::new(&live.scene().files);
        Ok(Self {
            variant: opts.variant,
            opts,
            ego,
            drive,
            input: DriveInput::default(),
            mode,
            free,
            driver_view,
            display: DisplayControls::default(),
            display_error: None,
            shadows: true,
            renderer,
            adapter_name: ctx.adapter_name.clone(),
            timing_on,
            last: None,
            full_readback: false,
            cpu_frame_ms: 0.0,
            gpu_passes: None,
            meter: None,
            meter_pixel: None,
            watch,
            reload_message: None,
            reload_error: false,
            frames: 0,
            adb: None,
            adb_time_s: 0.0,
            adb_message: None,
            live,
        })
    }

    /// Whether the glare-free high beam is on.
    pub fn adb_on(&self) -> bool {
        self.adb.is_some()
    }

    /// Switches the glare-free high beam (docs/adb.md, default settings) on the driven car's
    /// adaptive lamps on or off; off puts every segment and pixel of those lamps back fully on.
    /// A car without an adaptive lamp leaves it off with a message.
    pub fn set_adb(&mut self, on: bool) {
        self.adb_message = None;
        if !on {
            if let Some(d) = self.adb.take() {
                for &l in d.lamps() {
                    if let Some(full) = self.live.scene().lamps[l]
                        .adaptive()
                        .map(|a| a.sampler.model().full_state())
                    {
                        let _ = self.live.set_lamp_adaptive_state(l, full);
                    }
                }
            }
            return;
        }
        let Some(ego) = self.ego else {
            self.adb_message = Some("ADB: the scene has no car to drive".into());
            return;
        };
        match live_scene::sim::AdbDriver::new(
            self.live.scene(),
            ego,
            live_scene::sim::adb::LawConfig::default(),
        ) {
            Ok(d) if d.lamps().is_empty() => {
                self.adb_message = Some(format!(
                    "ADB: {} has no adaptive (matrix or pixel) lamp",
                    self.live.scene().vehicles[ego].name
                ));
            }
            Ok(d) => {
                self.adb = Some(d);
                self.adb_time_s = 0.0;
            }
            Err(e) => self.adb_message = Some(format!("ADB: {e}")),
        }
    }

    /// Per lamp the law drives, its name and the H-V boxes it dimmed at the last frame (degrees:
    /// H from, to; V from, to).
    pub fn adb_regions(&self) -> Vec<(String, Vec<[f64; 4]>)> {
        let Some(d) = &self.adb else {
            return Vec::new();
        };
        d.lamps()
            .iter()
            .zip(d.regions())
            .map(|(&l, r)| {
                (
                    self.live.scene().lamps[l].name.clone(),
                    r.iter()
                        .map(|r| [r.h_deg[0], r.h_deg[1], r.v_deg[0], r.v_deg[1]])
                        .collect(),
                )
            })
            .collect()
    }

    /// The scene with its current state.
    pub fn scene(&self) -> &Scene {
        self.live.scene()
    }

    /// Switches a lamp on or off.
    pub fn set_lamp_on(&mut self, lamp: usize, on: bool) {
        self.live.set_lamp_on(lamp, on);
    }

    /// Sets a lamp's dimming factor.
    pub fn set_lamp_dim(&mut self, lamp: usize, dim: f64) {
        self.live.set_lamp_dim(lamp, dim);
    }

    pub fn size(&self) -> [u32; 2] {
        self.opts.size
    }

    /// Rebuilds the renderer (variant, shadows, or reloaded photometry).
    pub fn rebuild(&mut self, ctx: &GpuContext) -> anyhow::Result<()> {
        let mut r = build_renderer(ctx, &self.live, self.variant, self.shadows, self.opts.size)?;
        self.timing_on = r.enable_pass_timing();
        self.renderer = r;
        Ok(())
    }

    /// Reloads the scene when one of its files (scene, includes, lamp files, models) changed on
    /// disk. Keeps the car, camera and the user's lamp settings (by lamp name); on an error keeps
    /// the last good scene and sets [`Self::reload_message`].
    pub fn poll_reload(&mut self, ctx: &GpuContext) {
        if !self.watch.changed() {
            return;
        }
        match self.reload(ctx) {
            Ok(()) => {
                self.reload_message = Some(format!(
                    "reloaded {} at frame {}",
                    self.opts.scene_path.display(),
                    self.frames
                ));
                self.reload_error = false;
            }
            Err(e) => {
                self.reload_message =
                    Some(format!("reload failed, keeping the last good scene: {e:#}"));
                self.reload_error = true;
            }
        }
    }

    fn reload(&mut self, ctx: &GpuContext) -> anyhow::Result<()> {
        let mut fresh = scene::load(&self.opts.scene_path)
            .with_context(|| format!("loading {}", self.opts.scene_path.display()))?;
        self.watch = Watch::new(&fresh.files);
        for id in 0..fresh.lamps.len() {
            let old = self
                .scene()
                .lamps
                .iter()
                .find(|o| o.name == fresh.lamps[id].name);
            if let Some(old) = old {
                let (on, dim, color) = (old.on, old.dim, old.color().clone());
                fresh.lamps[id].on = on;
                fresh.lamps[id].dim = dim;
                fresh.set_lamp_color(id, color);
            }
        }
        let fresh = LiveScene::new(fresh);
        let renderer = build_renderer(ctx, &fresh, self.variant, self.shadows, self.opts.size)?;
        self.live = fresh;
        self.renderer = renderer;
        self.timing_on = self.renderer.enable_pass_timing();
        Ok(())
    }

    /// Re-aims a lamp in its parent frame (yaw left, pitch down, roll; rad).
    pub fn set_lamp_aim(&mut self, lamp: usize, aim: scene::Euler) {
        self.live.set_lamp_aim(lamp, aim);
    }

    /// Sets a lamp's colour to a blackbody of `kelvin`.
    pub fn set_lamp_cct(&mut self, lamp: usize, kelvin: f64) {
        self.live
            .set_lamp_color(lamp, scene::LampColor::Blackbody { kelvin });
    }

    /// The camera of the current mode for the render size.
    pub fn camera(&self) -> Camera {
        let [w, h] = self.opts.size;
        let scene = self.scene();
        let (world_from_vehicle, eye_local) = match self.ego {
            Some(v) => (
                scene.vehicles[v].world_from_vehicle,
                scene.vehicles[v].eye_m,
            ),
            None => (glam::DMat4::IDENTITY, DVec3::new(0.0, 0.0, 1.2)),
        };
        let at = |p: DVec3| world_from_vehicle.transform_point3(p);
        let fwd = world_from_vehicle.transform_vector3(DVec3::X).normalize();
        let up = world_from_vehicle.transform_vector3(DVec3::Z).normalize();
        let heading = DVec3::new(self.drive.yaw_rad.cos(), self.drive.yaw_rad.sin(), 0.0);
        let ego = self.ego.map(|v| v as u32);
        let mut cam = match self.mode {
            CameraMode::Driver => match self.driver_view {
                Some(i) => Camera::from_view(&scene.views[i], w, h),
                None => Camera::look(at(eye_local), fwd, up, 40.0, w, h),
            },
            CameraMode::BirdsEye => {
                let centre = at(DVec3::new(25.0, 0.0, 0.0));
                Camera::look(centre + DVec3::Z * 60.0, -DVec3::Z, heading, 60.0, w, h)
            }
            CameraMode::Chase => {
                let eye = at(DVec3::ZERO) - heading * 9.0 + DVec3::Z * 3.5;
                let target = at(DVec3::new(15.0, 0.0, 0.0));
                Camera::look(eye, target - eye, DVec3::Z, 45.0, w, h)
            }
            CameraMode::Screen25m => {
                let lamps: Vec<DVec3> = scene
                    .lamps
                    .iter()
                    .filter(|l| l.vehicle.is_some() && l.vehicle == self.ego && l.on)
                    .map(|l| l.world_position_m())
                    .collect();
                let c = if lamps.is_empty() {
                    at(DVec3::new(0.75, 0.0, 0.65))
                } else {
                    lamps.iter().copied().sum::<DVec3>() / lamps.len() as f64
                };
                // ±10° vertical: the regulation screen's useful band at 25 m (≈ ±4.4 m).
                Camera::look(c, fwd, up, 20.0, w, h)
            }
            CameraMode::FreeFly => {
                Camera::look(self.free.eye_m, self.free.forward(), DVec3::Z, 60.0, w, h)
            }
        };
        // From the driver's seat and the lamps' centres the own body would only occlude: hide
        // it there. Outside views see it, moved with the car (`set_vehicle_transforms`).
        if matches!(self.mode, CameraMode::Driver | CameraMode::Screen25m) {
            cam.hidden_vehicle = ego;
        }
        cam
    }

    /// Steps the car by `dt_s`, renders one frame and reads its targets back.
    pub fn frame(&mut self, dt_s: f64) -> anyhow::Result<&FrameImages> {
        let road = self.scene().road.clone();
        self.drive.step(dt_s, self.input, road.as_ref());
        if let Some(v) = self.ego {
            let pose = self.drive.pose(road.as_ref());
            self.live.set_vehicle_pose(v, pose);
        }
        if let Some(d) = self.adb.as_mut() {
            self.adb_time_s += dt_s.max(0.0);
            d.update_on_traffic(
                &mut self.live,
                self.adb_time_s,
                self.drive.speed_mps.abs() * 3.6,
            );
        }
        match self.display.to_gpu() {
            Ok(d) => {
                self.renderer.set_display(d);
                self.display_error = None;
            }
            Err(e) => self.display_error = Some(format!("{e:#}")),
        }
        let readback = if self.full_readback {
            Readback::Full
        } else {
            Readback::Display
        };
        let camera = self.camera();
        let t0 = Instant::now();
        let img = self.live.render(&mut self.renderer, camera, readback)?;
        self.cpu_frame_ms = t0.elapsed().as_secs_f64() * 1e3;
        if self.timing_on {
            self.gpu_passes = self.renderer.pass_times().ok().flatten();
        }
        self.last = Some(img);
        self.frames += 1;
        if let Some(p) = self.meter_pixel {
            self.meter = self.read_meter(p);
        }
        Ok(self.last.as_ref().expect("just set"))
    }

    /// Puts the lux meter on a pixel of the render target (it follows the frames from then on).
    pub fn set_meter(&mut self, pixel: Option<[u32; 2]>) {
        self.meter_pixel = pixel;
        self.meter = pixel.and_then(|p| self.read_meter(p));
    }

    fn read_meter(&self, [x, y]: [u32; 2]) -> Option<MeterReading> {
        self.last.as_ref()?; // nothing rendered yet
        let px = self.renderer.read_pixel([x, y]).ok().flatten()?;
        let point_m = px
            .position_m
            .map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        let lamps = match point_m {
            Some(q) => self
                .scene()
                .lamps
                .iter()
                .map(|l| {
                    (
                        l.name.clone(),
                        l.hv_deg_of_world_point(q),
                        (q - l.world_position_m()).length(),
                    )
                })
                .collect(),
            None => Vec::new(),
        };
        Some(MeterReading {
            pixel: [x, y],
            illuminance_lx: px.illuminance_lx,
            luminance_cd_m2: px.luminance[3],
            point_m,
            lamps,
        })
    }

    /// Saves the last frame's display image as an 8-bit PNG (atomic write).
    pub fn save_png(&self, path: &Path) -> anyhow::Result<()> {
        let img = self.last.as_ref().context("no frame rendered yet")?;
        let rgb: Vec<u8> = img
            .display_rgba8
            .iter()
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        colorimetry::image_io::write_png8(path, img.width, img.height, &rgb)
            .with_context(|| format!("writing screenshot {}", path.display()))?;
        Ok(())
    }

    /// Moves the free-fly camera: forward/right/up in m, turns in rad.
    pub fn fly(&mut self, forward_m: f64, right_m: f64, up_m: f64, yaw: f64, pitch: f64) {
        let f = self.free.forward();
        let flat = DVec2::new(f.x, f.y).normalize_or(DVec2::X);
        let right = DVec3::new(flat.y, -flat.x, 0.0);
        self.free.eye_m += f * forward_m + right * right_m + DVec3::Z * up_m;
        self.free.yaw_rad += yaw;
        self.free.pitch_rad = (self.free.pitch_rad + pitch).clamp(-1.5, 1.5);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixels whose rendered surface point lies in vehicle `v`'s body bounding box at its
    /// current pose (2 cm slack for f32 positions).
    fn pixels_on_body(e: &Engine, v: usize) -> usize {
        let veh = &e.scene().vehicles[v];
        let (lo, hi) = veh.body_bounds_m().expect("the vehicle has a body");
        let (lo, hi) = (lo - 0.02, hi + 0.02);
        let vehicle_from_world = veh.world_from_vehicle.inverse();
        e.last
            .as_ref()
            .unwrap()
            .position_m
            .iter()
            .filter(|p| p.iter().all(|c| c.is_finite()))
            .map(|p| vehicle_from_world.transform_point3(DVec3::from_array(p.map(f64::from))))
            .filter(|q| q.cmpge(lo).all() && q.cmple(hi).all())
            .count()
    }

    /// The chase camera sees the own car's body where the car is now, 30 m from where the
    /// renderer was built (GPU; lavapipe in CI); the driver's view never sees it.
    #[test]
    fn chase_view_shows_the_driven_body_where_it_is() {
        let Some(ctx) = render_gpu::test_context() else {
            return;
        };
        let opts = EngineOptions {
            scene_path: PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../../examples/scenes/country-road.toml"),
            view: None,
            variant: Variant::parse("map2d").unwrap(),
            size: [160, 90],
        };
        let mut e = Engine::new(&ctx, opts).unwrap();
        e.full_readback = true; // pixels_on_body reads the positions
        let ego = e.ego.unwrap();
        e.mode = CameraMode::Chase;
        e.frame(0.0).unwrap();
        let at_start = pixels_on_body(&e, ego);
        let x0 = e.scene().vehicles[ego].pose.position_m.x;
        e.drive.xy_m.x += 30.0; // 30 m along the straight (heading +x)
        e.frame(0.0).unwrap();
        let dx = e.scene().vehicles[ego].pose.position_m.x - x0;
        assert!((dx - 30.0).abs() < 1e-9, "the car moved {dx} m");
        let moved = pixels_on_body(&e, ego);
        e.mode = CameraMode::Driver;
        e.frame(0.0).unwrap();
        let driver = pixels_on_body(&e, ego);
        eprintln!(
            "own body pixels: chase {at_start} at start, {moved} after 30 m; driver {driver}"
        );
        assert!(
            at_start > 100,
            "the chase view sees the car ({at_start} px)"
        );
        assert!(moved > 100, "the body moved with the car ({moved} px)");
        assert_eq!(driver, 0, "the driver's view hides the own body");
    }

    /// Key B's glare-free high beam on adb-oncoming.toml: at 90 km/h it dims a box around the
    /// oncoming car in both matrix lamps (some segments at 0, most at 1); off puts every segment
    /// back at 1; a car without adaptive lamps leaves it off with a message (GPU; lavapipe in CI).
    #[test]
    fn adb_key_dims_around_the_oncoming_car_and_back() {
        let Some(ctx) = render_gpu::test_context() else {
            return;
        };
        let scenes = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes");
        let opts = |name: &str| EngineOptions {
            scene_path: scenes.join(name),
            view: None,
            variant: Variant::parse("map2d").unwrap(),
            size: [64, 36],
        };
        let mut e = Engine::new(&ctx, opts("adb-oncoming.toml")).unwrap();
        let levels = |e: &Engine| -> Vec<Vec<f32>> {
            let s = e.scene();
            s.vehicles[e.ego.unwrap()]
                .lamps
                .iter()
                .filter_map(|&l| match s.lamps[l].adaptive().map(|a| &a.state) {
                    Some(photometry::adaptive::AdaptiveState::Levels(v)) => Some(v.clone()),
                    _ => None,
                })
                .collect()
        };
        assert!(!e.adb_on());
        e.set_adb(true);
        assert!(e.adb_on(), "{:?}", e.adb_message);
        e.drive.speed_mps = 25.0;
        e.frame(0.0).unwrap();
        let l = levels(&e);
        assert_eq!(l.len(), 2);
        for lamp in &l {
            let off = lamp.iter().filter(|&&v| v == 0.0).count();
            assert!(off > 0 && off < lamp.len() / 2, "{lamp:?}");
        }
        let r = e.adb_regions();
        assert_eq!(r.len(), 2);
        assert!(r.iter().all(|(_, boxes)| boxes.len() == 1), "{r:?}");
        // Oncoming in the other lane: the box lies left of the axis (negative H).
        assert!(r[0].1[0][0] < 0.0, "{r:?}");
        e.set_adb(false);
        assert!(levels(&e).iter().flatten().all(|&v| v == 1.0));
        e.frame(0.0).unwrap();
        let mut plain = Engine::new(&ctx, opts("country-road.toml")).unwrap();
        plain.set_adb(true);
        assert!(!plain.adb_on());
        assert!(
            plain
                .adb_message
                .as_deref()
                .unwrap_or("")
                .contains("adaptive"),
            "{:?}",
            plain.adb_message
        );
    }
}
