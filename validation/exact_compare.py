"""Validation of the exact and cubic models against the corotational FE (docs/exact.md).

A validation script beside the tests, not part of the library (issue 17). Run
`.venv/bin/python validation/exact_compare.py [--quick]`; it prints the markdown tables.
tests/test_exact_fe.py and bench/exact.py load it by file path (validation/load.py). Cases:

* free-vibration backbone of mode 1 (undamped): nonlinear normal modes of the exact and cubic
  models by shooting (start at rest, half period tau with q'(tau) = 0, tip amplitude fixed);
  the FE is started from the exact model's orbit (mapped onto its nodes) and its period is
  measured from the tip's zero crossings. Each model's frequency is normalised by its own
  linear omega_1, so mesh and time-step errors of the linear frequency drop out.
* steady principal parametric resonance at Omega = 2 omega_1 (each model's own), a0 = factor x
  the first-order threshold 4 zeta omega_1^2 / g_1, with stiffness-proportional (Kelvin-Voigt)
  damping beta = 2 zeta / omega_1 in all three models (zeta_p = beta omega_p / 2), which is the
  same material damping in the rotation-angle model and in the FE.

FE convergence: meshes of n and 2n elements, time steps T1/s and T1/(2s); the converged value
is the Richardson extrapolation (both errors are O(h^2)).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from fcrm.config import Config, load_config
from fcrm.exact.corotational import build_corotational, linear_frequencies, simulate_fe
from fcrm.exact.integrate import harmonic_rows
from fcrm.exact.model import ExactModel, build_exact_model
from fcrm.exact.simulate import _simulate, steady_shooting
from fcrm.modal import modal_analysis
from fcrm.quadrature import composite_gauss
from fcrm.rom import build_rom, mode_summary


def exact_to_fe(config: Config, q: np.ndarray, qd: np.ndarray, elements: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """FE nodal state (u, v) of the exact model's configuration (q, q'): element chords follow
    the exact centreline's chord angles with their undeformed length (no spurious axial
    strain), nodal rotations and rates are theta(s_k), theta_t(s_k)."""
    L = config.beam.length
    modal = modal_analysis(config, len(q))
    s, w = composite_gauss(L, elements, 16)
    th, thd = q @ modal.shapes(s, 1), qd @ modal.shapes(s, 1)

    def tot(f):
        return np.concatenate([[0.0], np.cumsum((f * w).reshape(elements, 16).sum(1))])

    x, y = tot(np.cos(th)), tot(np.sin(th))
    xd, yd = tot(-np.sin(th) * thd), tot(np.cos(th) * thd)
    dx, dy, dxd, dyd = np.diff(x), np.diff(y), np.diff(xd), np.diff(yd)
    a = np.arctan2(dy, dx)
    ad = (dx * dyd - dy * dxd) / (dx**2 + dy**2)
    l0 = L / elements
    se = np.arange(1, elements + 1) * l0
    u, v = np.zeros(3 * elements), np.zeros(3 * elements)
    u[0::3] = np.cumsum(l0 * np.cos(a)) - se
    u[1::3] = np.cumsum(l0 * np.sin(a))
    u[2::3] = q @ modal.shapes(se, 1)
    v[0::3] = np.cumsum(-l0 * np.sin(a) * ad)
    v[1::3] = np.cumsum(l0 * np.cos(a) * ad)
    v[2::3] = qd @ modal.shapes(se, 1)
    return u, v


def _crossing_period(t: np.ndarray, y: np.ndarray) -> float:
    i = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    if len(i) < 2:
        return math.nan
    tz = t[i] - y[i] * (t[i + 1] - t[i]) / (y[i + 1] - y[i])
    return float((tz[-1] - tz[0]) / (len(tz) - 1))


# --- backbone --------------------------------------------------------------------------

def _nnm(flow, tip, n: int, amp: float, q_guess: np.ndarray, tau_guess: float
         ) -> tuple[np.ndarray, float]:
    """Shooting for the symmetric free periodic orbit from rest: unknowns (q0, tau),
    equations q'(tau) = 0 and tip(q0) = amp. flow(q0, tau) -> q'(tau)."""
    x = np.concatenate([q_guess, [tau_guess]])

    def res(x):
        return np.concatenate([flow(x[:n], x[n]), [tip(x[:n]) - amp]])

    for _ in range(12):
        r = res(x)
        if np.abs(r[:n]).max() < 1e-11 * (1 + np.abs(x[:n]).max() / x[n]) and abs(r[n]) < 1e-13:
            break
        J = np.empty((n + 1, n + 1))
        for j in range(n + 1):
            d = 1e-7 * max(abs(x[j]), 1e-3 * (x[n] if j == n else np.abs(x[:n]).max()))
            xp = x.copy()
            xp[j] += d
            J[:, j] = (res(xp) - r) / d
        x = x - np.linalg.solve(J, r)
    return x[:n], float(x[n])


def backbone_exact(model: ExactModel, amps_over_l: list[float]) -> list[tuple]:
    """[(A/L, omega/omega_1, q0, tau)] along the exact model's mode-1 NNM."""
    n, L = model.modes, model.length
    w1 = model.natural_frequencies[0]

    def flow(q0, tau):
        # the integrator behind the deprecated fcrm.exact.simulate_exact (same numbers)
        s = _simulate(model, tau, None, None, q0, None, np.array([0.0, tau]), None, 1e-12,
                      1e-15, math.pi, 50_000_000)
        return s.qd[-1]

    out = []
    q, tau = np.eye(n)[0] * 0.0, math.pi / w1
    for a in amps_over_l:
        if not q.any():
            q = np.eye(n)[0] * a * L / model.tip_shape[0]
        q, tau = _nnm(flow, lambda q0: model.tip(q0)[0], n, a * L, q, tau)
        out.append((a, math.pi / tau / w1, q.copy(), tau))
    return out


def backbone_cubic(rom, amps_over_l: list[float]) -> list[tuple]:
    """[(A/L, omega/omega_1)] along the cubic model's mode-1 NNM (fcrm.simulate)."""
    from fcrm.simulate import simulate

    n, L = rom.modes, rom.length
    w1 = rom.natural_frequencies[0]

    def flow(q0, tau):
        s = simulate(rom, tau, q0=q0, qd0=np.zeros(n), rtol=1e-12, dt_s=tau,
                     tip_limit_m=10 * L)
        return s.qd[-1]

    out = []
    q, tau = np.zeros(n), math.pi / w1
    for a in amps_over_l:
        if not q.any():
            q = np.eye(n)[0] * a * L / rom.tip_shape[0]
        q, tau = _nnm(flow, lambda q0: float(rom.tip_shape @ q0), n, a * L, q, tau)
        out.append((a, math.pi / tau / w1))
    return out


def fe_free(config: Config, q0: np.ndarray, elements: int, steps_per_period: int,
            periods: int = 4) -> tuple[float, float]:
    """(omega/omega_1 of the FE, tip amplitude / L) of free vibration from the exact state."""
    beam = build_corotational(config, elements)
    w1 = linear_frequencies(beam, 1)[0]
    T1 = 2 * math.pi / w1
    u, v = exact_to_fe(config, q0, np.zeros_like(q0), elements)
    r = simulate_fe(beam, periods * T1, T1 / steps_per_period, np.zeros((0, 4)), u, v)
    if not r.bounded:
        return math.nan, math.nan
    T = _crossing_period(r.t, r.tip_deflection_m)
    return T1 / T, float(np.abs(r.tip_deflection_m).max() / config.beam.length)


def richardson(coarse: float, fine: float) -> float:
    """Limit of an O(h^2) sequence from h and h/2."""
    return fine + (fine - coarse) / 3.0


# --- steady parametric resonance ---------------------------------------------------------

@dataclass(frozen=True)
class ParametricCase:
    """zeta of mode 1 [-] and a0 as a multiple of the first-order threshold."""

    zeta: float
    factor: float


def _damped_config(config: Config, zeta: float, modes: int) -> Config:
    w = modal_analysis(config, modes).omega_rad_s
    ratios = [float(zeta * wi / w[0]) for wi in w]
    return config.with_overrides({"damping.ratio": ratios})


def threshold(config: Config, zeta: float) -> float:
    """First-order parametric threshold 4 zeta omega_1^2 L / g_1 [m/s^2] of mode 1."""
    s = mode_summary(build_rom(config, 1))[0]
    return 4 * zeta * s["omega_rad_s"] ** 2 * config.beam.length / s["parametric_gain"]


def guess_amplitude(config: Config, case: ParametricCase) -> float:
    """First-order steady tip amplitude at Omega = 2 omega_1 [m] (Mathieu-Duffing)."""
    s = mode_summary(build_rom(config, 1))[0]
    return config.beam.length * math.sqrt(case.zeta * math.sqrt(case.factor**2 - 1)
                                          / s["backbone_coefficient"])


def steady_exact_case(config: Config, case: ParametricCase, modes: int):
    """Steady orbit of the exact model (shooting)."""
    cfg = _damped_config(config, case.zeta, modes)
    model = build_exact_model(cfg, modes)
    a0 = case.factor * threshold(config, case.zeta)
    f = 2 * model.natural_frequencies_hz[0]
    q0 = np.eye(modes)[0] * guess_amplitude(config, case) / model.tip_shape[0]
    settle = int(8.0 / (case.zeta * 2 * math.pi * f / 2) * f)
    return steady_shooting(model, axial=(a0, f), q0=q0, settle_periods=settle), model, a0, f


def steady_cubic_case(config: Config, case: ParametricCase, modes: int) -> float:
    """Steady tip amplitude [mm] of the cubic model (fcrm.simulate.steady_state)."""
    from fcrm.simulate import steady_state

    cfg = _damped_config(config, case.zeta, modes)
    rom = build_rom(cfg, modes)
    a0 = case.factor * threshold(config, case.zeta)
    f = 2 * rom.natural_frequencies_hz[0]
    q0 = np.eye(modes)[0] * guess_amplitude(config, case) / rom.tip_shape[0]
    st = steady_state(rom, f, a0, q0=q0, max_periods=20000, tol=1e-9, tip_limit_m=10 * rom.length)
    return float(st.tip_amplitude_mm) if st.bounded else math.nan


def steady_fe_case(config: Config, case: ParametricCase, state: np.ndarray, modes: int,
                   elements: int, steps_per_period: int, settle_tau: float = 8.0
                   ) -> tuple[float, float]:
    """(steady tip amplitude [mm], change over the last relaxation time [mm]) of the FE
    started from the exact model's periodic state, Omega = 2 omega_1 of the FE."""
    beam0 = build_corotational(config, elements)
    w1 = linear_frequencies(beam0, 1)[0]
    beta = 2 * case.zeta / w1
    beam = build_corotational(config, elements, kelvin_voigt_s=beta)
    f = w1 / math.pi
    harm = harmonic_rows((case.factor * threshold(config, case.zeta), f), None)
    u, v = exact_to_fe(config, state[:modes], state[modes:], elements)
    T1 = 2 * math.pi / w1
    tau = 1.0 / (case.zeta * w1)
    dur = math.ceil(settle_tau * tau / T1) * T1
    r = simulate_fe(beam, dur, T1 / steps_per_period, harm, u, v)
    if not r.bounded:
        return math.nan, math.nan
    per = int(round(T1 / (T1 / steps_per_period)))
    y = r.tip_deflection_m

    def amp(k0):
        seg = y[k0:k0 + 2 * per]
        return 0.5 * (seg.max() - seg.min())

    last = amp(len(y) - 2 * per - 1)
    prev = amp(len(y) - 2 * per - 1 - int(tau / T1) * per)
    return 1e3 * last, 1e3 * (last - prev)


def main(argv: list[str] | None = None) -> None:  # pragma: no cover - validation script
    argv = sys.argv[1:] if argv is None else argv
    quick = "--quick" in argv
    config = load_config(overrides={"payload.mass": 0.05})
    L = config.beam.length
    modes = 3
    ne, sp = (10, 100) if quick else (20, 200)
    print(f"# exact model validation (m_t = 0.05 kg, N = {modes}, FE {ne}/{2 * ne} el, "
          f"{sp}/{2 * sp} steps per T1)\n")
    amps = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    free_cfg = config.with_overrides({"damping.ratio": 0.0})
    ex = backbone_exact(build_exact_model(free_cfg, modes), amps)
    cu = backbone_cubic(build_rom(free_cfg, modes), amps)
    print("| A/L | FE w/w1 | exact w/w1 | cubic w/w1 | exact dev of shift | cubic dev of shift |")
    print("|---|---|---|---|---|---|")
    for (a, we, q0, _), (_, wc) in zip(ex, cu, strict=True):
        vals = [fe_free(free_cfg, q0, m, s) for m, s in ((ne, sp), (2 * ne, 2 * sp))]
        wf = richardson(vals[0][0], vals[1][0])
        print(f"| {a:.1f} | {wf:.6f} | {we:.6f} | {wc:.6f} | "
              f"{(we - wf) / (wf - 1):+.2%} | {(wc - wf) / (wf - 1):+.2%} |", flush=True)
    print("\n| zeta | a0/a_c | a0 [m/s^2] | FE [mm] | FE drift [mm] | exact [mm] | cubic [mm] "
          "| exact dev | cubic dev | A/L |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for case in (ParametricCase(0.01, 1.1), ParametricCase(0.01, 1.5),
                 ParametricCase(0.002, 1.1), ParametricCase(0.002, 1.5)):
        st, _, a0, _ = steady_exact_case(config, case, modes)
        cub = steady_cubic_case(config, case, modes)
        fe = [steady_fe_case(config, case, st.state, modes, m, s)
              for m, s in ((ne, sp), (2 * ne, 2 * sp))]
        af = richardson(fe[0][0], fe[1][0])
        print(f"| {case.zeta} | {case.factor} | {a0:.3f} | {af:.2f} | {fe[1][1]:+.3f} | "
              f"{st.tip_amplitude_mm:.2f} | {cub:.2f} | "
              f"{(st.tip_amplitude_mm - af) / af:+.2%} | {(cub - af) / af:+.2%} | "
              f"{af / 1e3 / L:.2f} |", flush=True)


if __name__ == "__main__":  # pragma: no cover
    main()
