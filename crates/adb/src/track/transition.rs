//! The transition zone between dimmed and undimmed light (FMVSS 108 S9.4.1.6.4.5: at most 1.0°
//! wide, horizontally and vertically).
//!
//! Measured on an adaptive lamp as commanded, in its photometric frame, from the ratio
//! `r(H, V) = I_commanded / I_full` (the module as commanded over the module fully on; directions
//! where the module fully on gives less than 1 cd have no ratio). A direction is **dimmed** where
//! r ≤ 0.1 and **unreduced** where r ≥ 0.99; the transition zone is what lies between. Across
//! each edge of each dimmed region, along H at the region's middle V and along V at its middle H,
//! its width is the distance from the last dimmed to the first unreduced direction, both found
//! by a 0.05° scan and then bisection to 10⁻⁹°. A region with no unreduced light beyond an edge
//! (a full-height matrix column has no vertical edge) has no transition zone there.
//!
//! The track test checks it on the lamps as commanded at the middle of each of the scenario's
//! bins, once the law has settled ([`super::commanded::settled`]), because S9.4.1.6.4.5 is a
//! photometric requirement on a beam, not on the beam in motion.

use photometry::adaptive::{AdaptiveSampler, AdaptiveState};

use super::scenario::Scenario;
use super::{Ego, TrackConfig, TrackError};
use crate::law::{DimRegion, LawConfig};

/// S9.4.1.6.4.5's limit, degrees.
pub const LIMIT_DEG: f64 = 1.0;
/// r at or below which light is dimmed.
pub const DIMMED_RATIO: f64 = 0.1;
/// r at or above which light is unreduced.
pub const UNREDUCED_RATIO: f64 = 0.99;
/// Below this the module fully on is dark and has no ratio, cd.
pub const DARK_CD: f64 = 1.0;

/// The transition zone check of one scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionResult {
    /// The widest transition zone found, degrees (0 when no edge was found).
    pub max_deg: f64,
    pub limit_deg: f64,
    /// Edges measured.
    pub edges: usize,
    pub pass: bool,
}

/// The widths (degrees) of the transition zones at every edge of `regions` on a lamp sampled by
/// `sampler`, commanded `state` (module docs).
pub fn measure(
    sampler: &AdaptiveSampler,
    state: &AdaptiveState,
    regions: &[DimRegion],
) -> Vec<f64> {
    let full = sampler.model().full_state();
    let ratio = |h: f64, v: f64| -> Option<f64> {
        let f = sampler.intensity_at_hv(&full, h, v);
        (f >= DARK_CD).then(|| sampler.intensity_at_hv(state, h, v) / f)
    };
    let mut widths = Vec::new();
    for r in regions {
        let vm = 0.5 * (r.v_deg[0] + r.v_deg[1]);
        let hm = 0.5 * (r.h_deg[0] + r.h_deg[1]);
        let along_h = |h: f64| ratio(h, vm);
        let along_v = |v: f64| ratio(hm, v);
        widths.extend(edges(
            &along_h,
            [r.h_deg[0] - 3.0, r.h_deg[1] + 3.0],
            [-90.0, 90.0],
        ));
        widths.extend(edges(
            &along_v,
            [r.v_deg[0] - 3.0, r.v_deg[1] + 3.0],
            [-90.0, 90.0],
        ));
    }
    widths
}

/// The transition widths along one scan line of the ratio `f` over `span` (clamped to `bounds`).
fn edges(f: &dyn Fn(f64) -> Option<f64>, span: [f64; 2], bounds: [f64; 2]) -> Vec<f64> {
    const STEP_DEG: f64 = 0.05;
    let (a, b) = (span[0].max(bounds[0]), span[1].min(bounds[1]));
    let n = ((b - a) / STEP_DEG).ceil() as usize;
    let x: Vec<f64> = (0..=n).map(|i| (a + STEP_DEG * i as f64).min(b)).collect();
    let dimmed = |x: f64| f(x).is_some_and(|r| r <= DIMMED_RATIO);
    let unreduced = |x: f64| f(x).is_some_and(|r| r >= UNREDUCED_RATIO);
    let Some(first) = x.iter().position(|&x| dimmed(x)) else {
        return Vec::new();
    };
    let last = x.iter().rposition(|&x| dimmed(x)).expect("one is dimmed");
    let mut out = Vec::new();
    // Toward smaller x.
    if first > 0
        && let Some(j) = (0..first).rev().find(|&j| unreduced(x[j]))
    {
        let core = boundary(&dimmed, x[first], x[first - 1]);
        let lit = boundary(&unreduced, x[j], x[j + 1]);
        out.push(core - lit);
    }
    // Toward larger x.
    if let Some(j) = (last + 1..x.len()).find(|&j| unreduced(x[j])) {
        let core = boundary(&dimmed, x[last], x[last + 1]);
        let lit = boundary(&unreduced, x[j], x[j - 1]);
        out.push(lit - core);
    }
    out
}

/// Bisection for where `p` stops holding between `inside` (where it holds) and `outside`.
fn boundary(p: &dyn Fn(f64) -> bool, mut inside: f64, mut outside: f64) -> f64 {
    while (outside - inside).abs() > 1e-9 {
        let mid = 0.5 * (inside + outside);
        if p(mid) {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    0.5 * (inside + outside)
}

/// The check of one scenario (module docs).
pub fn check_scenario(
    ego: &Ego,
    law_config: &LawConfig,
    track: &TrackConfig,
    scenario: &Scenario,
) -> Result<TransitionResult, TrackError> {
    let mut widths = Vec::new();
    for settled in super::commanded::settled(ego, law_config, track, scenario)? {
        for (i, cmd) in settled.commands.iter().enumerate() {
            let a = settled
                .ego
                .adaptive_lamp(i)
                .adaptive()
                .expect("an adaptive lamp");
            widths.extend(measure(&a.sampler, &cmd.state, &cmd.regions));
        }
    }
    let max_deg = widths.iter().copied().fold(0.0, f64::max);
    Ok(TransitionResult {
        max_deg,
        limit_deg: LIMIT_DEG,
        edges: widths.len(),
        pass: max_deg <= LIMIT_DEG + 1e-6,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law::{ControlledLamp, Detection, Law, LawConfig};
    use glam::{DMat4, DVec3};
    use photometry::adaptive::{AdaptiveModel, HvWindow, PixelBase, PixelFilter, PixelGrid};

    fn pixel_lamp() -> AdaptiveModel {
        let grid = PixelGrid::new(
            HvWindow::new([-10.0, 10.0], [-5.0, 5.0]).unwrap(),
            400,
            200,
            PixelFilter::Nearest,
        )
        .unwrap();
        AdaptiveModel::pixel(PixelBase::UniformCd(10_000.0), grid).unwrap()
    }

    /// A 0.05° pixel lamp with a 0.5° ramp: the zone is the ramp, 0.5° minus what the 0.05°
    /// pixels quantise away. Pixels at ramp distance δ get δ/0.5 from the pixel's nearest
    /// edge, so the last dimmed pixel (r ≤ 0.1) ends at δ = 0.05 and the first unreduced one
    /// (r ≥ 0.99, δ ≥ 0.495) begins at δ = 0.5: 0.45° on each side, in H and in V.
    #[test]
    fn a_ramp_is_measured_as_its_width() {
        let model = pixel_lamp();
        let lamp = ControlledLamp::new(
            "p",
            DMat4::from_translation(DVec3::new(0.0, 0.0, 0.0)),
            DMat4::IDENTITY,
            &model,
        );
        let config = LawConfig {
            margin_deg: 0.52,
            transition_deg: 0.5,
            rise_s: 0.0,
            fall_s: 0.0,
            ..LawConfig::default()
        };
        let mut law = Law::new(config, vec![lamp]).unwrap();
        let det = Detection {
            id: 1,
            time_s: 0.0,
            points_m: vec![DVec3::new(50.0, 1.0, 0.0)],
        };
        let c = law.update(0.0, 80.0, &[det]);
        let w = measure(&model.sampler(), &c[0].state, &c[0].regions);
        assert_eq!(w.len(), 4, "{w:?}");
        for x in &w {
            assert!((x - 0.45).abs() < 1e-6, "{w:?}");
        }
    }

    /// A hard edge (no ramp) between two windowed segments has no width.
    #[test]
    fn a_segment_step_has_no_width() {
        let model = crate::synthetic::matrix_high_beam();
        let s = model.sampler();
        let mut levels = vec![1.0f32; 62];
        levels[31] = 0.0; // H 0…1°
        let state = AdaptiveState::Levels(levels);
        let region = DimRegion {
            id: 1,
            h_deg: [0.2, 0.8],
            v_deg: [-0.3, 0.3],
        };
        let w = measure(&s, &state, &[region]);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(w.iter().all(|x| x.abs() < 1e-6), "{w:?}");
        // A neighbour at half level widens the zone to that segment: 1°.
        let mut levels = vec![1.0f32; 62];
        levels[31] = 0.0;
        levels[32] = 0.5;
        let w = measure(&s, &AdaptiveState::Levels(levels), &[region]);
        assert!(w.iter().any(|x| (x - 1.0).abs() < 1e-6), "{w:?}");
    }
}
