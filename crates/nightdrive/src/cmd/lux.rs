//! `nightdrive lux`: the virtual lux meter — illuminance at a point on a surface from one lamp,
//! no occlusion.
//!
//! `E = f_tilt · I(d) · cos α / r²` (lx), `v = point − lamp`, `r = |v|`, `d = lamp_from_world · v`,
//! `cos α = n̂ · (−v̂)`, and 0 where the surface faces away (cos α ≤ 0). `f_tilt` is the file's
//! TILT factor at the lamp's tilt (its up axis from the world's +z, `photometry::tilt`), 1 for a
//! file without tilt data.
//!
//! The lamp frame is placed directly in world coordinates (metres, degrees):
//! `world_from_lamp = T(pos) · Rz(yaw) · Ry(pitch) · Rx(roll)`, right-handed rotations about the
//! world axes z, y, x (intrinsic z-y'-x''). With the lamp frame x forward, y left, z up this gives
//! the project's signs: positive yaw turns the beam LEFT (+x toward +y), positive pitch aims it
//! DOWN (a right-handed rotation about +y takes +x toward −z), positive roll puts the right side
//! down (+y, the left side, goes up). Tests below pin each sign.
//!
//! Forms: `--at X,Y,Z --normal NX,NY,NZ [--json]` for one point (printed to 4 significant
//! digits, whole lux from 1000 lx, as a lux meter shows it; JSON `{ "lux": …, "tilt_factor": … }`
//! with the full f64), or
//! `--points FILE.csv [-o OUT.csv]` for many: a header naming at least the columns x,y,z,nx,ny,nz
//! (any order, other columns kept), one point per line; the output repeats every input column and
//! appends `lux`, to OUT.csv (written atomically) or stdout.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use glam::{DAffine3, DVec3};
use rayon::prelude::*;

use super::util::parse_floats;

#[derive(clap::Args)]
pub struct Args {
    /// Photometry file (IES LM-63 or EULUMDAT)
    pub file: PathBuf,
    /// Lamp position (photometric centre) in world coordinates, metres
    #[arg(
        long,
        value_name = "X,Y,Z",
        default_value = "0,0,0",
        allow_hyphen_values = true
    )]
    pub lamp_pos: String,
    /// Lamp rotation in degrees: yaw (+ turns left), pitch (+ aims down), roll (+ right side down)
    #[arg(
        long,
        value_name = "YAW,PITCH,ROLL",
        default_value = "0,0,0",
        allow_hyphen_values = true
    )]
    pub lamp_rot: String,
    /// The point, world coordinates in metres
    #[arg(
        long,
        value_name = "X,Y,Z",
        allow_hyphen_values = true,
        required_unless_present = "points",
        conflicts_with = "points"
    )]
    pub at: Option<String>,
    /// Surface normal at the point (world, any length > 0)
    #[arg(
        long,
        value_name = "NX,NY,NZ",
        allow_hyphen_values = true,
        required_unless_present = "points",
        conflicts_with = "points"
    )]
    pub normal: Option<String>,
    /// CSV of points with columns x,y,z,nx,ny,nz (header line first)
    #[arg(long, value_name = "FILE.csv")]
    pub points: Option<PathBuf>,
    /// Output CSV for --points (default: stdout)
    #[arg(
        short = 'o',
        long = "output",
        value_name = "OUT.csv",
        requires = "points"
    )]
    pub output: Option<PathBuf>,
    /// Print JSON `{ "lux": … }` (single point)
    #[arg(long, conflicts_with = "points")]
    pub json: bool,
}

/// `world_from_lamp = T(pos) · Rz(yaw) · Ry(pitch) · Rx(roll)`, angles in degrees (module doc;
/// `photometry::lux_meter::world_from_lamp_deg`).
pub fn world_from_lamp(pos_m: DVec3, yaw_deg: f64, pitch_deg: f64, roll_deg: f64) -> DAffine3 {
    photometry::lux_meter::world_from_lamp_deg(pos_m, [yaw_deg, pitch_deg, roll_deg])
}

/// `v` as a lux meter shows it: 4 significant digits for 0.001 ≤ |v| < 1000 (trailing zeros
/// kept: "25.00"), whole lux up to 10⁶, otherwise `1.234e-5` style.
fn four_digits(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    // Rounded first, so that 9.9996 counts as 10.00, not 9.9996 with one digit too many.
    let rounded: f64 = format!("{v:.3e}").parse().unwrap_or(v);
    let a = rounded.abs();
    if (1e3..1e6).contains(&a) {
        format!("{v:.0}")
    } else if (1e-3..1e3).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{rounded:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}

/// Illuminance of a lamp without tilt data, with the checks a user boundary needs (the
/// meter's, `photometry::lux_meter`).
#[cfg(test)]
fn lux_at(
    sampler: &photometry::sample::Sampler,
    world_from_lamp: &DAffine3,
    point: DVec3,
    normal: DVec3,
) -> Result<f64, &'static str> {
    photometry::lux_meter::LuxMeter::new(sampler, None, *world_from_lamp).lux_at(point, normal)
}

pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let pos = DVec3::from_array(parse_floats::<3>(&args.lamp_pos, "--lamp-pos")?);
    let [yaw, pitch, roll] = parse_floats::<3>(&args.lamp_rot, "--lamp-rot")?;
    let xf = world_from_lamp(pos, yaw, pitch, roll);
    // Read the CSV before the lamp so a bad CSV is reported without parsing the lamp first.
    let text = match &args.points {
        Some(path) => Some(user_files::read_to_string(
            path,
            user_files::DEFAULT_MAX_BYTES,
        )?),
        None => None,
    };
    let table = match (&args.points, &text) {
        (Some(path), Some(text)) => Some(parse_points_csv(text, &path.display().to_string())?),
        _ => None,
    };
    let lamp = photometry::load_file(&args.file)?;
    let sampler = lamp.distribution.sampler();
    let meter = photometry::lux_meter::LuxMeter::new(&sampler, lamp.tilt.as_ref(), xf);
    let tilt_factor = meter.tilt_factor();
    match table {
        None => {
            let (Some(at), Some(normal)) = (&args.at, &args.normal) else {
                bail!("give --at X,Y,Z and --normal NX,NY,NZ, or --points FILE.csv");
            };
            let p = DVec3::from_array(parse_floats::<3>(at, "--at")?);
            let n = DVec3::from_array(parse_floats::<3>(normal, "--normal")?);
            let e = meter
                .lux_at(p, n)
                .map_err(|e| anyhow::anyhow!("--at/--normal: {e}"))?;
            if args.json {
                println!(
                    "{}",
                    serde_json::json!({ "lux": e, "tilt_factor": tilt_factor })
                );
            } else {
                println!("{} lx", four_digits(e));
            }
        }
        Some(table) => {
            let file = args.points.as_deref().unwrap_or(Path::new("")).display();
            // Every row in parallel; the first bad row (in file order) is the error.
            let lux: Vec<Result<f64, &'static str>> = table
                .rows
                .par_iter()
                .map(|row| meter.lux_at(row.point, row.normal))
                .collect();
            if let Some((row, e)) = table
                .rows
                .iter()
                .zip(&lux)
                .find_map(|(row, l)| l.err().map(|e| (row, e)))
            {
                bail!("{file}:{}: {e}", row.line);
            }
            let out = output_csv(&table, &lux);
            match &args.output {
                Some(path) => {
                    let inputs: Vec<_> = [Some(&args.file), args.points.as_ref()]
                        .into_iter()
                        .flatten()
                        .cloned()
                        .collect();
                    crate::cmd::util::write_outputs(&[(path, &out)], &inputs)?
                }
                None => std::io::Write::write_all(&mut std::io::stdout().lock(), &out)?,
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

struct PointRow<'a> {
    /// The row as read, without its line end.
    raw: &'a str,
    /// 1-based line number.
    line: usize,
    point: DVec3,
    normal: DVec3,
}

struct PointTable<'a> {
    header: Vec<String>,
    rows: Vec<PointRow<'a>>,
}

/// Rows formatted by one task of [`output_csv`].
const CHUNK_ROWS: usize = 4096;

/// The output CSV: the input header and rows, each with `,lux` appended (the shortest text that
/// reads back to the same f64), formatted in parallel.
fn output_csv(table: &PointTable, lux: &[Result<f64, &'static str>]) -> Vec<u8> {
    let mut out = table.header.join(",").into_bytes();
    out.extend_from_slice(b",lux\n");
    let chunks: Vec<Vec<u8>> = table
        .rows
        .par_chunks(CHUNK_ROWS)
        .zip(lux.par_chunks(CHUNK_ROWS))
        .map(|(rows, lux)| {
            let mut buf = Vec::with_capacity(rows.len() * 64);
            let mut text = zmij::Buffer::new();
            for (row, e) in rows.iter().zip(lux) {
                buf.extend_from_slice(row.raw.as_bytes());
                buf.push(b',');
                buf.extend_from_slice(text.format(*e.as_ref().unwrap_or(&f64::NAN)).as_bytes());
                buf.push(b'\n');
            }
            buf
        })
        .collect();
    for c in chunks {
        out.extend_from_slice(&c);
    }
    out
}

/// Parses the `--points` CSV: comma-separated, a header line, no quoting; blank lines skipped.
/// Errors name the file, the 1-based line and column (field) and what was expected.
fn parse_points_csv<'a>(text: &'a str, file: &str) -> anyhow::Result<PointTable<'a>> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let Some((hline, header)) = lines.next() else {
        bail!("{file}: expected a header line with columns x,y,z,nx,ny,nz, found an empty file");
    };
    let header: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    let col = |name: &str| -> anyhow::Result<usize> {
        header
            .iter()
            .position(|h| h.eq_ignore_ascii_case(name))
            .with_context(|| {
                format!(
                    "{file}:{}: expected a column named {name:?} in the header, found {:?}",
                    hline + 1,
                    header.join(",")
                )
            })
    };
    let idx = [
        col("x")?,
        col("y")?,
        col("z")?,
        col("nx")?,
        col("ny")?,
        col("nz")?,
    ];
    let mut rows = Vec::new();
    let mut fields: Vec<&str> = Vec::with_capacity(header.len());
    for (ln, line) in lines {
        let line = line.trim_end_matches('\r');
        if line.contains('"') {
            bail!(
                "{file}:{}: expected plain comma-separated numbers, found a quote",
                ln + 1
            );
        }
        fields.clear();
        fields.extend(line.split(',').map(str::trim));
        if fields.len() != header.len() {
            bail!(
                "{file}:{}: expected {} fields as in the header, found {}",
                ln + 1,
                header.len(),
                fields.len()
            );
        }
        let mut v = [0.0f64; 6];
        for (k, &c) in idx.iter().enumerate() {
            let f = fields[c];
            v[k] = f
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .with_context(|| {
                    format!(
                        "{file}:{}:{}: expected a number for column {:?}, found {f:?}",
                        ln + 1,
                        c + 1,
                        header[c]
                    )
                })?;
        }
        rows.push(PointRow {
            raw: line,
            line: ln + 1,
            point: DVec3::new(v[0], v[1], v[2]),
            normal: DVec3::new(v[3], v[4], v[5]),
        });
    }
    Ok(PointTable { header, rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use photometry::{IntensityDistribution, PhotometricType, Symmetry};

    /// A Type A lamp with I = 1000 + 40·H + 100·V (cd) over H, V ∈ [−30, 30]: bilinear, so the
    /// sampled value anywhere in range is this closed form.
    fn ramp_lamp() -> IntensityDistribution {
        let ax: Vec<f64> = (0..=12).map(|k| -30.0 + 5.0 * k as f64).collect();
        let mut cd = Vec::new();
        for &h in &ax {
            for &v in &ax {
                cd.push(1000.0 + 40.0 * h + 100.0 * v);
            }
        }
        IntensityDistribution::new(PhotometricType::A, ax.clone(), ax, cd, Symmetry::None).unwrap()
    }

    #[test]
    fn positive_pitch_aims_down() {
        // Ry(+10°) takes the lamp's +x to (cos 10°, 0, −sin 10°): below the horizon.
        let xf = world_from_lamp(DVec3::ZERO, 0.0, 10.0, 0.0);
        let fwd = xf.transform_vector3(DVec3::X);
        assert!(
            fwd.z < 0.0 && (fwd.z + 10f64.to_radians().sin()).abs() < 1e-15,
            "{fwd}"
        );
        // A lamp 1 m up pitched 10° down: its axis meets the ground at x = 1/tan 10°. There the
        // lamp sees H = V = 0 (I = 1000 cd), r² = 1 + x², cos α = 1/r (normal +z).
        let d = ramp_lamp().sampler();
        let xf = world_from_lamp(DVec3::new(0.0, 0.0, 1.0), 0.0, 10.0, 0.0);
        let x = 1.0 / 10f64.to_radians().tan();
        let r2 = 1.0 + x * x;
        let want = 1000.0 * (1.0 / r2.sqrt()) / r2;
        let got = lux_at(&d, &xf, DVec3::new(x, 0.0, 0.0), DVec3::Z).unwrap();
        assert!(
            (got - want).abs() < 1e-9 * want,
            "expected {want} lx, got {got} lx"
        );
        // Seen from a lamp pitched down, a fixed road point appears higher (docs/conventions.md
        // §3): the ground point straight ahead at 20 m is at V = 10° − atan(1/20), not −atan(1/20).
        let e = lux_at(&d, &xf, DVec3::new(20.0, 0.0, 0.0), DVec3::Z).unwrap();
        let v = 10.0 - (1.0f64 / 20.0).atan().to_degrees();
        let want = (1000.0 + 100.0 * v) * (1.0 / 401f64.sqrt()) / 401.0;
        assert!(
            (e - want).abs() < 1e-9 * want,
            "expected {want} lx, got {e} lx"
        );
    }

    #[test]
    fn positive_yaw_turns_left_and_roll_right_side_down() {
        let fwd = world_from_lamp(DVec3::ZERO, 30.0, 0.0, 0.0).transform_vector3(DVec3::X);
        assert!(fwd.y > 0.0, "yaw + turns toward +y (left): {fwd}");
        let left = world_from_lamp(DVec3::ZERO, 0.0, 0.0, 15.0).transform_vector3(DVec3::Y);
        assert!(
            left.z > 0.0,
            "roll + lifts the left side, so the right side goes down: {left}"
        );
        // Yawed lamp: a wall point 10 m ahead of the world origin and 2 m to the world's left
        // (y = +2), normal facing the lamp (−x). Lamp yawed 11.3099° = atan(2/10) left: the point
        // is on its axis, H = V = 0 → I = 1000 cd, r² = 104, cos α = 10/√104.
        let d = ramp_lamp().sampler();
        let yaw = (0.2f64).atan().to_degrees();
        let xf = world_from_lamp(DVec3::ZERO, yaw, 0.0, 0.0);
        let got = lux_at(&d, &xf, DVec3::new(10.0, 2.0, 0.0), DVec3::NEG_X).unwrap();
        let want = 1000.0 * (10.0 / 104f64.sqrt()) / 104.0;
        assert!(
            (got - want).abs() < 1e-9 * want,
            "expected {want} lx, got {got} lx"
        );
        // Unrotated, the same point is 11.31° LEFT: H = −11.31° → I = 1000 − 40·11.31.
        let got = lux_at(
            &d,
            &world_from_lamp(DVec3::ZERO, 0.0, 0.0, 0.0),
            DVec3::new(10.0, 2.0, 0.0),
            DVec3::NEG_X,
        )
        .unwrap();
        let want = (1000.0 - 40.0 * yaw) * (10.0 / 104f64.sqrt()) / 104.0;
        assert!(
            (got - want).abs() < 1e-9 * want,
            "expected {want} lx, got {got} lx"
        );
        // Rolled 90° (right side down): the lamp's left (+y) points to world +z, so a point above
        // the axis in world (z = +1 at 10 m) is seen to the lamp's LEFT: H = −atan(0.1), V = 0.
        let xf = world_from_lamp(DVec3::ZERO, 0.0, 0.0, 90.0);
        let got = lux_at(&d, &xf, DVec3::new(10.0, 0.0, 1.0), DVec3::NEG_X).unwrap();
        let h = (0.1f64).atan().to_degrees();
        let want = (1000.0 - 40.0 * h) * (10.0 / 101f64.sqrt()) / 101.0;
        assert!(
            (got - want).abs() < 1e-9 * want,
            "expected {want} lx, got {got} lx"
        );
    }

    #[test]
    fn one_point_prints_four_significant_digits() {
        for (v, text) in [
            (0.070_970_280_336_864_88, "0.07097"),
            (25.0, "25.00"),
            (9.999_6, "10.00"),
            (92.487, "92.49"),
            (999.96, "1000"),
            (38_293.04, "38293"),
            (2.5e6, "2.500e6"),
            (1.234_56e-5, "1.235e-5"),
            (0.0, "0"),
        ] {
            assert_eq!(four_digits(v), text, "{v}");
        }
    }

    #[test]
    fn facing_away_is_zero_and_bad_points_are_errors() {
        let d = ramp_lamp().sampler();
        let xf = world_from_lamp(DVec3::ZERO, 0.0, 0.0, 0.0);
        assert_eq!(
            lux_at(&d, &xf, DVec3::new(10.0, 0.0, 0.0), DVec3::X).unwrap(),
            0.0
        );
        assert!(lux_at(&d, &xf, DVec3::ZERO, DVec3::X).is_err());
        assert!(lux_at(&d, &xf, DVec3::X, DVec3::ZERO).is_err());
    }

    #[test]
    fn csv_errors_name_line_and_column() {
        let t = parse_points_csv(
            "id,x,y,z,nx,ny,nz\na,1,2,3,0,0,1\nb,1,2,zz,0,0,1\n",
            "p.csv",
        );
        let msg = format!("{:#}", t.err().unwrap());
        assert_eq!(
            msg,
            "p.csv:3:4: expected a number for column \"z\", found \"zz\""
        );
        let t = parse_points_csv("x,y,z,nx,ny\n", "p.csv");
        assert!(format!("{:#}", t.err().unwrap()).contains("expected a column named \"nz\""));
        let ok = parse_points_csv("nz,ny,nx,z,y,x\r\n1,0,0,3,2,1\r\n\r\n", "p.csv").unwrap();
        assert_eq!(ok.rows.len(), 1);
        assert_eq!(ok.rows[0].point, DVec3::new(1.0, 2.0, 3.0));
        assert_eq!(ok.rows[0].normal, DVec3::new(0.0, 0.0, 1.0));
    }

    /// `--points` keeps every input column in order and appends `lux`, each value the
    /// single-point path's; across parallel chunks the first bad row in file order is the error.
    #[test]
    fn points_file_rows_keep_their_columns_and_order() {
        let dir = tempfile::tempdir().unwrap();
        let lamp = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/lamps/low-beam.ies");
        let (pts, out) = (dir.path().join("p.csv"), dir.path().join("o.csv"));
        let n = 3 * CHUNK_ROWS + 5;
        let mut text = String::from("id,x,y,z,nx,ny,nz\n");
        for k in 0..n {
            text.push_str(&format!(
                "p{k},{},{},0,0,0,1\n",
                5.0 + k as f64 * 0.01,
                -2.0 + (k % 7) as f64
            ));
        }
        std::fs::write(&pts, &text).unwrap();
        let args = |points: &Path| Args {
            file: lamp.clone(),
            lamp_pos: "0,0,0.65".into(),
            lamp_rot: "2,1,0".into(),
            at: None,
            normal: None,
            points: Some(points.to_path_buf()),
            output: Some(out.clone()),
            json: false,
        };
        assert_eq!(run(args(&pts)).unwrap(), ExitCode::SUCCESS);
        let sampler = photometry::load_file(&lamp).unwrap().distribution.sampler();
        let xf = world_from_lamp(DVec3::new(0.0, 0.0, 0.65), 2.0, 1.0, 0.0);
        let got = std::fs::read_to_string(&out).unwrap();
        let mut lines = got.lines();
        assert_eq!(lines.next(), Some("id,x,y,z,nx,ny,nz,lux"));
        let (input, mut rows) = (text.lines().skip(1), 0);
        for (line, want_raw) in lines.zip(input) {
            let (raw, lux) = line.rsplit_once(',').unwrap();
            assert_eq!(raw, want_raw);
            let f: Vec<f64> = raw.split(',').skip(1).map(|v| v.parse().unwrap()).collect();
            let want = lux_at(&sampler, &xf, DVec3::new(f[0], f[1], f[2]), DVec3::Z).unwrap();
            assert_eq!(lux.parse::<f64>().unwrap(), want, "{line}");
            rows += 1;
        }
        assert_eq!(rows, n);
        // Two bad rows in different chunks: the first is named.
        let mut bad: Vec<String> = text.lines().map(String::from).collect();
        bad[2 * CHUNK_ROWS] = "q,1,0,0,0,0,0".into();
        bad[CHUNK_ROWS + 3] = "q,2,0,0,0,0,0".into();
        let bad_pts = dir.path().join("bad.csv");
        std::fs::write(&bad_pts, bad.join("\n")).unwrap();
        let e = run(args(&bad_pts)).unwrap_err().to_string();
        assert!(
            e.ends_with(&format!(
                "bad.csv:{}: the normal is the zero vector",
                CHUNK_ROWS + 4
            )),
            "{e}"
        );
    }
}
