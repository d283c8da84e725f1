"""Cross-section properties of the arm's section shapes (SI, numpy-vectorised).

The bending plane of the arm is that of its vibration: `thickness` (rect) and `height`
(rect_tube) lie in the bending direction, `width` across it. Second moments are about the
section's centroidal axes; the torsion constant is St Venant's: the series solution for the
solid rectangle, Bredt's thin-walled formula for the rectangular tube, exact for round ones.
"""

from __future__ import annotations

import math

import numpy as np

SHAPES = ("rect", "rect_tube", "round_tube", "round_bar")
DIMENSIONS = {"rect": ("width", "thickness"), "rect_tube": ("width", "height", "wall"),
              "round_tube": ("diameter", "wall"), "round_bar": ("diameter",)}
ALL_DIMENSIONS = ("width", "thickness", "height", "wall", "diameter")
_SERIES_TERMS = 60  # odd terms of the rectangle's torsion series: truncation < 1e-9 relative


def _rect_torsion(a, t):
    """St Venant J [m^4] of a solid a x t rectangle (any orientation): the series
    (a t^3 / 3) (1 - 192 t / (pi^5 a) sum_{n odd} tanh(n pi a / (2 t)) / n^5), a >= t."""
    a, t = np.maximum(a, t), np.minimum(a, t)
    n = np.arange(1, 2 * _SERIES_TERMS, 2, dtype=float)
    r = np.asarray(a / t, float)[..., None]
    s = np.sum(np.tanh(n * math.pi * r / 2.0) / n**5, axis=-1)
    return a * t**3 / 3.0 * (1.0 - 192.0 / math.pi**5 * (t / a) * s)


def section_properties(shape: str, **dims) -> dict[str, np.ndarray | float]:
    """Area, second moments, section modulus and torsion constant of a section shape.

    Parameters
    ----------
    shape : {"rect", "rect_tube", "round_tube", "round_bar"}
        The section shape.
    **dims : float or numpy.ndarray
        Its dimensions [m] (broadcast together): rect ``width``, ``thickness``; rect_tube
        ``width``, ``height``, ``wall``; round_tube ``diameter``, ``wall``; round_bar
        ``diameter``.

    Returns
    -------
    dict
        ``area`` A [m^2], ``second_moment`` I in the bending plane [m^4],
        ``second_moment_out_of_plane`` [m^4], ``outer_fibre`` c [m] (distance of the extreme
        fibre from the neutral axis in the bending plane), ``section_modulus`` S = I / c
        [m^3], ``torsion_constant`` J [m^4].

    Examples
    --------
    >>> from fcrm.config import section_properties
    >>> p = section_properties("rect", width=0.0675, thickness=0.002)
    >>> print(f"A = {p['area']:.3e} m^2, I = {p['second_moment']:.3e} m^4")
    A = 1.350e-04 m^2, I = 4.500e-11 m^4
    >>> p = section_properties("round_bar", diameter=0.01)  # J = 2 I for a round section
    >>> bool(abs(p["torsion_constant"] - 2 * p["second_moment"]) < 1e-24)
    True
    """
    if shape == "rect":
        b, h = dims["width"], dims["thickness"]
        a = b * h
        i, i2, c = a * h**2 / 12.0, a * b**2 / 12.0, h / 2.0
        j = _rect_torsion(b, h)
    elif shape == "rect_tube":
        b, h, t = dims["width"], dims["height"], dims["wall"]
        bi, hi = b - 2.0 * t, h - 2.0 * t
        a = b * h - bi * hi
        i, i2, c = (b * h**3 - bi * hi**3) / 12.0, (h * b**3 - hi * bi**3) / 12.0, h / 2.0
        bm, hm = b - t, h - t
        j = 4.0 * (bm * hm) ** 2 * t / (2.0 * (bm + hm))  # Bredt, thin-walled
    elif shape in ("round_tube", "round_bar"):
        d = dims["diameter"]
        di = d - 2.0 * dims["wall"] if shape == "round_tube" else 0.0 * d
        a = math.pi * (d**2 - di**2) / 4.0
        i = math.pi * (d**4 - di**4) / 64.0
        i2, c, j = i, d / 2.0, 2.0 * i
    else:
        raise ValueError(f"unknown section shape {shape!r} (one of {', '.join(SHAPES)})")
    out = {"area": a, "second_moment": i, "second_moment_out_of_plane": i2, "outer_fibre": c,
           "section_modulus": i / c, "torsion_constant": j}
    return {k: (float(v) if np.ndim(v) == 0 else np.asarray(v, float)) for k, v in out.items()}
