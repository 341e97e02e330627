//! Scene files with includes. The input is a top scene file and, after the line
//! [`SEPARATOR`], the fragment it may include as [`FRAGMENT`]; both are written into a folder
//! laid out like `examples/` (a small lamp under each bundled lamp's name, small adaptive modules
//! under the bundled modules' names, the bundled car model and OpenDRIVE map) and loaded with
//! `scene::load`, the path every command takes. A top file whose lamp names [`FRAGMENT`] as its
//! `file` makes the fragment an adaptive module description.
//!
//! Every input loads under a small budget ([`FUZZ_LIMITS`], appended as the top file's
//! `[limits]`): a scene within the default budget may rightly take seconds and gigabytes, and a
//! fuzz run wants thousands of loads. An input with its own `[limits]` is skipped for the same
//! reason (the budget it asks for is its own).

use std::path::Path;

/// Separates the top scene file from the fragment in an input.
pub const SEPARATOR: &[u8] = b"\n#@@ fragment\n";
/// Where the fragment is written, relative to the top file.
pub const FRAGMENT: &str = "parts/fragment.toml";

/// The budget of a fuzzed scene.
pub const FUZZ_LIMITS: &str = "\n[limits]\nmax_triangles = 200000\nmax_lamps = 16\nmax_files = 8\nmax_pieces = 5000\n\
     max_pixels = 100000\n";

/// A complete Type C lamp, small enough to read thousands of times.
const LAMP: &str = "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 2 1 2 0 0 0\n1 1 0\n0 45 90\n0 90\n\
                    100 80 10\n100 70 5\n";

/// A Type A lamp over H −30…30°, V −10…10° (the bundled matrix module's file's range, so the
/// bundled windows tile it), standing in for `matrix-84.ies`.
const MATRIX_LAMP: &str = "IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 3 3 2 0 0 0\n1 1 0\n-10 0 10\n\
                           -30 0 30\n100 200 100\n200 60000 200\n100 200 100\n";

/// A two-segment module standing in for `matrix-84.toml`.
const MATRIX_MODULE: &str = "[adaptive]\nkind = \"segmented\"\nfile = \"matrix-84.ies\"\n\n\
                             [[segment]]\nname = \"l\"\nh_deg = [-30.0, 0.0]\nv_deg = [-10.0, 11.0]\n\n\
                             [[segment]]\nname = \"r\"\nh_deg = [0.0, 31.0]\nv_deg = [-10.0, 11.0]\n";

/// A 16 × 8 pixel module standing in for `pixel-dmd.toml`.
const PIXEL_MODULE: &str = "[adaptive]\nkind = \"pixel\"\nuniform_cd = 50000.0\nh_deg = [-7.0, 7.0]\n\
                            v_deg = [-3.5, 3.5]\npixels = [16, 8]\nfilter = \"bilinear\"\n";

pub fn scene(data: &[u8]) {
    let _ = parse(data);
}

pub fn parse(data: &[u8]) -> Result<(), String> {
    let (top, fragment) = split(data);
    let top = with_fuzz_limits(top).ok_or("sets its own [limits]")?;
    crate::scratch::with_dir("scene", set_up, |root| {
        let dir = root.join("scenes");
        std::fs::write(dir.join(FRAGMENT), fragment).map_err(crate::message)?;
        let path = dir.join("scene.toml");
        std::fs::write(&path, &top).map_err(crate::message)?;
        scene::load(&path).map(|_| ()).map_err(crate::message)
    })
}

/// The top file and the fragment of an input.
pub fn split(data: &[u8]) -> (&[u8], &[u8]) {
    match data.windows(SEPARATOR.len()).position(|w| w == SEPARATOR) {
        Some(i) => (&data[..i], &data[i + SEPARATOR.len()..]),
        None => (data, &[]),
    }
}

/// The input as a pair of files, the inverse of [`split`].
pub fn join(top: &[u8], fragment: &[u8]) -> Vec<u8> {
    [top, SEPARATOR, fragment].concat()
}

/// The top file with [`FUZZ_LIMITS`] appended; None when it has its own `[limits]`. Text that is
/// not TOML is left as it is: the loader refuses it before building anything.
fn with_fuzz_limits(top: &[u8]) -> Option<Vec<u8>> {
    let Ok(text) = std::str::from_utf8(top) else {
        return Some(top.to_vec());
    };
    match text.parse::<toml::Table>() {
        Ok(t) if t.contains_key("limits") => None,
        Ok(_) => Some([top, FUZZ_LIMITS.as_bytes()].concat()),
        Err(_) => Some(top.to_vec()),
    }
}

/// `scenes/` (with `parts/` and the bundled OpenDRIVE map), `lamps/` and `models/`, as in
/// `examples/`.
fn set_up(root: &Path) -> std::io::Result<()> {
    let examples = crate::repo_root().join("examples");
    std::fs::create_dir_all(root.join("scenes/parts"))?;
    std::fs::create_dir_all(root.join("lamps"))?;
    std::fs::create_dir_all(root.join("models"))?;
    for lamp in ["low-beam", "low-beam-lht", "high-beam", "fog"] {
        std::fs::write(root.join(format!("lamps/{lamp}.ies")), LAMP)?;
    }
    std::fs::write(root.join("lamps/matrix-84.ies"), MATRIX_LAMP)?;
    std::fs::write(root.join("lamps/matrix-84.toml"), MATRIX_MODULE)?;
    std::fs::write(root.join("lamps/pixel-dmd.toml"), PIXEL_MODULE)?;
    std::fs::copy(
        examples.join("models/car.gltf"),
        root.join("models/car.gltf"),
    )?;
    std::fs::copy(
        examples.join("scenes/parts/two-lane.xodr"),
        root.join("scenes/parts/two-lane.xodr"),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_and_join_are_inverse() {
        let data = join(b"a = 1", b"b = 2");
        assert_eq!(split(&data), (&b"a = 1"[..], &b"b = 2"[..]));
        assert_eq!(split(b"only"), (&b"only"[..], &b""[..]));
    }

    #[test]
    fn the_fuzz_budget_is_added_unless_the_input_sets_one() {
        let with = with_fuzz_limits(b"[scene]\nname = \"x\"").unwrap();
        assert!(String::from_utf8(with).unwrap().ends_with(FUZZ_LIMITS));
        assert_eq!(with_fuzz_limits(b"[limits]\nmax_files = 1"), None);
        assert_eq!(with_fuzz_limits(b"limits.max_files = 1"), None);
        assert_eq!(with_fuzz_limits(b"[[["), Some(b"[[[".to_vec()));
    }
}
