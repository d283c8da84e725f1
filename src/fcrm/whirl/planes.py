"""The arm's two bending planes one at a time: the other commands' ``model.planes = 2`` outputs.

The 2N-coordinate model of `fcrm.whirl.build_spatial_rom` (q = [q_w (N, in-plane, along z);
q_v (N, out-of-plane, along y)]) has block-diagonal linear matrices: linearised about the rest
state, the two planes do not couple (docs/spatial.md). So

- `plane_rom` gives one plane's N-coordinate model (its block; the in-plane one is the planar
  model, the out-of-plane one the planar model of the arm turned by 90 degrees);
- `plane_charts` the Floquet chart of each plane's linearisation (`PlaneCharts`): the chart of
  the 2N model is their union (largest multiplier over both planes). Its tongues open at
  2 f_w,k / n (in-plane) and 2 f_v,k / n (out-of-plane); combination tongues f_w,i +- f_v,j
  between the planes cannot occur, because no linear term couples the planes;
- `directed_lateral` the model whose lateral base acceleration acts at an angle in the y-z
  plane (a diagonal move: one acceleration profile, hence one shaper, for both planes);
- `turned_section` the same arm with its section turned by 90 degrees (its out-of-plane
  bending becomes the planar model's), an independent route to the out-of-plane numbers.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.errors import FcrmInputError
from fcrm.floquet import StabilityChart, stability_chart
from fcrm.jsonable import JsonAlias
from fcrm.rom_types import ReducedOrderModel
from fcrm.whirl.rom3d import out_of_plane_forcing

__all__ = ["PLANES", "PlaneCharts", "directed_lateral", "plane_charts", "plane_rom",
           "turned_section"]

# the setup the Examples share: a 10 mm round bar's model in both planes, one mode per plane
_doc = docfill(round_bar="""\
>>> from fcrm import load_config
>>> from fcrm.whirl import build_spatial_rom
>>> from fcrm.whirl.planes import plane_charts
>>> rom3 = build_spatial_rom(load_config(overrides={"beam.section": "round_bar",
...                                                 "beam.diameter": 0.01}), 1)""")

PLANES = ("in_plane", "out_of_plane")  # the `plane` coordinate of every two-plane output

CROSS_PLANE_NOTE = ("the two planes do not couple in the linearisation about the rest state: "
                    "no combination tongue f_w,i +- f_v,j between the planes")


def _halves(rom3: ReducedOrderModel) -> int:
    if rom3.meta.get("planes") != 2:
        raise FcrmInputError("rom: needs the model in both planes (fcrm.whirl.build_spatial_rom)")
    return int(rom3.meta["modes_per_plane"])


def plane_rom(rom3: ReducedOrderModel, plane: str) -> ReducedOrderModel:
    """One plane's N-coordinate model from the 2N-coordinate model in both planes.

    Parameters
    ----------
    rom3 : ReducedOrderModel
        The model in both planes (`fcrm.whirl.build_spatial_rom`).
    plane : {"in_plane", "out_of_plane"}
        w (along z, the planar model's plane) or v (along y).

    Returns
    -------
    ReducedOrderModel
        The plane's block: mass, damping, stiffness, parametric [SI], its lateral forcing
        vector (Rz'' in-plane, Ry'' out-of-plane), tip shape [kg^-0.5], the plane's own cubic
        and inertia tensors (exact while the other plane is at rest).

    Raises
    ------
    FcrmInputError
        A model not in both planes, an unknown plane, or linear blocks that couple the planes.

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm import build_rom, load_config
    >>> from fcrm.whirl import build_spatial_rom
    >>> from fcrm.whirl.planes import plane_rom
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.03,
    ...                              "beam.height": 0.02, "beam.wall": 0.0015})
    >>> rom3 = build_spatial_rom(cfg, modes=2)
    >>> w = plane_rom(rom3, "in_plane")
    >>> bool(np.allclose(w.stiffness, build_rom(cfg, 2).stiffness, rtol=1e-12))
    True
    >>> v = plane_rom(rom3, "out_of_plane")
    >>> print(f"{v.natural_frequencies[0] / w.natural_frequencies[0]:.4f}")  # sqrt(I_out/I_in)
    1.3832
    """
    n = _halves(rom3)
    if plane not in PLANES:
        raise FcrmInputError(f"plane: must be one of {', '.join(PLANES)} (got {plane!r})")
    for name in ("mass", "damping", "stiffness", "parametric"):
        m = np.asarray(getattr(rom3, name))
        off = max(float(np.max(np.abs(m[:n, n:]))), float(np.max(np.abs(m[n:, :n]))))
        if off > 1e-12 * max(float(np.max(np.abs(m))), 1e-300):
            raise FcrmInputError(f"rom: its {name} couples the two planes; the planes cannot be "
                                 "taken one at a time")
    s = slice(0, n) if plane == "in_plane" else slice(n, 2 * n)
    ix4 = (s, s, s, s)
    forcing = (np.asarray(rom3.meta.get("in_plane_forcing", rom3.forcing), float)
               if plane == "in_plane" else out_of_plane_forcing(rom3))
    tip = (rom3.tip_shape if plane == "in_plane"
           else np.asarray(rom3.meta["out_of_plane_tip_shape"], float))
    slope = None if rom3.tip_slope is None else np.asarray(rom3.tip_slope)[:n]
    meta = {k: v for k, v in rom3.meta.items()
            if k not in ("planes", "out_of_plane_tip_shape", "out_of_plane_forcing",
                         "in_plane_forcing", "lateral_angle_rad")}
    return ReducedOrderModel(
        mass=rom3.mass[s, s], damping=rom3.damping[s, s], stiffness=rom3.stiffness[s, s],
        parametric=rom3.parametric[s, s], forcing=np.asarray(forcing)[s],
        cubic=rom3.cubic[ix4], inertia=rom3.inertia[ix4], tip_shape=tip[s],
        length=rom3.length, tip_slope=slope,
        natural_frequencies=rom3.natural_frequencies[s],
        damping_ratios=rom3.damping_ratios[s], time_scale=rom3.time_scale,
        formulation=rom3.formulation, label=f"{rom3.label} ({plane.replace('_', '-')})",
        meta=dict(meta, plane=plane))


def directed_lateral(rom3: ReducedOrderModel, angle_rad: float) -> ReducedOrderModel:
    """The model whose lateral base acceleration points at `angle_rad` in the y-z plane.

    The ROM's lateral channel a(t) [m/s^2] then acts as Rz'' = cos(angle) a(t) (in-plane)
    and Ry'' = sin(angle) a(t) (out-of-plane): forcing = cos(angle) f_z + sin(angle) f_y.
    A diagonal move has one acceleration profile, so one input shaper shapes both planes.

    Parameters
    ----------
    rom3 : ReducedOrderModel
        The model in both planes (`fcrm.whirl.build_spatial_rom`).
    angle_rad : float
        Angle [rad] of the lateral acceleration from the in-plane z axis towards y (0: the
        planar model's lateral direction).

    Returns
    -------
    ReducedOrderModel
        `rom3` with its forcing vector replaced (``meta["lateral_angle_rad"]``).

    Examples
    --------
    >>> import math
    >>> from fcrm import load_config
    >>> from fcrm.whirl import build_spatial_rom
    >>> from fcrm.whirl.planes import directed_lateral
    >>> cfg = load_config(overrides={"beam.section": "round_bar", "beam.diameter": 0.01})
    >>> rom45 = directed_lateral(build_spatial_rom(cfg, modes=1), math.pi / 4)
    >>> bool(abs(rom45.forcing[0] - rom45.forcing[1]) < 1e-15)  # equal share, round bar
    True
    """
    _halves(rom3)
    a = float(angle_rad)
    if not math.isfinite(a):
        raise FcrmInputError(f"angle_rad: must be finite (got {angle_rad})")
    f_z = np.asarray(rom3.meta.get("in_plane_forcing", rom3.forcing), float)
    f = math.cos(a) * f_z + math.sin(a) * out_of_plane_forcing(rom3)
    return dataclasses.replace(rom3, forcing=f,
                               meta=dict(rom3.meta, lateral_angle_rad=a,
                                         in_plane_forcing=f_z.tolist()))


def turned_section(config: Config) -> Config:
    """The same arm with its section turned by 90 degrees about the arm's axis.

    Its in-plane bending is the original's out-of-plane one: a "rect" swaps beam.width and
    beam.thickness, a "rect_tube" beam.width and beam.height; round sections are unchanged.
    The payload turns with it (inertia_yy <-> inertia_zz, offset (y, z) -> (-z, y)).

    Parameters
    ----------
    config : Config
        An arm with a section shape.

    Returns
    -------
    Config
        The turned arm (SI).

    Examples
    --------
    >>> from fcrm import load_config
    >>> from fcrm.whirl.planes import turned_section
    >>> b = turned_section(load_config()).beam  # the paper's 67.5 mm x 2 mm strip
    >>> print(f"{b.width * 1e3:g} x {b.thickness * 1e3:g} mm")
    2 x 67.5 mm
    """
    b, p = config.beam, config.payload
    shape = b.shape
    if shape is None:
        raise FcrmInputError("beam.section: turning the section needs a section shape")
    over: dict[str, Any] = {}
    if shape == "rect":
        over = {"beam.section": "rect", "beam.width": b.thickness, "beam.thickness": b.width}
    elif shape == "rect_tube":
        over = {"beam.section": "rect_tube", "beam.width": b.height, "beam.height": b.width,
                "beam.wall": b.wall}
    iyy = 0.0 if p.inertia_yy is None else p.inertia_yy
    over |= {"payload.offset_y": -p.offset_z, "payload.offset_z": p.offset_y,
             "payload.inertia_zz": iyy, "payload.inertia_yy": p.inertia_zz,
             "payload.rotary_inertia": p.inertia_zz + p.mass * p.offset_y ** 2}
    return config.with_overrides(over)


@_doc
@dataclass(frozen=True)
class PlaneCharts(JsonAlias):
    """Floquet charts of both planes' linearisations over one (Omega, a0) grid.

    Returned by `plane_charts`.

    Parameters
    ----------
    in_plane : StabilityChart
        The in-plane (w, along z) chart: tongues at 2 f_w,k / n.
    out_of_plane : StabilityChart
        The out-of-plane (v, along y) chart: tongues at 2 f_v,k / n.

    Attributes
    ----------
    max_multiplier : numpy.ndarray
        (NF, NA) largest ``|mu|`` [-] of the model in both planes (over both planes).
    critical_a0 : numpy.ndarray
        (NF,) lowest unstable a0 [m/s^2] of either plane (NaN: none in the range).

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm import load_config
    >>> from fcrm.whirl import build_spatial_rom
    >>> from fcrm.whirl.planes import plane_charts
    >>> cfg = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.03,
    ...     "beam.height": 0.02, "beam.wall": 0.0015, "beam.length": 0.8, "payload.mass": 0.1})
    >>> rom3 = build_spatial_rom(cfg, modes=1)
    >>> f_w, f_v = rom3.natural_frequencies_hz
    >>> ch = plane_charts(rom3, np.linspace(1.9 * f_w, 2.1 * f_v, 41), [0.0, 500.0, 1000.0])
    >>> [(r["plane"], r["label"]) for r in ch.to_dict()["regions"]]
    [('in_plane', '2f1'), ('out_of_plane', '2f1')]
    """

    in_plane: StabilityChart
    out_of_plane: StabilityChart

    @property
    def charts(self) -> tuple[StabilityChart, StabilityChart]:
        """(in_plane, out_of_plane), in the order of `PLANES`.

        Examples
        --------
        >>> import numpy as np
        %(round_bar)s
        >>> ch = plane_charts(rom3, [10.0, 20.0], [0.0, 1.0])  # Omega [Hz], a0 [m/s^2]
        >>> ch.charts[1] is ch.out_of_plane
        True
        """
        return self.in_plane, self.out_of_plane

    @property
    def max_multiplier(self) -> np.ndarray:
        """(NF, NA) largest ``|mu|`` [-] over both planes.

        Examples
        --------
        >>> import numpy as np
        %(round_bar)s
        >>> ch = plane_charts(rom3, [10.0, 20.0], [0.0, 1.0])  # Omega [Hz], a0 [m/s^2]

        Without excitation each plane's multiplier over one period is exp(-zeta 2 pi f_1 /
        Omega) (zeta = 0.01, f_1 = 30.68 Hz):

        >>> f1 = rom3.natural_frequencies_hz[0]
        >>> decay = np.exp(-0.01 * 2 * np.pi * f1 / np.array([10.0, 20.0]))
        >>> bool(np.allclose(ch.max_multiplier[:, 0], decay, rtol=1e-6))
        True
        """
        return np.maximum(self.in_plane.max_multiplier, self.out_of_plane.max_multiplier)

    @property
    def critical_a0(self) -> np.ndarray:
        """(NF,) lowest unstable a0 [m/s^2] of either plane (NaN: none in the range).

        Examples
        --------
        >>> import numpy as np
        %(round_bar)s
        >>> ch = plane_charts(rom3, [10.0, 20.0], [0.0, 1.0])  # Omega [Hz], a0 [m/s^2]
        >>> ch.critical_a0.tolist()  # 1 m/s^2 does not reach a tongue at 10 or 20 Hz
        [nan, nan]
        """
        c = np.vstack([ch.critical_a0 for ch in self.charts])
        out = np.full(c.shape[1], np.nan)
        have = np.isfinite(c).any(axis=0)
        out[have] = np.nanmin(c[:, have], axis=0)
        return out

    def to_dict(self) -> dict:
        """JSON-ready dict: the planar chart's keys and the per-plane values.

        The per-plane values lie along a leading `plane` axis.

        Returns
        -------
        dict
            ``frequency_hz`` [Hz], ``a0_m_s2`` [m/s^2], ``max_multiplier`` (NF, NA) and
            ``critical_a0_m_s2`` (NF,) of the model in both planes; ``plane`` (the names),
            ``max_multiplier_by_plane`` (2, NF, NA), ``critical_a0_by_plane_m_s2`` (2, NF),
            ``natural_frequencies_by_plane_hz`` (2, N); ``regions`` of both planes, each with
            its ``plane``; ``natural_frequencies_hz`` (2N: in-plane then out-of-plane);
            ``note`` on the cross-plane tongues. Non-finite values are None.

        Examples
        --------
        >>> import numpy as np
        %(round_bar)s
        >>> ch = plane_charts(rom3, [10.0, 20.0], [0.0, 1.0])
        >>> d = ch.to_dict()
        >>> d["plane"], np.shape(d["max_multiplier_by_plane"])
        (['in_plane', 'out_of_plane'], (2, 2, 2))
        """
        ds = [ch.to_dict() for ch in self.charts]

        def clean(a):
            return [clean(x) for x in a] if isinstance(a, list | np.ndarray) else (
                None if a is None or not np.isfinite(a) else float(a))

        regions = [dict(r, plane=pl) for pl, d in zip(PLANES, ds, strict=True)
                   for r in d["regions"]]
        return {"frequency_hz": ds[0]["frequency_hz"], "a0_m_s2": ds[0]["a0_m_s2"],
                "max_multiplier": clean(self.max_multiplier),
                "critical_a0_m_s2": clean(self.critical_a0),
                "natural_frequencies_hz": ds[0]["natural_frequencies_hz"]
                + ds[1]["natural_frequencies_hz"],
                "regions": sorted(regions, key=lambda r: r["frequency_hz"]),
                "planes": 2, "plane": list(PLANES),
                "max_multiplier_by_plane": [d["max_multiplier"] for d in ds],
                "critical_a0_by_plane_m_s2": [d["critical_a0_m_s2"] for d in ds],
                "natural_frequencies_by_plane_hz": [d["natural_frequencies_hz"] for d in ds],
                "note": CROSS_PLANE_NOTE}

    def to_xarray(self) -> Any:
        """The charts as one xarray Dataset with a ``plane`` dimension.

        Returns
        -------
        xarray.Dataset
            ``max_multiplier`` [-] over (plane, frequency_hz [Hz], a0_m_s2 [m/s^2]),
            ``critical_a0`` [m/s^2] over (plane, frequency_hz); ``plane`` = `PLANES`.

        Examples
        --------
        >>> import numpy as np
        %(round_bar)s
        >>> ch = plane_charts(rom3, [10.0, 20.0], [0.0, 1.0])
        >>> ch.to_xarray()["max_multiplier"].dims
        ('plane', 'frequency_hz', 'a0_m_s2')
        """
        import xarray as xr

        ds = xr.concat([ch.to_xarray() for ch in self.charts], dim="plane",
                       combine_attrs="drop")
        ds = ds.assign_coords(plane=("plane", list(PLANES)))
        ds.attrs = {"natural_frequencies_in_plane_hz": self.in_plane.natural_frequencies_hz,
                    "natural_frequencies_out_of_plane_hz":
                        self.out_of_plane.natural_frequencies_hz,
                    "critical_rtol": self.in_plane.critical_rtol,
                    "regions": json.dumps(self.to_dict()["regions"]), "note": CROSS_PLANE_NOTE}
        return ds

    def plot(self, ax: Any = None, roms: Sequence[ReducedOrderModel] | None = None) -> Any:
        """Both planes' charts side by side (in-plane left, out-of-plane right).

        Parameters
        ----------
        ax : sequence of two matplotlib Axes, optional
            Where to draw; a new figure with two panels when None.
        roms : sequence of two ReducedOrderModel, optional
            The planes' models (`plane_rom`), for the multiple-scales tongue boundaries.

        Returns
        -------
        numpy.ndarray
            The two Axes.

        Examples
        --------
        >>> import numpy as np
        %(round_bar)s
        >>> ch = plane_charts(rom3, [10.0, 20.0], [0.0, 1.0])
        >>> ch.plot()[1].get_title()
        'out-of-plane bending (tongues at 2 f_v,k / n)'
        """
        if ax is None:
            from fcrm.plots import new_figure

            _, axs = new_figure(1, 2, width=13.0, height=4.8)
            ax = axs[0]
        for i, (pl, ch) in enumerate(zip(PLANES, self.charts, strict=True)):
            ch.plot(ax[i], rom=None if roms is None else roms[i])
            ax[i].set_title(f"{pl.replace('_', '-')} bending (tongues at "
                            f"2 f_{'w' if i == 0 else 'v'},k / n)")
        return np.asarray(ax)


@_doc
def plane_charts(rom3: ReducedOrderModel, frequencies_hz: Sequence[float],
                 a0_m_s2: Sequence[float], **options: Any) -> PlaneCharts:
    """Floquet charts of both planes' linearisations about the rest state.

    Each is `fcrm.floquet.stability_chart` of the plane's model (`plane_rom`); the chart of
    the model in both planes is their union, its block-diagonal monodromy matrix having the
    multipliers of both blocks.

    Parameters
    ----------
    rom3 : ReducedOrderModel
        The model in both planes (`fcrm.whirl.build_spatial_rom`).
    frequencies_hz : sequence of float
        Axial excitation frequencies [Hz], > 0 and increasing.
    a0_m_s2 : sequence of float
        Axial amplitudes [m/s^2], >= 0 and increasing.
    **options
        Passed to `fcrm.floquet.stability_chart` (refine, critical_rtol, ...).

    Returns
    -------
    PlaneCharts
        The in-plane and out-of-plane charts.

    Examples
    --------
    A round bar: both planes alike, so the two charts are the same.

    >>> import numpy as np
    %(round_bar)s
    >>> ch = plane_charts(rom3, [10.0, 20.0], [0.0, 1.0])
    >>> bool(np.array_equal(ch.in_plane.max_multiplier, ch.out_of_plane.max_multiplier))
    True
    """
    return PlaneCharts(*(stability_chart(plane_rom(rom3, pl), frequencies_hz, a0_m_s2,
                                         **options) for pl in PLANES))
