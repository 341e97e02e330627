//! Frame time of the benchmark's adaptive lamp pairs against its plain pair under the same load:
//! the three rigs of `nightdrive bench`'s map2d 2-lamp rows (plain, 84 segments, 1600 × 800
//! pixels; `live_scene::bench`) built side by side and their frames interleaved, one frame of
//! each per round in a rotating order, so that a change of the machine's load reaches all three
//! alike. Prints per kind the median frame and upload times, and the median and range (10th–90th
//! percentile) of the per-round ratios to the plain pair.
//!
//! `cargo run --release -p live-scene --example adaptive_pairs -- [ROUNDS [WxH]]` (default 100
//! rounds at 1280x720, after 10 warm-up rounds).

use live_scene::bench::{BenchCase, BenchRig, LampKind};
use render_gpu::{GpuContext, Variant};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let rounds: usize = args.next().map_or(Ok(100), |a| a.parse())?;
    let (width, height) = match args.next() {
        Some(s) => {
            let (w, h) = s.split_once('x').ok_or("size: WxH")?;
            (w.parse()?, h.parse()?)
        }
        None => (1280, 720),
    };
    let ctx = GpuContext::new()?;
    let kinds = [LampKind::Plain, LampKind::Segmented, LampKind::Pixel];
    let mut rigs = kinds
        .iter()
        .map(|&kind| {
            BenchRig::new(
                &ctx,
                &BenchCase {
                    kind,
                    variant: Variant::Map2d,
                    lamps: 2,
                    profiles: 1,
                    width,
                    height,
                    shadows: true,
                    shadow_cluster_m: render_gpu::RenderConfig::default().shadow_cluster_m,
                    warmup: 0,
                    frames: 0,
                },
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    let warmup = 10;
    let mut times: Vec<Vec<live_scene::bench::FrameTime>> = vec![Vec::new(); kinds.len()];
    for round in 0..warmup + rounds {
        for k in 0..kinds.len() {
            let i = (round + k) % kinds.len();
            let t = rigs[i].frame(round)?;
            if round >= warmup {
                times[i].push(t);
            }
        }
    }
    let quantile = |v: &mut Vec<f64>, p: f64| {
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * p).round() as usize]
    };
    println!(
        "adapter {}, map2d {width}x{height}, shadows, {rounds} rounds after {warmup}",
        ctx.adapter_name
    );
    for (i, kind) in kinds.iter().enumerate() {
        let mut frame: Vec<f64> = times[i].iter().map(|t| t.frame_ms).collect();
        let mut upload: Vec<f64> = times[i].iter().map(|t| t.upload_ms).collect();
        let mut ratio: Vec<f64> = times[i]
            .iter()
            .zip(&times[0])
            .map(|(t, p)| t.frame_ms / p.frame_ms)
            .collect();
        println!(
            "{:<9} frame {:7.2} ms (median), upload {:6.2} ms; per-round ratio to plain: median \
             {:.3}, 10–90 % {:.3}–{:.3}",
            kind.name(),
            quantile(&mut frame, 0.5),
            quantile(&mut upload, 0.5),
            quantile(&mut ratio, 0.5),
            quantile(&mut ratio, 0.1),
            quantile(&mut ratio, 0.9),
        );
    }
    Ok(())
}
