"""Table 1 of the paper (ANSYS) against the analytic and FE models: an honest comparison.

The paper's numbers are typed here from the paper (not read from fcrm.paper), and the
reference frequencies come from the cantilever-with-tip-mass frequency equation solved with
brentq in this file: 1 + cos b cosh b + r b (cos b sinh b - sin b cosh b) = 0, b = beta L,
r = m_t / (rho A L), f = b^2 / (2 pi L^2) sqrt(EI / rho A)."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from fcrm.paper import TABLE1_HZ, table1_comparison

# Ju et al. 2017, Table 1 [Hz], payload [kg] -> first three modes
PAPER = {0.0: (7.080, 44.443, 124.638), 0.05: (3.479, 33.199, 103.314),
         0.1: (2.619, 32.234, 102.176)}
L, RHO, AREA, E = 0.4, 2030.0, 1.35e-4, 25e9  # the paper's Sect. 4
I2 = 4.5e-11  # m^4: the 67.5 mm x 2 mm section (the paper omits I; README)


def tip_mass_frequencies(m_t: float, modes: int = 3) -> np.ndarray:
    r = m_t / (RHO * AREA * L)

    def h(b):
        return 1 + math.cos(b) * math.cosh(b) + r * b * (math.cos(b) * math.sinh(b)
                                                          - math.sin(b) * math.cosh(b))

    grid = np.linspace(0.1, 12.0, 4000)
    vals = [h(b) for b in grid]
    roots = [brentq(h, a, b, xtol=1e-14) for a, b, va, vb in
             zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True) if va * vb < 0]
    b = np.array(roots[:modes])
    return b**2 / (2 * math.pi * L**2) * math.sqrt(E * I2 / (RHO * AREA))


@pytest.fixture(scope="module")
def rows():
    return {r.payload_kg: r for r in table1_comparison()}


def test_paper_numbers_are_the_papers():
    assert {k: tuple(v) for k, v in TABLE1_HZ.items()} == PAPER


def test_table1(rows):
    for mt, paper in PAPER.items():
        ref = tip_mass_frequencies(mt)
        r = rows[mt]
        np.testing.assert_allclose(r.analytic_hz, ref, rtol=1e-9)  # same equation, solved twice
        np.testing.assert_allclose(r.fem_hz, ref, rtol=5e-4)  # FE (40 elements) within 0.05 %
        assert tuple(r.paper_hz) == paper
        np.testing.assert_allclose(r.deviation, ref / np.array(paper) - 1, atol=1e-9)
    # the bare arm agrees with ANSYS within 0.3 % in all three modes (measured 0.24 %)
    assert np.all(np.abs(tip_mass_frequencies(0.0) / np.array(PAPER[0.0]) - 1) < 3e-3)
    # with the stated payloads the published first frequency is far too low ...
    for mt in (0.05, 0.1):
        assert tip_mass_frequencies(mt)[0] / PAPER[mt][0] - 1 > 0.15
    # ... but an Euler-Bernoulli arm reproduces each published row within 0.3 % per mode
    # with a fitted payload (checked here with this file's frequency equation), and that
    # payload exceeds the stated one
    for mt in (0.05, 0.1):
        r = rows[mt]
        fit = tip_mass_frequencies(r.identified_payload_kg)
        assert np.all(np.abs(fit / np.array(PAPER[mt]) - 1) < 3e-3)
        np.testing.assert_allclose(fit / np.array(PAPER[mt]) - 1, r.identified_residuals,
                                   atol=1e-6)
        assert r.identified_payload_kg > 1.5 * mt
