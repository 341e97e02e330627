"""Errors are NightdriveError with the CLI's located message (file:line:col)."""

import re

import pytest

import nightdrive

from conftest import isotropic_ies


def cli_error(cli, *args) -> str:
    out = cli.run(*args, check=False)
    assert out.returncode == 2, out.stderr
    lines = [l for l in out.stderr.splitlines() if l.startswith("error: ")]
    assert lines, out.stderr
    return lines[0][len("error: "):]


def test_broken_lamp_file_is_located(cli, tmp_path):
    bad = tmp_path / "broken.ies"
    # The candela line has a word where a number must be: line 8.
    bad.write_text(isotropic_ies().replace("1000.0 1000.0 1000.0", "1000.0 lots 1000.0"))
    with pytest.raises(nightdrive.NightdriveError) as e:
        nightdrive.load(bad)
    msg = str(e.value)
    assert re.search(re.escape(str(bad)) + r":8:\d+", msg), msg
    assert msg == cli_error(cli, "info", bad)
    assert isinstance(e.value, ValueError)


def test_broken_scene_file_is_located(cli, tmp_path):
    bad = tmp_path / "broken.toml"
    bad.write_text('[scene]\nname = "x"\n\n[[object]]\nkind = "plane"\nsize_m = [1.0, "wide"]\n')
    with pytest.raises(nightdrive.NightdriveError) as e:
        nightdrive.Scene.load(bad)
    msg = str(e.value)
    assert re.search(re.escape(str(bad)) + r":6:\d+", msg), msg
    assert msg == cli_error(cli, "scene", "check", bad)


def test_missing_file_names_it(tmp_path):
    with pytest.raises(nightdrive.NightdriveError, match="nope.ies"):
        nightdrive.load(tmp_path / "nope.ies")
