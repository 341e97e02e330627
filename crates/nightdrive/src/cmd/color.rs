//! `nightdrive color`: the colour of a lamp from a CCT, a spectrum or a chromaticity.
//!
//! Forms:
//! * `--cct K [--method planck|kang|daylight]` — Planckian locus by exact integration (default), the Kang 2002
//!   fit, or the CIE daylight (D series) locus;
//! * `--spectrum FILE.csv` — a `wavelength_nm,value` spectrum; also prints its CCT and Duv (closest point of
//!   the exact Planckian locus in CIE 1960 uv) and luminous efficacy over the sampled range;
//! * `--xy X,Y` — a CIE 1931 chromaticity (CCT and Duv too when |Duv| ≤ 0.05).
//!
//! Prints xy, CIE 1960 uv, CIE 1976 u′v′, XYZ with Y = 1, linear RGB in `--space` scaled so that the largest
//! component is 1, and the 8-bit encoded value (the space's transfer function, components clipped to
//! [0, 1]). `--json` gives keys `x`, `y`, `u`, `v`, `u_prime`, `v_prime`, `X`, `Y`, `Z`, `rgb_linear`, `rgb8`,
//! `in_gamut`, `space`, `source`, and `cct`, `duv` (spectrum, xy), `efficacy_lm_per_w` (spectrum).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use colorimetry::RgbSpace;
use colorimetry::chroma::{xy_to_upvp1976, xy_to_uv1960, xy_to_xyz};
use colorimetry::report::{CctMethod, ColorReport, ReportError};

use super::util::parse_floats;

/// How `--cct` becomes a chromaticity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Planck's law integrated against the CIE 1931 2° CMFs (exact).
    Planck,
    /// Kang et al. 2002 cubic fit (1667–25000 K).
    Kang,
    /// CIE daylight locus, D series (4000–25000 K).
    Daylight,
}

#[derive(clap::Args)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["cct", "spectrum", "xy"])))]
pub struct Args {
    /// Correlated colour temperature, K
    #[arg(long, value_name = "K", allow_negative_numbers = true)]
    pub cct: Option<f64>,
    /// How to turn --cct into a chromaticity
    #[arg(long, value_enum, default_value = "planck", requires = "cct")]
    pub method: Method,
    /// Spectrum CSV (wavelength_nm,value per line; # comments and one header line allowed)
    #[arg(long, value_name = "FILE.csv")]
    pub spectrum: Option<PathBuf>,
    /// CIE 1931 chromaticity
    #[arg(long, value_name = "X,Y", allow_hyphen_values = true)]
    pub xy: Option<String>,
    /// RGB space: srgb, rec709, rec2020, display-p3, dci-p3, adobe-rgb, cie-rgb, acescg
    #[arg(long, value_name = "NAME", default_value = "srgb")]
    pub space: String,
    /// Print JSON instead of text
    #[arg(long)]
    pub json: bool,
}

impl From<Method> for CctMethod {
    fn from(m: Method) -> Self {
        match m {
            Method::Planck => CctMethod::Planck,
            Method::Kang => CctMethod::Kang,
            Method::Daylight => CctMethod::Daylight,
        }
    }
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let space = RgbSpace::by_name(&args.space).with_context(|| {
        format!(
            "--space: unknown colour space {:?}; expected one of {}",
            args.space,
            RgbSpace::NAMES.join(", ")
        )
    })?;
    // The report is `colorimetry::report`'s; its errors leave the argument to us.
    let report = if let Some(k) = args.cct {
        ColorReport::from_cct(k, args.method.into(), space).map_err(|e| match e {
            ReportError::NotATemperature(_) => anyhow::anyhow!("--cct: {e}"),
            _ => anyhow::anyhow!("--cct {e}"),
        })?
    } else if let Some(path) = &args.spectrum {
        ColorReport::from_spectrum(path, space)?
    } else if let Some(text) = &args.xy {
        let xy = parse_floats::<2>(text, "--xy")?;
        ColorReport::from_xy(xy, space).map_err(|e| anyhow::anyhow!("--xy: {e}"))?
    } else {
        bail!("give one of --cct, --spectrum or --xy");
    };
    print_report(&report, args.json)?;
    Ok(ExitCode::SUCCESS)
}

fn print_report(r: &ColorReport, json: bool) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string_pretty(&r.to_json())?);
    } else {
        let xyz = xy_to_xyz(r.xy);
        let uv = xy_to_uv1960(r.xy);
        let upvp = xy_to_upvp1976(r.xy);
        let (rgb_linear, in_gamut, rgb8) = r.rgb();
        println!("source:      {}", r.source);
        println!("xy:          {:.5}, {:.5}", r.xy[0], r.xy[1]);
        println!("uv (1960):   {:.5}, {:.5}", uv[0], uv[1]);
        println!("u'v' (1976): {:.5}, {:.5}", upvp[0], upvp[1]);
        println!("XYZ (Y = 1): {:.5}, {:.5}, {:.5}", xyz[0], xyz[1], xyz[2]);
        if let Some((cct, duv)) = r.cct_duv {
            println!("CCT:         {cct:.1} K, Duv {duv:+.5}");
        }
        if let Some(k) = r.efficacy_lm_per_w {
            println!("efficacy:    {k:.2} lm/W (over the sampled range)");
        }
        println!(
            "{} linear: {:.5}, {:.5}, {:.5} (max = 1){}",
            r.space.name,
            rgb_linear[0],
            rgb_linear[1],
            rgb_linear[2],
            if in_gamut {
                ""
            } else {
                "  OUT OF GAMUT (negative component)"
            }
        );
        println!(
            "{} 8-bit:  {}, {}, {}",
            r.space.name, rgb8[0], rgb8[1], rgb8[2]
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use colorimetry::chroma::cct_duv;
    use colorimetry::math::mul_vec;

    fn report(xy: [f64; 2], space: &str) -> ColorReport {
        ColorReport {
            source: String::new(),
            xy,
            cct_duv: cct_duv(xy).ok(),
            efficacy_lm_per_w: None,
            space: RgbSpace::by_name(space).unwrap(),
        }
    }

    #[test]
    fn json_keys_and_d65_white() {
        let v = report([0.3127, 0.3290], "srgb").to_json();
        for k in [
            "x",
            "y",
            "X",
            "Y",
            "Z",
            "rgb_linear",
            "rgb8",
            "u",
            "v",
            "cct",
            "duv",
        ] {
            assert!(v.get(k).is_some(), "missing key {k}");
        }
        assert_eq!(v["Y"], 1.0);
        assert_eq!(v["rgb8"], serde_json::json!([255, 255, 255]));
        // D65: u = 0.1978, v = 0.3122 (CIE 015); CCT ≈ 6504 K, Duv ≈ +0.0032.
        assert!((v["u"].as_f64().unwrap() - 0.1978).abs() < 1e-4);
        assert!((v["cct"].as_f64().unwrap() - 6504.0).abs() < 3.0);
    }

    #[test]
    fn illuminant_a_in_srgb() {
        // Illuminant A (0.44757, 0.40745): sRGB linear ≈ (1, 0.4476, 0.1265) after scaling to max 1
        // (XYZ→sRGB matrix, the inverse NPM of the sRGB primaries and D65 to 7 decimals, applied by
        // hand: R = 3.2409699·1.098466 − 1.5373832 − 0.4986108·0.355823).
        let r = report([0.44757, 0.40745], "srgb");
        let (lin, in_gamut, rgb8) = r.rgb();
        let xyz = [0.44757 / 0.40745, 1.0, (1.0 - 0.44757 - 0.40745) / 0.40745];
        let m = [
            [3.2409699, -1.5373832, -0.4986108],
            [-0.9692436, 1.8759675, 0.0415551],
            [0.0556301, -0.2039770, 1.0569715],
        ];
        let by_hand = mul_vec(&m, xyz);
        for i in 0..3 {
            assert!(
                (lin[i] - by_hand[i] / by_hand[0]).abs() < 1e-5,
                "{lin:?} vs {by_hand:?}"
            );
        }
        assert!(in_gamut);
        assert_eq!(rgb8[0], 255);
        // sRGB encode of 0.4476 → 0.6990 → 178.
        assert_eq!(rgb8[1], 178);
    }
}
