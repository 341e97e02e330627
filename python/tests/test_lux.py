"""nightdrive.lux: closed forms, the CLI's numbers, located refusals."""

import csv
import math

import numpy as np
import pytest

import nightdrive

from conftest import LOW_BEAM


def test_inverse_square_cosine_law(isotropic_lamp):
    lamp = nightdrive.load(isotropic_lamp)
    # 1000 cd, 10 m straight down: 10 lx; at 60° incidence on the floor, 1000 cos60 / r².
    x = 10.0 * math.tan(math.radians(60.0))
    pts = np.array([[0.0, 0.0, 0.0], [x, 0.0, 0.0], [0.0, 0.0, 20.0]])
    e = nightdrive.lux(lamp, pts, [0.0, 0.0, 1.0], position=(0, 0, 10))
    r2 = x * x + 100.0
    assert e[0] == pytest.approx(10.0, rel=1e-12)
    assert e[1] == pytest.approx(1000.0 * 0.5 / r2, rel=1e-12)
    # Above the lamp, the floor-facing normal faces away: 0.
    assert e[2] == 0.0


def test_rotation_signs():
    lamp = nightdrive.load(LOW_BEAM)
    hot = [[25.0, 0.0, 0.0]]
    n = [-1.0, 0.0, 0.0]
    straight = nightdrive.lux(lamp, hot, n)[0]
    # + yaw turns the beam left (+y): a point 10° to the left gets what H = 0 got.
    left = [[25 * math.cos(math.radians(10)), 25 * math.sin(math.radians(10)), 0.0]]
    nl = [-math.cos(math.radians(10)), -math.sin(math.radians(10)), 0.0]
    turned = nightdrive.lux(lamp, left, nl, rotation=(10.0, 0.0, 0.0))[0]
    assert turned == pytest.approx(straight, rel=1e-9)
    # + pitch aims down: a point 2° below the axis gets what V = 0 got.
    down = [[25 * math.cos(math.radians(2)), 0.0, -25 * math.sin(math.radians(2))]]
    nd_ = [-math.cos(math.radians(2)), 0.0, math.sin(math.radians(2))]
    pitched = nightdrive.lux(lamp, down, nd_, rotation=(0.0, 2.0, 0.0))[0]
    assert pitched == pytest.approx(straight, rel=1e-9)
    assert straight > 0


def test_equal_to_the_cli_points_csv(cli, tmp_path):
    rng = np.random.default_rng(7)
    n = 500
    pts = np.column_stack([rng.uniform(1, 80, n), rng.uniform(-10, 10, n), rng.uniform(-0.5, 1, n)])
    nrm = np.column_stack([rng.normal(0, 0.2, n), rng.normal(0, 0.2, n), np.ones(n)])
    path = tmp_path / "points.csv"
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["x", "y", "z", "nx", "ny", "nz"])
        for p, q in zip(pts, nrm):
            w.writerow([repr(float(v)) for v in (*p, *q)])
    out = tmp_path / "lux.csv"
    cli.run(
        "lux", LOW_BEAM, "--lamp-pos=0.3,-0.7,0.65", "--lamp-rot=1.5,0.57,-0.4",
        "--points", path, "-o", out,
    )
    with out.open() as f:
        want = np.array([float(r["lux"]) for r in csv.DictReader(f)])
    got = nightdrive.lux(
        nightdrive.load(LOW_BEAM), pts, nrm, position=(0.3, -0.7, 0.65), rotation=(1.5, 0.57, -0.4)
    )
    assert got.shape == want.shape
    assert (want > 0).sum() > n // 2
    assert np.max(np.abs(got - want) / np.maximum(np.abs(want), 1e-300)) <= 1e-9


def test_single_point_equals_the_cli_json(cli):
    want = cli.json(
        "lux", LOW_BEAM, "--lamp-pos", "0,0,0.65", "--lamp-rot", "0,0.57,0",
        "--at", "50,-1.75,0", "--normal", "0,0,1", "--json",
    )["lux"]
    got = nightdrive.lux(nightdrive.load(LOW_BEAM), [[50, -1.75, 0]], [0, 0, 1],
                         position=(0, 0, 0.65), rotation=(0, 0.57, 0))[0]
    assert abs(got - want) <= 1e-9 * abs(want)


def test_bad_rows_are_named():
    lamp = nightdrive.load(LOW_BEAM)
    pts = np.array([[10.0, 0, 0], [20.0, 0, 0], [0.0, 0, 0]])
    nrm = np.array([[-1.0, 0, 0], [0.0, 0, 0], [-1.0, 0, 0]])
    with pytest.raises(nightdrive.NightdriveError, match=r"points\[1\]: the normal is the zero vector"):
        nightdrive.lux(lamp, pts, nrm)
    with pytest.raises(nightdrive.NightdriveError, match=r"points\[2\]: the point coincides"):
        nightdrive.lux(lamp, pts, [-1.0, 0, 0])
    with pytest.raises(nightdrive.NightdriveError, match="N×3"):
        nightdrive.lux(lamp, np.zeros((4, 2)), [0, 0, 1])
    with pytest.raises(nightdrive.NightdriveError, match="as many rows"):
        nightdrive.lux(lamp, np.ones((4, 3)), np.ones((3, 3)))
    assert nightdrive.lux(lamp, np.zeros((0, 3)), np.zeros((0, 3))).shape == (0,)


def test_non_contiguous_inputs_are_accepted():
    lamp = nightdrive.load(LOW_BEAM)
    big = np.column_stack([np.linspace(5, 50, 20), np.zeros(20), np.full(20, -0.65),
                           np.zeros(20)])
    pts = big[:, :3]  # a strided view
    assert not pts.flags["C_CONTIGUOUS"]
    e = nightdrive.lux(lamp, pts, [0, 0, 1])
    assert np.array_equal(e, nightdrive.lux(lamp, np.ascontiguousarray(pts), [0, 0, 1]))


def test_the_gil_is_released_during_the_call():
    """Another Python thread keeps running while lux works through millions of points."""
    import threading
    import time

    lamp = nightdrive.load(LOW_BEAM)
    n = 3_000_000
    pts = np.column_stack([np.linspace(2, 100, n), np.zeros(n), np.full(n, -0.65)])
    state = {"running": False, "done": False}

    def work():
        state["running"] = True
        t0 = time.perf_counter()
        nightdrive.lux(lamp, pts, [0, 0, 1])
        state["seconds"] = time.perf_counter() - t0
        state["done"] = True

    t = threading.Thread(target=work)
    t.start()
    while not state["running"]:
        pass
    count = 0
    while not state["done"]:
        count += 1
    t.join()
    # Held for the whole call, the GIL would let this loop run a handful of times at most.
    assert state["seconds"] > 0.02
    assert count > 10_000, (count, state["seconds"])
