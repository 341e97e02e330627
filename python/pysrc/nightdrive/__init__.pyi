"""Type stubs for nightdrive (units in names: _m metres, _deg degrees, _cd candela, _lx lux,
_lm lumen; luminance in cd/m²)."""

import os
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]
ArrayLike = npt.ArrayLike

class NightdriveError(ValueError):
    """Bad input: the CLI's message, with file:line:col where the input has a location."""

class Lamp:
    """A photometry file (IES LM-63 or EULUMDAT): the fields of ``nightdrive info``."""

    @property
    def file(self) -> str: ...
    @property
    def format(self) -> str: ...
    @property
    def version(self) -> str: ...
    @property
    def photometric_type(self) -> str: ...
    @property
    def lamps(self) -> int: ...
    @property
    def lumens_per_lamp(self) -> Optional[float]: ...
    @property
    def candela_multiplier(self) -> float: ...
    @property
    def ballast_factor(self) -> float: ...
    @property
    def vertical_angle_count(self) -> int: ...
    @property
    def horizontal_angle_count(self) -> int: ...
    @property
    def symmetry(self) -> str: ...
    @property
    def max_candela(self) -> float: ...
    @property
    def max_at(self) -> dict[str, float]: ...
    @property
    def keywords(self) -> list[dict[str, str]]: ...
    @property
    def flux_lm(self) -> float: ...
    @property
    def tilt(self) -> Optional[dict[str, Any]]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def vertical_deg(self) -> npt.NDArray[np.float64]: ...
    @property
    def horizontal_deg(self) -> npt.NDArray[np.float64]: ...
    def info(self) -> dict[str, Any]: ...
    def sample(self, h_deg: ArrayLike, v_deg: ArrayLike) -> Any:
        """cd at automotive H-V angles (degrees); broadcasts; scalars give a float."""
    def sample_native(self, a_deg: ArrayLike, b_deg: ArrayLike) -> Any:
        """cd at the file's native angles (degrees), as ``nightdrive sample``."""
    def intensity(self, directions: ArrayLike) -> npt.NDArray[np.float64]:
        """cd toward (..., 3) lamp-frame directions (x forward, y left, z up)."""
    def screen(
        self,
        h_range_deg: tuple[float, float] = (-30.0, 30.0),
        v_range_deg: tuple[float, float] = (-10.0, 10.0),
        step_deg: float = 0.25,
        quantity: str = "cd",
        distance_m: float = 25.0,
    ) -> dict[str, npt.NDArray[np.float64]]:
        """h_deg (nh,), v_deg (nv,), values (nv, nh) in cd or lx."""
    def flux(self) -> float:
        """Luminous flux, lm."""

def load(path: PathLike) -> Lamp: ...
def info(lamp: Union[Lamp, PathLike]) -> dict[str, Any]: ...
def lux(
    lamp: Lamp,
    points: ArrayLike,
    normals: ArrayLike,
    position: Sequence[float] = (0.0, 0.0, 0.0),
    rotation: Sequence[float] = (0.0, 0.0, 0.0),
) -> npt.NDArray[np.float64]:
    """lx at N×3 points (m) with N×3 (or one) normals; lamp at ``position`` (m), rotated by
    (yaw, pitch, roll) in degrees as ``nightdrive lux --lamp-rot``."""

def check(
    lamp: Union[PathLike, Lamp, Sequence[Union[PathLike, Lamp]]],
    regulation: str = "r149-00-b",
    aim: Optional[str] = None,
    lht: bool = False,
    conditions: Sequence[str] = (),
    aim_from: Sequence[Union[PathLike, Lamp]] = (),
) -> dict[str, Any]:
    """The JSON of ``nightdrive check --json``."""

def color(
    cct: Optional[float] = None,
    xy: Optional[Sequence[float]] = None,
    spectrum: Optional[PathLike] = None,
    method: str = "planck",
    space: str = "srgb",
) -> dict[str, Any]:
    """The JSON of ``nightdrive color --json`` (cct in K)."""

class Scene:
    """A scene with settable vehicle poses and lamp states."""

    last_backend: Optional[str]
    @staticmethod
    def load(path: PathLike) -> Scene: ...
    @property
    def file(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def views(self) -> list[str]: ...
    @property
    def vehicles(self) -> list[str]: ...
    @property
    def lamps(self) -> list[str]: ...
    @property
    def triangle_count(self) -> int: ...
    def pose(self, vehicle: str) -> dict[str, Any]: ...
    def set_pose(
        self,
        vehicle: str,
        position_m: Optional[Sequence[float]] = None,
        rotation_deg: Optional[Sequence[float]] = None,
        dynamic_pitch_deg: Optional[float] = None,
    ) -> None: ...
    def lamp_state(self, lamp: str) -> dict[str, Any]: ...
    def set_lamp(
        self,
        lamp: str,
        on: Optional[bool] = None,
        dim: Optional[float] = None,
        aim_deg: Optional[Sequence[float]] = None,
    ) -> None: ...
    def set_group(self, group: str, on: bool) -> int: ...
    def set_lamp_file(self, lamp: str, path: PathLike) -> None: ...
    def driving_metrics(self, group: str = "low-beam", vehicle: Optional[str] = None) -> dict[str, Any]:
        """Seeing distance (m), eye glare (lx) and oncoming veil (cd/m², TI %)."""
    def check(
        self,
        regulation: str = "r149-00-b",
        group: str = "low-beam",
        vehicle: Optional[str] = None,
        aim: str = "regulation",
    ) -> dict[str, Any]: ...
    def render(
        self,
        view: Optional[str] = None,
        quantity: str = "luminance",
        backend: str = "auto",
        width: Optional[int] = None,
        height: Optional[int] = None,
        shadows: bool = True,
    ) -> npt.NDArray[np.float32]:
        """(height, width) float32: cd/m² ("luminance") or lx ("illuminance")."""
    def grid(
        self,
        origin_m: Sequence[float],
        u_m: Sequence[float],
        v_m: Sequence[float],
        nu: int,
        nv: int,
    ) -> npt.NDArray[np.float64]:
        """(nv, nu) float64 illuminance in lx on a plane's grid of nodes."""
