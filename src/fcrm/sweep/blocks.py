"""Block (batched) forms of the built-in sweep quantities.

Each block gets one model's config and the chunk's values of the axes it vectorises, and
calls the batched solver once across them:

* per_model_block (natural_frequencies, critical_a0): the point function once per model, its
  value (or status) broadcast over the excitation axes, which it does not depend on;
* max_multiplier_block: `fcrm.floquet.max_multiplier_grid` on frequency x amplitude, the
  batched Floquet evaluation of `stability_chart(refine=False)`;
* steady_block: the compiled steady-state kernel of `fcrm.simulate.steady_state`, one lane per
  point from the same start state, on threads without the GIL (no config or model per point);
* envelope_block: one `fcrm.envelope.operating_envelope` call over the chunk's speeds and
  payloads.

A block returns None where it cannot reproduce the point function (an exact-kinematics model,
gravity, a frequency outside the kernel's domain); the chunk kernel then evaluates those points
one by one.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numba
import numpy as np

from fcrm.config import Config
from fcrm.sweep.chunks import _eval_point, message
from fcrm.sweep.quantities import (
    CAPPED,
    MESSAGE_CHARS,
    NOT_CONVERGED,
    UNBOUNDED,
    Block,
    Flagged,
    Unbounded,
    _rom,
    get_quantity,
    steady_value,
)

AF, AA = "excitation.axial_frequency", "excitation.axial_amplitude"
LF, LA = "excitation.lateral_frequency", "excitation.lateral_amplitude"


def _shape(grid: dict[str, np.ndarray]) -> tuple[int, ...]:
    return tuple(len(v) for v in grid.values())


def natural_frequencies_block(config: Config, grid: dict[str, np.ndarray],
                              **params: Any) -> Block:
    """natural_frequencies, once per model (see per_model_block)."""
    return per_model_block("natural_frequencies", config, grid, params)


def critical_a0_block(config: Config, grid: dict[str, np.ndarray], **params: Any) -> Block:
    """critical_a0, once per model (see per_model_block)."""
    return per_model_block("critical_a0", config, grid, params)


def per_model_block(name: str, config: Config, grid: dict[str, np.ndarray],
                    params: dict) -> Block:
    """A quantity of the model alone: the point function runs once and its value and status
    hold at every excitation point of the sub-grid (it does not depend on them)."""
    q = get_quantity(name)
    extra = tuple(len(c) for c in q.coords(config, params).values())
    shape = _shape(grid)
    v, code, text = _eval_point(q.func, config, params, extra)
    values = np.full(shape + extra, np.nan)
    if v is not None:
        values[...] = v
    status = np.full(shape, code, np.int8)
    msgs = dict.fromkeys(range(int(np.prod(shape))), text) if code else {}
    return Block(values, status, msgs)


def _axes_of(grid: dict[str, np.ndarray], keys: tuple[str, ...], config_values: tuple):
    """Values along each of `keys` (the config's own value where it is not an axis), and the
    permutation from the kernel's key order to the grid's axis order."""
    vals = [np.asarray(grid[k], float) if k in grid else np.array([float(d)])
            for k, d in zip(keys, config_values, strict=True)]
    order = [keys.index(k) for k in grid]
    return vals, order


def _to_grid(arr: np.ndarray, keys: tuple[str, ...], grid: dict[str, np.ndarray],
             order: list[int]) -> np.ndarray:
    """Kernel array over `keys` -> array over the grid's axes (drops the non-axis keys)."""
    drop = tuple(i for i, k in enumerate(keys) if k not in grid)
    return np.transpose(np.squeeze(arr, axis=drop) if drop else arr,
                        [sorted(order).index(o) for o in order])


def max_multiplier_block(config: Config, grid: dict[str, np.ndarray]) -> Block | None:
    """Largest Floquet multiplier on the sub-grid frequency x amplitude (one batched call)."""
    from fcrm.floquet import max_multiplier, max_multiplier_grid

    ex = config.excitation
    (f, a), order = _axes_of(grid, (AF, AA), (ex.axial_frequency, ex.axial_amplitude))
    if not (np.all(f > 0) and np.all(np.isfinite(f)) and np.all(a >= 0)):
        return None  # the point function names the bad value
    rom = _rom(config)
    mu = max_multiplier_grid(rom, f, a)
    # the steps of a row are set by its largest amplitude: a lane that overflowed next to a
    # larger one is redone alone, as the point function does (statuses must agree)
    for i, j in zip(*np.nonzero(~np.isfinite(mu)), strict=True):
        mu[i, j] = max_multiplier(rom, float(f[i]), float(a[j]))
    mu = _to_grid(mu, (AF, AA), grid, order)
    bad = ~np.isfinite(mu)
    values = np.where(bad, np.nan, mu)
    status = np.where(bad, UNBOUNDED, 0).astype(np.int8)
    text = message(Unbounded("multiplier overflows within one period"))
    return Block(values, status, dict.fromkeys(np.flatnonzero(bad).tolist(), text))


# -- steady amplitude ------------------------------------------------------------------------

def steady_block(config: Config, grid: dict[str, np.ndarray], initial_tip_m: float = 1e-3,
                 max_periods: int = 5000) -> Block | None:
    """Steady tip amplitude of every point of the sub-grid: one model and its compiled tuple
    for the block, then the compiled steady-state kernel of fcrm.simulate.steady_state (with
    its defaults), one GIL-free lane per point from the same start state as the point
    function, on numba's thread count."""
    if config.model.kinematics != "cubic":
        return None
    grav = getattr(config, "gravity", None)
    if grav is not None and getattr(grav, "active", False):
        return None  # the lanes below set up the gravity-free problem only
    from fcrm.errors import FcrmInputError
    from fcrm.simulate.core import initial_state
    from fcrm.simulate.rhs import model_tuple
    from fcrm.simulate.steady import NRES, _result, excitation_motion
    from fcrm.sweep._steady_lanes import steady_lane

    rom = _rom(config)
    mdl = model_tuple(rom)
    tipmax = float(np.max(np.abs(rom.tip_shape)))
    rtol, spp = 1e-9, 50  # steady_state's defaults
    atol = rtol * (1e-3 / tipmax)  # as steady_state rounds it
    atol_q = 1e-9 / tipmax
    ex = config.excitation
    shape = _shape(grid)
    keys = list(grid)
    status = np.zeros(shape, np.int8)
    values = np.full(shape, np.nan)
    msgs: dict[int, str] = {}
    lanes = []
    for flat, idx in enumerate(np.ndindex(*shape)):
        v = {k: float(grid[k][i]) for k, i in zip(keys, idx, strict=True)}
        f, a0 = v.get(AF, ex.axial_frequency), v.get(AA, ex.axial_amplitude)
        lat, fl = v.get(LA, ex.lateral_amplitude), v.get(LF, ex.lateral_frequency)
        try:
            mot, per = excitation_motion(f, a0, lat, fl)
        except FcrmInputError:
            return None  # rare: the point function gives the message
        y = initial_state(rom, None, None, initial_tip_m)
        lanes.append((flat, idx, mot.pack(), per, y, np.zeros(NRES), a0 > 0 and lat == 0))
    # lanes on numba's thread count (GIL-free; each lane alone, so the values do not depend
    # on the number of threads); interleaved parts balance neighbouring points
    nthreads = max(1, min(int(numba.get_num_threads()), len(lanes)))

    def run(part: list) -> None:
        for ln in part:
            steady_lane(mdl, ln[2], ln[4], ln[3], spp, rtol, atol, rom.length, 20,
                        int(max_periods), 1e-6, atol_q, 8, ln[5])

    parts = [lanes[i::nthreads] for i in range(nthreads)]
    if nthreads == 1:
        run(parts[0])
    else:
        with ThreadPoolExecutor(nthreads) as pool:
            list(pool.map(run, parts))  # waits for every part; re-raises a part's exception
    for flat, idx, _, per, y, res, parametric in lanes:
        try:
            out = steady_value(_result(rom, res, per, y, parametric))
        except Unbounded as exc:
            status[idx], msgs[flat] = UNBOUNDED, message(exc)
            continue
        if isinstance(out, Flagged):
            values[idx] = out.value
            status[idx], msgs[flat] = NOT_CONVERGED, out.message[:MESSAGE_CHARS]
        else:
            values[idx] = out
    return Block(values, status, msgs)


# -- operating envelope ----------------------------------------------------------------------

def envelope_max_multiplier_block(config: Config, grid: dict[str, np.ndarray]) -> Block:
    """envelope_max_multiplier on the sub-grid (see envelope_block)."""
    return envelope_block("max_multiplier", config, grid, None)


def envelope_margin_block(config: Config, grid: dict[str, np.ndarray],
                          margin_cap: float = 1e3) -> Block:
    """envelope_margin on the sub-grid (see envelope_block)."""
    return envelope_block("margin", config, grid, margin_cap)


def envelope_tip_amplitude_block(config: Config, grid: dict[str, np.ndarray]) -> Block:
    """envelope_tip_amplitude on the sub-grid (see envelope_block)."""
    return envelope_block("tip", config, grid, None)


def envelope_block(what: str, config: Config, grid: dict[str, np.ndarray],
                   cap: float | None) -> Block:
    """One operating_envelope call over the sub-grid's speeds and payloads (sorted and made
    unique for the call, mapped back to the grid order)."""
    from fcrm.envelope import operating_envelope

    keys = ("drive.traverse_speed", "payload.mass")
    (v, m), order = _axes_of(grid, keys, (config.drive.traverse_speed, config.payload.mass))
    vs, vi = np.unique(v, return_inverse=True)
    ms, mi = np.unique(m, return_inverse=True)
    kw = {"margin_cap": cap} if cap is not None else {}
    env = operating_envelope(config, vs, ms, refine_bands=False, **kw)
    arr = {"margin": env.margin, "tip": env.tip_amplitude_mm,
           "max_multiplier": env.max_multiplier}[what]
    arr = _to_grid(np.asarray(arr)[np.ix_(vi, mi)], keys, grid, order)
    bad = ~np.isfinite(arr)
    flat = np.flatnonzero(bad).tolist()
    if what == "margin":
        values = np.where(bad, cap, arr)
        status = np.where(bad, CAPPED, 0).astype(np.int8)
        return Block(values, status, dict.fromkeys(flat, f"margin > {cap:g}"))
    text = message(Unbounded("parametrically unstable: no bounded forced response"
                             if what == "tip" else "multiplier overflows within one period"))
    return Block(np.where(bad, np.nan, arr), np.where(bad, UNBOUNDED, 0).astype(np.int8),
                 dict.fromkeys(flat, text))
