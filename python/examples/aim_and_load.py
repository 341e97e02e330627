"""How the bundled low beam's seeing distance and oncoming glare vary with aim and load.

A study on the bundled country road: the ego car's low beams aimed from 1° up to 1° down
(pitch offsets −1…+1°, + aims down) with the driver alone and with a 250 kg rear load (body
pitch −0.6°, nose up; a figure for a mid-size car, not a measurement), run on every local core
(or on Dask: ``--scheduler tcp://host:8786``, or ``--scheduler local`` for a local cluster).
Plots the 5 lx seeing distance at the right road edge and the largest illuminance at an
oncoming driver's eye against the aim offset, one line per load, to ``aim_and_load.png``, and
prints the table.

Run from the repository root: ``python python/examples/aim_and_load.py [-o out.png]``
(needs ``pip install './python[study]' matplotlib``).
"""

import argparse
from pathlib import Path

import numpy as np

from nightdrive.study import Load, Study

ROOT = Path(__file__).resolve().parents[2]
REAR_LOAD_PITCH_DEG = -0.6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="aim_and_load.png")
    ap.add_argument("--scheduler", help='a Dask scheduler address, or "local"')
    args = ap.parse_args()

    study = Study(
        scenes=[ROOT / "examples" / "scenes" / "country-road.toml"],
        aim_offsets_deg=list(np.round(np.linspace(-1.0, 1.0, 9), 3)),
        loads=[Load("driver only", 0.0), Load("250 kg rear load", REAR_LOAD_PITCH_DEG)],
    )
    client = None
    if args.scheduler:
        from distributed import Client

        client = Client() if args.scheduler == "local" else Client(args.scheduler)
    table = study.run(client=client)
    print(table[["aim_pitch_deg", "load", "pass", "worst_margin_pct", "seeing_right_5lx_m",
                 "glare_max_lx", "veil_ti_50m_pct"]].to_string(index=False))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    for load, rows in table.groupby("load", sort=False):
        rows = rows.sort_values("aim_pitch_deg")
        a1.plot(rows.aim_pitch_deg, rows.seeing_right_5lx_m, marker="o", label=load)
        a2.plot(rows.aim_pitch_deg, rows.glare_max_lx, marker="o", label=load)
    a1.set(xlabel="aim offset, pitch (°, + down)", ylabel="seeing distance at 5 lx, right edge (m)",
           title="Seeing distance (straight road)")
    a2.set(xlabel="aim offset, pitch (°, + down)", ylabel="max illuminance at the eye (lx)",
           title="Oncoming driver's glare (straight road)", yscale="log")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend()
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
