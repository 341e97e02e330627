//! `nightdrive adb-test SCENE [--scenario N|all] [--json] [-o report.html]` (or
//! `--synthetic-ego` instead of SCENE): the FMVSS 108 ADB virtual track test (`adb::track`,
//! `docs/adb.md`) of a scene vehicle's lamps under the glare-free high-beam law.
//!
//! Exit codes: 0 every scenario passes, 1 some scenario fails, 2 bad input.
//!
//! JSON (`--json`, stdout is this one document; progress goes to stderr): `pass`, `ego`
//! {`source` (the scene path or "synthetic"), `vehicle`, `lamps`, `adaptive_lamps`}, `law` (the
//! settings used), `scenarios` [{`number`, `name`, `pass`, `speed_kmh`, `radius_m` (null on a
//! straight), `max_range_m`, `bins` [{`from_m`, `to_m`, `max_lx` (rounded to 0.1 lx; null: no
//! sample), `limit_lx`, `pass`, `max_raw_lx`, `photometer`, `at_range_m`}], `transition_zone`
//! {`max_deg`, `limit_deg`, `edges`, `pass`}, `samples`, `excluded_by_pitch`}].

mod html;

use std::path::PathBuf;
use std::process::ExitCode;

use adb::law::LawConfig;
use adb::track::{self, Ego, SCENARIOS, Scenario, ScenarioResult, TrackConfig};
use anyhow::{Context, bail};
use serde_json::{Value, json};

#[derive(clap::Args)]
#[command(after_long_help = "\
Runs the eight scenarios of the FMVSS 108 adaptive driving beam track test (49 CFR 571.108
S14.9.3.12) on a virtual track: the scene's vehicle (the first with an adaptive lamp, or
--vehicle) drives at the top of each scenario's speed band toward a stationary stimulus
vehicle, the control law dims its matrix or pixel lamps around the stimulus with the given
latency, and the illuminance at the stimulus's photometers is scored per distance bin
(maximum, rounded to 0.1 lx, against the limit). The transition zone between dimmed and
undimmed light is checked too (at most 1.0 deg, S9.4.1.6.4.5).
The scenario table and the limits come from an open implementation of the test, not from
the regulation text: to be checked against 49 CFR 571.108 S14.9.3.12 (docs/adb.md).
--synthetic-ego tests the built-in vehicle (synthetic low beams and 62-segment matrix high
beams) instead of a scene.
Exit codes: 0 all scenarios pass, 1 some scenario fails, 2 bad input.")]
pub struct Args {
    /// Scene file (.toml) with the ego vehicle and its lamps
    #[arg(
        required_unless_present = "synthetic_ego",
        conflicts_with = "synthetic_ego"
    )]
    pub scene: Option<PathBuf>,
    /// Test the built-in synthetic matrix-headlamp vehicle instead of a scene
    #[arg(long)]
    pub synthetic_ego: bool,
    /// The ego vehicle (default: the first with an adaptive lamp, else the first)
    #[arg(long)]
    pub vehicle: Option<String>,
    /// Scenario number 1-8, or all
    #[arg(long, default_value = "all")]
    pub scenario: String,
    /// Print one JSON document instead of tables
    #[arg(long)]
    pub json: bool,
    /// Write an HTML report with a plot per scenario
    #[arg(long, short = 'o', value_name = "REPORT.html")]
    pub output: Option<PathBuf>,
    /// Law settings file (TOML: margin_deg, transition_deg, hysteresis_deg, latency_s, predict,
    /// hold_s, speed_gate_kmh, speed_gate_hysteresis_kmh, rise_s, fall_s, update_period_s; each
    /// optional); the options below override it
    #[arg(long, value_name = "LAW.toml")]
    pub law: Option<PathBuf>,
    /// Law: margin around a road user's points, degrees
    #[arg(long)]
    pub margin_deg: Option<f64>,
    /// Law: width of the ramp from dimmed to full beside a region, degrees (0: on/off)
    #[arg(long)]
    pub transition_deg: Option<f64>,
    /// Law: how much farther a region must move before a dimmed cell comes back, degrees
    #[arg(long)]
    pub hysteresis_deg: Option<f64>,
    /// Law: detection latency, seconds
    #[arg(long)]
    pub latency_s: Option<f64>,
    /// Law: do not carry tracks to the present (the latency is not made up for)
    #[arg(long)]
    pub no_predict: bool,
    /// Law: time a level takes to rise from 0 to 1, seconds
    #[arg(long)]
    pub rise_s: Option<f64>,
    /// Law: time a level takes to fall from 1 to 0, seconds
    #[arg(long)]
    pub fall_s: Option<f64>,
    /// Law: time between two updates (a camera frame), seconds
    #[arg(long)]
    pub update_period_s: Option<f64>,
    /// Leave the adaptive lamps fully on (a lamp that never dims)
    #[arg(long)]
    pub no_dimming: bool,
    /// Time between two illuminance samples, seconds
    #[arg(long)]
    pub sample_period_s: Option<f64>,
}

/// Largest law settings file read.
const MAX_LAW_FILE_BYTES: u64 = 1 << 20;

/// The law settings: the defaults, or `--law`'s file, with the command line's overrides.
fn law_config(a: &Args) -> anyhow::Result<LawConfig> {
    let d = match &a.law {
        Some(path) => {
            let text = user_files::read_to_string(path, MAX_LAW_FILE_BYTES)
                .with_context(|| format!("cannot read law settings {}", path.display()))?;
            toml::from_str::<LawConfig>(&text)
                .with_context(|| format!("law settings {}", path.display()))?
        }
        None => LawConfig::default(),
    };
    Ok(LawConfig {
        margin_deg: a.margin_deg.unwrap_or(d.margin_deg),
        transition_deg: a.transition_deg.unwrap_or(d.transition_deg),
        hysteresis_deg: a.hysteresis_deg.unwrap_or(d.hysteresis_deg),
        latency_s: a.latency_s.unwrap_or(d.latency_s),
        predict: d.predict && !a.no_predict,
        rise_s: a.rise_s.unwrap_or(d.rise_s),
        fall_s: a.fall_s.unwrap_or(d.fall_s),
        update_period_s: a.update_period_s.unwrap_or(d.update_period_s),
        ..d
    })
}

fn scenarios(spec: &str) -> anyhow::Result<Vec<&'static Scenario>> {
    if spec.eq_ignore_ascii_case("all") {
        return Ok(SCENARIOS.iter().collect());
    }
    let n: u8 = spec
        .parse()
        .ok()
        .filter(|n| (1..=8).contains(n))
        .with_context(|| format!("--scenario {spec}: expected a number from 1 to 8, or all"))?;
    Ok(vec![Scenario::by_number(n).expect("1 to 8 exist")])
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let chosen = scenarios(&args.scenario)?;
    let law = law_config(&args)?;
    law.validate().context("law settings")?;
    let track_config = TrackConfig {
        sample_period_s: args
            .sample_period_s
            .unwrap_or(TrackConfig::default().sample_period_s),
        dimming: !args.no_dimming,
        ..TrackConfig::default()
    };
    let (scene, source) = match &args.scene {
        Some(path) => {
            let s = scene::load(path)
                .with_context(|| format!("cannot read scene {}", path.display()))?;
            (s, path.display().to_string())
        }
        None => (adb::synthetic::ego_scene(), "synthetic".to_string()),
    };
    if let Some(out) = &args.output {
        let mut inputs = scene.files.clone();
        inputs.extend(args.law.clone());
        user_files::refuse_inputs([out.as_path()], &inputs)?;
    }
    let ego = Ego::from_scene(&scene, args.vehicle.as_deref())?;
    if ego.adaptive_count() == 0 && !args.json {
        eprintln!(
            "note: vehicle `{}` has no adaptive lamp; its lamps are tested as they are",
            ego.name
        );
    }
    let results = track::run_all(&ego, &law, &track_config, &chosen, |s| {
        eprintln!("adb-test: scenario {} ({})", s.number, s.name);
    });
    let results = match results {
        Ok(r) => r,
        Err(e @ track::TrackError::Setting { .. }) => bail!("{e}"),
        Err(e) => return Err(e.into()),
    };
    let pass = results.iter().all(|r| r.pass);
    if let Some(out) = &args.output {
        let page = html::report(&source, &ego, &law, &results);
        user_files::write_atomic(out, page.as_bytes())
            .with_context(|| format!("cannot write {}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    if args.json {
        let doc = json!({
            "pass": pass,
            "ego": {
                "source": source,
                "vehicle": ego.name,
                "lamps": ego.lamps().len(),
                "adaptive_lamps": ego.adaptive_count(),
            },
            "law": serde_json::to_value(law)?,
            "scenarios": results.iter().map(scenario_json).collect::<Vec<Value>>(),
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_tables(&source, &ego, &results);
    }
    Ok(crate::exit::check(!pass))
}

fn scenario_json(r: &ScenarioResult) -> Value {
    json!({
        "number": r.scenario.number,
        "name": r.scenario.name,
        "pass": r.pass,
        "speed_kmh": r.speed_kmh,
        "radius_m": r.radius_m,
        "max_range_m": r.scenario.max_range_m,
        "bins": r.bins.iter().map(|b| json!({
            "from_m": b.bin.from_m,
            "to_m": b.bin.to_m,
            "max_lx": b.max_lx(),
            "limit_lx": b.bin.limit_lx(),
            "pass": b.pass,
            "max_raw_lx": b.max_raw_lx,
            "photometer": b.photometer,
            "at_range_m": b.at_range_m,
        })).collect::<Vec<Value>>(),
        "transition_zone": {
            "max_deg": r.transition.max_deg,
            "limit_deg": r.transition.limit_deg,
            "edges": r.transition.edges,
            "pass": r.transition.pass,
        },
        "samples": r.samples,
        "excluded_by_pitch": r.excluded,
    })
}

fn print_tables(source: &str, ego: &Ego, results: &[ScenarioResult]) {
    println!(
        "FMVSS 108 ADB track test (S14.9.3.12; table and limits to be checked against the \
         regulation text): {source}, vehicle {} ({} lamps, {} adaptive)",
        ego.name,
        ego.lamps().len(),
        ego.adaptive_count()
    );
    for r in results {
        let road = match r.radius_m {
            Some(radius) => format!("radius {radius:.1} m"),
            None => "straight".to_string(),
        };
        println!(
            "\n{} {}: {}  ({:.1} km/h, {road})",
            r.scenario.number,
            r.scenario.name,
            verdict(r.pass),
            r.speed_kmh
        );
        println!("  range (m)    max (lx)  limit (lx)  verdict  where");
        for b in &r.bins {
            let max = b.max_lx().map_or("-".to_string(), |m| format!("{m:.1}"));
            let at = match (b.photometer, b.at_range_m) {
                (Some(p), Some(at)) => {
                    format!("{p} at {at:.1} m ({:.3} lx)", b.max_raw_lx.unwrap_or(0.0))
                }
                _ => "no sample".to_string(),
            };
            println!(
                "  {:>5.0}-{:<5.0} {:>9}  {:>10.1}  {:<7}  {at}",
                b.bin.from_m,
                b.bin.to_m,
                max,
                b.bin.limit_lx(),
                verdict(b.pass)
            );
        }
        println!(
            "  transition zone: {:.3} deg (limit {:.1}, {} edges) {}",
            r.transition.max_deg,
            r.transition.limit_deg,
            r.transition.edges,
            verdict(r.transition.pass)
        );
        if r.excluded > 0 {
            println!(
                "  pitch exclusion dropped {} of {} samples",
                r.excluded, r.samples
            );
        }
    }
    let pass = results.iter().all(|r| r.pass);
    println!("\noverall: {}", verdict(pass));
}

fn verdict(pass: bool) -> &'static str {
    if pass { "pass" } else { "FAIL" }
}
