"""nightdrive.Scene: grids against the lux meter and the CLI, renders, poses and lamp states."""

import csv
import math
import pickle

import numpy as np
import pytest

import nightdrive

from conftest import EXAMPLES, LOW_BEAM

TEST_PLANE = EXAMPLES / "scenes" / "test-plane.toml"
COUNTRY = EXAMPLES / "scenes" / "country-road.toml"
# test-plane.toml: the lamp 0.65 m above the plane z = 0, aimed 1 % down along +x.
PITCH_DEG = math.degrees(math.atan(0.01))


def plane_grid(scene):
    return scene.grid((2.0, -8.0, 0.0), (30.0, 0.0, 0.0), (0.0, 16.0, 0.0), 16, 9)


def test_grid_is_the_lux_meter_on_an_open_plane():
    scene = nightdrive.Scene.load(TEST_PLANE)
    g = plane_grid(scene)
    assert g.shape == (9, 16) and g.dtype == np.float64
    i, j = np.meshgrid(np.arange(16), np.arange(9))
    pts = np.column_stack([2.0 + 30.0 * i.ravel() / 15, -8.0 + 16.0 * j.ravel() / 8, np.zeros(i.size)])
    # The reference renderer's inverse-square law is an independent copy of the meter's.
    e = nightdrive.lux(nightdrive.load(LOW_BEAM), pts, [0, 0, 1], position=(0, 0, 0.65),
                       rotation=(0.0, PITCH_DEG, 0.0)).reshape(9, 16)
    assert np.allclose(g, e, rtol=1e-9, atol=1e-12)
    assert g.max() > 1.0


def test_grid_equals_the_cli_csv(cli, tmp_path):
    out = tmp_path / "grid.csv"
    cli.run("grid", TEST_PLANE, "--plane", "2,-8,0;30,0,0;0,16,0;16,9", "--csv", out)
    with out.open() as f:
        rows = list(csv.DictReader(f))
    key = next(k for k in rows[0] if k.startswith("e") or "lux" in k or k.endswith("lx"))
    want = np.array([float(r[key]) for r in rows])
    got = plane_grid(nightdrive.Scene.load(TEST_PLANE)).ravel()
    assert want.shape == got.shape
    assert np.allclose(got, want, rtol=1e-9, atol=0.0)


def test_lamp_states_scale_the_light():
    scene = nightdrive.Scene.load(TEST_PLANE)
    full = plane_grid(scene)
    scene.set_lamp("lamp", dim=0.25)
    assert np.allclose(plane_grid(scene), 0.25 * full, rtol=1e-12)
    scene.set_lamp("lamp", on=False)
    assert not plane_grid(scene).any()
    scene.set_lamp("lamp", on=True, dim=1.0, aim_deg=(0.0, 10.0, 0.0))
    assert scene.lamp_state("lamp")["aim_deg"][1] == pytest.approx(10.0)
    # Aimed 10° down, the hot spot moves near: more light close in, less far out.
    aimed = plane_grid(scene)
    assert aimed[:, 0].sum() > full[:, 0].sum() and aimed[:, -1].sum() < full[:, -1].sum()
    with pytest.raises(nightdrive.NightdriveError, match="no lamp named"):
        scene.set_lamp("nope", on=False)
    with pytest.raises(nightdrive.NightdriveError, match="dim"):
        scene.set_lamp("lamp", dim=2.0)


def test_render_is_float32_in_physical_units():
    scene = nightdrive.Scene.load(TEST_PLANE)
    img = scene.render(view="top", quantity="illuminance", backend="cpu", width=80)
    assert img.dtype == np.float32 and img.shape == (48, 80)
    assert scene.last_backend == "cpu"
    assert img.max() > 1.0 and (img >= 0).all()
    lum = scene.render(view="top", quantity="luminance", backend="cpu", width=80)
    # Lambertian ρ = 0.5: L = ρ E / π wherever there is light.
    lit = img > 1.0
    assert np.allclose(lum[lit], 0.5 * img[lit] / np.pi, rtol=1e-4)
    with pytest.raises(nightdrive.NightdriveError, match="no view named"):
        scene.render(view="nope")
    with pytest.raises(nightdrive.NightdriveError, match="quantity"):
        scene.render(quantity="radiance")


def test_vehicle_pose_moves_its_lamps():
    scene = nightdrive.Scene.load(COUNTRY)
    ego = scene.vehicles[0]
    plane = ((5.0, -6.0, 0.0), (60.0, 0.0, 0.0), (0.0, 12.0, 0.0), 13, 7)
    before = scene.grid(*plane)
    pose = scene.pose(ego)
    scene.set_pose(ego, dynamic_pitch_deg=1.0)
    assert scene.pose(ego)["dynamic_pitch_deg"] == pytest.approx(1.0)
    assert scene.pose(ego)["position_m"] == pose["position_m"]
    after = scene.grid(*plane)
    assert not np.allclose(before, after)
    # Pickling carries the state set since loading.
    back = pickle.loads(pickle.dumps(scene))
    assert np.array_equal(back.grid(*plane), after)
    with pytest.raises(nightdrive.NightdriveError, match="no vehicle named"):
        scene.set_pose("nobody", position_m=(0, 0, 0))


def test_gpu_render_matches_the_cpu_reference():
    """The GPU path (live-scene → render-gpu) against the CPU reference, on any adapter
    (lavapipe in CI); without one the test is skipped loudly, or fails under
    NIGHTDRIVE_REQUIRE_ALL=1."""
    import os

    scene = nightdrive.Scene.load(TEST_PLANE)
    try:
        gpu = scene.render(view="top", quantity="illuminance", backend="gpu", width=80)
    except nightdrive.NightdriveError as e:
        if "adapter" not in str(e).lower() or os.environ.get("NIGHTDRIVE_REQUIRE_ALL") == "1":
            raise
        pytest.skip(f"no GPU adapter: {e}")
    assert scene.last_backend == "gpu"
    cpu = scene.render(view="top", quantity="illuminance", backend="cpu", width=80)
    assert gpu.shape == cpu.shape and gpu.dtype == np.float32
    lit = cpu > 1.0
    rel = np.abs(gpu[lit] - cpu[lit]) / cpu[lit]
    assert lit.sum() > 100
    assert np.percentile(rel, 99) < 0.01, np.percentile(rel, 99)
    auto = scene.render(view="top", quantity="illuminance", width=80)
    assert scene.last_backend == "gpu" and np.array_equal(auto, gpu)


@pytest.mark.parametrize("aim", ["regulation", "as-installed"])
def test_scene_check_equals_the_cli(cli, aim):
    want = cli.json("check", COUNTRY, "--regulation", "r149-00-b", "--aim", aim, "--json")
    got = nightdrive.Scene.load(COUNTRY).check("r149-00-b", aim=aim)
    # The CLI adds a note naming the scene's lamps; everything else is the same report.
    want["aim"]["notes"] = [n for n in want["aim"]["notes"] if not n.startswith("scene lamps:")]
    if not want["aim"]["notes"]:
        del want["aim"]["notes"]
    assert got == want


def test_driving_metrics_follow_the_aim():
    scene = nightdrive.Scene.load(COUNTRY)
    before = scene.driving_metrics()
    for name in ("ego/low-beam-left", "ego/low-beam-right"):
        y, p, r = scene.lamp_state(name)["aim_deg"]
        scene.set_lamp(name, aim_deg=(y, p + 1.0, r))
    after = scene.driving_metrics()

    def seeing(m):
        row = next(s for s in m["seeing"] if s["road"] == "straight" and s["edge"] == "Right")
        return dict(map(tuple, row["distances_m"]))[5.0]

    assert 20.0 < seeing(after) < seeing(before) < 400.0
    # Replacing the lamps' photometry with the same file changes nothing.
    scene2 = nightdrive.Scene.load(COUNTRY)
    for name in ("ego/low-beam-left", "ego/low-beam-right"):
        scene2.set_lamp_file(name, scene2.lamp_state(name)["file"])
    assert scene2.driving_metrics() == before
