//! `bench --ceiling --json`: one JSON document on stdout, every row with its ceiling ratio, the
//! bare pass's timings in the top-level `ceiling` object (never among the rows); a filtered run
//! of map2d at 1280×720 has the segmented and pixel rows after the plain one.

use crate::nightdrive;

#[test]
fn bench_ceiling_json_gives_every_row_its_ratio() {
    if render_gpu::test_context().is_none() {
        return; // test_context printed the skip notice (or panicked under NIGHTDRIVE_REQUIRE_ALL=1)
    }
    let common = [
        "bench",
        "--json",
        "--lighting",
        "map2d",
        "--lamps",
        "1,2",
        "--profiles",
        "1",
        "--size",
        "80x48",
        "--frames",
        "100",
        "--warmup",
        "1",
    ];
    let mut with = common.to_vec();
    with.push("--ceiling");
    let (code, out, err) = nightdrive(&with);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).expect("stdout is one JSON document");
    let rows = doc["rows"].as_array().unwrap();
    let ceiling = doc["ceiling"]["rows"].as_array().unwrap();
    assert_eq!((rows.len(), ceiling.len()), (2, 2));
    for (row, lamps) in rows.iter().zip([1, 2]) {
        assert_eq!(row["lamps"], lamps);
        assert_eq!(row["variant"], "map2d");
        assert_eq!(row["lamp_kind"], "plain");
        let c = ceiling
            .iter()
            .find(|c| c["lamps"] == lamps && c["width"] == 80 && c["height"] == 48)
            .unwrap_or_else(|| panic!("no bare-pass timing for {lamps} lamps"));
        assert!(
            c.get("variant").is_none(),
            "a ceiling entry is not a frame row"
        );
        let (frame, bare) = (
            row["frame_ms_median"].as_f64().unwrap(),
            c["frame_ms_median"].as_f64().unwrap(),
        );
        assert!(frame > 0.0 && bare > 0.0, "{frame} {bare}");
        let ratio = row["ceiling_ratio"].as_f64().unwrap();
        assert!((ratio - frame / bare).abs() <= 1e-9 * ratio, "{ratio}");
        assert_eq!(c["frames"], 100);
    }
    // Without --ceiling: no bare pass, no ratios.
    let (code, out, err) = nightdrive(&common);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(doc["ceiling"].is_null());
    assert!(doc["rows"][0]["ceiling_ratio"].is_null());
}

#[test]
fn a_filtered_map2d_run_at_1280x720_has_the_adaptive_rows() {
    if render_gpu::test_context().is_none() {
        return;
    }
    let (code, out, err) = nightdrive(&[
        "bench",
        "--json",
        "--lighting",
        "map2d",
        "--lamps",
        "2",
        "--profiles",
        "1",
        "--size",
        "1280x720",
        "--frames",
        "100",
        "--warmup",
        "0",
    ]);
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).expect("stdout is one JSON document");
    let rows = doc["rows"].as_array().unwrap();
    let kinds: Vec<&str> = rows
        .iter()
        .map(|r| r["lamp_kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["plain", "segmented", "pixel"]);
    for r in rows {
        assert_eq!(
            (r["lamps"].as_u64(), r["profiles"].as_u64()),
            (Some(2), Some(1))
        );
        assert_eq!(
            (r["width"].as_u64(), r["height"].as_u64()),
            (Some(1280), Some(720))
        );
        assert!(r["frame_ms_median"].as_f64().unwrap() > 0.0);
    }
}
