//! The colour of a lamp from a CCT, a spectrum or a chromaticity, as `nightdrive color` and the
//! Python package's `nightdrive.color` report it: one builder for both.
//!
//! A [`ColorReport`] holds the chromaticity and where it came from; [`ColorReport::to_json`] gives
//! keys `x`, `y`, `u`, `v` (CIE 1960), `u_prime`, `v_prime` (CIE 1976), `X`, `Y`, `Z` (Y = 1),
//! `rgb_linear` (in the chosen space, largest component 1), `rgb8` (its transfer function,
//! components clipped to [0, 1]), `in_gamut`, `space`, `source`, and `cct`, `duv` (spectrum,
//! xy), `efficacy_lm_per_w` (spectrum).

use std::path::Path;

use crate::chroma::{
    cct_duv, daylight_xy, kang2002_xy, planck_xy, xy_to_upvp1976, xy_to_uv1960, xy_to_xyz,
    xyz_to_xy,
};
use crate::math::mul_vec;
use crate::spectrum::SampledSpectrum;
use crate::{ColorError, RgbSpace};

/// How a CCT becomes a chromaticity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CctMethod {
    /// Planck's law integrated against the CIE 1931 2° CMFs (exact).
    Planck,
    /// Kang et al. 2002 cubic fit (1667–25000 K).
    Kang,
    /// CIE daylight locus, D series (4000–25000 K).
    Daylight,
}

impl CctMethod {
    /// Every method's name, as [`CctMethod::name`] gives it.
    pub const NAMES: [&'static str; 3] = ["planck", "kang", "daylight"];

    /// "planck", "kang" or "daylight".
    pub fn name(self) -> &'static str {
        match self {
            Self::Planck => "planck",
            Self::Kang => "kang",
            Self::Daylight => "daylight",
        }
    }

    /// The method called `name` (as [`CctMethod::name`] spells it).
    pub fn by_name(name: &str) -> Option<Self> {
        match name {
            "planck" => Some(Self::Planck),
            "kang" => Some(Self::Kang),
            "daylight" => Some(Self::Daylight),
            _ => None,
        }
    }
}

/// Why an input has no colour report. The messages leave out which argument it was: the caller
/// says that (the CLI: `--cct: …`, `--cct …`, `--xy: …`).
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A CCT that is not a finite number.
    #[error("{0} is not a temperature in K")]
    NotATemperature(f64),
    /// A CCT outside the method's range.
    #[error("{kelvin}: {reason}")]
    CctRange {
        /// The temperature given, K.
        kelvin: f64,
        /// Why the method has no chromaticity for it.
        reason: ColorError,
    },
    /// An xy pair that is no chromaticity.
    #[error("({0}, {1}) is not a chromaticity: need x ≥ 0, y > 0, x + y ≤ 1")]
    NotAChromaticity(f64, f64),
    /// A spectrum file that cannot be read (its own located message).
    #[error(transparent)]
    Spectrum(ColorError),
    /// A spectrum without luminance.
    #[error("{path}: the spectrum has no positive luminance within 360–830 nm (XYZ = {xyz:?})")]
    NoLuminance {
        /// The spectrum file.
        path: String,
        /// Its tristimulus values.
        xyz: [f64; 3],
    },
    /// A spectrum whose chromaticity has no CCT.
    #[error("{path}: no CCT")]
    NoCct {
        /// The spectrum file.
        path: String,
        /// Why its chromaticity has no CCT.
        source: ColorError,
    },
}

/// A computed colour, before printing.
#[derive(Clone, Debug)]
pub struct ColorReport {
    /// Where it came from ("cct 4300 K (planck)", "spectrum FILE", "xy X,Y").
    pub source: String,
    /// CIE 1931 chromaticity.
    pub xy: [f64; 2],
    /// CCT (K) and Duv, where known.
    pub cct_duv: Option<(f64, f64)>,
    /// Luminous efficacy of a spectrum over its sampled range (lm/W).
    pub efficacy_lm_per_w: Option<f64>,
    /// The RGB space of `rgb_linear` and `rgb8`.
    pub space: RgbSpace,
}

impl ColorReport {
    /// A correlated colour temperature in K, by `method`.
    pub fn from_cct(kelvin: f64, method: CctMethod, space: RgbSpace) -> Result<Self, ReportError> {
        if !kelvin.is_finite() {
            return Err(ReportError::NotATemperature(kelvin));
        }
        let xy = match method {
            CctMethod::Planck => planck_xy(kelvin),
            CctMethod::Kang => kang2002_xy(kelvin),
            CctMethod::Daylight => daylight_xy(kelvin),
        }
        .map_err(|reason| ReportError::CctRange { kelvin, reason })?;
        Ok(Self {
            source: format!("cct {kelvin} K ({})", method.name()),
            xy,
            cct_duv: None,
            efficacy_lm_per_w: None,
            space,
        })
    }

    /// A `wavelength_nm,value` spectrum CSV: its chromaticity, CCT, Duv and efficacy.
    pub fn from_spectrum(path: &Path, space: RgbSpace) -> Result<Self, ReportError> {
        let s = SampledSpectrum::from_csv_file(path).map_err(ReportError::Spectrum)?;
        let xyz = s.to_xyz();
        let name = path.display().to_string();
        if !(xyz[1] > 0.0) || xyz.iter().any(|v| *v < 0.0) {
            return Err(ReportError::NoLuminance { path: name, xyz });
        }
        let xy = xyz_to_xy(xyz);
        let cd = cct_duv(xy).map_err(|source| ReportError::NoCct {
            path: name.clone(),
            source,
        })?;
        Ok(Self {
            source: format!("spectrum {name}"),
            xy,
            cct_duv: Some(cd),
            efficacy_lm_per_w: s.luminous_efficacy_lm_per_w(),
            space,
        })
    }

    /// A CIE 1931 chromaticity (CCT and Duv too where they exist).
    pub fn from_xy(xy: [f64; 2], space: RgbSpace) -> Result<Self, ReportError> {
        let [x, y] = xy;
        if !(x >= 0.0 && y > 0.0 && x + y <= 1.0) {
            return Err(ReportError::NotAChromaticity(x, y));
        }
        Ok(Self {
            source: format!("xy {x},{y}"),
            xy,
            cct_duv: cct_duv(xy).ok(),
            efficacy_lm_per_w: None,
            space,
        })
    }

    /// Linear RGB with max component 1, whether all components are ≥ 0, and the 8-bit encoded
    /// value.
    pub fn rgb(&self) -> ([f64; 3], bool, [u8; 3]) {
        let rgb = mul_vec(&self.space.rgb_from_xyz(), xy_to_xyz(self.xy));
        let max = rgb.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let rgb_linear = rgb.map(|c| c / max);
        let in_gamut = rgb_linear.iter().all(|c| *c >= -1e-12);
        let rgb8 = rgb_linear.map(|c| (self.space.encode(c.clamp(0.0, 1.0)) * 255.0).round() as u8);
        (rgb_linear, in_gamut, rgb8)
    }

    /// The JSON of `nightdrive color --json` (module doc).
    pub fn to_json(&self) -> serde_json::Value {
        let xyz = xy_to_xyz(self.xy);
        let uv = xy_to_uv1960(self.xy);
        let upvp = xy_to_upvp1976(self.xy);
        let (rgb_linear, in_gamut, rgb8) = self.rgb();
        let mut v = serde_json::json!({
            "source": self.source,
            "space": self.space.name,
            "x": self.xy[0], "y": self.xy[1],
            "u": uv[0], "v": uv[1],
            "u_prime": upvp[0], "v_prime": upvp[1],
            "X": xyz[0], "Y": xyz[1], "Z": xyz[2],
            "rgb_linear": rgb_linear,
            "rgb8": rgb8,
            "in_gamut": in_gamut,
        });
        if let Some((cct, duv)) = self.cct_duv {
            v["cct"] = cct.into();
            v["duv"] = duv.into();
        }
        if let Some(k) = self.efficacy_lm_per_w {
            v["efficacy_lm_per_w"] = k.into();
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn srgb() -> RgbSpace {
        RgbSpace::by_name("srgb").unwrap()
    }

    /// Refusals name what is wrong and nothing of the caller's arguments.
    #[test]
    fn refusals() {
        let e = ColorReport::from_cct(f64::NAN, CctMethod::Planck, srgb()).unwrap_err();
        assert_eq!(e.to_string(), "NaN is not a temperature in K");
        let e = ColorReport::from_cct(-5.0, CctMethod::Planck, srgb()).unwrap_err();
        assert!(
            e.to_string().starts_with("-5: ") && e.to_string().contains("100..1e6 K"),
            "{e}"
        );
        let e = ColorReport::from_xy([-0.1, 0.3], srgb()).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("(-0.1, 0.3) is not a chromaticity"),
            "{e}"
        );
    }

    /// D65's chromaticity: CCT ≈ 6504 K (CIE 015), white in sRGB; a CCT names its method.
    #[test]
    fn d65_and_sources() {
        let r = ColorReport::from_xy([0.3127, 0.3290], srgb()).unwrap();
        let (cct, _) = r.cct_duv.unwrap();
        assert!((cct - 6504.0).abs() < 3.0, "{cct}");
        assert_eq!(r.rgb().2, [255, 255, 255]);
        assert_eq!(r.to_json()["source"], "xy 0.3127,0.329");
        let r = ColorReport::from_cct(4300.0, CctMethod::Kang, srgb()).unwrap();
        assert_eq!(r.source, "cct 4300 K (kang)");
        for name in CctMethod::NAMES {
            assert_eq!(CctMethod::by_name(name).unwrap().name(), name);
        }
    }
}
