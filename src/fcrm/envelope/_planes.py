"""The operating envelope of both bending planes (``model.planes = 2``).

Linearised about the straight arm the two planes do not couple (`fcrm.whirl.plane_rom`), so
each plane's ripple margin, largest multiplier, forced tip amplitude and forbidden bands are
the planar envelope of that plane's model: the in-plane one is the planar model's, the
out-of-plane one the planar model with EI_out (the arm turned by 90 degrees). The drive's
lateral harmonics act on each plane in turn (an eccentricity's run-out turns with the screw
and shakes both). The arm's margin is the smaller of the two, its largest multiplier the
larger. On top, `fcrm.envelope._whirl` tells whether a plane's planar parametric response
whirls anywhere in the range.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from fcrm._docfill import docfill
from fcrm.config import Config
from fcrm.envelope._operating import _grid, operating_envelope
from fcrm.envelope._result import UNSTABLE, Envelope
from fcrm.envelope._whirl import WhirlVerdict, assess_whirl
from fcrm.errors import FcrmInputError
from fcrm.jsonable import JsonAlias

__all__ = ["PlanesEnvelope", "operating_envelope_planes"]

PLANE_NAMES = ("in_plane", "out_of_plane")

# the setup the Examples share: the default arm in both planes, its envelope on a 2 x 1 strip
_CFG = """\
>>> import fcrm
>>> from fcrm.envelope import operating_envelope_planes
>>> cfg = fcrm.load_config(overrides={"model.planes": 2})"""
_doc = docfill(planes_cfg=_CFG, planes_env=_CFG + """
>>> env = operating_envelope_planes(cfg, [0.1, 0.15], [0.05], modes=1)""")


@_doc
@dataclass(frozen=True, eq=False)
class PlanesEnvelope(JsonAlias):
    """Operating envelope of both bending planes and the whirl verdict (SI).

    Parameters
    ----------
    in_plane : Envelope
        The in-plane (w, along z: the planar model's) envelope.
    out_of_plane : Envelope
        The out-of-plane (v, along y) envelope.
    whirl : WhirlVerdict
        Whether a planar parametric response whirls, and where.

    Examples
    --------
    %(planes_env)s
    >>> env.margin.shape, env.to_dict()["whirl"]["whirls"] is None  # a strip: not assessed
    ((2, 1), True)
    """

    in_plane: Envelope
    out_of_plane: Envelope
    whirl: WhirlVerdict

    @property
    def planes(self) -> tuple[Envelope, Envelope]:
        """(in_plane, out_of_plane), in the order of `fcrm.whirl.PLANES`.

        Examples
        --------
        >>> import numpy as np
        %(planes_env)s
        >>> env.planes[1] is env.out_of_plane
        True
        """
        return self.in_plane, self.out_of_plane

    @property
    def speed_m_s(self) -> np.ndarray:
        """Traverse speeds (NV,) [m/s].

        Examples
        --------
        >>> import numpy as np
        %(planes_env)s
        >>> env.speed_m_s.tolist()
        [0.1, 0.15]
        """
        return self.in_plane.speed_m_s

    @property
    def payload_kg(self) -> np.ndarray:
        """Payload masses (NM,) [kg].

        Examples
        --------
        >>> import numpy as np
        %(planes_env)s
        >>> env.payload_kg.tolist()
        [0.05]
        """
        return self.in_plane.payload_kg

    @property
    def max_multiplier(self) -> np.ndarray:
        """(NV, NM) largest Floquet multiplier [-] of the arm: the larger of the planes'.

        Examples
        --------
        >>> import numpy as np
        %(planes_env)s
        >>> hi = np.maximum(env.in_plane.max_multiplier, env.out_of_plane.max_multiplier)
        >>> bool(np.array_equal(env.max_multiplier, hi))
        True
        """
        return np.maximum(self.in_plane.max_multiplier, self.out_of_plane.max_multiplier)

    @property
    def margin(self) -> np.ndarray:
        """(NV, NM) ripple margin [-] of the arm: the smaller of the planes'.

        Examples
        --------
        >>> import numpy as np
        %(planes_env)s
        >>> lo = np.minimum(env.in_plane.margin, env.out_of_plane.margin)
        >>> bool(np.array_equal(env.margin, lo)), env.margin.shape
        (True, (2, 1))
        """
        return np.minimum(self.in_plane.margin, self.out_of_plane.margin)

    @property
    def bounded(self) -> np.ndarray:
        """(NV, NM) bool: both planes stable (bounded forced response).

        Examples
        --------
        >>> import numpy as np
        %(planes_env)s
        >>> env.bounded.tolist()  # the damped arm, away from the tongues
        [[True], [True]]
        """
        return ~(self.max_multiplier > UNSTABLE)

    @property
    def tip_amplitude_mm(self) -> np.ndarray:
        """(NV, NM) in-plane tip amplitude [mm], NaN wherever either plane is unstable.

        Examples
        --------
        >>> import numpy as np
        %(planes_env)s
        >>> bool(np.array_equal(env.tip_amplitude_mm, env.in_plane.tip_amplitude_mm))
        True
        """
        return np.where(self.bounded, self.in_plane.tip_amplitude_mm, np.nan)

    @property
    def forbidden_bands(self) -> tuple[dict, ...]:
        """The forbidden bands of both planes, each with its ``plane``, by payload and speed.

        Examples
        --------
        >>> import numpy as np
        %(planes_env)s
        >>> env.forbidden_bands  # none between 0.1 and 0.15 m/s
        ()
        """
        out = [dict(b, plane=pl) for pl, env in zip(PLANE_NAMES, self.planes, strict=True)
               for b in env.forbidden_bands]
        return tuple(sorted(out, key=lambda b: (b["payload_kg"], b["speed_min_m_s"])))

    def plot(self, ax: Any = None, title: str | None = None) -> Any:
        """Both planes' envelopes: one row of panels (stability, margin, tip) per plane.

        The whirling planar responses are marked (x) on their plane's stability panel.

        Parameters
        ----------
        ax : numpy.ndarray of matplotlib Axes, optional
            (2, 3) axes; a new figure when None.
        title : str, optional
            Prefix of the stability panels' titles.

        Returns
        -------
        numpy.ndarray
            The (2, 3) Axes.

        Examples
        --------
        %(planes_cfg)s
        >>> env = operating_envelope_planes(cfg, [0.1, 0.2], [0.0, 0.05], modes=1)
        >>> env.plot()[1, 0].get_title()[:12]
        'out-of-plane'
        """
        from fcrm.plots import envelope as pe

        if ax is None:
            from fcrm.plots import new_figure

            _, ax = new_figure(2, 3, width=15.0, height=8.4)
        ax = np.asarray(ax)
        for p, (pl, env) in enumerate(zip(PLANE_NAMES, self.planes, strict=True)):
            name = pl.replace("_", "-")
            pe.draw_stability(env, ax[p, 0], f"{title + ': ' if title else ''}{name} bending")
            pe.draw_margin(env, ax[p, 1])
            pe.draw_tip(env, ax[p, 2])
            hot = [q for q in self.whirl.points if q["plane"] == pl and q["whirls"]]
            if hot:
                ax[p, 0].plot([q["speed_m_s"] for q in hot], [q["payload_kg"] for q in hot],
                              "x", color="magenta", ms=7, mew=1.6,
                              label=f"{name} response whirls")
                ax[p, 0].legend(loc="upper right", fontsize=7)
        return ax

    def to_dict(self) -> dict:
        """Plain dict for JSON: the planar envelope's keys and the per-plane values.

        Returns
        -------
        dict
            The planar keys hold the arm's values: ``max_multiplier`` (the larger of the
            planes'), ``margin`` (the smaller), ``forbidden_bands`` (both planes', each with
            ``plane``), ``natural_frequencies_hz`` (NM, 2N: in-plane then out-of-plane);
            ``tip_amplitude_mm``, ``tip_linear_mm`` and ``nonlinear`` are the in-plane ones
            (``tip_amplitude_mm`` null wherever either plane is unstable). Added: ``planes``
            (2), ``plane`` (the names), ``max_multiplier_by_plane``, ``margin_by_plane``,
            ``tip_amplitude_by_plane_mm``, ``tip_linear_by_plane_mm``, ``nonlinear_by_plane``
            (2, NV, NM), ``natural_frequencies_by_plane_hz`` (2, NM, N),
            ``forbidden_bands_by_plane`` and ``whirl`` (`WhirlVerdict.to_dict`).

        Examples
        --------
        %(planes_cfg)s
        >>> d = operating_envelope_planes(cfg, [0.3], [0.1], modes=1).to_dict()
        >>> d["plane"], len(d["natural_frequencies_hz"][0])
        (['in_plane', 'out_of_plane'], 2)
        """
        ds = [env.to_dict() for env in self.planes]
        out = dict(ds[0])
        out.update(
            max_multiplier=self.max_multiplier.tolist(), margin=self.margin.tolist(),
            tip_amplitude_mm=self.tip_amplitude_mm.tolist(),
            natural_frequencies_hz=np.hstack([env.natural_frequencies_hz
                                              for env in self.planes]).tolist(),
            forbidden_bands=[dict(b) for b in self.forbidden_bands],
            planes=2, plane=list(PLANE_NAMES),
            max_multiplier_by_plane=[d["max_multiplier"] for d in ds],
            margin_by_plane=[d["margin"] for d in ds],
            tip_amplitude_by_plane_mm=[d["tip_amplitude_mm"] for d in ds],
            tip_linear_by_plane_mm=[d["tip_linear_mm"] for d in ds],
            nonlinear_by_plane=[d["nonlinear"] for d in ds],
            natural_frequencies_by_plane_hz=[d["natural_frequencies_hz"] for d in ds],
            forbidden_bands_by_plane=[d["forbidden_bands"] for d in ds],
            whirl=self.whirl.to_dict())
        return out

    def to_xarray(self) -> Any:
        """Both planes' grids as one xarray.Dataset with a leading ``plane`` dimension.

        Returns
        -------
        xarray.Dataset
            The planar envelope's variables over (plane, speed_m_s, payload_kg), and
            ``whirl_exponent`` [1/s] over the same (NaN: no planar response).

        Examples
        --------
        %(planes_cfg)s
        >>> ds = operating_envelope_planes(cfg, [0.1, 0.3], [0.05], modes=1).to_xarray()
        >>> ds.margin.dims
        ('plane', 'speed_m_s', 'payload_kg')
        """
        import json

        import xarray as xr

        ds = xr.concat([env.to_xarray() for env in self.planes], dim="plane",
                       combine_attrs="drop_conflicts")
        ds = ds.assign_coords(plane=("plane", list(PLANE_NAMES)))
        ds["whirl_exponent"] = (("plane", "speed_m_s", "payload_kg"),
                                self.whirl.exponent_by_plane)
        ds["whirl_exponent"].attrs["units"] = "1/s"
        ds.attrs.update(forbidden_bands=json.dumps(_jsonable(list(self.forbidden_bands))),
                        whirl=json.dumps(_jsonable(self.whirl.to_dict())))
        return ds


def _jsonable(obj: Any) -> Any:
    from fcrm.jsonable import to_jsonable

    return to_jsonable(obj)


def operating_envelope_planes(config: Config, speeds_m_s: Sequence[float],
                              payloads_kg: Sequence[float], *, modes: int | None = None,
                              margin_cap: float = 1e3, refine_bands: bool = True,
                              nonlinear: bool = True, whirl: bool = True) -> PlanesEnvelope:
    """Operating envelope of both bending planes of `config`'s arm, and whether it whirls.

    Parameters
    ----------
    config : Config
        The arm (a section shape; the nonlinear model in both planes takes it:
        `fcrm.whirl.check_isotropic`) and its drive (``drive.*``).
    speeds_m_s : sequence of float
        Traverse speeds [m/s], strictly increasing, > 0.
    payloads_kg : sequence of float
        Payload masses [kg], strictly increasing, >= 0.
    modes : int, optional
        Modes per plane N (default ``config.model.modes``).
    margin_cap : float
        Ripple margins above this factor [-] are reported as inf.
    refine_bands : bool
        Refine the edges of the forbidden speed bands (regula falsi in v).
    nonlinear : bool
        Near a lateral resonance, use the multiple-scales primary resonance for the tip.
    whirl : bool
        Assess whirling (multiple scales, `fcrm.envelope._whirl`); False: not assessed.

    Returns
    -------
    PlanesEnvelope
        Each plane's `Envelope`, the combined margin and multiplier, the whirl verdict.

    Raises
    ------
    FcrmInputError
        Bad grids, or an arm the model in both planes does not take (one line, the key).

    Examples
    --------
    A square tube: both planes alike, and axial ripple cannot make it whirl.

    >>> import numpy as np
    >>> import fcrm
    >>> from fcrm.envelope import operating_envelope_planes
    >>> cfg = fcrm.load_config(overrides={"model.planes": 2, "beam.section": "rect_tube",
    ...     "beam.width": 0.02, "beam.height": 0.02, "beam.wall": 0.0015})
    >>> env = operating_envelope_planes(cfg, [0.1, 0.2], [0.05], modes=1)
    >>> bool(np.array_equal(env.in_plane.margin, env.out_of_plane.margin)), env.whirl.whirls
    (True, False)
    """
    from fcrm.whirl import build_spatial_rom, check_isotropic, plane_rom

    speeds = _grid("speeds_m_s", speeds_m_s, True, 1)
    payloads = _grid("payloads_kg", payloads_kg, False, 1)
    if not (math.isfinite(margin_cap) and margin_cap > 1):
        raise FcrmInputError(f"margin_cap: must be finite and > 1 (got {margin_cap})")
    check_isotropic(config)
    n = int(config.model.modes if modes is None else modes)

    def builder(plane: str):
        return lambda c: plane_rom(build_spatial_rom(c, n), plane)

    envs = [operating_envelope(config, speeds, payloads, modes=n, margin_cap=margin_cap,
                               refine_bands=refine_bands, nonlinear=nonlinear,
                               rom_builder=builder(pl)) for pl in PLANE_NAMES]
    verdict = (assess_whirl(config, speeds, payloads, n) if whirl else
               WhirlVerdict(False, "not requested", np.full((2, speeds.size, payloads.size),
                                                            np.nan), speeds=speeds,
                            payloads=payloads))
    return PlanesEnvelope(envs[0], envs[1], verdict)
