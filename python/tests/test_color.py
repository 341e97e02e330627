"""nightdrive.color: the JSON of `nightdrive color --json`."""

import pytest

import nightdrive


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        (["--cct", "4300"], {"cct": 4300}),
        (["--cct", "6000", "--method", "daylight", "--space", "rec2020"],
         {"cct": 6000, "method": "daylight", "space": "rec2020"}),
        (["--xy", "0.3127,0.3290"], {"xy": (0.3127, 0.3290)}),
    ],
)
def test_equal_to_the_cli_json(cli, cli_args, kwargs):
    assert nightdrive.color(**kwargs) == cli.json("color", *cli_args, "--json")


def test_spectrum_file(cli, tmp_path):
    path = tmp_path / "flat.csv"
    path.write_text("wavelength_nm,value\n" + "".join(f"{nm},1\n" for nm in range(380, 781, 5)))
    got = nightdrive.color(spectrum=path)
    assert got == cli.json("color", "--spectrum", path, "--json")
    # Equal energy: x = y = 1/3.
    assert got["x"] == pytest.approx(1 / 3, abs=2e-4) and got["y"] == pytest.approx(1 / 3, abs=2e-4)


def test_refusals():
    with pytest.raises(nightdrive.NightdriveError, match="100..1e6 K"):
        nightdrive.color(cct=-5)
    with pytest.raises(nightdrive.NightdriveError, match=r"\(-0.1, 0.3\) is not a chromaticity"):
        nightdrive.color(xy=(-0.1, 0.3))
    with pytest.raises(nightdrive.NightdriveError, match="exactly one"):
        nightdrive.color(cct=3000, xy=(0.3, 0.3))
    with pytest.raises(nightdrive.NightdriveError, match="srgb"):
        nightdrive.color(cct=3000, space="cmyk")
