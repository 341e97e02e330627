//! TILT multiplying factors (LM-63 tilt section, `TILT=INCLUDE` or `TILT=<file>`).
//!
//! Some lamps (metal halide above all) change their output with their burning position. A file
//! with tilt data lists multiplying factors against the luminaire's **tilt angle**: how far the
//! installed luminaire is tilted from the position it was measured in. The candela values hold for
//! tilt 0; at tilt τ every value is multiplied by `f(τ)`.
//!
//! nightdrive's reading (`docs/conventions.md` §5, "TILT factors"):
//! - τ is the angle between the luminaire's measured up axis (+z of the lamp frame, which is the
//!   photometric frame of every type after the file-convention fix) posed in the world and the
//!   world's up: `τ = acos(ẑ_lamp · ẑ_world)`, 0…180°;
//! - `f` is linear between the listed angles and holds its end values outside them;
//! - the same τ is used for all three lamp-to-luminaire geometries. The geometry says how the lamp
//!   sits in the luminaire (vertical; horizontal and stays so; horizontal and tilts with it), which
//!   the laboratory's factors already account for; it is kept and shown, not used.

use glam::DVec3;

/// How the lamp sits in the luminaire (TILT record 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum LampToLuminaire {
    /// 1: lamp vertical, base up or base down.
    Vertical,
    /// 2: lamp horizontal; it stays horizontal when the luminaire tilts.
    HorizontalStays,
    /// 3: lamp horizontal; it tilts with the luminaire.
    HorizontalTilts,
}

impl LampToLuminaire {
    /// The LM-63 code (1, 2 or 3), or None for any other number.
    pub fn from_code(code: i64) -> Option<Self> {
        match code {
            1 => Some(Self::Vertical),
            2 => Some(Self::HorizontalStays),
            3 => Some(Self::HorizontalTilts),
            _ => None,
        }
    }

    /// The LM-63 code: 1, 2 or 3 (the inverse of [`Self::from_code`]).
    pub fn code(self) -> i64 {
        match self {
            Self::Vertical => 1,
            Self::HorizontalStays => 2,
            Self::HorizontalTilts => 3,
        }
    }

    /// Short description for summaries.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Vertical => "lamp vertical",
            Self::HorizontalStays => "lamp horizontal, stays horizontal",
            Self::HorizontalTilts => "lamp horizontal, tilts with the luminaire",
        }
    }
}

/// The multiplying factor against tilt angle, validated: at least one pair, angles finite and
/// strictly increasing, factors finite and ≥ 0.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TiltTable {
    pub geometry: LampToLuminaire,
    angles_deg: Vec<f64>,
    multipliers: Vec<f64>,
}

/// Why a tilt table cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TiltError {
    #[error("a tilt table needs at least one angle")]
    Empty,
    #[error("{angles} tilt angles but {multipliers} multiplying factors")]
    Mismatch { angles: usize, multipliers: usize },
    #[error("tilt angles must increase strictly: {prev}° is followed by {next}°")]
    NotIncreasing { prev: f64, next: f64 },
    #[error("tilt multiplying factor {index} is {value}; expected a finite number ≥ 0")]
    BadMultiplier { index: usize, value: f64 },
}

impl TiltTable {
    pub fn new(
        geometry: LampToLuminaire,
        angles_deg: Vec<f64>,
        multipliers: Vec<f64>,
    ) -> Result<Self, TiltError> {
        if angles_deg.is_empty() {
            return Err(TiltError::Empty);
        }
        if angles_deg.len() != multipliers.len() {
            return Err(TiltError::Mismatch {
                angles: angles_deg.len(),
                multipliers: multipliers.len(),
            });
        }
        if let Some(w) = angles_deg.windows(2).find(|w| !(w[1] > w[0])) {
            return Err(TiltError::NotIncreasing {
                prev: w[0],
                next: w[1],
            });
        }
        if let Some((i, &m)) = multipliers
            .iter()
            .enumerate()
            .find(|(_, m)| !(m.is_finite() && **m >= 0.0))
        {
            return Err(TiltError::BadMultiplier {
                index: i + 1,
                value: m,
            });
        }
        Ok(Self {
            geometry,
            angles_deg,
            multipliers,
        })
    }

    pub fn angles_deg(&self) -> &[f64] {
        &self.angles_deg
    }

    pub fn multipliers(&self) -> &[f64] {
        &self.multipliers
    }

    /// `f(τ)`: linear between the listed angles, the end values outside them.
    pub fn multiplier_at(&self, tilt_deg: f64) -> f64 {
        let a = &self.angles_deg;
        let m = &self.multipliers;
        let last = a.len() - 1;
        if !(tilt_deg > a[0]) {
            return m[0];
        }
        if tilt_deg >= a[last] {
            return m[last];
        }
        // First index with a[k] > τ; 1 ≤ k ≤ last here.
        let k = a.partition_point(|&x| x <= tilt_deg);
        let t = (tilt_deg - a[k - 1]) / (a[k] - a[k - 1]);
        m[k - 1] + t * (m[k] - m[k - 1])
    }
}

/// Tilt angle τ (degrees, 0…180) of a luminaire whose measured up axis points along `up_world`
/// (world frame, z up): the angle between the two, `atan2(|ẑ × u|, ẑ · u)` (accurate near 0°).
pub fn tilt_deg_from_up(up_world: DVec3) -> f64 {
    let (sin, cos) = (up_world.truncate().length(), up_world.z);
    sin.atan2(cos).to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> TiltTable {
        TiltTable::new(
            LampToLuminaire::Vertical,
            vec![0.0, 30.0, 90.0],
            vec![1.0, 0.9, 0.6],
        )
        .unwrap()
    }

    #[test]
    fn linear_between_angles_and_held_outside() {
        let t = table();
        assert_eq!(t.multiplier_at(0.0), 1.0);
        assert_eq!(t.multiplier_at(30.0), 0.9);
        assert!((t.multiplier_at(15.0) - 0.95).abs() < 1e-15);
        assert!((t.multiplier_at(60.0) - 0.75).abs() < 1e-15);
        assert_eq!(t.multiplier_at(-5.0), 1.0);
        assert_eq!(t.multiplier_at(120.0), 0.6);
        assert_eq!(t.multiplier_at(f64::NAN), 1.0);
    }

    #[test]
    fn tilt_angle_of_the_up_axis() {
        assert_eq!(tilt_deg_from_up(DVec3::Z), 0.0);
        assert!((tilt_deg_from_up(DVec3::X) - 90.0).abs() < 1e-12);
        assert!((tilt_deg_from_up(-DVec3::Z) - 180.0).abs() < 1e-12);
        let a = 25f64.to_radians();
        let up = DVec3::new(0.0, -a.sin(), a.cos()) * 3.0;
        assert!((tilt_deg_from_up(up) - 25.0).abs() < 1e-12);
        let f = table().multiplier_at(tilt_deg_from_up(up));
        assert!((f - (1.0 - 0.1 * 25.0 / 30.0)).abs() < 1e-12);
    }

    #[test]
    fn geometry_codes_round_trip() {
        for code in 1..=3 {
            assert_eq!(LampToLuminaire::from_code(code).unwrap().code(), code);
        }
        assert_eq!(LampToLuminaire::from_code(4), None);
    }

    #[test]
    fn invalid_tables_are_refused() {
        let g = LampToLuminaire::Vertical;
        assert_eq!(TiltTable::new(g, vec![], vec![]), Err(TiltError::Empty));
        assert!(matches!(
            TiltTable::new(g, vec![0.0, 10.0], vec![1.0]),
            Err(TiltError::Mismatch { .. })
        ));
        assert!(matches!(
            TiltTable::new(g, vec![0.0, 10.0, 10.0], vec![1.0; 3]),
            Err(TiltError::NotIncreasing { .. })
        ));
        assert!(matches!(
            TiltTable::new(g, vec![0.0, 10.0], vec![1.0, -0.1]),
            Err(TiltError::BadMultiplier { index: 2, .. })
        ));
        // One pair is a constant factor.
        let one = TiltTable::new(g, vec![0.0], vec![0.8]).unwrap();
        assert_eq!(one.multiplier_at(45.0), 0.8);
    }
}
