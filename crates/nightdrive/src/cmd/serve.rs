//! `nightdrive serve`: render a scene in real time, driven by a simulator over UDP
//! (`docs/sim-protocol.md`), on one view or on CAVE walls (`--walls`).
//!
//! Arguments, printing and the summary live here; the serve loop is `sim-link`'s, the scene
//! adapter and the frame sinks (GPU views and walls, or the probe-point stand-in) are
//! `live-scene`'s, and `--window` shows the frames through the viewer's windows.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use anyhow::{Context, bail};
use live_scene::LiveError;
use live_scene::sim::{GpuSink, ProbeSink, SimRig, SinkOptions};
use sim_link::cave::Cave;
use sim_link::receiver::{ReceiverConfig, Staleness};
use sim_link::server::{
    self, FrameSink, ServeEvent, ServeLoop, ServeOptions, Server, ServerConfig,
};

use crate::cmd::util::ImageSize;

/// Longest `--duration-s`, s (100 days).
const MAX_DURATION_S: f64 = 8.64e6;
/// The `--fps` range, frames/s: at the slowest one frame in about 17 minutes, so that the frame
/// interval 1 / fps stays a finite duration.
const MIN_FPS: f64 = 1e-3;
const MAX_FPS: f64 = 1e3;

/// Which renderer `serve` uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Renderer {
    /// The GPU if an adapter exists, else the probe stand-in
    Auto,
    /// The GPU renderer (an error without an adapter)
    Gpu,
    /// Illuminance at road probe points, no image
    Probe,
}

#[derive(clap::Args)]
pub struct Args {
    /// Scene file (TOML, docs/scene-format.md)
    pub scene: PathBuf,
    /// UDP address to listen on (loopback by default)
    #[arg(long, default_value = "127.0.0.1:47800")]
    pub listen: SocketAddr,
    /// Render off-screen (the default; no display needed)
    #[arg(long, conflicts_with = "window")]
    pub headless: bool,
    /// Show the frames in a window (one per `window` wall with --walls; `images` walls are
    /// written as in headless mode). Esc or closing a window ends serve
    #[arg(long)]
    pub window: bool,
    /// With --window --walls: open `window` walls as ordinary windows instead of full screen on
    /// their monitor
    #[arg(long, requires = "window")]
    pub windowed: bool,
    /// With --window: save what the first window shows as PNG when serve ends, or after every
    /// frame when FILE contains `{frame}` (the zero-padded frame index of the frame acks)
    #[arg(long, value_name = "FILE", requires = "window")]
    pub screenshot: Option<PathBuf>,
    /// CAVE walls file (examples/cave/): one off-axis view per wall from the tracked eye
    #[arg(long, value_name = "CAVE.toml")]
    pub walls: Option<PathBuf>,
    /// Record every datagram received (good or bad) to FILE
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Stop recording (with a warning) when the recording reaches this size, MiB
    #[arg(
        long,
        value_name = "MIB",
        default_value_t = 1024.0,
        allow_negative_numbers = true
    )]
    pub record_max_mb: f64,
    /// Renderer
    #[arg(long, value_enum, default_value_t = Renderer::Auto)]
    pub renderer: Renderer,
    /// Free-running frame rate in frames/s, 0.001 to 1000; without it frames are rendered on
    /// frame requests (lock-step)
    #[arg(long, allow_negative_numbers = true)]
    pub fps: Option<f64>,
    /// Warn when no good packet arrived for this long (ms)
    #[arg(long, default_value_t = 500)]
    pub stale_ms: u64,
    /// Move vehicles along their heading by speed between pose packets
    #[arg(long)]
    pub extrapolate: bool,
    /// Scene vehicle the simulator's own vehicle (id 0) drives (default: "ego", else the first)
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Scene view to render without --walls (default: the first view riding on the own vehicle);
    /// checked against the scene for every renderer
    #[arg(long, conflicts_with = "walls")]
    pub view: Option<String>,
    /// Image size without --walls, WIDTHxHEIGHT
    #[arg(long, default_value = "640x360", conflicts_with = "walls")]
    pub size: ImageSize,
    /// Scale every wall's resolution by this factor (headless previews of a large CAVE)
    #[arg(
        long,
        default_value_t = 1.0,
        allow_negative_numbers = true,
        requires = "walls"
    )]
    pub wall_scale: f64,
    /// Write each frame of walls whose output is `images` (PNG)
    #[arg(long)]
    pub save_frames: bool,
    /// Stop after this many frames
    #[arg(long, visible_alias = "frames")]
    pub max_frames: Option<u64>,
    /// Stop after this many seconds
    #[arg(long, allow_negative_numbers = true)]
    pub duration_s: Option<f64>,
    /// Write the final counters and latency statistics as JSON to FILE
    #[arg(long, value_name = "FILE")]
    pub stats_json: Option<PathBuf>,
    /// Print only warnings and the summary
    #[arg(long)]
    pub quiet: bool,
    /// Run the glare-free high beam (docs/adb.md, default law settings) every frame on the own
    /// vehicle's adaptive lamps: on the simulator's detection list once one arrived, else on the
    /// scene's other vehicles (their eyes, lamps and rear lamps) as posed
    #[arg(long)]
    pub adb: bool,
    /// With --adb: the own vehicle's speed for the law's speed gate until a pose packet gives
    /// one, km/h (0 … 300; the gate lets the adaptive beam on from 32 km/h)
    #[arg(
        long,
        value_name = "KMH",
        default_value_t = 80.0,
        allow_negative_numbers = true,
        requires = "adb"
    )]
    pub adb_speed_kmh: f64,
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    run_with_stop(args, Some(stop_on_signals()))
}

/// A stop flag set by SIGINT or SIGTERM (Ctrl-C, `kill`), so serve ends like on Esc or
/// `--duration-s`: summary, `--stats-json`, exit 0. The handler only sets an atomic; a small thread
/// hands it to the serve loop's flag.
fn stop_on_signals() -> Arc<AtomicBool> {
    let stop = Arc::new(AtomicBool::new(false));
    #[cfg(unix)]
    {
        use std::sync::atomic::Ordering;
        static SIGNALLED: AtomicBool = AtomicBool::new(false);
        extern "C" fn on_signal(_: libc::c_int) {
            SIGNALLED.store(true, Ordering::Relaxed);
        }
        // SAFETY: the handler is async-signal-safe (one atomic store).
        unsafe {
            let handler = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            libc::signal(libc::SIGINT, handler);
            libc::signal(libc::SIGTERM, handler);
        }
        let flag = stop.clone();
        std::thread::spawn(move || {
            while !SIGNALLED.load(Ordering::Relaxed) {
                std::thread::sleep(Duration::from_millis(20));
            }
            flag.store(true, Ordering::Relaxed);
        });
    }
    stop
}

/// [`run`] with an external stop flag (tests, embedding).
pub fn run_with_stop(args: Args, stop: Option<Arc<AtomicBool>>) -> anyhow::Result<ExitCode> {
    if args.window && args.renderer == Renderer::Probe {
        bail!("--window needs the GPU renderer (--renderer auto or gpu), not the probe stand-in");
    }
    if let Some(fps) = args.fps
        && !(fps.is_finite() && (MIN_FPS..=MAX_FPS).contains(&fps))
    {
        bail!("--fps {fps}: expected a rate in [{MIN_FPS}, {MAX_FPS}] frames/s");
    }
    if let Some(s) = args.duration_s
        && !(s.is_finite() && s > 0.0 && s <= MAX_DURATION_S)
    {
        bail!("--duration-s {s}: expected 0 < seconds ≤ {MAX_DURATION_S} (100 days)");
    }
    if !(args.record_max_mb.is_finite() && args.record_max_mb > 0.0) {
        bail!(
            "--record-max-mb {}: expected a size > 0",
            args.record_max_mb
        );
    }
    if !(args.wall_scale.is_finite() && args.wall_scale > 0.0 && args.wall_scale <= 4.0) {
        bail!(
            "--wall-scale {}: expected a factor in (0, 4]",
            args.wall_scale
        );
    }
    let scene = scene::load(&args.scene).map_err(|e| anyhow::anyhow!("{e}"))?;
    // Every renderer refuses a view the scene lacks (the probe stand-in renders none, but a
    // misspelt name is still a mistake), before any GPU start-up.
    if let Some(name) = &args.view
        && !scene.views.iter().any(|v| &v.name == name)
    {
        return Err(LiveError::UnknownView {
            name: name.clone(),
            known: scene.views.iter().map(|v| v.name.clone()).collect(),
        }
        .into());
    }
    let mut inputs = scene.files.clone();
    inputs.push(args.scene.clone());
    inputs.extend(args.walls.clone());
    user_files::refuse_inputs(
        [&args.record, &args.stats_json, &args.screenshot]
            .into_iter()
            .flatten()
            .map(PathBuf::as_path),
        &inputs,
    )?;
    let mut cave = match &args.walls {
        Some(p) => Some(Cave::load(p).map_err(|e| anyhow::anyhow!("{e}"))?),
        None => None,
    };
    if let Some(c) = cave.as_mut() {
        for w in &mut c.walls {
            w.resolution = w
                .resolution
                .map(|n| ((n as f64 * args.wall_scale).round() as u32).max(1));
        }
    }
    let mut rig = SimRig::new(scene, args.vehicle.as_deref())?;
    if args.adb {
        if !(args.adb_speed_kmh.is_finite() && (0.0..=300.0).contains(&args.adb_speed_kmh)) {
            bail!(
                "--adb-speed-kmh {}: expected a speed from 0 to 300 km/h",
                args.adb_speed_kmh
            );
        }
        let n = rig
            .enable_adb(
                live_scene::sim::adb::LawConfig::default(),
                args.adb_speed_kmh,
                std::time::Instant::now(),
            )
            .map_err(|e| anyhow::anyhow!("--adb: {e}"))?;
        let own = &rig.live().scene().vehicles[rig.own()].name;
        if n == 0 {
            bail!(
                "--adb: vehicle `{own}` has no adaptive (matrix or pixel) lamp for the law to drive"
            );
        }
        if !args.quiet {
            eprintln!("adb: the glare-free high beam drives {n} lamps of `{own}`");
        }
    }
    let own_pose = rig.own_scene_pose();
    // The window's sink needs the window's device: it is made once the window is open.
    let (mut sink, window_rig): (Option<Box<dyn FrameSink>>, _) = if args.window {
        (None, Some(rig))
    } else {
        (Some(make_sink(&args, rig, cave.as_ref())?), None)
    };

    let config = ServerConfig {
        receiver: ReceiverConfig {
            stale_after: Duration::from_millis(args.stale_ms.max(1)),
            extrapolate: args.extrapolate,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut server = Server::bind(args.listen, config)
        .with_context(|| format!("cannot listen on {}", args.listen))?;
    if let Some(path) = &args.record {
        let max = (args.record_max_mb * 1024.0 * 1024.0) as u64;
        let rec = sim_link::record::Recorder::create(path, max)
            .with_context(|| format!("cannot create recording {}", path.display()))?;
        server.set_recorder(rec);
    }
    server.set_default_pose(own_pose);
    let addr = server.local_addr()?;
    eprintln!(
        "nightdrive serve: listening on {addr} ({}; receive buffer {} B){}",
        if args.fps.is_some() {
            "free-running"
        } else {
            "lock-step: frames on frame_request"
        },
        server.recv_buffer_bytes(),
        cave.as_ref()
            .map_or(String::new(), |c| format!(", {} CAVE walls", c.walls.len()))
    );
    let options = ServeOptions {
        frame_interval: args.fps.map(|f| Duration::from_secs_f64(1.0 / f)),
        max_frames: args.max_frames,
        max_duration: args.duration_s.map(Duration::from_secs_f64),
        stop,
    };
    let mut events = EventLog::new(args.quiet);
    match (sink.as_mut(), window_rig) {
        (Some(sink), _) => server::serve(
            &mut server,
            sink.as_mut(),
            cave.as_ref(),
            &options,
            &mut |e| events.handle(e),
        )
        .context("serve loop")?,
        (None, rig) => {
            let opts = viewer::serve_window::ServeWindowOptions {
                sink: sink_options(&args),
                windowed: args.windowed,
                screenshot: args.screenshot.clone(),
                lockstep: args.fps.is_none(),
            };
            let report = viewer::serve_window::run(
                &opts,
                rig.context("the scene for the window")?,
                cave.as_ref(),
                &mut server,
                ServeLoop::new(options),
                &mut |e| events.handle(e),
                &mut |notice| eprintln!("{notice}"),
            )?;
            if report.frames > 0 {
                let n = report.frames as f64;
                eprintln!(
                    "window: {} frames; per frame: render + read-back {:.1} ms, upload + overlay + present {:.1} ms (CPU wall, mean)",
                    report.frames,
                    1e3 * report.render_s / n,
                    1e3 * report.present_s / n
                );
            }
        }
    }

    let summary = summary_json(&server, sink.as_ref().map(|s| s.counts()));
    eprintln!("{}", summary_text(&server, args.window));
    if let Some(path) = &args.stats_json {
        let text = serde_json::to_string_pretty(&summary)? + "\n";
        crate::cmd::util::write_outputs(&[(path, text.as_bytes())], &inputs)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Prints what the serve loop reports (staleness changes, the first frame errors); shared by the
/// headless loop and the window.
struct EventLog {
    quiet: bool,
    sink_errors: u64,
}

impl EventLog {
    fn new(quiet: bool) -> Self {
        Self {
            quiet,
            sink_errors: 0,
        }
    }

    fn handle(&mut self, e: ServeEvent) {
        match e {
            ServeEvent::Staleness(Staleness::BecameStale { silent }) => {
                eprintln!(
                    "warning: no good packet for {} ms: holding the last good state",
                    silent.as_millis()
                )
            }
            ServeEvent::Staleness(Staleness::Recovered) => {
                if !self.quiet {
                    eprintln!("packets arrive again")
                }
            }
            ServeEvent::Frame(_) => {}
            ServeEvent::RateBehind {
                target_fps,
                achieved_fps,
            } => eprintln!(
                "warning: --fps {target_fps:.3} is not held: {achieved_fps:.1} frames/s over the \
                 last second (a frame takes longer than 1/fps)"
            ),
            ServeEvent::RecordingStopped { bytes } => eprintln!(
                "warning: the recording reached {bytes} bytes (--record-max-mb) and stopped; \
                 serve goes on without recording"
            ),
            ServeEvent::SinkError(msg) => {
                self.sink_errors += 1;
                if self.sink_errors <= 5 {
                    eprintln!("warning: frame failed: {msg}");
                }
            }
        }
    }
}

/// The closing summary; in window mode a frame is complete once presented.
fn summary_text(server: &Server, window: bool) -> String {
    let c = server.counters();
    let lat = |s: &server::LatencyStats| match (s.quantile_us(0.5), s.quantile_us(0.99)) {
        (Some(m), Some(p)) => format!("median {m} µs, p99 {p} µs (n = {})", s.count()),
        _ => "no samples".into(),
    };
    let dropped: Vec<String> = c
        .dropped
        .iter()
        .map(|(r, n)| format!("{} {n}", r.name()))
        .collect();
    format!(
        "packets: received {}, applied {}, dropped {}{}\nframes: {}; receipt → frame {}: state packets {}; frame requests {}",
        c.received,
        c.applied,
        c.dropped_total(),
        if dropped.is_empty() {
            String::new()
        } else {
            format!(" ({})", dropped.join(", "))
        },
        server.frames_rendered(),
        if window { "presented" } else { "complete" },
        lat(server.state_latency()),
        lat(server.request_latency()),
    )
}

/// The closing counters; `sink` is what the headless sink applied of adaptive commands and the
/// law (absent in window mode, whose sink lives in the viewer).
fn summary_json(server: &Server, sink: Option<server::SinkCounts>) -> serde_json::Value {
    let c = server.counters();
    let q = |s: &server::LatencyStats, p| s.quantile_us(p);
    let mut out = serde_json::json!({
        "received": c.received,
        "applied": c.applied,
        "applied_by_kind": c.applied_by_kind.iter().map(|(k, n)| (k.name().to_string(), serde_json::json!(n))).collect::<serde_json::Map<_, _>>(),
        "dropped": c.dropped.iter().map(|(r, n)| (r.name().to_string(), serde_json::json!(n))).collect::<serde_json::Map<_, _>>(),
        "dropped_by_class": c.dropped_by_class(),
        "pixel_frames_completed": c.pixel_frames_completed,
        "pixel_frames_abandoned": c.pixel_frames_abandoned,
        "frames": server.frames_rendered(),
        "sink_errors": server.sink_errors(),
        "latency_us": {
            "state_packet_to_frame": {"n": server.state_latency().count(), "median": q(server.state_latency(), 0.5), "p99": q(server.state_latency(), 0.99)},
            "frame_request_to_frame": {"n": server.request_latency().count(), "median": q(server.request_latency(), 0.5), "p99": q(server.request_latency(), 0.99)},
        },
    });
    if let (Some(k), Some(map)) = (sink, out.as_object_mut()) {
        map.insert("adaptive_applied".into(), k.adaptive_applied.into());
        map.insert("adaptive_refused".into(), k.adaptive_refused.into());
        map.insert("law_updates".into(), k.law_updates.into());
    }
    out
}

/// The frame sink `--renderer` asks for: the GPU views, or the probe-point stand-in (also when
/// `auto` finds no GPU device). Once a device is open, a sink it cannot make (a `--size` beyond
/// the adapter's limits, a wall too large) is an error, not a reason to fall back.
fn make_sink(args: &Args, rig: SimRig, cave: Option<&Cave>) -> anyhow::Result<Box<dyn FrameSink>> {
    if args.renderer != Renderer::Probe {
        match render_gpu::GpuContext::new() {
            Ok(ctx) => {
                return Ok(Box::new(GpuSink::new(
                    &ctx,
                    rig,
                    &sink_options(args),
                    cave,
                )?));
            }
            Err(e) if args.renderer == Renderer::Gpu => return Err(LiveError::from(e).into()),
            Err(e) => {
                eprintln!("note: no GPU device ({e}); using the probe-point stand-in")
            }
        }
    }
    Ok(Box::new(ProbeSink::new(rig)))
}

fn sink_options(args: &Args) -> SinkOptions {
    SinkOptions {
        size: args.size.to_array(),
        view: args.view.clone(),
        save_frames: args.save_frames,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim_link::client::Client;
    use sim_link::protocol::{LampCommand, LampState, Message, VehiclePose};
    use std::sync::atomic::Ordering;

    fn scene_path() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes/country-road.toml")
    }

    fn args(listen: SocketAddr) -> Args {
        Args {
            scene: scene_path(),
            listen,
            headless: true,
            window: false,
            windowed: false,
            screenshot: None,
            walls: None,
            record: None,
            renderer: Renderer::Probe,
            fps: None,
            stale_ms: 500,
            extrapolate: false,
            vehicle: None,
            view: None,
            size: "64x36".parse().unwrap(),
            record_max_mb: 1024.0,
            wall_scale: 1.0,
            save_frames: false,
            max_frames: None,
            duration_s: Some(60.0),
            stats_json: None,
            quiet: true,
            adb: false,
            adb_speed_kmh: 80.0,
        }
    }

    /// `serve` checks --view against the scene for every renderer, the probe stand-in included,
    /// before it binds or starts a GPU; --view, --size and --wall-scale that would be ignored
    /// (with or without --walls) are refused by the parser.
    #[test]
    fn serve_refuses_options_it_would_ignore() {
        for renderer in [Renderer::Probe, Renderer::Auto, Renderer::Gpu] {
            let mut a = args(free_addr());
            a.renderer = renderer;
            a.view = Some("bonnet-cam".into());
            let e = run_with_stop(a, None).unwrap_err().to_string();
            assert!(
                e.contains("no view \"bonnet-cam\"") && e.contains("\"driver\""),
                "{renderer:?}: {e}"
            );
        }
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            args: Args,
        }
        use clap::Parser;
        let scene = scene_path().display().to_string();
        let walls = "examples/cave/three-wall.toml";
        for extra in [
            &["--walls", walls, "--view", "driver"][..],
            &["--walls", walls, "--size", "64x36"],
            &["--wall-scale", "0.5"],
        ] {
            let argv = ["serve", scene.as_str()]
                .into_iter()
                .chain(extra.iter().copied());
            assert!(Cli::try_parse_from(argv).is_err(), "{extra:?} accepted");
        }
        for fine in [
            &["--walls", walls][..],
            &["--view", "driver", "--size", "64x36"],
        ] {
            let argv = ["serve", scene.as_str()]
                .into_iter()
                .chain(fine.iter().copied());
            assert!(Cli::try_parse_from(argv).is_ok(), "{fine:?} refused");
        }
    }

    /// A JSON-lines script is checked line by line and sent; the server applies each message.
    #[test]
    fn drive_replay_sends_json_lines() {
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("drive.jsonl");
        std::fs::write(
            &script,
            "# a scripted drive\n\
             {\"v\":1,\"seq\":0,\"reset\":true,\"type\":\"vehicle_pose\",\"vehicle\":0,\"position_m\":[30.0,-1.75,0.0],\"yaw_deg\":0.0,\"pitch_deg\":0.0,\"roll_deg\":0.0,\"speed_mps\":10.0,\"steering_deg\":0.0}\n\
             {\"v\":1,\"seq\":0,\"t_us\":1000,\"type\":\"lamp_state\",\"vehicle\":0,\"lamps\":[{\"index\":0,\"on\":false,\"dim\":1.0,\"aim_yaw_deg\":0.0,\"aim_pitch_deg\":0.0,\"segment_mask\":1}]}\n",
        )
        .unwrap();
        let addr = free_addr();
        let mut a = args(addr);
        a.stats_json = Some(dir.path().join("stats.json"));
        let stop = Arc::new(AtomicBool::new(false));
        let s2 = stop.clone();
        let server = std::thread::spawn(move || {
            run_with_stop(a, Some(s2))
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        wait_until_serving(addr);
        let replay = |path: PathBuf| {
            crate::cmd::drive_replay::run(crate::cmd::drive_replay::Args {
                trajectory: path,
                to: addr,
                speed: 1.0,
                lockstep: false,
                lamps: 4,
                json: false,
                ack_timeout_ms: 1000,
            })
        };
        replay(script.clone()).unwrap();
        let bad = dir.path().join("bad.jsonl");
        std::fs::write(&bad, "{\"v\":1,\"seq\":0,\"type\":\"frame_request\",\"request_id\":1}\n{\"v\":1,\"seq\":1,\"type\":\"lamp_state\"}\n").unwrap();
        let e = replay(bad).unwrap_err().to_string();
        assert!(e.contains("bad.jsonl:2:1:"), "{e}");
        std::thread::sleep(Duration::from_millis(300));
        stop.store(true, Ordering::Relaxed);
        server.join().unwrap().unwrap();
        let stats: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("stats.json")).unwrap())
                .unwrap();
        assert_eq!(stats["applied_by_kind"]["vehicle_pose"], 1);
        assert_eq!(stats["applied_by_kind"]["lamp_state"], 1);
    }

    /// Version 2 through serve: segment levels, a pixel frame and a detection list sent as JSON
    /// lines are applied (the levels to a matrix lamp; the pixel frame, meant for a low beam, is
    /// refused), and with --adb the law runs every frame; --stats-json counts them all.
    #[test]
    fn serve_applies_version_2_and_runs_the_law() {
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("adb.jsonl");
        let levels = vec!["0.0"; 84].join(",");
        std::fs::write(
            &script,
            format!(
                "{{\"v\":1,\"seq\":0,\"reset\":true,\"type\":\"vehicle_pose\",\"vehicle\":0,\"position_m\":[20.0,-1.75,0.0],\"yaw_deg\":0.0,\"pitch_deg\":0.0,\"roll_deg\":0.0,\"speed_mps\":25.0,\"steering_deg\":0.0}}\n\
                 {{\"v\":2,\"seq\":0,\"type\":\"segment_levels\",\"vehicle\":0,\"lamp\":3,\"levels\":[{levels}]}}\n\
                 {{\"v\":2,\"seq\":0,\"type\":\"pixel_chunk\",\"vehicle\":0,\"lamp\":0,\"encoding\":0,\"frame_id\":3,\"width\":4,\"height\":2,\"chunk_px\":8,\"chunk_index\":0,\"chunk_count\":1,\"data\":\"/////wAA//8=\"}}\n\
                 {{\"v\":2,\"seq\":0,\"type\":\"detections\",\"frame\":\"vehicle\",\"age_us\":0,\"points\":[{{\"id\":1,\"position_m\":[100.0,3.5,1.2]}}]}}\n"
            ),
        )
        .unwrap();
        let addr = free_addr();
        let mut a = args(addr);
        a.scene = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/scenes/adb-oncoming.toml");
        a.adb = true;
        a.stats_json = Some(dir.path().join("stats.json"));
        let stop = Arc::new(AtomicBool::new(false));
        let s2 = stop.clone();
        let server = std::thread::spawn(move || {
            run_with_stop(a, Some(s2))
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        wait_until_serving(addr);
        crate::cmd::drive_replay::run(crate::cmd::drive_replay::Args {
            trajectory: script,
            to: addr,
            speed: 1.0,
            lockstep: false,
            lamps: 4,
            json: false,
            ack_timeout_ms: 1000,
        })
        .unwrap();
        std::thread::sleep(Duration::from_millis(200));
        let mut c = Client::connect(addr).unwrap();
        assert!(c.request_frame(Duration::from_secs(5)).unwrap().is_some());
        stop.store(true, Ordering::Relaxed);
        server.join().unwrap().unwrap();
        let stats: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("stats.json")).unwrap())
                .unwrap();
        for kind in ["segment_levels", "pixel_chunk", "detections"] {
            assert_eq!(stats["applied_by_kind"][kind], 1, "{kind}: {stats}");
        }
        assert_eq!(stats["pixel_frames_completed"], 1, "{stats}");
        assert_eq!(stats["pixel_frames_abandoned"], 0);
        assert_eq!(stats["adaptive_applied"], 1, "{stats}");
        assert_eq!(stats["adaptive_refused"], 1, "{stats}");
        let frames = stats["frames"].as_u64().unwrap();
        assert!(frames >= 2);
        assert_eq!(
            stats["law_updates"], frames,
            "one law update a frame: {stats}"
        );
        assert_eq!(stats["dropped"], serde_json::json!({}), "{stats}");
    }

    /// --adb needs an adaptive lamp on the own vehicle, and a speed in range.
    #[test]
    fn serve_adb_is_refused_without_an_adaptive_lamp() {
        let mut a = args(free_addr());
        a.adb = true;
        let e = run_with_stop(a, None).unwrap_err().to_string();
        assert!(e.contains("--adb") && e.contains("ego"), "{e}");
        let mut a = args(free_addr());
        a.adb = true;
        a.adb_speed_kmh = f64::NAN;
        let e = run_with_stop(a, None).unwrap_err().to_string();
        assert!(e.contains("--adb-speed-kmh"), "{e}");
    }

    fn free_addr() -> SocketAddr {
        // Bind, read the port, release (the server binds it right after).
        let port = std::net::UdpSocket::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        format!("127.0.0.1:{port}").parse().unwrap()
    }

    fn wait_until_serving(addr: SocketAddr) {
        let mut c = Client::connect(addr).unwrap();
        for _ in 0..100 {
            if c.request_frame(Duration::from_millis(200))
                .unwrap()
                .is_some()
            {
                return;
            }
        }
        panic!("server on {addr} does not answer");
    }

    /// drive-replay sends the example drive in lock-step; its recording, replayed to a second
    /// server, gives that server the same counters.
    #[test]
    fn drive_replay_and_recording_replay() {
        let dir = tempfile::tempdir().unwrap();
        let trajectory = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/cave/straight-drive.csv");
        let mut stats = Vec::new();
        let mut input = trajectory.clone();
        for round in 0..2 {
            let addr = free_addr();
            let mut a = args(addr);
            a.record = Some(dir.path().join(format!("rec{round}.ndrec")));
            a.stats_json = Some(dir.path().join(format!("stats{round}.json")));
            let stop = Arc::new(AtomicBool::new(false));
            let s2 = stop.clone();
            let server = std::thread::spawn(move || {
                run_with_stop(a, Some(s2))
                    .map(|_| ())
                    .map_err(|e| e.to_string())
            });
            if round == 0 {
                wait_until_serving(addr);
            } else {
                std::thread::sleep(Duration::from_millis(300)); // the recording starts with the probe requests
            }
            let code = crate::cmd::drive_replay::run(crate::cmd::drive_replay::Args {
                trajectory: input.clone(),
                to: addr,
                speed: 1000.0,
                lockstep: round == 0,
                lamps: 4,
                json: false,
                ack_timeout_ms: 5000,
            })
            .unwrap();
            assert_eq!(code, ExitCode::SUCCESS);
            // Let the server drain what was sent without acks, then stop it.
            std::thread::sleep(Duration::from_millis(300));
            stop.store(true, Ordering::Relaxed);
            server.join().unwrap().unwrap();
            let text =
                std::fs::read_to_string(dir.path().join(format!("stats{round}.json"))).unwrap();
            stats.push(serde_json::from_str::<serde_json::Value>(&text).unwrap());
            input = dir.path().join("rec0.ndrec");
        }
        // 61 rows: a pose and a lamp state each, and a frame request in lock-step.
        assert_eq!(stats[0]["applied_by_kind"]["vehicle_pose"], 61);
        assert_eq!(stats[0]["applied_by_kind"]["lamp_state"], 61);
        for key in ["received", "applied", "applied_by_kind", "dropped"] {
            assert_eq!(stats[0][key], stats[1][key], "{key}");
        }
    }

    /// The subcommand end to end on loopback, in-process: packets in, acks out, a recording
    /// and a stats file written, counters as sent.
    #[test]
    fn serve_subcommand_on_loopback() {
        let dir = tempfile::tempdir().unwrap();
        // Find a free port: bind, read it, release (the server binds it right after).
        let port = std::net::UdpSocket::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let addr: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
        let mut a = args(addr);
        a.record = Some(dir.path().join("rec.ndrec"));
        a.stats_json = Some(dir.path().join("stats.json"));
        let stop = Arc::new(AtomicBool::new(false));
        let s2 = stop.clone();
        let server = std::thread::spawn(move || {
            run_with_stop(a, Some(s2))
                .map(|_| ())
                .map_err(|e| e.to_string())
        });
        let mut c = Client::connect(addr).unwrap();
        let mut first = None;
        // The server may still be loading the scene: retry the first request for a while.
        for _ in 0..100 {
            if let Some(ack) = c.request_frame(Duration::from_millis(200)).unwrap() {
                first = Some(ack);
                break;
            }
        }
        let first = first.expect("the server answers");
        c.send(&Message::LampState(LampState {
            vehicle: 0,
            lamps: (0..8)
                .map(|index| LampCommand {
                    index,
                    on: false,
                    dim: 1.0,
                    aim_yaw_deg: 0.0,
                    aim_pitch_deg: 0.0,
                    segment_mask: u64::MAX,
                })
                .collect(),
        }))
        .unwrap();
        let dark = c
            .request_frame(Duration::from_secs(10))
            .unwrap()
            .expect("ack");
        assert_ne!(
            dark.checksum, first.checksum,
            "switching the lamps off changes the frame"
        );
        c.send_raw(b"garbage!").unwrap();
        c.send(&Message::VehiclePose(VehiclePose {
            vehicle: 0,
            position_m: [50.0, -1.75, 0.0],
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            roll_deg: 0.0,
            speed_mps: 20.0,
            steering_deg: 0.0,
        }))
        .unwrap();
        let last = c
            .request_frame(Duration::from_secs(10))
            .unwrap()
            .expect("ack");
        assert_eq!(last.dropped_count, 1);
        stop.store(true, Ordering::Relaxed);
        server.join().unwrap().unwrap();
        let stats: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.path().join("stats.json")).unwrap())
                .unwrap();
        assert_eq!(stats["dropped"]["bad_magic"], 1);
        assert_eq!(
            stats["received"].as_u64().unwrap(),
            stats["applied"].as_u64().unwrap() + 1
        );
        let rec = sim_link::record::read_recording(&dir.path().join("rec.ndrec")).unwrap();
        assert_eq!(rec.len() as u64, stats["received"].as_u64().unwrap());
        assert!(rec.iter().any(|d| d.bytes == b"garbage!"));
    }
}
