"""Shared fixtures: the repository's example files, lamp files written for a test, and the
``nightdrive`` command-line binary to compare with."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
LOW_BEAM = EXAMPLES / "lamps" / "low-beam.ies"


def isotropic_ies(candela: float = 1000.0) -> str:
    """An absolute Type C IES file with `candela` in every direction (full sphere)."""
    return (
        "IESNA:LM-63-2002\n"
        "[TEST] isotropic\n"
        "TILT=NONE\n"
        "1 -1 1 3 1 1 2 0 0 0\n"
        "1 1 0\n"
        "0 90 180\n"
        "0\n"
        f"{candela} {candela} {candela}\n"
    )


@pytest.fixture
def isotropic_lamp(tmp_path: Path) -> Path:
    path = tmp_path / "isotropic.ies"
    path.write_text(isotropic_ies(1000.0))
    return path


def _cli_path() -> Path | None:
    env = os.environ.get("NIGHTDRIVE_BIN")
    if env:
        return Path(env)
    for profile in ("debug", "release"):
        p = ROOT / "target" / profile / "nightdrive"
        if p.is_file():
            return p
    return None


class Cli:
    """Runs the `nightdrive` binary; `json(...)` parses its --json output."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def run(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        out = subprocess.run(
            [str(self.path), *map(str, args)], capture_output=True, text=True, timeout=300
        )
        if check and out.returncode not in (0, 1):
            raise AssertionError(f"nightdrive {' '.join(map(str, args))}: {out.stderr}")
        return out

    def json(self, *args: str):
        return json.loads(self.run(*args).stdout)


@pytest.fixture(scope="session")
def cli() -> Cli:
    """The CLI binary (NIGHTDRIVE_BIN, else target/debug or target/release). Without one the
    test is skipped loudly, or fails under NIGHTDRIVE_REQUIRE_ALL=1 (as in .ci/run)."""
    path = _cli_path()
    if path is None or not path.is_file():
        msg = "no nightdrive binary (build it with `cargo build -p nightdrive` or set NIGHTDRIVE_BIN)"
        if os.environ.get("NIGHTDRIVE_REQUIRE_ALL") == "1":
            pytest.fail(msg)
        pytest.skip(msg)
    return Cli(path)


def need(module: str):
    """Imports an optional test dependency (pandas, distributed): skipped loudly without it, or
    a failure under NIGHTDRIVE_REQUIRE_ALL=1."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as e:
        msg = f"{module} is not installed (pip install './python[study]'): {e}"
        if os.environ.get("NIGHTDRIVE_REQUIRE_ALL") == "1":
            pytest.fail(msg)
        pytest.skip(msg, allow_module_level=True)
