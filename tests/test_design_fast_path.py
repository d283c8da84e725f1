"""The design loop's shortcuts against the full path: the recommended shaper designed without
fcrm.shaping's payload schedule, and the lazy evaluation (a design that misses a requirement
skips the costlier ones) against every requirement computed."""

import numpy as np
import pytest

from fcrm.design import parse_design_spec
from fcrm.design.evaluate import _shaper, margins, requirement_values
from fcrm.design.fast import RomCache, mode_set
from fcrm.design.optimise import evaluate_point
from fcrm.shaping import STANDARD_TYPES, design_shapers
from fcrm.shaping.modes import ModeSet

SPEC = {"arm": {"model.modes": 1, "drive.harmonics": [
            {"order": 1, "direction": "axial", "acceleration": 5.0}]},
        "variables": {"beam.thickness": [0.001, 0.01]},
        "requirements": {"min_frequency_hz": 6.0, "max_residual_mm": 0.05,
                         "min_ripple_margin": 2.0, "payloads": [0.0, 0.1, 3],
                         "speeds": [0.05, 0.5, 4],
                         "move": {"distance_m": 0.1, "max_accel_m_s2": 5.0}},
        "objectives": {"minimise": ["mass", "cycle_time"]}}


@pytest.mark.parametrize("h", [0.002, 0.004, 0.008])
def test_shaper_is_design_shapers_recommendation(h):
    spec = parse_design_spec(SPEC)
    cache = RomCache(spec.config({"beam.thickness": h}))
    # the independent path: fcrm.shaping's design over ModeSets rebuilt from the models
    sets = []
    for p in (0.0, 0.1):
        rom = cache.rom(p)
        part = np.abs(rom.tip_shape * rom.forcing) / rom.natural_frequencies ** 2
        sets.append(ModeSet(rom.natural_frequencies_hz, rom.damping_ratios, part / part.sum(),
                            np.zeros(rom.modes), p, "model"))
        assert np.allclose(mode_set(rom, p).participation, sets[-1].participation)
    want = design_shapers(sets, types=STANDARD_TYPES).recommended.shaper
    got = _shaper(spec, cache)
    assert got.type == want.type
    assert np.array_equal(got.t_s, want.t_s)
    assert np.array_equal(got.a, want.a)


def test_lazy_evaluation_equals_the_full_one_where_it_computes():
    spec = parse_design_spec(SPEC)
    for h in (0.0015, 0.003, 0.006):
        cfg = spec.config({"beam.thickness": h})
        full = requirement_values(spec, cfg)
        lazy = requirement_values(spec, cfg, lazy=True)
        m = margins(spec, full["values"])
        for k, v in lazy["values"].items():
            assert v is None or v == full["values"][k], k
        if min(m.values()) >= 0:  # a feasible design: everything computed, the same numbers
            assert lazy["skipped"] == [] and lazy["values"] == full["values"]
            assert lazy["cycle_time_s"] == full["cycle_time_s"]
        else:  # something skipped only after a computed requirement was missed
            done = {k: m[k] for k, v in lazy["values"].items() if v is not None}
            assert min(done.values()) < 0
            assert set(lazy["skipped"]) == {k for k, v in lazy["values"].items() if v is None}
    # the thin arm misses the frequency (closed form): no shaper, residual or Floquet
    thin = requirement_values(spec, spec.config({"beam.thickness": 0.0015}), lazy=True)
    assert thin["skipped"] == ["max_residual_mm", "min_ripple_margin"]
    assert thin["cycle_time_s"] is None
    ev = evaluate_point((spec, {"beam.thickness": 0.0015}, (), True))
    assert ev["margins"]["min_ripple_margin"] == 0.0 and ev["margins"]["min_frequency_hz"] < 0
