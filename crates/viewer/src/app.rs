//! The window: winit event loop, wgpu surface, egui (panel + the rendered image), keys.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use anyhow::{Context, anyhow};
use render_gpu::GpuContext;
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use crate::engine::{CameraMode, Engine, EngineOptions};
use crate::panel;
use crate::window::{self, EguiWindow, ImageTexture, WindowSurface};

/// What `nightdrive view` was asked for.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    pub engine: EngineOptions,
    /// Save the displayed image here after `frames` frames, then exit.
    pub screenshot: Option<PathBuf>,
    pub frames: u32,
    /// Render without a window (no X11/Wayland needed); requires `screenshot`.
    pub offscreen: bool,
}

/// Runs the viewer until the window closes (or the scripted screenshot is saved). Notices for the
/// user (the adapter, a fallback to off-screen rendering, the saved screenshot) go to `notice`.
pub fn run(opts: ViewerOptions, notice: &mut dyn FnMut(&str)) -> anyhow::Result<()> {
    if opts.offscreen {
        return run_offscreen(&opts, notice);
    }
    let event_loop = match EventLoop::new() {
        Ok(el) => el,
        Err(e) if opts.screenshot.is_some() => {
            notice(&format!(
                "warning: no window system ({e}); rendering offscreen for the screenshot"
            ));
            return run_offscreen(&opts, notice);
        }
        Err(e) => {
            return Err(anyhow!(
                "cannot open a window ({e}); is DISPLAY or WAYLAND_DISPLAY set? (rendering a \
                 screenshot off-screen needs neither)"
            ));
        }
    };
    let mut app = App {
        opts,
        notice,
        state: None,
        error: None,
        exit_offscreen: false,
    };
    event_loop.run_app(&mut app).context("window event loop")?;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if app.exit_offscreen {
        return run_offscreen(&app.opts, app.notice);
    }
    Ok(())
}

/// Renders `frames` frames without a window and saves the screenshot (the X11-free path).
pub fn run_offscreen(opts: &ViewerOptions, notice: &mut dyn FnMut(&str)) -> anyhow::Result<()> {
    let path = opts
        .screenshot
        .as_ref()
        .context("rendering off-screen needs a screenshot file to write")?;
    let ctx = GpuContext::new()?;
    let mut engine = Engine::new(&ctx, opts.engine.clone())?;
    notice(&format!("viewer (offscreen): {}", ctx.adapter_name));
    let t0 = Instant::now();
    for _ in 0..opts.frames.max(1) {
        engine.frame(1.0 / 30.0)?;
    }
    let fps = opts.frames.max(1) as f64 / t0.elapsed().as_secs_f64();
    engine.save_png(path)?;
    notice(&format!(
        "saved {} after {} frames ({fps:.1} frames/s)",
        path.display(),
        engine.frames
    ));
    Ok(())
}

struct Gfx {
    win: EguiWindow,
    ctx: GpuContext,
    image: ImageTexture,
    legend: Option<(egui::TextureHandle, crate::engine::DisplayControls)>,
    engine: Engine,
    keys: std::collections::HashSet<KeyCode>,
    last_frame: Instant,
    fps: f64,
    fps_frames: u32,
    fps_since: Instant,
    started: Instant,
    shot_request: bool,
    message: Option<String>,
}

struct App<'a> {
    notice: &'a mut dyn FnMut(&str),
    opts: ViewerOptions,
    state: Option<Gfx>,
    error: Option<anyhow::Error>,
    /// The window opened but its surface did not: finish the screenshot offscreen.
    exit_offscreen: bool,
}

impl App<'_> {
    fn init(&mut self, el: &ActiveEventLoop) -> anyhow::Result<Gfx> {
        let [w, h] = self.opts.engine.size;
        let attrs = Window::default_attributes()
            .with_title(format!(
                "nightdrive view — {}",
                self.opts.engine.scene_path.display()
            ))
            .with_inner_size(winit::dpi::PhysicalSize::new(w + 360, h.max(600)));
        let window = Arc::new(el.create_window(attrs).context("creating the window")?);
        let instance = window::new_instance(el);
        let surface = window::create_surface(&instance, &window)?;
        let ctx = window::open_context(&instance, Some(&surface))?;
        let present_mode = if self.opts.screenshot.is_some() {
            wgpu::PresentMode::AutoNoVsync
        } else {
            wgpu::PresentMode::AutoVsync
        };
        let surface = WindowSurface::new(window, surface, &ctx, present_mode, false)?;
        let engine = Engine::new(&ctx, self.opts.engine.clone())?;
        (self.notice)(&format!(
            "viewer: {} ({:?}, surface {:?})",
            ctx.adapter_name, present_mode, surface.config.format
        ));
        let mut win = EguiWindow::new(&ctx, surface);
        let image = ImageTexture::new(&ctx.device, &mut win.egui_renderer, engine.size());
        Ok(Gfx {
            win,
            ctx,
            image,
            legend: None,
            engine,
            keys: Default::default(),
            last_frame: Instant::now(),
            fps: 0.0,
            fps_frames: 0,
            fps_since: Instant::now(),
            started: Instant::now(),
            shot_request: false,
            message: None,
        })
    }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match self.init(el) {
            Ok(s) => {
                s.win.window().request_redraw();
                self.state = Some(s);
            }
            Err(e) => {
                if self.opts.screenshot.is_some() {
                    (self.notice)(&format!(
                        "warning: {e:#}; rendering offscreen for the screenshot instead"
                    ));
                    self.exit_offscreen = true;
                } else {
                    self.error = Some(e);
                }
                el.exit();
            }
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(g) = self.state.as_mut() else {
            return;
        };
        let consumed = g.win.on_window_event(&event);
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Resized(size) => {
                g.win.surface.resize(&g.ctx.device, size);
                g.win.window().request_redraw();
            }
            WindowEvent::KeyboardInput { event, .. } => {
                if let PhysicalKey::Code(code) = event.physical_key {
                    let down = event.state == ElementState::Pressed;
                    if down {
                        g.keys.insert(code);
                    } else {
                        g.keys.remove(&code);
                    }
                    if down && !event.repeat && !g.win.egui_ctx.egui_wants_keyboard_input() {
                        let e = &mut g.engine;
                        match code {
                            KeyCode::Digit1 => e.mode = CameraMode::Driver,
                            KeyCode::Digit2 => e.mode = CameraMode::BirdsEye,
                            KeyCode::Digit3 => e.mode = CameraMode::Chase,
                            KeyCode::Digit4 => e.mode = CameraMode::Screen25m,
                            KeyCode::Digit5 => e.mode = CameraMode::FreeFly,
                            KeyCode::Space => e.drive.auto = !e.drive.auto,
                            KeyCode::KeyB => {
                                let on = !e.adb_on();
                                e.set_adb(on);
                            }
                            KeyCode::F12 => g.shot_request = true,
                            KeyCode::Escape => el.exit(),
                            _ => {}
                        }
                    }
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(el) {
                    self.error = Some(e);
                    el.exit();
                }
            }
            _ => {
                let _ = consumed;
            }
        }
    }

    fn about_to_wait(&mut self, el: &ActiveEventLoop) {
        if let Some(g) = &self.state {
            if g.win.surface.is_minimized() {
                // Nothing to draw at size 0: poll again shortly instead of spinning.
                el.set_control_flow(ControlFlow::WaitUntil(
                    Instant::now() + std::time::Duration::from_millis(100),
                ));
            } else {
                el.set_control_flow(ControlFlow::Poll);
                g.win.window().request_redraw();
            }
        }
    }
}

impl App<'_> {
    fn redraw(&mut self, el: &ActiveEventLoop) -> anyhow::Result<()> {
        let Some(g) = self.state.as_mut() else {
            return Ok(());
        };
        if g.win.surface.is_minimized() {
            return Ok(());
        }
        let now = Instant::now();
        let dt = (now - g.last_frame).as_secs_f64();
        g.last_frame = now;
        // Frames per second over the last second or more (the first readout after one second).
        g.fps_frames += 1;
        let span = (now - g.fps_since).as_secs_f64();
        if span >= 1.0 {
            g.fps = g.fps_frames as f64 / span;
            g.fps_frames = 0;
            g.fps_since = now;
        }
        apply_keys(g, dt);
        g.engine.poll_reload(&g.ctx);
        let img = g.engine.frame(dt)?;
        g.image.upload(&g.ctx.queue, &img.display_rgba8);
        // egui frame: side panel and the image.
        let mut actions = panel::Actions::default();
        {
            let gref = &mut *g;
            let engine = &mut gref.engine;
            let legend = &mut gref.legend;
            let image_id = gref.image.id;
            let fps = gref.fps;
            let message = gref.message.clone();
            gref.win.draw(
                &gref.ctx,
                |ui| {
                    panel::ui(
                        ui,
                        engine,
                        legend,
                        image_id,
                        fps,
                        message.as_deref(),
                        &mut actions,
                    );
                },
                false,
            )?;
        }
        if actions.rebuild
            && let Err(e) = g.engine.rebuild(&g.ctx)
        {
            g.message = Some(format!("could not rebuild the renderer: {e:#}"));
        }
        if actions.screenshot {
            g.shot_request = true;
        }
        // Screenshots: F12 / panel button, or the scripted one.
        if g.shot_request {
            g.shot_request = false;
            let path = PathBuf::from(format!("nightdrive-{:06}.png", g.engine.frames));
            g.message = Some(match g.engine.save_png(&path) {
                Ok(()) => format!("saved {}", path.display()),
                Err(e) => format!("{e:#}"),
            });
        }
        if let Some(path) = &self.opts.screenshot
            && g.engine.frames >= self.opts.frames.max(1) as u64
        {
            g.engine.save_png(path)?;
            (self.notice)(&format!(
                "saved {} after {} frames ({:.1} frames/s since the window opened, last frame {:.1} ms render+readback)",
                path.display(),
                g.engine.frames,
                g.engine.frames as f64 / g.started.elapsed().as_secs_f64(),
                g.engine.cpu_frame_ms
            ));
            el.exit();
        }
        Ok(())
    }
}

/// Held keys → driving input (W/S or ↑/↓ throttle/brake, A/D or ←/→ steer), or free-fly moves.
fn apply_keys(g: &mut Gfx, dt: f64) {
    let k = |c: KeyCode| g.keys.contains(&c);
    let axis = |pos: bool, neg: bool| (pos as i32 - neg as i32) as f64;
    let e = &mut g.engine;
    if e.mode == CameraMode::FreeFly {
        let speed = if k(KeyCode::ShiftLeft) { 40.0 } else { 10.0 } * dt;
        e.fly(
            axis(k(KeyCode::KeyW), k(KeyCode::KeyS)) * speed,
            axis(k(KeyCode::KeyD), k(KeyCode::KeyA)) * speed,
            axis(k(KeyCode::KeyE), k(KeyCode::KeyQ)) * speed,
            axis(k(KeyCode::ArrowLeft), k(KeyCode::ArrowRight)) * dt,
            axis(k(KeyCode::ArrowUp), k(KeyCode::ArrowDown)) * dt,
        );
        e.input = Default::default();
    } else {
        e.input.throttle = axis(
            k(KeyCode::KeyW) || k(KeyCode::ArrowUp),
            k(KeyCode::KeyS) || k(KeyCode::ArrowDown),
        );
        e.input.steer = axis(
            k(KeyCode::KeyA) || k(KeyCode::ArrowLeft),
            k(KeyCode::KeyD) || k(KeyCode::ArrowRight),
        );
    }
}
