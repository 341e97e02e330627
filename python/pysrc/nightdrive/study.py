"""Parameter studies: lamps × aim offsets × load states × scenes, run on all local cores or on a
Dask cluster with the same code, results as a pandas DataFrame.

A :class:`Study` names its axes; every combination is one :class:`Case`, evaluated by
:func:`evaluate` in a fresh scene read from its file (cases ship paths and numbers, never live
objects, so any worker can run any case, and a case run twice gives the same row)::

    from nightdrive.study import Study, Load
    study = Study(
        scenes=["examples/scenes/country-road.toml"],
        lamps={"baseline": None, "variant": "my-low-beam.ies"},
        aim_offsets_deg=[(0.0, p) for p in (-1.0, -0.5, 0.0, 0.5, 1.0)],
        loads=[Load("driver only", 0.0), Load("250 kg rear", -0.6)],
    )
    table = study.run()                      # all local cores
    table = study.run(client=dask_client)    # a dask.distributed Client: local or remote

Per case: the vehicle's lamps of ``group`` get the lamp file (``None`` keeps the scene's own),
then the aim offset (yaw, pitch in degrees, + pitch aims down) plus the load state's body pitch
(degrees, + nose down: a rear load lifts the nose, a negative pitch) added to each lamp's aim.
The body pitch turns the beams with the body about the lamps; the small change of lamp height
that comes with it is not modelled. Metrics: the regulation check of the lamps as installed
(``pass``, ``worst_margin_pct``, ``worst_item``, ``failed_items``), the 5 lx and 1 lx seeing
distances on the straight road at the right and left edges (m; NaN when never reached), the
largest illuminance at the oncoming driver's eye on the straight road (lx, with where), and the
threshold increment of the oncoming veil at 50 m (%).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import os
import uuid
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import nightdrive

__all__ = ["Case", "Load", "Study", "evaluate", "COLUMNS"]


@dataclasses.dataclass(frozen=True)
class Load:
    """A load state: a name and the body pitch it causes (degrees, positive nose down)."""

    name: str
    pitch_deg: float = 0.0


@dataclasses.dataclass(frozen=True)
class Case:
    """One combination of a study: everything a worker needs, as paths and numbers."""

    index: int
    scene: str
    lamp_name: str
    lamp_file: Optional[str]
    aim_yaw_deg: float
    aim_pitch_deg: float
    load: str
    load_pitch_deg: float
    group: str
    vehicle: Optional[str]
    regulation: str


COLUMNS = [
    "case",
    "scene",
    "lamp",
    "aim_yaw_deg",
    "aim_pitch_deg",
    "load",
    "load_pitch_deg",
    "pass",
    "failed_items",
    "worst_margin_pct",
    "worst_item",
    "seeing_right_5lx_m",
    "seeing_left_5lx_m",
    "seeing_right_1lx_m",
    "seeing_left_1lx_m",
    "glare_max_lx",
    "glare_max_at_m",
    "veil_ti_50m_pct",
]


def _seeing(metrics: dict, edge: str, threshold_lx: float) -> float:
    for row in metrics["seeing"]:
        if row["road"] == "straight" and row["edge"].lower() == edge:
            for t, d in row["distances_m"]:
                if t == threshold_lx:
                    return math.nan if d is None else float(d)
    raise KeyError(f"no straight-road {edge} edge at {threshold_lx} lx in the metrics")


def evaluate(case: Case) -> Dict[str, Any]:
    """One row of the study's table (module doc). Reads the scene (and lamp file) itself."""
    scene = nightdrive.Scene.load(case.scene)
    vehicle = case.vehicle if case.vehicle is not None else scene.vehicles[0]
    lamps = [
        name
        for name in scene.lamps
        if scene.lamp_state(name)["group"] == case.group
        and scene.lamp_state(name)["vehicle"] == vehicle
    ]
    if not lamps:
        raise nightdrive.NightdriveError(
            f"{case.scene}: vehicle {vehicle!r} has no lamp in group {case.group!r}"
        )
    for name in lamps:
        if case.lamp_file is not None:
            scene.set_lamp_file(name, case.lamp_file)
        yaw, pitch, roll = scene.lamp_state(name)["aim_deg"]
        scene.set_lamp(
            name,
            aim_deg=(
                yaw + case.aim_yaw_deg,
                pitch + case.aim_pitch_deg + case.load_pitch_deg,
                roll,
            ),
        )
    check = scene.check(case.regulation, group=case.group, vehicle=vehicle, aim="as-installed")
    items = check["items"]
    worst = min(items, key=lambda i: i["margin_pct"]) if items else None
    m = scene.driving_metrics(group=case.group, vehicle=vehicle)
    glare = next(g for g in m["glare"] if g["road"] == "straight")
    veil = min(m["veil"], key=lambda v: abs(v["distance_m"] - 50.0))
    return {
        "case": case.index,
        "scene": case.scene,
        "lamp": case.lamp_name,
        "aim_yaw_deg": case.aim_yaw_deg,
        "aim_pitch_deg": case.aim_pitch_deg,
        "load": case.load,
        "load_pitch_deg": case.load_pitch_deg,
        "pass": bool(check["pass"]),
        "failed_items": sum(1 for i in items if not i["pass"]),
        "worst_margin_pct": float(worst["margin_pct"]) if worst else math.nan,
        "worst_item": worst["name"] if worst else "",
        "seeing_right_5lx_m": _seeing(m, "right", 5.0),
        "seeing_left_5lx_m": _seeing(m, "left", 5.0),
        "seeing_right_1lx_m": _seeing(m, "right", 1.0),
        "seeing_left_1lx_m": _seeing(m, "left", 1.0),
        "glare_max_lx": float(glare["max_lx"]),
        "glare_max_at_m": float(glare["max_at_m"]),
        "veil_ti_50m_pct": float(veil["ti_pct"]),
    }


def _aim(a: Union[float, Sequence[float]]) -> Tuple[float, float]:
    if isinstance(a, (int, float)):
        return (0.0, float(a))
    yaw, pitch = a
    return (float(yaw), float(pitch))


@dataclasses.dataclass
class Study:
    """A parameter study (module doc).

    ``scenes``: scene files. ``lamps``: lamp variants, a mapping name → lamp file (``None``
    keeps the scene's own lamps) or a list of files (named by their file name); default the
    scene's own. ``aim_offsets_deg``: (yaw, pitch) pairs in degrees, or pitch alone (+ down).
    ``loads``: :class:`Load` states (body pitch, degrees, + nose down), or (name, pitch_deg)
    pairs. ``group``: the lamp group studied; ``vehicle``: its vehicle (default the first);
    ``regulation``: the table of the check.
    """

    scenes: Sequence[Union[str, "os.PathLike[str]"]]
    lamps: Union[Mapping[str, Optional[Union[str, "os.PathLike[str]"]]], Sequence[Any], None] = None
    aim_offsets_deg: Sequence[Union[float, Sequence[float]]] = (0.0,)
    loads: Sequence[Union[Load, Tuple[str, float]]] = (Load("as loaded in the scene", 0.0),)
    group: str = "low-beam"
    vehicle: Optional[str] = None
    regulation: str = "r149-00-b"

    def cases(self) -> List[Case]:
        """Every combination, in a fixed order: scenes, then lamps, then aims, then loads."""
        if self.lamps is None:
            lamps: List[Tuple[str, Optional[str]]] = [("scene", None)]
        elif isinstance(self.lamps, Mapping):
            lamps = [(str(k), None if v is None else os.fspath(v)) for k, v in self.lamps.items()]
        else:
            lamps = [(os.path.basename(os.fspath(p)), os.fspath(p)) for p in self.lamps]
        loads = [l if isinstance(l, Load) else Load(str(l[0]), float(l[1])) for l in self.loads]
        out = []
        combos = itertools.product(
            [os.fspath(s) for s in self.scenes], lamps, [_aim(a) for a in self.aim_offsets_deg], loads
        )
        for k, (scene, (lamp_name, lamp_file), (yaw, pitch), load) in enumerate(combos):
            out.append(
                Case(
                    index=k,
                    scene=scene,
                    lamp_name=lamp_name,
                    lamp_file=lamp_file,
                    aim_yaw_deg=yaw,
                    aim_pitch_deg=pitch,
                    load=load.name,
                    load_pitch_deg=load.pitch_deg,
                    group=self.group,
                    vehicle=self.vehicle,
                    regulation=self.regulation,
                )
            )
        return out

    def run(self, client: Any = None, workers: Optional[int] = None, retries: int = 2):
        """Evaluates every case and returns the table (a pandas DataFrame, one row per case in
        case order, columns :data:`COLUMNS`).

        Without ``client``: on this machine, ``workers`` threads (default: every core; the
        computations release the GIL). With a ``dask.distributed.Client`` (``Client()`` for a
        local cluster, ``Client("tcp://scheduler:8786")`` for a real one): one task per case,
        retried up to ``retries`` times on failure; a worker lost mid-study has its tasks run
        again elsewhere by Dask. Every worker needs nightdrive installed and the files at the
        same paths."""
        import pandas as pd

        cases = self.cases()
        if client is None:
            n = workers or os.cpu_count() or 1
            with ThreadPoolExecutor(max_workers=n) as pool:
                rows = list(pool.map(evaluate, cases))
        else:
            # Keys unique to this run: a case's task is never confused with another run's.
            token = uuid.uuid4().hex
            futures = client.map(
                evaluate,
                cases,
                key=[f"nightdrive-case-{c.index}-{token}" for c in cases],
                retries=retries,
                pure=False,
            )
            rows = client.gather(futures)
        rows = sorted(rows, key=lambda r: r["case"])
        return pd.DataFrame(rows, columns=COLUMNS)

