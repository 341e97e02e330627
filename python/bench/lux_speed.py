"""Points per second of ``nightdrive.lux`` from Python: a plain timing script, not a test.

Run: ``python python/bench/lux_speed.py [LAMP] [N]``. Times the whole call (argument checks,
the loop in Rust, the result array) on N road points (default 4 million) in front of a lamp at
0.65 m, best of 5, on one thread (RAYON_NUM_THREADS=1, set before nightdrive is imported) and
again on all cores in a fresh process. Prints points per second of wall time and per CPU second
(the latter is steadier on a shared machine).
"""

import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def measure(lamp_path: str, n: int) -> float:
    import numpy as np

    import nightdrive

    lamp = nightdrive.load(lamp_path)
    rng = np.random.default_rng(1)
    points = np.column_stack(
        [rng.uniform(2.0, 120.0, n), rng.uniform(-15.0, 15.0, n), np.zeros(n)]
    )
    normals = np.broadcast_to(np.array([0.0, 0.0, 1.0]), points.shape).copy()
    best, best_cpu = float("inf"), float("inf")
    for _ in range(5):
        t0, c0 = time.perf_counter(), time.process_time()
        lux = nightdrive.lux(lamp, points, normals, position=(0, 0, 0.65), rotation=(0, 0.57, 0))
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    assert lux.shape == (n,) and lux.max() > 0
    return n / best, n / best_cpu


def main() -> None:
    lamp = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "examples/lamps/low-beam.ies")
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 4_000_000
    if os.environ.get("_LUX_SPEED_CHILD"):
        wall, cpu = measure(lamp, n)
        print(f"{wall:.6g} {cpu:.6g}")
        return
    for label, threads in [("one thread", "1"), ("all cores", "")]:
        env = dict(os.environ, _LUX_SPEED_CHILD="1")
        if threads:
            env["RAYON_NUM_THREADS"] = threads
        else:
            env.pop("RAYON_NUM_THREADS", None)
        out = subprocess.run(
            [sys.executable, __file__, lamp, str(n)], env=env, capture_output=True, text=True
        )
        if out.returncode != 0:
            sys.exit(out.stderr)
        wall, cpu = map(float, out.stdout.split())
        print(
            f"nightdrive.lux, {label}: {wall / 1e6:.1f} M points/s of wall time, "
            f"{cpu / 1e6:.1f} M points per CPU second ({n} points, best of 5)"
        )


if __name__ == "__main__":
    main()
