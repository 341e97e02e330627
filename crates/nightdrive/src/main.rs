//! `nightdrive` — the command-line front end. The only crate that prints to the terminal and
//! decides exit codes ([`exit`]): 0 success, 1 a check ran and failed, 2 bad input (message on
//! stderr), 70 an internal error — a panic is a bug, reported with where to report it.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd;
mod exit;

#[derive(Parser)]
#[command(
    name = "nightdrive",
    version,
    about = "Photometrically correct automotive headlamp simulation",
    long_about = "nightdrive reads measured lamp photometry (IES LM-63, EULUMDAT), mounts lamps on a \
                  vehicle and computes the lit night road in physical units (cd, lx, cd/m²)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Summarise a photometry file (IES or EULUMDAT)
    Info(cmd::info::Args),
    /// Candela at native angles (H,V for Types A/B; C,gamma for Type C)
    Sample(cmd::sample::Args),
    /// Illuminance in lux at a point on a surface from one lamp (no occlusion)
    Lux(cmd::lux::Args),
    /// Convert IES <-> EULUMDAT, or IES -> normalised LM-63-2019
    Convert(cmd::convert::Args),
    /// Write a synthetic automotive lamp (low-beam, high-beam, fog)
    Synth(cmd::synth::Args),
    /// Colour of a lamp from a CCT, chromaticity or spectrum
    Color(cmd::color::Args),
    /// Scene files: validate and summarise
    Scene(cmd::scene::Args),
    /// Render a view of a scene to PNG (and EXR with physical values)
    Render(cmd::render::Args),
    /// Illuminance with occlusion at the nodes of a grid on a plane
    Grid(cmd::grid::Args),
    /// Run the built-in verification cases against closed forms
    Validate(cmd::validate::Args),
    /// Check a lamp or a scene against a headlamp regulation's test points
    Check(cmd::check::Args),
    /// Measuring screen: cd or lx over H-V degrees, isolines, cut-off, test points (PNG/SVG/CSV)
    Screen(cmd::screen::Args),
    /// Bird's-eye road isolux from bare lamps: false colour, contours, lanes (PNG/SVG/CSV)
    Isolux(cmd::isolux::Args),
    /// Polar or cartesian intensity diagram: sections through the maximum (PNG/SVG)
    Plot(cmd::plot::Args),
    /// Benchmark the real-time renderer
    Bench(cmd::bench::Args),
    /// Render in real time, driven by a driving simulator over UDP (docs/sim-protocol.md)
    Serve(cmd::serve::Args),
    /// Send a recorded drive (trajectory CSV) to a running `nightdrive serve`
    DriveReplay(cmd::drive_replay::Args),
    /// Interactive night-drive viewer: window, driving, lamp and display panel, lux meter
    View(cmd::view::Args),
    /// Self-contained HTML report (and --pdf): verdicts, inputs, screen, isolux, regulation, seeing distance, glare
    Report(cmd::report::Args),
    /// FMVSS 108 adaptive driving beam track test on a virtual track (eight scenarios, glare limits)
    AdbTest(cmd::adb_test::Args),
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Info(a) => cmd::info::run(a),
        Command::Sample(a) => cmd::sample::run(a),
        Command::Lux(a) => cmd::lux::run(a),
        Command::Convert(a) => cmd::convert::run(a),
        Command::Synth(a) => cmd::synth::run(a),
        Command::Color(a) => cmd::color::run(a),
        Command::Scene(a) => cmd::scene::run(a),
        Command::Render(a) => cmd::render::run(a),
        Command::Grid(a) => cmd::grid::run(a),
        Command::Validate(a) => cmd::validate::run(a),
        Command::Check(a) => cmd::check::run(a),
        Command::Screen(a) => cmd::screen::run(a),
        Command::Isolux(a) => cmd::isolux::run(a),
        Command::Plot(a) => cmd::plot::run(a),
        Command::Bench(a) => cmd::bench::run(a),
        Command::Serve(a) => cmd::serve::run(a),
        Command::DriveReplay(a) => cmd::drive_replay::run(a),
        Command::View(a) => cmd::view::run(a),
        Command::Report(a) => cmd::report::run(a),
        Command::AdbTest(a) => cmd::adb_test::run(a),
    }
}

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so printing into a closed pipe (`nightdrive check --list | head`)
    // would panic; restore the default so the process ends quietly as Unix tools do.
    // SAFETY: signal(2) with SIG_DFL, before any thread starts; no handler code runs.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(exit::BAD_INPUT)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    std::panic::set_hook(Box::new(|info| {
        eprintln!(
            "nightdrive: internal error: {info}\nThis is a bug in nightdrive, not in your input. \
             Please report it with the command line and input files at {}/issues",
            env!("CARGO_PKG_REPOSITORY")
        );
    }));
    match std::panic::catch_unwind(move || run(cli)) {
        Ok(Ok(code)) => code,
        Ok(Err(e)) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit::BAD_INPUT)
        }
        Err(_) => ExitCode::from(exit::INTERNAL_ERROR),
    }
}
