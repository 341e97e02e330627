"""nightdrive.study: the table locally, on a local Dask cluster of two worker processes, and with
a worker killed mid-study."""

import os
import signal
import threading
import time

import pytest

import nightdrive
from nightdrive.study import COLUMNS, Load, Study, evaluate

from conftest import EXAMPLES, LOW_BEAM, need

pd = need("pandas")
COUNTRY = EXAMPLES / "scenes" / "country-road.toml"


def three_by_five_by_three() -> Study:
    return Study(
        scenes=[COUNTRY],
        lamps={"scene": None, "low-beam": LOW_BEAM, "lht": EXAMPLES / "lamps" / "low-beam-lht.ies"},
        aim_offsets_deg=[-1.0, -0.5, 0.0, 0.5, 1.0],
        loads=[Load("driver", 0.0), Load("half", -0.3), Load("250 kg rear", -0.6)],
    )


def test_cases_and_local_table():
    study = three_by_five_by_three()
    cases = study.cases()
    assert len(cases) == 45 and [c.index for c in cases] == list(range(45))
    table = study.run(workers=2)
    assert list(table.columns) == COLUMNS and len(table) == 45
    assert list(table["case"]) == list(range(45))
    # The same case evaluated alone gives the same row.
    assert evaluate(cases[7]) == table.iloc[7].to_dict()
    # The scene's own lamps at its own aim pass R149 Class B as installed (nightdrive check).
    base = table[(table.lamp == "scene") & (table.aim_pitch_deg == 0.0) & (table.load == "driver")]
    assert bool(base["pass"].iloc[0]) is True
    # Aiming down shortens the 5 lx seeing distance; a rear load (nose up) lengthens it and
    # brings more light to the oncoming driver's eye.
    own = table[(table.lamp == "scene") & (table.load == "driver")].sort_values("aim_pitch_deg")
    seeing = list(own["seeing_right_5lx_m"])
    assert all(a >= b for a, b in zip(seeing, seeing[1:])), seeing
    loaded = table[(table.lamp == "scene") & (table.aim_pitch_deg == 0.0)].set_index("load")
    assert loaded.loc["250 kg rear", "seeing_right_5lx_m"] > loaded.loc["driver", "seeing_right_5lx_m"]
    assert loaded.loc["250 kg rear", "glare_max_lx"] >= loaded.loc["driver", "glare_max_lx"]


def test_a_case_is_the_scene_set_by_hand():
    study = Study(scenes=[COUNTRY], aim_offsets_deg=[(0.0, 0.5)], loads=[Load("x", -0.2)])
    row = study.run(workers=1).iloc[0]
    scene = nightdrive.Scene.load(COUNTRY)
    for name in ("ego/low-beam-left", "ego/low-beam-right"):
        y, p, r = scene.lamp_state(name)["aim_deg"]
        scene.set_lamp(name, aim_deg=(y, p + 0.3, r))
    m = scene.driving_metrics()
    straight = next(s for s in m["seeing"] if s["road"] == "straight" and s["edge"] == "Right")
    assert row["seeing_right_5lx_m"] == pytest.approx(dict(map(tuple, straight["distances_m"]))[5.0], rel=1e-12)
    check = scene.check(aim="as-installed")
    assert bool(row["pass"]) == check["pass"]
    assert row["worst_margin_pct"] == pytest.approx(min(i["margin_pct"] for i in check["items"]))


@pytest.fixture(scope="module")
def dask_client():
    distributed = need("distributed")
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    client = distributed.Client(cluster)
    yield client
    client.close()
    cluster.close()


def test_dask_gives_the_local_table(dask_client):
    study = three_by_five_by_three()
    local = study.run(workers=2)
    remote = study.run(client=dask_client)
    pd.testing.assert_frame_equal(local, remote)


def test_a_killed_worker_loses_nothing(dask_client):
    study = three_by_five_by_three()
    local = study.run(workers=2)
    done = {}

    def run():
        done["table"] = study.run(client=dask_client)

    t = threading.Thread(target=run)
    t.start()
    # Kill one worker process once the study is running and before it has finished.
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        n = dask_client.run_on_scheduler(
            lambda dask_scheduler: sum(
                1 for ts in dask_scheduler.tasks.values()
                if ts.key.startswith("nightdrive-case-") and ts.state == "memory"
            )
        )
        if n >= 3:
            break
        time.sleep(0.01)
    pids = dask_client.run(os.getpid)
    victim = sorted(pids)[0]
    killed_at = n
    os.kill(pids[victim], signal.SIGKILL)
    t.join(timeout=240)
    assert not t.is_alive()
    assert 3 <= killed_at < 45, killed_at
    table = done["table"]
    assert list(table["case"]) == list(range(45))
    pd.testing.assert_frame_equal(local, table)
