"""fcrm.sweep: spec validation, stored values, per-point errors, resume, local executors."""

from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numpy as np
import pytest

from fcrm.errors import FcrmInputError
from fcrm.sweep import (
    FAILED,
    INVALID,
    OK,
    UNBOUNDED,
    ProcessExecutor,
    Unbounded,
    error_messages,
    parse_spec,
    register_quantity,
    run_sweep,
)
from fcrm.sweep.spec import chunk_shape


# -- private test quantity: cheap, deterministic, with failures where we ask for them ------
def probe(config, fail_above: float = 1e9, unbounded_above: float = 1e9, delay: float = 0.0,
          crash_marker: str = ""):
    """[m_t / (rho A L), L * 1000] of the point; raises where asked (exercises the status)."""
    if delay:
        time.sleep(delay)
    m, L = config.payload.mass, config.beam.length
    if crash_marker == "always" and m == 0.05:
        os._exit(1)
    if crash_marker and m == 0.05 and not os.path.exists(crash_marker):
        Path(crash_marker).write_text("crashed once")
        os._exit(1)  # the worker process dies without a word
    if m > unbounded_above:
        raise Unbounded("grows without bound")
    if m > fail_above:
        raise RuntimeError(f"probe failed at m={m}")
    if L > 0.55:
        raise FcrmInputError("beam.length: probe refuses > 0.55 m")
    return np.array([m / (config.beam.mass_per_length * L), L * 1000.0])


register_quantity("test_probe", probe, {"component": [1, 2]}, units="-",
                  params={"fail_above": 1e9, "unbounded_above": 1e9, "delay": 0.0,
                          "crash_marker": ""})

RHO_A = 2030.0 * 1.35e-4  # paper arm, kg/m


def probe_spec(masses, lengths, chunk_points=2, **q):
    return parse_spec({"axes": {"payload.mass": list(masses), "beam.length": list(lengths)},
                       "quantity": {"name": "test_probe", **q}, "chunk_points": chunk_points})


def expected_probe(masses, lengths):
    m, L = np.meshgrid(np.asarray(masses, float), np.asarray(lengths, float), indexing="ij")
    return np.stack([m / (RHO_A * L), L * 1000.0], axis=-1)


def read_all(path):
    import xarray as xr

    ds = xr.open_zarr(str(path)).load()
    out = {k: ds[k].values for k in ds.variables}
    dense = np.full(ds["error"].shape, "", dtype=object)  # the sparse messages, densified
    for idx, text in error_messages(ds).items():
        dense[idx] = text
    out["error_message"] = dense
    return out


def assert_bitwise_equal(a, b):
    assert a.keys() == b.keys()
    for k in a:
        if a[k].dtype.kind in "fiub":
            assert a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes(), k
        else:
            assert np.array_equal(a[k], b[k]), k


# -- spec -----------------------------------------------------------------------------------
def test_spec_ranges_lists_and_order():
    s = parse_spec({"base": {"damping.ratio": 0.02},
                    "axes": {"payload.mass": [0.0, 0.05, 0.1],
                             "excitation.axial_frequency": {"start": 2.0, "stop": 12.0,
                                                            "num": 6},
                             "beam.length": {"start": 0.1, "stop": 1.0, "num": 3,
                                             "log": True}},
                    "quantity": {"name": "natural_frequencies"}})
    assert [a.key for a in s.axes] == ["payload.mass", "excitation.axial_frequency",
                                       "beam.length"]
    assert s.axes[1].values == (2.0, 4.0, 6.0, 8.0, 10.0, 12.0)
    np.testing.assert_allclose(s.axes[2].values, [0.1, math.sqrt(0.1), 1.0], rtol=1e-15)
    assert [a.units for a in s.axes] == ["kg", "Hz", "m"]
    assert s.base.damping.ratio == 0.02 and s.shape == (3, 6, 3) and s.n_points == 54
    assert s.params == {"modes": 3}  # default from the base config
    cfg = s.point_config((2, 1, 0))
    assert (cfg.payload.mass, cfg.excitation.axial_frequency, cfg.beam.length) == (0.1, 4.0, 0.1)


def test_chunking_covers_the_grid_once():
    for shape, pts in [((3, 7), 4), ((5,), 16), ((2, 3, 4), 5), ((4, 4), 1), ((3, 50), 16)]:
        cs = chunk_shape(shape, pts)
        assert all(1 <= c <= n for c, n in zip(cs, shape, strict=True))
        assert math.prod(cs) <= max(pts, 1)
        s = parse_spec({"axes": {f"beam.{k}": [0.1 * (i + 1) for i in range(n)]
                                 for k, n in zip(["length", "density", "youngs_modulus"],
                                                 shape, strict=False)},
                        "quantity": {"name": "natural_frequencies"}, "chunk_points": pts})
        seen = np.zeros(shape, int)
        for idx in s.chunk_indices():
            seen[s.chunk_slices(idx)] += 1
        assert (seen == 1).all()


def test_spec_hash_is_canonical():
    a = probe_spec([0.0, 0.1], [0.3, 0.4])
    b = parse_spec({"axes": {"payload": {"mass": [0.0, 0.1]}, "beam.length": [0.3, 0.4]},
                    "chunk_points": 2, "quantity": {"name": "test_probe"}})
    c = probe_spec([0.0, 0.1], [0.3, 0.41])
    assert a.sha256 == b.sha256 and a.sha256 != c.sha256


@pytest.mark.parametrize("data, msg", [
    ({"axes": {"payload.mas": [0.1]}}, "payload.mas: unknown key"),
    ({"axes": {"payload.mass": []}}, "must not be empty"),
    ({"axes": {"payload.mass": ["a", 0.1]}}, "values must be numbers"),
    ({"axes": {"payload.mass": [-0.1]}}, "payload.mass"),
    ({"axes": {"payload.mass": [0.1, 0.1]}}, "distinct"),
    ({"axes": {"payload.mass": {"start": 0, "stop": 1, "num": 0}}}, "empty axis"),
    ({"axes": {"payload.mass": {"start": 0, "stop": 1}}}, "needs start, stop and num"),
    ({"axes": {"payload.mass": {"start": 0, "stop": 1, "num": 3, "log": True}}}, "log range"),
    ({"axes": {"model.modes": [1.5]}}, "model.modes"),
    ({"axes": {}}, "at least one axis"),
    ({"axes": {"payload.mass": [0.1]}, "quantity": {"name": "nope"}}, "unknown quantity"),
    ({"axes": {"payload.mass": [0.1]}, "quantity": {"name": "critical_a0", "mode": 9}},
     "quantity.mode"),
    ({"axes": {"payload.mass": [0.1]}, "quantity": {"name": "critical_a0", "mod": 1}},
     "quantity.mod: unknown key"),
    ({"axes": {"payload.mass": [0.1]}, "base": {"damping.ratio": -1}}, "damping.ratio"),
    ({"axes": {"payload.mass": [0.1]}, "extra": 1}, "extra: unknown key"),
    ({"axes": {"payload.mass": [0.1]}, "chunk_points": 0}, "chunk_points"),
])
def test_bad_specs_raise_one_line(data, msg):
    data = {"quantity": {"name": "natural_frequencies"}, **data}
    with pytest.raises(FcrmInputError) as exc:
        parse_spec(data)
    assert msg in str(exc.value) and "\n" not in str(exc.value)


# -- values ---------------------------------------------------------------------------------
def _tip_mass_roots(mu: float, n: int) -> np.ndarray:
    """Roots of 1 + cos l cosh l + mu l (cos l sinh l - sin l cosh l) = 0 (clamped-tip mass)."""
    from scipy.optimize import brentq

    def g(x):  # divided by cosh for conditioning
        return 1 / np.cosh(x) + np.cos(x) + mu * x * (np.cos(x) * np.tanh(x) - np.sin(x))
    xs = np.linspace(0.1, 3.2 * n + 3, 20000)
    v = g(xs)
    idx = np.nonzero(np.sign(v[:-1]) != np.sign(v[1:]))[0][:n]
    return np.array([brentq(g, xs[i], xs[i + 1], xtol=1e-14) for i in idx])


def test_natural_frequencies_match_closed_form(tmp_path):
    masses, lengths = [0.0, 0.05], [0.3, 0.4, 0.5]
    s = parse_spec({"axes": {"payload.mass": masses, "beam.length": lengths},
                    "quantity": {"name": "natural_frequencies", "modes": 3}})
    res = run_sweep(s, tmp_path / "nf.zarr", executor="serial", progress=False)
    assert res.chunks_computed == s.n_chunks and res.n_errors == 0
    ds = res.open()
    f = ds["natural_frequencies"].values
    assert ds["natural_frequencies"].dims == ("payload.mass", "beam.length", "mode")
    assert list(ds["mode"].values) == [1, 2, 3]
    # bare cantilever: beta L = 1.87510407, 4.69409113, 7.85475744 (textbook)
    lam0 = np.array([1.875104068711961, 4.694091132974175, 7.854757438237613])
    ei = 25e9 * 4.5e-11
    for j, L in enumerate(lengths):
        want = lam0**2 / (2 * np.pi * L**2) * math.sqrt(ei / RHO_A)
        np.testing.assert_allclose(f[0, j], want, rtol=1e-9)
        lam = _tip_mass_roots(0.05 / (RHO_A * L), 3)
        np.testing.assert_allclose(f[1, j], lam**2 / (2 * np.pi * L**2) * math.sqrt(ei / RHO_A),
                                   rtol=1e-8)
    assert ds["payload.mass"].attrs["units"] == "kg" and ds["beam.length"].attrs["units"] == "m"
    assert ds["natural_frequencies"].attrs["units"] == "Hz"
    assert ds.attrs["spec_sha256"] == s.sha256 and ds.attrs["fcrm_version"]
    assert ds.attrs["start_time"].endswith("+00:00")
    assert bool(ds["done"].all())


def test_point_errors_are_recorded_and_sweep_continues(tmp_path):
    masses, lengths = [0.0, 0.05, 0.1, 0.2], [0.3, 0.5, 0.6]
    s = probe_spec(masses, lengths, chunk_points=3, fail_above=0.15, unbounded_above=0.075)
    res = run_sweep(s, tmp_path / "e.zarr", executor="serial", progress=False)
    d = read_all(tmp_path / "e.zarr")
    code, msg, val = d["error"], d["error_message"], d["test_probe"]
    want = expected_probe(masses, lengths)
    expect = np.full((4, 3), OK, np.int8)
    expect[:, 2] = INVALID           # L = 0.6 refused
    expect[2, :] = UNBOUNDED         # m = 0.1 > unbounded_above
    expect[3, :] = UNBOUNDED         # 0.2 is unbounded first (checked before failure)
    assert (code == expect).all()
    ok = code == OK
    np.testing.assert_array_equal(val[ok], want[ok])  # same arithmetic, exact
    assert np.isnan(val[~ok]).all()
    assert all(m == "" for m in msg[ok])
    assert "Unbounded: grows without bound" in msg[2, 0]
    assert "FcrmInputError: beam.length" in msg[0, 2]
    assert res.n_errors == int((~ok).sum())


def test_failed_status(tmp_path):
    s = probe_spec([0.0, 0.2], [0.3], fail_above=0.1)
    run_sweep(s, tmp_path / "f.zarr", executor="serial", progress=False)
    d = read_all(tmp_path / "f.zarr")
    assert list(d["error"][:, 0]) == [OK, FAILED]
    assert "RuntimeError: probe failed at m=0.2" == d["error_message"][1, 0]


# -- resume ---------------------------------------------------------------------------------
class Interrupt(Exception):
    pass


def test_resume_after_interrupt_is_bitwise_equal(tmp_path):
    masses, lengths = np.linspace(0, 0.1, 5), np.linspace(0.3, 0.6, 4)
    s = probe_spec(masses, lengths, chunk_points=3, unbounded_above=0.07)
    full = run_sweep(s, tmp_path / "full.zarr", executor="serial", progress=False)
    assert full.chunks_computed == s.n_chunks

    def stop_after_4(res, n, total):
        if n == 4:
            raise Interrupt

    with pytest.raises(Interrupt):
        run_sweep(s, tmp_path / "part.zarr", executor="serial", progress=False,
                  on_chunk=stop_after_4)
    assert int(read_all(tmp_path / "part.zarr")["done"].sum()) == 4
    again = run_sweep(s, tmp_path / "part.zarr", executor="serial", progress=False,
                      resume=True)
    assert (again.chunks_skipped, again.chunks_computed) == (4, s.n_chunks - 4)
    a, b = read_all(tmp_path / "full.zarr"), read_all(tmp_path / "part.zarr")
    assert_bitwise_equal(a, b)
    np.testing.assert_array_equal(a["test_probe"][a["error"] == 0],
                                  expected_probe(masses, lengths)[a["error"] == 0])
    # a complete store: nothing left to do
    third = run_sweep(s, tmp_path / "part.zarr", executor="serial", progress=False)
    assert third.chunks_computed == 0 and third.chunks_skipped == s.n_chunks


def _snapshot(root: Path) -> dict:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


def test_store_of_other_spec_is_refused_untouched(tmp_path):
    out = tmp_path / "s.zarr"
    run_sweep(probe_spec([0.0], [0.3, 0.4]), out, executor="serial", progress=False)
    before = _snapshot(out)
    with pytest.raises(FcrmInputError, match="different spec"):
        run_sweep(probe_spec([0.0], [0.3, 0.45]), out, executor="serial", progress=False)
    assert _snapshot(out) == before
    (tmp_path / "junk").mkdir()
    with pytest.raises(FcrmInputError, match="not an fcrm sweep store"):
        run_sweep(probe_spec([0.0], [0.3]), tmp_path / "junk", executor="serial",
                  progress=False)
    with pytest.raises(FcrmInputError, match="^resume: no sweep store"):
        run_sweep(probe_spec([0.0], [0.3]), tmp_path / "none.zarr", executor="serial",
                  resume=True, progress=False)
    assert not (tmp_path / "none.zarr").exists()


# -- local processes ------------------------------------------------------------------------
def test_processes_equal_serial_and_survive_a_dying_worker(tmp_path):
    masses, lengths = [0.0, 0.025, 0.05, 0.075], [0.3, 0.4, 0.5]
    s = probe_spec(masses, lengths, chunk_points=2)
    run_sweep(s, tmp_path / "ser.zarr", executor="serial", progress=False)
    marker = tmp_path / "crashed"
    s2 = probe_spec(masses, lengths, chunk_points=2, crash_marker=str(marker))
    res = run_sweep(s2, tmp_path / "proc.zarr", executor=ProcessExecutor(2), progress=False)
    assert marker.exists()  # a worker really died mid-sweep
    assert res.chunks_computed == s2.n_chunks and res.n_errors == 0
    a, b = read_all(tmp_path / "ser.zarr"), read_all(tmp_path / "proc.zarr")
    for k in ("test_probe", "error", "done"):
        assert a[k].tobytes() == b[k].tobytes(), k
    np.testing.assert_array_equal(a["test_probe"], expected_probe(masses, lengths))


def test_processes_record_a_chunk_that_always_kills_its_worker(tmp_path):
    masses, lengths = [0.0, 0.05, 0.1], [0.3, 0.4]
    s = probe_spec(masses, lengths, chunk_points=2, crash_marker="always")
    res = run_sweep(s, tmp_path / "k.zarr", executor=ProcessExecutor(2, retries=1),
                    progress=False)
    d = read_all(tmp_path / "k.zarr")
    assert res.chunks_computed == s.n_chunks and d["done"].all()
    assert list(d["error"][:, 0]) == [OK, FAILED, OK] and (d["error"][1] == FAILED).all()
    assert "worker process died 2 times" in d["error_message"][1, 0]
    ok = d["error"] == OK
    np.testing.assert_array_equal(d["test_probe"][ok], expected_probe(masses, lengths)[ok])
