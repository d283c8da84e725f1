"""Block (batched) evaluation of sweep chunks against point-by-point evaluation.

Each built-in block quantity is compared with the same point function registered without a
block, on the same grid and chunks: bitwise where the same kernel runs (per-model quantities,
the steady-state lanes, the chart's Floquet kernel), else within 1e-12 (relative), with the
status of every point equal. For max_multiplier that includes rows of >= 32 amplitudes, where
the block runs the chart's amplitude-polynomial path and the point the per-lane Taylor path
(the paper's arm, and a 2-mode arm with payload up to 300 m/s^2, checked also against a
converged reference). A private quantity with a hand-written block puts unbounded,
failed, flagged and declined points in the middle of blocks, over random axis orders and
chunk shapes (hypothesis).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fcrm.sweep import (
    FAILED,
    NOT_CONVERGED,
    OK,
    UNBOUNDED,
    Block,
    Flagged,
    Unbounded,
    error_messages,
    parse_spec,
    register_quantity,
    run_sweep,
)
from fcrm.sweep import quantities as q

# the built-in point functions, without their blocks
register_quantity("pt_max_multiplier", q.max_multiplier)
register_quantity("pt_critical_a0", q.critical_a0, params={"mode": 1})
register_quantity("pt_natural_frequencies", q.natural_frequencies,
                  {"mode": lambda b, p: np.arange(1, p["modes"] + 1)}, params={"modes": 2})
register_quantity("pt_steady_amplitude", q.steady_amplitude,
                  params={"initial_tip_m": 1e-3, "max_periods": 5000})
register_quantity("pt_envelope_tip_amplitude", q.envelope_tip_amplitude)

@pytest.fixture(autouse=True)
def strict_blocks(monkeypatch):
    """A block that raises fails the test instead of falling back to points silently."""
    monkeypatch.setenv("FCRM_SWEEP_STRICT_BLOCKS", "1")


SETTINGS = settings(max_examples=4, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


def run(tmp_path, name, axes, chunks, base=None, **params):
    spec = parse_spec({"axes": axes, "base": base or {}, "chunks": chunks,
                       "quantity": {"name": name, **params}})
    out = tmp_path / f"{name}-{len(list(tmp_path.iterdir()))}.zarr"
    ds = run_sweep(spec, out, executor="serial", progress=False).open().load()
    return ds, spec


def pair(tmp_path, name, axes, chunks, base=None, **params):
    """(block run, point run) of quantity `name` on the same grid and chunks."""
    b, spec = run(tmp_path, name, axes, chunks, base, **params)
    p, _ = run(tmp_path, "pt_" + name, axes, chunks, base, **params)
    assert b[name].dims == p["pt_" + name].dims
    return b[name].values, p["pt_" + name].values, b, p, spec


def assert_same_status(b, p):
    np.testing.assert_array_equal(b["error"].values, p["error"].values)
    assert error_messages(b) == error_messages(p)


# -- Floquet ---------------------------------------------------------------------------------
FREQS = [3.3, 7.1, 13.9, 14.2, 14.6, 28.0, 41.5, 66.0]


@SETTINGS
@given(data=st.data())
def test_max_multiplier_block_vs_points(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("mm")
    fi = data.draw(st.lists(st.sampled_from(FREQS), min_size=1, max_size=3, unique=True))
    na = data.draw(st.sampled_from([1, 3, 33]))  # the Taylor-lane and polynomial paths
    amps = list(np.geomspace(0.5, 120.0, na)) if na > 1 else [25.0]
    masses = data.draw(st.sampled_from([[0.0], [0.1]]))
    keys = {"payload.mass": masses, "excitation.axial_frequency": fi,
            "excitation.axial_amplitude": amps}
    order = data.draw(st.permutations(list(keys)))
    axes = {k: keys[k] for k in order}
    chunks = {k: data.draw(st.integers(1, len(v))) for k, v in axes.items()}
    vb, vp, b, p, _ = pair(tmp, "max_multiplier", axes, chunks)
    assert_same_status(b, p)
    ok = b["error"].values == OK
    np.testing.assert_allclose(vb[ok], vp[ok], rtol=1e-12, atol=0)
    assert np.isnan(vb[~ok]).all()


# a 2-mode arm with payload at large amplitudes: many Floquet rows take 3-5 Taylor steps per
# period, where the response's higher sidebands w + k Omega set the truncation error (before
# fcrm.floquet._core.sideband_steps the point path was 3.8e-11 off at 37 Hz, 300 m/s^2, near
# the combination tongue f1 + f2 = 36.1 Hz, while the block's polynomial path was within 7e-15)
TWO_MODE = {"model.modes": 2, "payload.mass": 0.1}
FREQS2 = [5.0, 21.0, 35.0, 36.0, 37.0, 38.0, 45.0, 61.0, 80.0]


@SETTINGS
@given(data=st.data())
def test_max_multiplier_block_vs_points_two_modes_to_300(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("mm2")
    fi = data.draw(st.lists(st.sampled_from(FREQS2), min_size=1, max_size=3, unique=True))
    na = data.draw(st.sampled_from([2, 33, 40]))  # Taylor lanes, polynomial rows
    amps = list(np.geomspace(1.0, 300.0, na))
    masses = data.draw(st.sampled_from([[0.1], [0.1, 0.2]]))
    keys = {"payload.mass": masses, "excitation.axial_frequency": fi,
            "excitation.axial_amplitude": amps}
    order = data.draw(st.permutations(list(keys)))
    axes = {k: keys[k] for k in order}
    chunks = {k: data.draw(st.integers(1, len(v))) for k, v in axes.items()}
    vb, vp, b, p, _ = pair(tmp, "max_multiplier", axes, chunks, {"model.modes": 2})
    assert_same_status(b, p)
    assert (b["error"].values == OK).all()
    np.testing.assert_allclose(vb, vp, rtol=1e-12, atol=0)


def test_two_mode_rows_at_300_agree_and_are_converged(tmp_path):
    """The issue's case, whole rows: block (polynomial path) = point (Taylor) within 1e-12
    at every point, and both within 1e-13 of a converged reference (per-lane Taylor at a
    third of the step, an independent step count)."""
    from fcrm import build_rom, load_config
    from fcrm.floquet._core import evaluate, prepare

    f, a = [35.0, 36.0, 37.0, 61.0], list(np.geomspace(1.0, 300.0, 40))
    vb, vp, b, p, _ = pair(tmp_path, "max_multiplier", {"excitation.axial_frequency": f,
                                                        "excitation.axial_amplitude": a},
                           {}, TWO_MODE)
    assert_same_status(b, p)
    np.testing.assert_allclose(vb, vp, rtol=1e-12, atol=0)
    prep = prepare(build_rom(load_config(overrides=TWO_MODE)))
    F, A = np.meshgrid(f, a, indexing="ij")
    ref, _ = evaluate(prep, 1.0 / F.ravel(), [np.array([[2 * np.pi * x, 1.0, 0.0]])
                                              for x in F.ravel()],
                      A.reshape(-1, 1), lanes=1, method="taylor", step_factor=3.0)
    ref = ref.reshape(F.shape)
    np.testing.assert_allclose(vp, ref, rtol=1e-13, atol=0)
    np.testing.assert_allclose(vb, ref, rtol=1e-13, atol=0)


def test_max_multiplier_block_is_the_chart_kernel(tmp_path):
    """Same kernel, same sub-grid: the block equals stability_chart(refine=False) bitwise."""
    from fcrm import build_rom, load_config
    from fcrm.floquet import stability_chart

    f, a = [5.0, 14.17, 30.0], list(np.geomspace(1.0, 200.0, 36))
    ds, spec = run(tmp_path, "max_multiplier", {"excitation.axial_frequency": f,
                                                "excitation.axial_amplitude": a},
                   {"excitation.axial_frequency": 2})
    chart = stability_chart(build_rom(load_config()), f[:2], a, refine=False)
    assert ds["max_multiplier"].values[:2].tobytes() == chart.max_multiplier.tobytes()
    chart = stability_chart(build_rom(load_config()), f[2:], a, refine=False)
    assert ds["max_multiplier"].values[2:].tobytes() == chart.max_multiplier.tobytes()


def test_overflowing_points_in_the_middle_of_a_block(tmp_path):
    # at 1 Hz the multiplier overflows between 1e5 and 1e6 m/s^2; 1e5 stays finite alone
    axes = {"excitation.axial_frequency": [7.0, 1.0, 14.0],
            "excitation.axial_amplitude": [10.0, 1e5, 1e6, 1e3]}
    vb, vp, b, p, _ = pair(tmp_path, "max_multiplier", axes, {}, {"model.modes": 2})
    assert_same_status(b, p)
    err = b["error"].values
    assert err[1, 2] == UNBOUNDED and err[1, 1] == OK and (err[[0, 2]] == OK).all()
    assert "overflows" in error_messages(b)[(1, 2)]
    ok = err == OK
    np.testing.assert_allclose(vb[ok], vp[ok], rtol=1e-12)


def test_zero_frequency_falls_back_to_points(tmp_path):
    axes = {"excitation.axial_frequency": [0.0, 14.17],
            "excitation.axial_amplitude": [5.0, 30.0]}
    vb, vp, b, p, _ = pair(tmp_path, "max_multiplier", axes, {})
    assert_same_status(b, p)
    assert (b["error"].values[0] == 2).all() and "frequency_hz" in error_messages(b)[(0, 0)]
    assert vb[1].tobytes() == vp[1].tobytes()  # the point path ran: the same kernel


# -- per-model quantities, steady state, envelope ------------------------------------------
def test_per_model_blocks_are_bitwise_the_points(tmp_path):
    axes = {"excitation.axial_frequency": [5.0, 9.0, 12.0], "payload.mass": [0.0, 0.07],
            "excitation.axial_amplitude": [1.0, 2.0]}
    for name, params in (("critical_a0", {"mode": 1}), ("natural_frequencies", {"modes": 2})):
        vb, vp, b, p, _ = pair(tmp_path, name, axes, {"payload.mass": 1}, **params)
        assert vb.tobytes() == vp.tobytes(), name
        assert_same_status(b, p)
        # one model per payload: constant along the excitation axes
        assert (vb == vb[:1, :1, :1]).reshape(vb.shape[0], -1)[:, 0].all()


def test_steady_block_is_bitwise_the_points(tmp_path):
    axes = {"excitation.lateral_frequency": [3.0, 10.0],
            "excitation.lateral_amplitude": [0.01, 0.05]}
    base = {"excitation.axial_amplitude": 0.0}
    vb, vp, b, p, _ = pair(tmp_path, "steady_amplitude", axes, {}, base, max_periods=2000)
    assert vb.tobytes() == vp.tobytes()
    assert_same_status(b, p)
    # linear in the forcing amplitude (off resonance, small forcing): a second check
    np.testing.assert_allclose(vb[:, 1] / vb[:, 0], 5.0, rtol=2e-3)


def test_steady_block_flags_divergence_and_non_convergence(tmp_path):
    axes = {"excitation.axial_amplitude": [0.0, 4000.0, 25.0]}
    base = {"excitation.axial_frequency": 14.17, "excitation.lateral_amplitude": 0.0}
    vb, vp, b, p, _ = pair(tmp_path, "steady_amplitude", axes, {}, base, max_periods=30)
    assert_same_status(b, p)
    err = list(b["error"].values)
    assert err[1] == UNBOUNDED and NOT_CONVERGED in err  # 30 periods: too few to settle
    ok = ~np.isnan(vp)
    assert vb[ok].tobytes() == vp[ok].tobytes()


def test_envelope_block_vs_points(tmp_path):
    axes = {"payload.mass": [0.05, 0.0], "drive.traverse_speed": [0.9, 0.3]}
    for name in ("envelope_tip_amplitude",):  # inf where unstable: the multipliers too
        vb, vp, b, p, _ = pair(tmp_path, name, axes, {})
        assert_same_status(b, p)
        ok = b["error"].values == OK
        np.testing.assert_allclose(vb[ok], vp[ok], rtol=1e-12, atol=0)


# -- the engine: statuses inside blocks, declined blocks, axis order ------------------------
def _value(m, length, f, a):
    return 1000.0 * m + length + 1e-3 * f + 1e-6 * a


def engine_point(config):
    m, length = config.payload.mass, config.beam.length
    f, a = config.excitation.axial_frequency, config.excitation.axial_amplitude
    if f == 3.0:
        raise Unbounded(f"grows at f={f}")
    if a == 7.0:
        raise RuntimeError(f"broke at a={a}")
    v = _value(m, length, f, a)
    return Flagged(v, NOT_CONVERGED, "slow") if f == 5.0 else v


def engine_block(config, grid):
    m, length = config.payload.mass, config.beam.length
    if m == 0.02:
        return None  # declined: these points are evaluated one by one
    keys = list(grid)
    ex = config.excitation
    mesh = np.meshgrid(*grid.values(), indexing="ij")
    f = mesh[keys.index("excitation.axial_frequency")] if "excitation.axial_frequency" in keys \
        else np.full(mesh[0].shape, ex.axial_frequency)
    a = mesh[keys.index("excitation.axial_amplitude")] if "excitation.axial_amplitude" in keys \
        else np.full(mesh[0].shape, ex.axial_amplitude)
    values = _value(m, length, f, a)
    status = np.zeros(f.shape, np.int8)
    msgs = {}
    for flat, (fv, av) in enumerate(zip(f.ravel(), a.ravel(), strict=True)):
        if fv == 3.0:
            status.flat[flat], msgs[flat] = UNBOUNDED, f"Unbounded: grows at f={fv}"
        elif av == 7.0:
            status.flat[flat], msgs[flat] = FAILED, f"RuntimeError: broke at a={av}"
        elif fv == 5.0:
            status.flat[flat], msgs[flat] = NOT_CONVERGED, "slow"
    values[(status != OK) & (status != NOT_CONVERGED)] = np.nan
    return Block(values, status, msgs)


register_quantity("engine", engine_point, block=engine_block,
                  vector_keys=("excitation.axial_frequency", "excitation.axial_amplitude"))
register_quantity("pt_engine", engine_point)


@SETTINGS
@given(data=st.data())
def test_statuses_inside_blocks_over_random_subgrids(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("eng")
    keys = {"payload.mass": data.draw(st.sampled_from([[0.0], [0.0, 0.02, 0.05]])),
            "excitation.axial_frequency": data.draw(st.lists(
                st.sampled_from([2.0, 3.0, 4.0, 5.0, 6.0]), min_size=1, max_size=4,
                unique=True)),
            "excitation.axial_amplitude": data.draw(st.lists(
                st.sampled_from([1.0, 7.0, 9.0, 11.0]), min_size=1, max_size=4, unique=True)),
            "beam.length": data.draw(st.sampled_from([[0.4], [0.3, 0.5]]))}
    order = data.draw(st.permutations(list(keys)))
    axes = {k: keys[k] for k in order}
    chunks = {k: data.draw(st.integers(1, len(v))) for k, v in axes.items()}
    vb, vp, b, p, _ = pair(tmp, "engine", axes, chunks)
    assert vb.tobytes() == vp.tobytes()
    assert_same_status(b, p)
    err = b["error"].values
    fax = list(axes).index("excitation.axial_frequency")
    f = np.asarray(axes["excitation.axial_frequency"])
    f = f.reshape([-1 if i == fax else 1 for i in range(len(axes))])
    assert (err[np.broadcast_to(f == 3.0, err.shape)] == UNBOUNDED).all()


@pytest.mark.parametrize("bad", ["shape", "raise"])
def test_a_broken_block_falls_back_to_points(tmp_path, bad, monkeypatch):
    monkeypatch.delenv("FCRM_SWEEP_STRICT_BLOCKS")
    def broken(config, grid):
        if bad == "raise":
            raise RuntimeError("block bug")
        return Block(np.zeros(1), np.zeros(1, np.int8))

    globals()["broken_" + bad] = broken
    broken.__qualname__ = broken.__name__ = "broken_" + bad
    register_quantity("engine_" + bad, engine_point, block=broken,
                      vector_keys=("excitation.axial_frequency",))
    axes = {"excitation.axial_frequency": [2.0, 3.0, 5.0], "payload.mass": [0.0, 0.05]}
    ch = {"excitation.axial_frequency": 3}
    b, _ = run(tmp_path, "engine_" + bad, axes, ch)
    p, _ = run(tmp_path, "pt_engine", axes, ch)
    assert b["engine_" + bad].values.tobytes() == p["pt_engine"].values.tobytes()
    assert_same_status(b, p)


def test_builtin_blocks_run_and_do_not_decline():
    """The comparisons above are only worth something if the blocks really ran."""
    from fcrm import load_config
    from fcrm.sweep import blocks

    cfg = load_config(overrides={"excitation.axial_amplitude": 0.0})
    f, a = np.array([14.17, 9.0]), np.array([1.0, 30.0, 5.0])
    calls = [
        blocks.max_multiplier_block(cfg, {"excitation.axial_amplitude": a,
                                          "excitation.axial_frequency": f}),
        blocks.critical_a0_block(cfg, {"excitation.axial_frequency": f}, mode=1),
        blocks.natural_frequencies_block(cfg, {"drive.traverse_speed": f}, modes=2),
        blocks.steady_block(cfg, {"excitation.lateral_amplitude": np.array([0.01])},
                            max_periods=300),
        blocks.envelope_margin_block(cfg, {"drive.traverse_speed": np.array([0.3, 0.1])}),
    ]
    shapes = [(3, 2), (2,), (2, 2), (1,), (2,)]
    for out, shape in zip(calls, shapes, strict=True):
        assert isinstance(out, Block) and out.values.shape == shape
