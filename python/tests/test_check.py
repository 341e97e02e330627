"""nightdrive.check: the JSON of `nightdrive check --json`."""

import pytest

import nightdrive

from conftest import EXAMPLES, LOW_BEAM


@pytest.mark.parametrize(
    "args, kwargs",
    [
        ([], {}),
        (["--aim", "regulation"], {"aim": "regulation"}),
        (["--lht"], {"lht": True}),
    ],
)
def test_equal_to_the_cli_json(cli, args, kwargs):
    want = cli.json("check", LOW_BEAM, "--regulation", "r149-00-b", "--json", *args)
    got = nightdrive.check(LOW_BEAM, regulation="r149-00-b", **kwargs)
    assert got == want
    assert got["items"] and all({"name", "measured", "pass"} <= set(i) for i in got["items"])


def test_a_pair_and_a_lamp_object(cli):
    left, right = LOW_BEAM, EXAMPLES / "lamps" / "low-beam.ies"
    want = cli.json("check", left, right, "--regulation", "r123-c", "--json")
    assert nightdrive.check([nightdrive.load(left), right], regulation="r123-c") == want


def test_driving_beam_fails_a_passing_beam_table():
    r = nightdrive.check(EXAMPLES / "lamps" / "high-beam.ies", regulation="r149-00-b")
    assert r["pass"] is False
    assert any(not i["pass"] for i in r["items"])


def test_unknown_regulation_lists_the_known_ones():
    with pytest.raises(nightdrive.NightdriveError, match="r149-00-b"):
        nightdrive.check(LOW_BEAM, regulation="r999")
    with pytest.raises(nightdrive.NightdriveError, match="aim"):
        nightdrive.check(LOW_BEAM, aim="sideways")


@pytest.mark.parametrize("args, kwargs", [([], {}), (["--aim", "as-installed"], {"aim": "as-installed"})])
def test_a_scene_file_is_checked_as_the_cli_checks_it(cli, args, kwargs):
    scene = EXAMPLES / "scenes" / "country-road.toml"
    want = cli.json("check", scene, "--regulation", "r149-00-driving-b", "--json", *args)
    got = nightdrive.check(scene, regulation="r149-00-driving-b", **kwargs)
    want["aim"]["notes"] = [n for n in want["aim"].get("notes", []) if not n.startswith("scene lamps:")]
    if not want["aim"]["notes"]:
        del want["aim"]["notes"]
    assert got == want
