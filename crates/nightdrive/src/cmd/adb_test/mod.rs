//! `nightdrive adb-test SCENE [--scenario N|all] [--json] [-o report.html]` (or
//! `--synthetic-ego` instead of SCENE): the FMVSS 108 ADB virtual track test (`adb::track`,
//! `docs/adb.md`) of a scene vehicle's lamps under the glare-free high-beam law.
//!
//! Exit codes: 0 every scenario passes (glare and photometry), 1 some scenario fails, 2 bad input.
//!
//! JSON (`--json`, stdout is this one document; progress goes to stderr): `pass`, `ego`
//! {`source` (the scene path or "synthetic"), `vehicle`, `lamps`, `adaptive_lamps`}, `law` (the
//! settings used), `scenarios` [{`number`, `name`, `pass`, `speed_kmh`, `radius_m` (null on a
//! straight), `max_range_m`, `bins` [{`from_m`, `to_m`, `max_lx` (rounded to 0.1 lx; null: no
//! sample), `limit_lx`, `pass`, `max_raw_lx`, `photometer`, `at_range_m`}], `transition_zone`
//! {`max_deg`, `limit_deg`, `edges`, `pass`}, `samples`, `excluded_by_pitch`, `glare_pass` (the
//! bins and the transition zone), `photometry` {`pass`, `upper_table`, `lower_table`,
//! `hv_max_cd`, `evaluated`, `failed`, `points`, `skipped`} (S9.4.1.6.4.3–.5, `photometry`)}],
//! `glare_pass`, `photometry_pass`. A scenario's `pass` is its glare and photometry verdicts
//! together; the run's `pass` is every scenario's.

mod html;
mod photometry;

use std::path::PathBuf;
use std::process::ExitCode;

use adb::law::LawConfig;
use adb::track::{self, Ego, SCENARIOS, Scenario, ScenarioResult, TrackConfig};
use analysis::regulation::Regulation;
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
undimmed light is checked too (at most 1.0 deg, S9.4.1.6.4.5), and the ADB photometry
(S9.4.1.6.4.3-.5): each adaptive headlamp as commanded at the middle of each bin, its
unreduced light against the upper-beam table (--upper-table, default fmvss108-ub1), its
dimmed light against the lower-beam table's maxima (--lower-table, default fmvss108-lb1v),
transition-zone points against the upper-beam H-V maximum only. A scenario passes when its
glare bins, its transition zone and its photometry pass; the JSON gives `glare_pass` and
`photometry.pass` apart.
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
    /// Upper-beam table the unreduced light must meet (see `nightdrive check --list`)
    #[arg(long, value_name = "TABLE", default_value = photometry::DEFAULT_UPPER)]
    pub upper_table: String,
    /// Lower-beam table whose maxima the dimmed light must meet
    #[arg(long, value_name = "TABLE", default_value = photometry::DEFAULT_LOWER)]
    pub lower_table: String,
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
    let (upper, lower) = photometry::tables(&args.upper_table, &args.lower_table)?;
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
    let mut photometries = Vec::new();
    for r in &results {
        eprintln!("adb-test: photometry of scenario {}", r.scenario.number);
        photometries.push(photometry::check(
            &ego,
            &law,
            &track_config,
            &r.scenario,
            (&upper, &lower),
        )?);
    }
    let glare_pass = results.iter().all(|r| r.pass);
    let photometry_pass = photometries.iter().all(|p| p.pass);
    let pass = glare_pass && photometry_pass;
    let tables = (&upper, &lower);
    if let Some(out) = &args.output {
        let page = html::report(&source, &ego, &law, &results, &photometries, tables);
        user_files::write_atomic(out, page.as_bytes())
            .with_context(|| format!("cannot write {}", out.display()))?;
        eprintln!("wrote {}", out.display());
    }
    if args.json {
        let doc = json!({
            "pass": pass,
            "glare_pass": glare_pass,
            "photometry_pass": photometry_pass,
            "ego": {
                "source": source,
                "vehicle": ego.name,
                "lamps": ego.lamps().len(),
                "adaptive_lamps": ego.adaptive_count(),
            },
            "law": serde_json::to_value(law)?,
            "scenarios": results
                .iter()
                .zip(&photometries)
                .map(|(r, p)| scenario_json(r, p, tables))
                .collect::<Vec<Value>>(),
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print_tables(&source, &ego, &results, &photometries, tables);
    }
    Ok(crate::exit::check(!pass))
}

fn scenario_json(
    r: &ScenarioResult,
    p: &photometry::ScenarioPhotometry,
    tables: (&Regulation, &Regulation),
) -> Value {
    json!({
        "number": r.scenario.number,
        "name": r.scenario.name,
        "pass": r.pass && p.pass,
        "glare_pass": r.pass,
        "photometry": photometry::json(p, tables),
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

fn print_tables(
    source: &str,
    ego: &Ego,
    results: &[ScenarioResult],
    photometries: &[photometry::ScenarioPhotometry],
    (upper, lower): (&Regulation, &Regulation),
) {
    println!(
        "FMVSS 108 ADB track test (S14.9.3.12; table and limits to be checked against the \
         regulation text): {source}, vehicle {} ({} lamps, {} adaptive)",
        ego.name,
        ego.lamps().len(),
        ego.adaptive_count()
    );
    for (r, p) in results.iter().zip(photometries) {
        let road = match r.radius_m {
            Some(radius) => format!("radius {radius:.1} m"),
            None => "straight".to_string(),
        };
        println!(
            "\n{} {}: {}  ({:.1} km/h, {road})",
            r.scenario.number,
            r.scenario.name,
            verdict(r.pass && p.pass),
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
        let failed: Vec<_> = p.failed().collect();
        println!(
            "  glare: {}; photometry ({} unreduced / {} maxima dimmed, as commanded at each \
             bin's middle): {} of {} test items failed {}",
            verdict(r.pass),
            upper.name,
            lower.name,
            failed.len(),
            p.evaluated(),
            verdict(p.pass)
        );
        for (c, pt) in failed.iter().take(12) {
            let bound = match (pt.result.required_min, pt.result.required_max) {
                (Some(min), Some(max)) => format!("{min:.0}-{max:.0}"),
                (Some(min), None) => format!(">= {min:.0}"),
                (None, Some(max)) => format!("<= {max:.0}"),
                (None, None) => "-".to_string(),
            };
            println!(
                "    {:>3.0}-{:<3.0} m {:<12} {} {:<14} {:<10} {:>9.0} cd  required {bound}",
                c.from_m,
                c.to_m,
                c.lamp,
                pt.table,
                pt.result.name,
                pt.area.name(),
                pt.result.measured
            );
        }
        if failed.len() > 12 {
            println!("    … and {} more (--json for all)", failed.len() - 12);
        }
    }
    let glare = results.iter().all(|r| r.pass);
    let phot = photometries.iter().all(|p| p.pass);
    println!(
        "\nglare: {}; photometry: {}; overall: {}",
        verdict(glare),
        verdict(phot),
        verdict(glare && phot)
    );
}

fn verdict(pass: bool) -> &'static str {
    if pass { "pass" } else { "FAIL" }
}
