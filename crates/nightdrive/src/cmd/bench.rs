//! `nightdrive bench [--full] [--json]`: speed of the real-time GPU renderer, like the thesis'
//! speed table — frames per second (median over ≥ 100 whole frames after warm-up) and frame time
//! per lighting variant, for lamps × distinct photometry profiles at a resolution. The scene and
//! lamps are built in (`live_scene::bench`). Exit code 2 when no GPU adapter exists.
//!
//! `--ceiling` also times, on the same adapter, the bare reference pass of
//! `render_gpu::ceiling` (the naive per-lamp evaluation, kept fixed) at every lamp count and size
//! of the matrix, and gives each row its `ceiling_ratio` = frame time / bare-pass time at the
//! same lamp count and size. The bare pass's own timings are the JSON's top-level `ceiling`
//! object, never rows. Progress and the time left go to stderr.
//!
//! Every run that includes map2d at 1280×720 also has, after that variant's plain rows, a row
//! for a pair of 84-segment matrix lamps and one for a pair of 1600 × 800-pixel lamps, each
//! commanded anew every frame (`live_scene::bench::LampKind`), whatever `--lamps` and
//! `--profiles` say; every row's `lamp_kind` is "plain", "segmented" or "pixel".

use std::process::ExitCode;

use anyhow::{Context, bail};
use live_scene::bench::{BenchCase, BenchRow, CeilingRow, LampKind, bench_row, ceiling_row};
use render_gpu::{GpuContext, Variant};

use crate::cmd::progress::DelayedProgress;
use crate::cmd::util::{ImageSize, Lighting};

#[derive(clap::Args)]
pub struct Args {
    /// Larger matrix: adds 4 lamps, 8 profiles and 1920×1080
    #[arg(long)]
    pub full: bool,
    /// Print JSON instead of a table
    #[arg(long)]
    pub json: bool,
    /// Timed frames per row (at least 100)
    #[arg(long, default_value_t = 100)]
    pub frames: usize,
    /// Untimed warm-up frames per row
    #[arg(long, default_value_t = 10)]
    pub warmup: usize,
    /// Only these variants (comma-separated)
    #[arg(long, value_enum, value_delimiter = ',')]
    pub lighting: Option<Vec<Lighting>>,
    /// Only these lamp counts (comma-separated), instead of the matrix's
    #[arg(long)]
    pub lamps: Option<String>,
    /// Only these profile counts (comma-separated), instead of the matrix's
    #[arg(long)]
    pub profiles: Option<String>,
    /// Only this resolution, WIDTHxHEIGHT (e.g. 1920x1080), instead of the matrix's
    #[arg(long)]
    pub size: Option<ImageSize>,
    /// Render without shadow maps (to see what they cost)
    #[arg(long)]
    pub no_shadows: bool,
    /// Lamps within this distance (m) of a cluster's first lamp share one shadow map; 0 gives
    /// one map per lamp (default: the renderer's, 0.25 m: one map per headlamp housing here)
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub shadow_cluster_m: Option<f64>,
    /// Also time the bare reference lighting pass and give each row its ceiling_ratio
    #[arg(long)]
    pub ceiling: bool,
}

fn list(text: &str, what: &str) -> anyhow::Result<Vec<usize>> {
    text.split(',')
        .map(|p| {
            let p = p.trim();
            match p.parse::<usize>() {
                Ok(v) if v > 0 => Ok(v),
                _ => bail!("{what}: {p:?} is not a positive whole number"),
            }
        })
        .collect()
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(100..=100_000).contains(&args.frames) {
        bail!(
            "--frames: 100 … 100000 frames are timed per row (got {})",
            args.frames
        );
    }
    if args.warmup > 100_000 {
        bail!(
            "--warmup: at most 100000 untimed frames (got {})",
            args.warmup
        );
    }
    let variants: Vec<Variant> = match &args.lighting {
        None => Variant::ALL.to_vec(),
        Some(list) => list.iter().map(|&l| l.into()).collect(),
    };
    let lamps = match &args.lamps {
        Some(t) => list(t, "--lamps")?,
        None if args.full => vec![2, 4, 8, 16],
        None => vec![2, 8, 16],
    };
    let profiles = match &args.profiles {
        Some(t) => list(t, "--profiles")?,
        None if args.full => vec![1, 4, 8],
        None => vec![1, 4],
    };
    let sizes = match args.size {
        Some(s) => vec![(s.width, s.height)],
        None if args.full => vec![(1280, 720), (1920, 1080)],
        None => vec![(1280, 720)],
    };
    let shadow_cluster_m = args
        .shadow_cluster_m
        .unwrap_or(render_gpu::RenderConfig::default().shadow_cluster_m);
    if !(shadow_cluster_m.is_finite() && shadow_cluster_m >= 0.0) {
        bail!("--shadow-cluster-m: expected a distance ≥ 0 m, got {shadow_cluster_m}");
    }
    let ctx = GpuContext::new().context("`nightdrive bench` needs a GPU adapter")?;
    if !args.json {
        println!("adapter: {}", ctx.adapter_name);
        for m in &ctx.missing_features {
            println!("note: {m}");
        }
        println!(
            "whole frames ({}shadow maps + G-buffer + lighting + display), median of {} after {} warm-up",
            if args.no_shadows { "no " } else { "" },
            args.frames,
            args.warmup
        );
        if !args.no_shadows {
            println!(
                "lamps in two housings; one shadow map per cluster of lamps within {shadow_cluster_m} m"
            );
        }
        println!(
            "{:<9} {:<9} {:>5} {:>8} {:>5} {:>10} {:>8} {:>10} {:>9} {:>12} {:>11} {:>8} {:>8}  GPU ms: shadows / G-buffer / lighting",
            "variant",
            "lamp kind",
            "lamps",
            "profiles",
            "maps",
            "size",
            "fps",
            "frame ms",
            "p90 ms",
            "memory MiB",
            "light MiB",
            "setup s",
            "ceiling"
        );
    }
    // Every (size, variant, profiles, lamps) of the matrix with plain lamps; after the plain rows
    // of map2d at 1280×720, the adaptive pairs (84 segments, 1600 × 800 pixels), whatever the
    // lamp and profile filters.
    let mut cases: Vec<BenchCase> = Vec::new();
    for &(w, h) in &sizes {
        for &v in &variants {
            for &p in &profiles {
                for &l in &lamps {
                    cases.push(BenchCase {
                        kind: LampKind::Plain,
                        variant: v,
                        lamps: l,
                        profiles: p,
                        width: w,
                        height: h,
                        shadows: !args.no_shadows,
                        shadow_cluster_m,
                        warmup: args.warmup,
                        frames: args.frames,
                    });
                }
            }
            if v == Variant::Map2d && (w, h) == (1280, 720) {
                for kind in [LampKind::Segmented, LampKind::Pixel] {
                    cases.push(BenchCase {
                        kind,
                        variant: v,
                        lamps: 2,
                        profiles: 1,
                        width: w,
                        height: h,
                        shadows: !args.no_shadows,
                        shadow_cluster_m,
                        warmup: args.warmup,
                        frames: args.frames,
                    });
                }
            }
        }
    }
    let row_count = cases.len();
    let ceiling_count = if args.ceiling {
        sizes.len() * lamps.len()
    } else {
        0
    };
    let bar = DelayedProgress::new((row_count + ceiling_count) as u64, "bench", "rows");
    let mut done = 0u64;
    let mut ceilings: Vec<CeilingRow> = Vec::new();
    if args.ceiling {
        for &(w, h) in &sizes {
            for &l in &lamps {
                let c = ceiling_row(&ctx, l, w, h, args.warmup, args.frames)
                    .with_context(|| format!("bare reference pass lamps={l} {w}x{h}"))?;
                ceilings.push(c);
                done += 1;
                bar.set(done);
            }
        }
    }
    let ceiling_of = |r: &BenchRow| {
        ceilings
            .iter()
            .find(|c| (c.lamps, c.width, c.height) == (r.lamps, r.width, r.height))
    };
    let mut rows: Vec<BenchRow> = Vec::new();
    for case in &cases {
        let (v, l, p, w, h) = (
            case.variant,
            case.lamps,
            case.profiles,
            case.width,
            case.height,
        );
        let row = bench_row(&ctx, case).with_context(|| {
            format!(
                "benchmark row {} {} lamps={l} profiles={p} {w}x{h}",
                v.name(),
                case.kind.name()
            )
        })?;
        done += 1;
        bar.set(done);
        if !args.json {
            let mib = |b: u64| b as f64 / (1024.0 * 1024.0);
            let ratio = ceiling_of(&row).map_or("-".to_string(), |c| {
                format!("{:.2}", row.frame_ms_median / c.frame_ms_median)
            });
            bar.suspend(|| println!(
                "{:<9} {:<9} {:>5} {:>8} {:>5} {:>10} {:>8.1} {:>10.2} {:>9.2} {:>12.1} {:>11.2} {:>8.2} {:>8}  {}",
                v.name(),
                row.kind.name(),
                l,
                p,
                row.shadow_maps,
                format!("{w}x{h}"),
                row.fps,
                row.frame_ms_median,
                row.frame_ms_p90,
                mib(row.memory_bytes),
                mib(row.light_data_bytes),
                row.setup_s,
                ratio,
                row.pass_ms.map_or("-".to_string(), |p| format!(
                    "{:.2} / {:.2} / {:.2}",
                    p[0], p[1], p[2]
                ))
            ));
        }
        rows.push(row);
    }
    bar.finish();
    if args.json {
        let rows: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| {
                serde_json::json!({
                    "variant": r.variant.name(),
                    "lamp_kind": r.kind.name(),
                    "lamps": r.lamps,
                    "profiles": r.profiles,
                    "width": r.width,
                    "height": r.height,
                    "fps": r.fps,
                    "frame_ms_median": r.frame_ms_median,
                    "frame_ms_p90": r.frame_ms_p90,
                    "frames": r.frames,
                    "shadows": r.shadows,
                    "shadow_maps": r.shadow_maps,
                    "shadow_cluster_m": shadow_cluster_m,
                    "memory_bytes": r.memory_bytes,
                    "light_data_bytes": r.light_data_bytes,
                    "setup_s": r.setup_s,
                    "gpu_ms": r.pass_ms.map(|p| serde_json::json!({"shadows": p[0], "gbuffer": p[1], "lighting": p[2]})),
                    "ceiling_ratio": ceiling_of(r).map(|c| r.frame_ms_median / c.frame_ms_median),
                })
            })
            .collect();
        let ceiling = args.ceiling.then(|| {
            serde_json::json!({
                "pass": "bare per-lamp lighting (render_gpu::ceiling): 3x3 rotation, two atan2, \
                         one 2x2-footprint texel of a 1024x512 candela map, one shadow compare, \
                         E = I cos a / r^2, times a diffuse albedo; every pixel",
                "rows": ceilings.iter().map(|c| serde_json::json!({
                    "lamps": c.lamps,
                    "width": c.width,
                    "height": c.height,
                    "frame_ms_median": c.frame_ms_median,
                    "frame_ms_p90": c.frame_ms_p90,
                    "frames": c.frames,
                    "setup_s": c.setup_s,
                })).collect::<Vec<_>>(),
            })
        });
        let out = serde_json::json!({
            "adapter": ctx.adapter_name,
            "missing_features": ctx.missing_features,
            "rows": rows,
            "ceiling": ceiling,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    }
    Ok(ExitCode::SUCCESS)
}
