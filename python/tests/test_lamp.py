"""nightdrive.load and Lamp: the fields of `nightdrive info`, sampling, flux."""

import math
import pickle

import numpy as np
import pytest

import nightdrive

from conftest import LOW_BEAM


def test_info_fields_are_the_clis(cli):
    want = cli.json("info", LOW_BEAM, "--json")
    got = nightdrive.info(nightdrive.load(LOW_BEAM))
    assert got.keys() == want.keys()
    for k in want:
        if k == "file":
            continue
        if isinstance(want[k], float):
            assert got[k] == pytest.approx(want[k], rel=1e-12), k
        elif k == "max_at":
            for kk, v in want[k].items():
                assert got[k][kk] == pytest.approx(v, rel=1e-12, abs=1e-12), kk
        else:
            assert got[k] == want[k], k


def test_isotropic_flux_is_4_pi_i(isotropic_lamp):
    lamp = nightdrive.load(isotropic_lamp)
    assert lamp.photometric_type == "C"
    assert lamp.max_candela == 1000.0
    assert lamp.flux() == pytest.approx(4 * math.pi * 1000.0, rel=1e-9)
    assert lamp.flux_lm == lamp.flux()
    assert lamp.lumens_per_lamp is None
    assert lamp.tilt is None
    assert lamp.keywords == [{"name": "TEST", "value": "isotropic"}]


def test_sample_at_nodes_equals_the_cli(cli):
    lamp = nightdrive.load(LOW_BEAM)
    ats = [(1.72, -0.86), (-3.43, 0.57), (0.0, 0.0), (1.5, -1.3), (100.0, 0.0)]
    want = cli.json("sample", LOW_BEAM, *[f"--at={a},{b}" for a, b in ats], "--json")
    got = lamp.sample_native([a for a, _ in ats], [b for _, b in ats])
    assert got.shape == (len(ats),)
    for g, w in zip(got, want):
        assert g == pytest.approx(w["candela"], rel=1e-12, abs=0.0)
    # The peak node: its value is max_candela, exactly.
    assert lamp.sample_native(1.5, -1.3) == lamp.max_candela


def test_sample_hv_broadcasts_and_matches_directions():
    lamp = nightdrive.load(LOW_BEAM)
    h = np.linspace(-20, 20, 9)
    v = np.linspace(-5, 3, 5)[:, None]
    grid = lamp.sample(h, v)
    assert grid.shape == (5, 9)
    # Type A: H-V angles are the native angles.
    assert np.array_equal(grid, lamp.sample_native(h, v))
    assert isinstance(lamp.sample(0.0, 0.0), float)
    # Directions: H positive right is −y in the lamp frame, V positive up is +z.
    hh, vv = np.radians(10.0), np.radians(-2.0)
    d = np.array([math.cos(vv) * math.cos(hh), -math.cos(vv) * math.sin(hh), math.sin(vv)])
    got = lamp.intensity(np.stack([d, 3.0 * d]))
    assert got.shape == (2,)
    assert got[0] == pytest.approx(lamp.sample(10.0, -2.0), rel=1e-9)
    assert got[1] == pytest.approx(got[0], rel=1e-12)
    assert lamp.intensity(np.zeros((2, 2, 3))).shape == (2, 2)


def test_outside_the_measured_range_is_zero(isotropic_lamp):
    lamp = nightdrive.load(LOW_BEAM)
    assert lamp.sample_native(0.0, 95.0) == 0.0
    iso = nightdrive.load(isotropic_lamp)
    dirs = np.random.default_rng(3).normal(size=(1000, 3))
    assert np.allclose(iso.intensity(dirs), 1000.0, rtol=1e-12)


def test_lamps_pickle_as_their_path():
    lamp = nightdrive.load(LOW_BEAM)
    back = pickle.loads(pickle.dumps(lamp))
    assert back.file == lamp.file
    assert back.flux() == lamp.flux()
    assert back.sample(1.0, -1.0) == lamp.sample(1.0, -1.0)


def test_screen_is_the_sampled_intensity_and_the_inverse_square_law():
    lamp = nightdrive.load(LOW_BEAM)
    sc = lamp.screen(h_range_deg=(-10, 10), v_range_deg=(-4, 2), step_deg=0.5)
    h, v, cd = sc["h_deg"], sc["v_deg"], sc["values"]
    assert h.shape == (41,) and v.shape == (13,) and cd.shape == (13, 41)
    assert np.allclose(cd, lamp.sample(h[None, :], v[:, None]), rtol=1e-12)
    # On a flat screen 25 m ahead: E = I cos a / r², r = 25 / cos a at the node's direction.
    lx = lamp.screen(h_range_deg=(-10, 10), v_range_deg=(-4, 2), step_deg=0.5, quantity="lx")["values"]
    hh, vv = np.radians(h[None, :]), np.radians(v[:, None])
    d = np.stack(np.broadcast_arrays(np.cos(vv) * np.cos(hh), np.cos(vv) * np.sin(hh), np.sin(vv)))
    cos_a = d[0] / np.linalg.norm(d, axis=0)
    want = cd * cos_a ** 3 / 25.0 ** 2
    assert np.allclose(lx, want, rtol=1e-6), np.max(np.abs(lx / want - 1))
    with pytest.raises(nightdrive.NightdriveError, match="quantity"):
        lamp.screen(quantity="nits")
