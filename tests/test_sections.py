"""Section shapes: area, second moments, section modulus and torsion constant against
independent formulas (composites of rectangles with the parallel-axis theorem, numerical
integration, Timoshenko's tabulated torsion coefficients)."""

import math

import numpy as np
import pytest

from fcrm import ConfigError, load_config
from fcrm.config import section_properties


def _grid_moments(inside, half_w, half_h, n=1201):
    """A, I (bending: about the width axis, y the bending direction) by midpoint integration."""
    x = (np.arange(n) + 0.5) / n * 2 * half_w - half_w
    y = (np.arange(n) + 0.5) / n * 2 * half_h - half_h
    xx, yy = np.meshgrid(x, y)
    da = (2 * half_w / n) * (2 * half_h / n)
    m = inside(xx, yy)
    return m.sum() * da, (m * yy**2).sum() * da, (m * xx**2).sum() * da


def test_rect_tube_by_its_walls():
    b, h, t = 0.04, 0.06, 0.003
    p = section_properties("rect_tube", width=b, height=h, wall=t)
    # two flanges (b x t at +-(h - t)/2) and two webs (t x (h - 2t)), parallel-axis theorem
    flange_i = b * t**3 / 12 + b * t * ((h - t) / 2) ** 2
    web_i = t * (h - 2 * t) ** 3 / 12
    assert p["area"] == pytest.approx(2 * b * t + 2 * t * (h - 2 * t), rel=1e-12)
    assert p["second_moment"] == pytest.approx(2 * flange_i + 2 * web_i, rel=1e-12)
    web2 = (h - 2 * t) * t**3 / 12 + (h - 2 * t) * t * ((b - t) / 2) ** 2
    assert p["second_moment_out_of_plane"] == pytest.approx(2 * t * b**3 / 12 + 2 * web2,
                                                            rel=1e-12)
    assert p["section_modulus"] == pytest.approx(p["second_moment"] / (h / 2), rel=1e-12)
    # Bredt's thin-walled tube as Roark writes it: 2 t (b-t)^2 (h-t)^2 / (b + h - 2 t)
    assert p["torsion_constant"] == pytest.approx(
        2 * t * (b - t) ** 2 * (h - t) ** 2 / (b + h - 2 * t), rel=1e-12)


def test_round_tube_by_numerical_integration():
    d, t = 0.03, 0.004
    p = section_properties("round_tube", diameter=d, wall=t)
    a, i, i2 = _grid_moments(lambda x, y: ((x**2 + y**2) <= (d / 2) ** 2)
                             & ((x**2 + y**2) >= (d / 2 - t) ** 2), d / 2, d / 2)
    assert p["area"] == pytest.approx(a, rel=2e-3)
    assert p["second_moment"] == pytest.approx(i, rel=2e-3)
    assert p["second_moment_out_of_plane"] == pytest.approx(i2, rel=2e-3)
    assert p["torsion_constant"] == pytest.approx(i + i2, rel=2e-3)  # polar moment
    bar = section_properties("round_bar", diameter=d)
    assert bar["section_modulus"] == pytest.approx(math.pi * d**3 / 32, rel=1e-12)


@pytest.mark.parametrize("ratio,k", [(1.0, 0.141), (2.0, 0.229), (4.0, 0.281), (10.0, 0.312)])
def test_rectangle_torsion_against_timoshenko_table(ratio, k):
    # Timoshenko & Goodier, Theory of Elasticity, table of k1 in J = k1 a b^3 (a/b = ratio)
    b = 0.002
    p = section_properties("rect", width=ratio * b, thickness=b)
    assert p["torsion_constant"] / (ratio * b * b**3) == pytest.approx(k, abs=6e-4)


def test_sections_in_the_config_and_their_errors():
    c = load_config(overrides={"beam.section": "rect_tube", "beam.width": 0.02,
                               "beam.height": 0.03, "beam.wall": 0.002})
    p = section_properties("rect_tube", width=0.02, height=0.03, wall=0.002)
    assert c.beam.section_area == p["area"] and c.beam.section_second_moment == p["second_moment"]
    for over, key in [({"beam.section": "rect_tube"}, "beam.section"),
                      ({"beam.section": "round_tube", "beam.diameter": 0.01, "beam.wall": 0.006},
                       "beam.wall"),
                      ({"beam.height": 0.01}, "beam.height"),
                      ({"beam.section": "round_bar", "beam.diameter": -1.0}, "beam.diameter"),
                      ({"beam.area": 1e-4, "beam.section": "round_bar"}, "beam.area")]:
        with pytest.raises(ConfigError, match=key.replace(".", r"\.")) as exc:
            load_config(overrides=over)
        assert "\n" not in str(exc.value)
