"""nightdrive: automotive headlamp light in physical units, from Python.

The same crates as the ``nightdrive`` command line (not a wrapper around it): lamp photometry
(IES LM-63, EULUMDAT), the virtual lux meter, scenes rendered by the CPU reference or the GPU,
illuminance grids, regulation checks and colour.

Units are in the names: ``_m`` metres, ``_deg`` degrees, ``_cd`` candela, ``_lx`` lux,
``_lm`` lumen, cd/m² for luminance. Frames and angles follow docs/conventions.md: world x east,
y north, z up; lamp and vehicle frames x forward, y left, z up; rotations (yaw, pitch, roll) in
degrees, z-y'-x'', positive yaw turns left, positive pitch aims down, positive roll puts the
right side down; H positive right, V positive up.

Errors in the input raise :class:`NightdriveError` (a ``ValueError``) whose message is the one
the CLI prints, with file:line:col where the input has a location. Long calls release the GIL.
"""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from . import _nightdrive
from ._nightdrive import NightdriveError

__all__ = [
    "Lamp",
    "NightdriveError",
    "Scene",
    "check",
    "color",
    "load",
    "lux",
    "info",
]

PathLike = Union[str, "os.PathLike[str]"]


def _vec3(v: Sequence[float], what: str) -> Tuple[float, float, float]:
    a = np.asarray(v, dtype=np.float64)
    if a.shape != (3,):
        raise NightdriveError(f"{what}: expected three numbers, found shape {a.shape}")
    return (float(a[0]), float(a[1]), float(a[2]))


def _rows3(a: Any, what: str) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float64)
    if a.ndim == 1 and a.shape == (3,):
        a = a.reshape(1, 3)
    if a.ndim != 2 or a.shape[1] != 3:
        raise NightdriveError(f"{what}: expected an N×3 array, found shape {a.shape}")
    return a


class Lamp:
    """A lamp's photometry, read by :func:`load`: the fields of ``nightdrive info`` as
    attributes, candela by angle or direction, and flux.

    Attributes: ``file``, ``format`` ("ies" | "ldt"), ``version``, ``photometric_type``
    ("A" | "B" | "C"), ``lamps``, ``lumens_per_lamp`` (lm, None for absolute photometry),
    ``candela_multiplier``, ``ballast_factor``, ``vertical_angle_count``,
    ``horizontal_angle_count`` (as written in the file), ``symmetry``, ``max_candela`` (cd),
    ``max_at`` (dict ``a_deg``, ``b_deg``, ``h_deg``, ``v_deg``), ``keywords``
    (``[{"name", "value"}]``), ``flux_lm`` (lm), ``tilt`` (None or ``{"geometry",
    "angles_deg", "multipliers"}``), ``warnings`` (list of str), ``vertical_deg`` and
    ``horizontal_deg`` (the expanded grid's angles, degrees).

    Pickles as its path: unpickling reads the file again (for process pools and Dask).
    """

    __slots__ = ("_raw",)

    def __init__(self, raw: "_nightdrive.Lamp") -> None:
        self._raw = raw

    def __reduce__(self):
        return (load, (os.fspath(self.file),))

    def __repr__(self) -> str:
        return repr(self._raw)

    file = property(lambda self: self._raw.file, doc="The path as given to :func:`load`.")
    format = property(lambda self: self._raw.format, doc='"ies" or "ldt".')
    version = property(lambda self: self._raw.version, doc="The file's format version.")
    photometric_type = property(lambda self: self._raw.photometric_type, doc='"A", "B" or "C".')
    lamps = property(lambda self: self._raw.lamps, doc="Number of lamps in the luminaire.")
    lumens_per_lamp = property(
        lambda self: self._raw.lumens_per_lamp, doc="lm per lamp; None for absolute photometry."
    )
    candela_multiplier = property(lambda self: self._raw.candela_multiplier)
    ballast_factor = property(lambda self: self._raw.ballast_factor)
    vertical_angle_count = property(
        lambda self: self._raw.vertical_angle_count, doc="As written in the file."
    )
    horizontal_angle_count = property(
        lambda self: self._raw.horizontal_angle_count, doc="As written in the file."
    )
    symmetry = property(lambda self: self._raw.symmetry)
    max_candela = property(lambda self: self._raw.max_candela, doc="cd, all multipliers applied.")
    flux_lm = property(
        lambda self: self._raw.flux_lm,
        doc="lm: the exact integral of the sampled distribution over its measured range.",
    )
    warnings = property(lambda self: list(self._raw.warnings))
    vertical_deg = property(lambda self: self._raw.vertical_deg, doc="Expanded grid, degrees.")
    horizontal_deg = property(lambda self: self._raw.horizontal_deg, doc="Expanded grid, degrees.")

    @property
    def max_at(self) -> dict:
        """Where ``max_candela`` is: ``a_deg``, ``b_deg`` (the file's own angles) and
        ``h_deg``, ``v_deg`` (the same direction in automotive H-V angles)."""
        a, b, h, v = self._raw.max_at
        return {"a_deg": a, "b_deg": b, "h_deg": h, "v_deg": v}

    @property
    def keywords(self) -> list:
        """``[{"name": ..., "value": ...}]`` in file order."""
        return [{"name": k, "value": v} for k, v in self._raw.keywords]

    @property
    def tilt(self) -> Optional[dict]:
        """The TILT section (``geometry``, ``angles_deg``, ``multipliers``) or None."""
        return json.loads(self._raw.tilt_json)

    def info(self) -> dict:
        """The fields of ``nightdrive info --json`` as a dict."""
        return {
            "file": os.fspath(self.file),
            "format": self.format,
            "version": self.version,
            "photometric_type": self.photometric_type,
            "lamps": self.lamps,
            "lumens_per_lamp": self.lumens_per_lamp,
            "candela_multiplier": self.candela_multiplier,
            "ballast_factor": self.ballast_factor,
            "vertical_angle_count": self.vertical_angle_count,
            "horizontal_angle_count": self.horizontal_angle_count,
            "symmetry": self.symmetry,
            "max_candela": self.max_candela,
            "max_at": self.max_at,
            "keywords": self.keywords,
            "flux_lm": self.flux_lm,
            "tilt": self.tilt,
            "warnings": self.warnings,
        }

    def sample(self, h_deg: Any, v_deg: Any) -> Any:
        """Candela (cd) at automotive H-V angles in degrees (H positive right, V positive up,
        from the lamp's forward axis), bilinear in the file's grid and 0 outside its measured
        range. ``h_deg`` and ``v_deg`` broadcast like numpy arrays; scalars give a float."""
        h, v, shape = _broadcast(h_deg, v_deg)
        out = self._raw.sample_hv(h, v).reshape(shape)
        return float(out) if shape == () else out

    def sample_native(self, a_deg: Any, b_deg: Any) -> Any:
        """Candela (cd) at the file's native angles, as ``nightdrive sample --at A,B``: H,V for
        Types A and B, C,γ for Type C (degrees), bilinear, 0 outside the measured range."""
        a, b, shape = _broadcast(a_deg, b_deg)
        out = self._raw.sample_native(a, b).reshape(shape)
        return float(out) if shape == () else out

    def intensity(self, directions: Any) -> np.ndarray:
        """Candela (cd) toward directions in the lamp frame (x forward, y left, z up; any
        length > 0): an (..., 3) array gives an (...) array."""
        d = np.asarray(directions, dtype=np.float64)
        if d.shape[-1:] != (3,):
            raise NightdriveError(
                f"directions: expected an (..., 3) array, found shape {d.shape}"
            )
        flat = np.ascontiguousarray(d.reshape(-1, 3))
        return self._raw.intensity_rows(flat).reshape(d.shape[:-1])

    def screen(
        self,
        h_range_deg: Tuple[float, float] = (-30.0, 30.0),
        v_range_deg: Tuple[float, float] = (-10.0, 10.0),
        step_deg: float = 0.25,
        quantity: str = "cd",
        distance_m: float = 25.0,
    ) -> dict:
        """The measuring screen of ``nightdrive screen`` as arrays: ``quantity`` "cd"
        (intensity) or "lx" (illuminance on a flat screen ``distance_m`` ahead), at H-V nodes
        from ``h_range_deg`` and ``v_range_deg`` every ``step_deg`` (degrees), the lamp as
        aimed in its file. Returns ``{"h_deg": (nh,), "v_deg": (nv,), "values": (nv, nh)}``,
        ``values[j, i]`` at ``(h_deg[i], v_deg[j])``."""
        h, v, values = self._raw.screen_raw(
            (float(h_range_deg[0]), float(h_range_deg[1])),
            (float(v_range_deg[0]), float(v_range_deg[1])),
            float(step_deg),
            quantity,
            float(distance_m),
        )
        return {"h_deg": h, "v_deg": v, "values": values}

    def flux(self) -> float:
        """Luminous flux in lm (``flux_lm``)."""
        return self._raw.flux()


def load(path: PathLike) -> Lamp:
    """Reads a photometry file (IES LM-63 of any edition, or EULUMDAT) into a :class:`Lamp`."""
    return Lamp(_nightdrive.load(os.fspath(path)))


def info(lamp: Union[Lamp, PathLike]) -> dict:
    """The fields of ``nightdrive info --json`` as a dict, for a :class:`Lamp` or a path."""
    if not isinstance(lamp, Lamp):
        lamp = load(lamp)
    return lamp.info()


def _broadcast(a: Any, b: Any) -> Tuple[np.ndarray, np.ndarray, Tuple[int, ...]]:
    a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
    shape = a.shape
    return np.ascontiguousarray(a).ravel(), np.ascontiguousarray(b).ravel(), shape


def lux(
    lamp: Lamp,
    points: Any,
    normals: Any,
    position: Sequence[float] = (0.0, 0.0, 0.0),
    rotation: Sequence[float] = (0.0, 0.0, 0.0),
) -> np.ndarray:
    """Illuminance in lx at each point, from ``lamp`` alone, no occlusion: ``nightdrive lux``.

    ``points`` (world, metres) and ``normals`` (world, any length > 0) are N×3 arrays (one
    normal of shape (3,) is used for every point). ``position`` is the lamp's photometric
    centre in world coordinates (m); ``rotation`` is (yaw, pitch, roll) in degrees with the
    CLI's ``--lamp-rot`` order and signs (z-y'-x''; + yaw turns left, + pitch aims down, + roll
    puts the right side down). ``E = f_tilt · I(d) · cos α / r²``, 0 where the surface faces
    away. Returns a float64 array of N values, the same numbers as ``nightdrive lux``.
    A zero normal or a point on the lamp raises :class:`NightdriveError` naming the row.
    """
    p = _rows3(points, "points")
    n = _rows3(normals, "normals")  # one normal of shape (3,) serves every point
    return _nightdrive.lux(lamp._raw, p, n, _vec3(position, "position"), _vec3(rotation, "rotation"))


def check(
    lamp: Union[PathLike, Lamp, Sequence[Union[PathLike, Lamp]]],
    regulation: str = "r149-00-b",
    aim: Optional[str] = None,
    lht: bool = False,
    conditions: Sequence[str] = (),
    aim_from: Sequence[Union[PathLike, Lamp]] = (),
) -> dict:
    """A lamp file, or a left + right pair, against a regulation's test table: the JSON of
    ``nightdrive check LAMP [LAMP2] --regulation NAME --json`` as dicts and lists.

    ``aim``: "as-is" (the file's own aim; the default for lamp files) or "regulation" (virtual
    aiming as the table says). A scene file (``.toml``) checks its first vehicle's lamps of the
    table's beam (low-beam or high-beam), re-aimed by virtual aiming unless
    ``aim="as-installed"``, as :meth:`Scene.check`.
    ``lht`` mirrors the table for left-hand traffic; ``conditions`` are the table's stated
    conditions (``nightdrive check --list``); ``aim_from`` the lamp files whose aim is kept
    (R123 Classes V, E, W). ``result["items"]`` goes straight into ``pandas.DataFrame``;
    ``result["pass"]`` is the verdict. Angles in degrees, intensities in cd.
    """
    lamps = [lamp] if isinstance(lamp, (str, os.PathLike, Lamp)) else list(lamp)
    if len(lamps) == 1 and not isinstance(lamps[0], Lamp):
        if os.fspath(lamps[0]).lower().endswith(".toml"):
            # A scene: its first vehicle's lamps of the regulation's beam, re-aimed as the
            # regulation measures them unless aim="as-installed" (as `nightdrive check SCENE`).
            if lht or conditions or aim_from:
                raise NightdriveError("a scene's check takes no lht, conditions or aim_from")
            beam = _nightdrive.regulation_beam(regulation)
            group = "high-beam" if beam == "driving" else "low-beam"
            mode = "regulation" if aim is None else aim
            return Scene.load(lamps[0]).check(regulation, group=group, aim=mode)

    def path(x: Union[PathLike, Lamp]) -> str:
        return os.fspath(x.file) if isinstance(x, Lamp) else os.fspath(x)

    text = _nightdrive.check_json(
        [path(x) for x in lamps],
        regulation,
        "as-is" if aim is None else aim,
        bool(lht),
        [str(c) for c in conditions],
        [path(x) for x in aim_from],
    )
    return json.loads(text)


def color(
    cct: Optional[float] = None,
    xy: Optional[Sequence[float]] = None,
    spectrum: Optional[PathLike] = None,
    method: str = "planck",
    space: str = "srgb",
) -> dict:
    """The colour of a lamp, as ``nightdrive color --json``: from exactly one of ``cct`` (a
    correlated colour temperature in K, by ``method`` "planck" (exact), "kang" (Kang 2002 fit)
    or "daylight" (CIE D series)), ``xy`` (a CIE 1931 chromaticity) or ``spectrum`` (a
    ``wavelength_nm,value`` CSV). Keys: ``x``, ``y``, ``u``, ``v`` (CIE 1960), ``u_prime``,
    ``v_prime`` (CIE 1976), ``X``, ``Y``, ``Z`` (Y = 1), ``rgb_linear`` (``space``, largest
    component 1), ``rgb8``, ``in_gamut``, ``space``, ``source``, and ``cct``, ``duv`` (K; xy and
    spectrum), ``efficacy_lm_per_w`` (spectrum)."""
    xy2 = None
    if xy is not None:
        a = np.asarray(xy, dtype=np.float64)
        if a.shape != (2,):
            raise NightdriveError(f"xy: expected two numbers, found shape {a.shape}")
        xy2 = (float(a[0]), float(a[1]))
    text = _nightdrive.color_json(
        None if cct is None else float(cct),
        xy2,
        None if spectrum is None else os.fspath(spectrum),
        method,
        space,
    )
    return json.loads(text)


class Scene:
    """A scene (TOML, docs/scene-format.md) with settable vehicle poses and lamp states,
    rendered and measured in physical units. Read one with :meth:`Scene.load`.

    Attributes: ``file``, ``name``, ``views``, ``vehicles``, ``lamps`` (names, in file order),
    ``triangle_count``, ``last_backend`` (the backend of the last :meth:`render`).

    Pickles as its path and the state set since loading (poses, lamp states): unpickling reads
    the file again and re-applies them (for process pools and Dask).
    """

    def __init__(self, raw: "_nightdrive.Scene", ops: Optional[list] = None) -> None:
        self._raw = raw
        self._ops: list = []
        self.last_backend: Optional[str] = None
        for name, args, kwargs in ops or []:
            getattr(self, name)(*args, **kwargs)

    @staticmethod
    def load(path: PathLike) -> "Scene":
        """Reads a scene file with its includes, lamps and models."""
        return Scene(_nightdrive.Scene.load(os.fspath(path)))

    def __reduce__(self):
        return (_scene_with_ops, (os.fspath(self.file), list(self._ops)))

    def __repr__(self) -> str:
        return repr(self._raw)

    file = property(lambda self: self._raw.file, doc="The path as given to :meth:`load`.")
    name = property(lambda self: self._raw.name)
    views = property(lambda self: self._raw.views, doc="View names.")
    vehicles = property(lambda self: self._raw.vehicles, doc="Vehicle names.")
    lamps = property(lambda self: self._raw.lamps, doc="Lamp names.")
    triangle_count = property(lambda self: self._raw.triangle_count)

    def pose(self, vehicle: str) -> dict:
        """A vehicle's pose: ``position_m`` (world), ``rotation_deg`` (yaw, pitch, roll) and
        ``dynamic_pitch_deg`` (load or braking, positive nose down)."""
        return self._raw.pose(vehicle)

    def set_pose(
        self,
        vehicle: str,
        position_m: Optional[Sequence[float]] = None,
        rotation_deg: Optional[Sequence[float]] = None,
        dynamic_pitch_deg: Optional[float] = None,
    ) -> None:
        """Moves a vehicle; its lamps, body and the views riding on it follow. Arguments left
        None keep their value."""
        p = None if position_m is None else _vec3(position_m, "position_m")
        r = None if rotation_deg is None else _vec3(rotation_deg, "rotation_deg")
        d = None if dynamic_pitch_deg is None else float(dynamic_pitch_deg)
        self._raw.set_pose(vehicle, p, r, d)
        self._ops.append(("set_pose", (vehicle, p, r, d), {}))

    def lamp_state(self, lamp: str) -> dict:
        """A lamp's state: ``group``, ``vehicle``, ``on``, ``dim``, ``aim_deg`` (yaw, pitch,
        roll in its parent frame), ``position_m`` (in its parent frame), ``file``."""
        return self._raw.lamp_state(lamp)

    def set_lamp(
        self,
        lamp: str,
        on: Optional[bool] = None,
        dim: Optional[float] = None,
        aim_deg: Optional[Sequence[float]] = None,
    ) -> None:
        """Sets a lamp's state: on/off, dimming factor (0…1), aim (yaw, pitch, roll in
        degrees, in its parent frame). Arguments left None keep their value."""
        a = None if aim_deg is None else _vec3(aim_deg, "aim_deg")
        on = None if on is None else bool(on)
        dim = None if dim is None else float(dim)
        self._raw.set_lamp(lamp, on, dim, a)
        self._ops.append(("set_lamp", (lamp, on, dim, a), {}))

    def set_group(self, group: str, on: bool) -> int:
        """Switches every lamp of ``group`` ("low-beam", "high-beam", ...) on or off; returns
        how many lamps it has."""
        n = self._raw.set_group(group, bool(on))
        self._ops.append(("set_group", (group, bool(on)), {}))
        return n

    def set_lamp_file(self, lamp: str, path: PathLike) -> None:
        """Replaces a lamp's photometry with another file (IES or EULUMDAT); its placement,
        aim and state are kept."""
        self._raw.set_lamp_file(lamp, os.fspath(path))
        self._ops.append(("set_lamp_file", (lamp, os.fspath(path)), {}))

    def driving_metrics(self, group: str = "low-beam", vehicle: Optional[str] = None) -> dict:
        """Seeing distance, eye glare and oncoming veil of a vehicle's lamps of ``group``
        (switched on), as ``nightdrive report`` computes them: in the vehicle frame, on the
        IIHS roads (straight, left and right curves), no occlusion.

        ``seeing``: ``[{road, edge, distances_m: [[threshold_lx, m or None]]}]`` (5, 3, 1 lx,
        sensors 0.25 m high facing the vehicle); ``glare``: ``[{road, max_lx, max_at_m,
        profile}]`` (illuminance at the oncoming driver's eye, 1.1 m high, 30–300 m);
        ``veil``: ``[{distance_m, l_veil_cd_m2, ti_pct, ...}]`` (the own driver facing an
        oncoming car with the same lamps)."""
        return json.loads(self._raw.driving_metrics_json(vehicle, group))

    def check(
        self,
        regulation: str = "r149-00-b",
        group: str = "low-beam",
        vehicle: Optional[str] = None,
        aim: str = "regulation",
    ) -> dict:
        """A vehicle's lamps of ``group`` (one, or a left/right pair, switched on) against a
        regulation's table, in the vehicle's H-V system: ``aim`` "regulation" (re-aimed by
        virtual aiming, as ``nightdrive check SCENE`` does by default) or "as-installed" (the
        scene's mounting and the aim set on the lamps). The CLI's JSON keys (its ``aim.notes``
        about the scene's lamps are left out)."""
        return json.loads(self._raw.check_json(vehicle, group, regulation, aim))

    def render(
        self,
        view: Optional[str] = None,
        quantity: str = "luminance",
        backend: str = "auto",
        width: Optional[int] = None,
        height: Optional[int] = None,
        shadows: bool = True,
    ) -> np.ndarray:
        """One view as a float32 (height, width) array in physical units, row 0 at the top:
        ``quantity`` "luminance" (cd/m² toward the eye) or "illuminance" (lx on the visible
        surface), the values ``nightdrive render --exr`` writes. ``view``: a view name
        (default "driver" where the scene has one, else its first). ``backend``: "cpu" (the
        reference ray caster), "gpu" (wgpu, through live-scene), or "auto" (the GPU where an
        adapter exists, else the CPU). The image size is the view's unless ``width`` /
        ``height`` are given (one alone keeps the view's aspect)."""
        img, used = self._raw.render_raw(view, quantity, backend, width, height, bool(shadows))
        self.last_backend = used
        return img

    def grid(
        self,
        origin_m: Sequence[float],
        u_m: Sequence[float],
        v_m: Sequence[float],
        nu: int,
        nv: int,
    ) -> np.ndarray:
        """Illuminance in lx (every lamp that is on, shadows on) on a grid of nodes spanning a
        plane, as ``nightdrive grid --plane "origin;u;v;nu,nv"``: node (i, j) at
        ``origin_m + i/(nu−1)·u_m + j/(nv−1)·v_m``, the receiving side along u × v. Returns a
        float64 (nv, nu) array: ``out[j, i]``."""
        return self._raw.grid(
            _vec3(origin_m, "origin_m"), _vec3(u_m, "u_m"), _vec3(v_m, "v_m"), int(nu), int(nv)
        )


def _scene_with_ops(path: str, ops: list) -> Scene:
    return Scene(_nightdrive.Scene.load(path), ops)
