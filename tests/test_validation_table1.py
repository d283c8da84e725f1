"""Table 1 of the paper (ANSYS) against the analytic and FE models: an honest comparison."""

import numpy as np

from fcrm.paper import TABLE1_HZ, table1_comparison


def test_table1():
    rows = {r.payload_kg: r for r in table1_comparison()}
    # analytic vs our own FE: 0.05 % (the foundation issue's criterion)
    for r in rows.values():
        np.testing.assert_allclose(r.analytic_hz, r.fem_hz, rtol=5e-4)
    # the bare arm agrees with ANSYS within 0.3 % in all three modes
    assert np.all(np.abs(rows[0.0].deviation) < 3e-3)
    # with the stated payloads the published first frequency is far too low ...
    assert rows[0.05].deviation[0] > 0.15 and rows[0.1].deviation[0] > 0.15
    # ... but an Euler-Bernoulli arm reproduces each published row within 0.3 % per mode
    # with a fitted payload, and that payload exceeds the stated one
    for mt in (0.05, 0.1):
        r = rows[mt]
        assert np.all(np.abs(r.identified_residuals) < 3e-3)
        assert r.identified_payload_kg > 1.5 * mt
        assert tuple(r.paper_hz) == TABLE1_HZ[mt]
