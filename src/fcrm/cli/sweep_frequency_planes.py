"""`fcrm sweep-frequency` with model.planes = 2: the sweep of the model in both planes.

The 2N-coordinate model (`fcrm.whirl.build_spatial_rom`) is swept like the planar one
(`fcrm.simulate.frequency_sweep`'s chains and kernel), seeded in mode p of the plane and, with
``--out-of-plane-tip``, also in mode p out of the plane (the re-seed of a decayed state keeps
that ratio). Without that seed the out-of-plane coordinates stay exactly zero (the in-plane
motion is a solution of the model in both planes) and the in-plane amplitudes are the planar
sweep's. The out-of-plane amplitude is half the peak-to-peak v(L) over 4 excitation periods
(the longest response period the sweep tests) from each point's end state."""

from __future__ import annotations

import time

import numpy as np

from fcrm.cli.common import require

MULTIPLE = 4  # frequency_sweep's max_multiple: response periods tested, in excitation periods


def build_spatial(cfg, mode: int):
    """The model in both planes with max(mode, model.modes) modes per plane (cubic only)."""
    from fcrm.whirl import build_spatial_rom

    require(cfg.model.kinematics == "cubic", "model.kinematics: the model in both planes is "
            "the cubic one (model.planes = 2 needs model.kinematics = 'cubic')")
    return build_spatial_rom(cfg, max(mode, cfg.model.modes))


def sweep_planes(rom3, cfg, mode: int, a0: float, freqs: np.ndarray, direction: str,
                 max_periods: int, out_of_plane_tip_mm: float):
    """(FrequencySweep of the in-plane tip, out-of-plane amplitudes [mm] (ND, NF))."""
    from fcrm.simulate.sweep import (
        _run_chains,
        model_tuple,
        sweep_arguments,
        sweep_point,
        sweep_result,
    )
    from fcrm.whirl import check_out_of_plane

    require(np.isfinite(out_of_plane_tip_mm) and abs(out_of_plane_tip_mm) < 1e3,
            f"--out-of-plane-tip: must be a finite deflection in mm (got {out_of_plane_tip_mm})")
    if out_of_plane_tip_mm != 0.0:
        check_out_of_plane(rom3)
    # frequency_sweep's defaults (fcrm sweep-frequency passes direction, mode, max_periods)
    initial_tip_m, floor_tip_m, spp, rtol, tol, atol_tip_m = 1e-3, 1e-6, 50, 1e-8, 1e-5, 1e-8
    f, a0v = sweep_arguments(rom3, freqs, a0, direction, "rk4", mode, 0.0, initial_tip_m,
                             floor_tip_m, spp, 20, max_periods, None)
    dirs = ("up", "down") if direction == "both" else (direction,)
    n, half = rom3.modes, rom3.modes // 2
    v_tip = np.asarray(rom3.meta["out_of_plane_tip_shape"], float)
    y0 = np.zeros(2 * n)
    y0[mode - 1] = initial_tip_m / rom3.tip_shape[mode - 1]
    y0[half + mode - 1] = 1e-3 * out_of_plane_tip_mm / v_tip[half + mode - 1]
    tmax = float(np.max(np.abs(rom3.tip_shape)))
    at, aq = rtol * 1e-3 / tmax, atol_tip_m / tmax
    freqs_c = np.array([f if d == "up" else f[::-1] for d in dirs])
    mdl = model_tuple(rom3)
    seg, rip, mv = np.zeros((0, 5)), np.zeros((0, 5)), np.array([0.0, 0.0, 1.0])

    def point(c: int, fc: float, y: np.ndarray, h: float, res: np.ndarray) -> None:
        sweep_point(mdl, 1, seg, rip, mv, fc, float(a0v[0]), 0.0, y, h, True, spp, rtol, at,
                    rom3.length, 20, max_periods, tol, aq, MULTIPLE, res)

    import numba

    t0 = time.perf_counter()
    out, yend, _ = _run_chains(point, freqs_c, y0, floor_tip_m / tmax,
                               max(1, min(numba.get_num_threads(),
                                          numba.config.NUMBA_NUM_THREADS)))
    elapsed = time.perf_counter() - t0
    order = [slice(None) if d == "up" else slice(None, None, -1) for d in dirs]
    grid = np.stack([out[c][order[c]] for c in range(len(dirs))])[:, None]
    ends = np.stack([yend[c][order[c]] for c in range(len(dirs))])
    sw = sweep_result(f, a0v, dirs, grid, "rk4", elapsed, rom3.length)
    v_amp = out_of_plane_amplitudes(rom3, sw, ends, float(a0v[0]))
    return sw, v_amp


def out_of_plane_amplitudes(rom3, sw, ends: np.ndarray, a0: float) -> np.ndarray:
    """(ND, NF) half peak-to-peak v(L) [mm] over 4 excitation periods from each bounded
    point's end state (NaN where unbounded; exactly 0 where the state has no v)."""
    from fcrm.simulate import simulate

    n = rom3.modes
    half = n // 2
    v_tip = np.asarray(rom3.meta["out_of_plane_tip_shape"], float)
    amp = np.full(sw.bounded.shape[::2], np.nan)
    for i in range(amp.shape[0]):
        for j, fj in enumerate(sw.frequencies_hz):
            if not sw.bounded[i, 0, j]:
                continue
            y = ends[i, j]
            if not np.any(y[half:n]) and not np.any(y[n + half:]):
                amp[i, j] = 0.0  # in the plane: v stays exactly zero
                continue
            per = MULTIPLE / float(fj)
            res = simulate(rom3, per, q0=y[:n], qd0=y[n:], dt_s=per / 400.0,
                           method="dop853", axial=(a0, float(fj)))
            amp[i, j] = 0.5e3 * float(np.ptp(res.q @ v_tip)) if res.bounded else np.nan
    return amp


def planes_result(rom3, sw, v_amp: np.ndarray, mode: int, seed_mm: float) -> dict:
    """The JSON keys of both planes, added to the planar ones (whose amplitudes are w's)."""
    from fcrm.whirl.planes import PLANES

    half = rom3.modes // 2
    fn = rom3.natural_frequencies_hz
    out = {"planes": 2, "plane": list(PLANES), "out_of_plane_tip_mm": seed_mm,
           "natural_frequencies_by_plane_hz": [fn[:half].tolist(), fn[half:].tolist()],
           "resonance_by_plane_hz": [2 * float(fn[mode - 1]), 2 * float(fn[half + mode - 1])]}
    from fcrm.simulate.core import LARGE_AMPLITUDE_FRACTION

    if sw.warning is None and np.any(np.nan_to_num(v_amp) > 1e3 * LARGE_AMPLITUDE_FRACTION
                                     * rom3.length):
        out["warning"] = ("out-of-plane amplitudes above 0.2 L: the cubic model is past its "
                          "range of validity")
    for i, d in enumerate(sw.directions):
        w = [float(x) if np.isfinite(x) else None for x in sw.tip_amplitude_mm[i, 0]]
        v = [float(x) if np.isfinite(x) else None for x in v_amp[i]]
        out[d] = {"out_of_plane_tip_amplitude_mm": v, "tip_amplitude_by_plane_mm": [w, v]}
    return out


def draw_planes(ax, sw, v_amp: np.ndarray, ms_out) -> None:
    """The out-of-plane amplitudes (dashed, open markers) and their multiple-scales curve."""
    if ms_out is not None:
        ms_out.plot(ax, color="0.5", label="multiple scales, out-of-plane")
    for i, d in enumerate(sw.directions):
        ax.plot(sw.frequencies_hz, v_amp[i], "--", marker="o", mfc="none", ms=3, lw=0.8,
                label=f"out-of-plane v, sweep {d}")
    ax.relim()
    ax.autoscale_view()


def planes_text(sw, v_amp: np.ndarray) -> list[str]:
    """One text line per direction: both planes' largest amplitudes."""
    lines = []
    for i, d in enumerate(sw.directions):
        w = np.where(sw.bounded[i, 0], sw.tip_amplitude_mm[i, 0], 0.0)
        v = np.nan_to_num(v_amp[i])
        lines.append(f"sweep {d}: max amplitude in-plane {np.max(w):.4g} mm, out-of-plane "
                     f"{np.max(v):.4g} mm, unbounded at {int(np.sum(~sw.bounded[i, 0]))} "
                     "frequencies")
    return lines
