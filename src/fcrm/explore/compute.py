"""Pure computations behind the explorer's panels (no HTTP here)."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np

from fcrm.config import Config, ConfigError, parse_value
from fcrm.errors import FcrmInputError

#: control name -> config key (the controls the page offers)
CONTROLS: dict[str, str] = {
    "payload_mass": "payload.mass",
    "payload_rotary_inertia": "payload.rotary_inertia",
    "damping_ratio": "damping.ratio",
    "beam_length": "beam.length",
    "beam_width": "beam.width",
    "beam_thickness": "beam.thickness",
    "modes": "model.modes",
    "formulation": "model.formulation",
    "axial_amplitude": "excitation.axial_amplitude",
    "lateral_amplitude": "excitation.lateral_amplitude",
}
KEY_TO_CONTROL = {v: k for k, v in CONTROLS.items()}

#: largest Floquet chart side a request may ask for (n x n points; 400^2 is ~10 s on one core)
MAX_CHART_N = 400
#: largest request body the server reads [bytes]; a page's controls are well under 1 kB
MAX_BODY_BYTES = 1 << 20
#: the explorer opens at this multiple of mode 1's parametric threshold, inside the tongue
DEFAULT_THRESHOLD_FACTOR = 1.2


class ControlError(FcrmInputError):
    """A bad control value; `control` names the offending control."""

    def __init__(self, control: str, message: str) -> None:
        super().__init__(message)
        self.control = control


def _shown(raw: Any) -> str:
    """A control's raw value in a message as a person writes it: a number as 7 or 2.5 (never
    np.float64(...)), text quoted ('abc')."""
    if isinstance(raw, bool) or not isinstance(raw, int | float | np.number):
        return repr(raw) if isinstance(raw, str) else str(raw)
    return f"{float(raw):.6g}" if isinstance(raw, float | np.floating) else str(int(raw))


def parse_params(base: Config, params: dict[str, Any]) -> tuple[Config, int]:
    """Validated config and mode p from the page's raw control values (strings or numbers).

    Raises ControlError with the same one-line message the CLI prints for the key.
    """
    overrides = {}
    for name, raw in params.items():
        if name == "mode" or name.startswith("_"):  # _n etc.: panel options, not config
            continue
        if name not in CONTROLS:
            raise ControlError(name, f"{name}: unknown control")
        key = CONTROLS[name]
        value = parse_value(str(raw).strip()) if isinstance(raw, str) else raw
        overrides[key] = value
    try:
        cfg = base.with_overrides(overrides)
    except ConfigError as exc:
        msg = str(exc)
        key = msg.split(":", 1)[0].strip()
        raise ControlError(KEY_TO_CONTROL.get(key, "config"), msg) from None
    raw_mode = params.get("mode", 1)
    mode = parse_value(str(raw_mode)) if isinstance(raw_mode, str) else raw_mode
    if isinstance(mode, bool) or not isinstance(mode, int | float) or mode != int(mode) \
            or not 1 <= int(mode) <= cfg.model.modes:
        raise ControlError("mode", f"mode: must be an integer between 1 and model.modes = "
                                   f"{cfg.model.modes} (got {_shown(raw_mode)})")
    return cfg, int(mode)


def chart_size(params: dict[str, Any], default: int = 100) -> int:
    """The chart side `_n` of a request: an integer in 2..MAX_CHART_N (else ControlError)."""
    raw = params.get("_n", default)
    n = parse_value(raw.strip()) if isinstance(raw, str) else raw
    if isinstance(n, bool) or not isinstance(n, int | float) or not np.isfinite(n) \
            or n != int(n) or not 2 <= int(n) <= MAX_CHART_N:
        raise ControlError("_n", f"_n: chart size must be an integer in 2..{MAX_CHART_N} "
                                 f"(got {_shown(raw)})")
    return int(n)


def branch_range(params: dict[str, Any]) -> tuple[float, float]:
    """The branch panel's frequency range (`_f_lo`, `_f_hi`) [Hz]: finite, 0 < lo < hi."""
    try:
        lo, hi = float(params["_f_lo"]), float(params["_f_hi"])
    except (KeyError, TypeError, ValueError):
        raise ControlError("_f_lo", "_f_lo, _f_hi: both required, numbers in Hz") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 < lo < hi):
        raise ControlError("_f_lo", f"_f_lo, _f_hi: need finite 0 < _f_lo < _f_hi "
                                    f"(got {lo}, {hi})")
    return lo, hi


def round_significant(value: float, digits: int = 3) -> float:
    """`value` rounded to `digits` significant digits, as a person would type it (24.2, not
    24.22941754); 0 and non-finite values are returned as they are.

    Examples
    --------
    >>> round_significant(24.22941754), round_significant(0.0675000000001, 6)
    (24.2, 0.0675)
    """
    v = float(value)
    if v == 0.0 or not np.isfinite(v):
        return v
    return float(f"{v:.{digits}g}")


def default_axial_amplitude(cfg: Config) -> float:
    """DEFAULT_THRESHOLD_FACTOR x mode 1's first-order parametric threshold [m/s^2], so the
    first screen shows the resonance (the paper arm's 1.5 m/s^2 lies far below it)."""
    from fcrm.perturbation import critical_a0
    from fcrm.rom import build_rom

    return DEFAULT_THRESHOLD_FACTOR * float(critical_a0(build_rom(cfg), 1))


def chart_grid(rom, cfg: Config, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The chart's (frequency [Hz], a0 [m/s^2]) axes: frequencies geometric from 0.2 f1 to
    2.3 f2, so the thin low-frequency tongues (2 f_p / k) get as many columns as the wide
    ones; a0 linear up to 1.5x the highest threshold of the modes shown (both tongues open)."""
    from fcrm.perturbation import critical_a0

    w = rom.natural_frequencies_hz
    f_hi = 2.3 * w[min(1, rom.modes - 1)] if rom.modes > 1 else 2.6 * w[0]
    freqs = np.geomspace(0.2 * w[0], f_hi, n)
    shown = range(1, min(2, rom.modes) + 1)
    a_max = 1.5 * max(max(critical_a0(rom, p) for p in shown), cfg.excitation.axial_amplitude)
    return freqs, np.linspace(0.0, a_max, n)


def modes_panel(cfg: Config) -> dict:
    """Mass-normalised mode shapes (dimensionless, sqrt(rho A L) phi) and frequencies [Hz]."""
    from fcrm.modal import modal_analysis

    n = min(cfg.model.modes, 4)
    res = modal_analysis(cfg, cfg.model.modes)
    x = np.linspace(0.0, cfg.beam.length, 121)
    s = np.sqrt(cfg.beam.mass_per_length * cfg.beam.length)
    shapes = res.shapes(x)[:n] * s
    return {"x_mm": (x * 1e3).tolist(), "shapes": shapes.tolist(),
            "frequencies_hz": res.frequencies_hz.tolist(),
            "nodes_mm": [(res.nodes_m(k) * 1e3).tolist() for k in range(1, n + 1)]}


def frc_panel(rom, mode: int, a0: float) -> dict:
    """Multiple-scales frequency response of mode p at a0 [m/s^2] (branches, spine, jumps)."""
    from fcrm.perturbation import critical_a0, frequency_response, transition_curve

    fr = frequency_response(rom, mode, a0)
    out = fr.to_dict()
    out["critical_a0_m_s2"] = critical_a0(rom, mode)
    out["transition_width_hz"] = float(transition_curve(rom, mode, [a0]).width_hz(a0))
    return out


def summary_panel(rom) -> list[dict]:
    """Per-mode summary (gain, backbone coefficient, character, threshold)."""
    from fcrm.perturbation import critical_a0
    from fcrm.rom import mode_summary

    rows = mode_summary(rom)
    for r in rows:
        r["critical_a0_m_s2"] = critical_a0(rom, r["index"])
    return rows


def chart_panel(rom, cfg: Config, n: int, cancel: threading.Event,
                progress: Callable[[float], None]) -> dict | None:
    """Floquet chart n x n over (Omega, a0) (grid: chart_grid) with the multiple-scales
    boundaries; computed in row blocks so it can report progress and stop when cancelled
    (returns None then)."""
    from fcrm.floquet import max_multiplier_grid
    from fcrm.perturbation import critical_a0, transition_curve

    freqs, a0 = chart_grid(rom, cfg, n)
    a_max = float(a0[-1])
    mu = np.empty((n, n))
    block = max(1, n // 10)
    for i in range(0, n, block):
        if cancel.is_set():
            return None
        mu[i:i + block] = max_multiplier_grid(rom, freqs[i:i + block], a0)
        progress(min(1.0, (i + block) / n))
    curves = []
    for p in range(1, rom.modes + 1):
        tc = transition_curve(rom, p, np.linspace(critical_a0(rom, p), a_max, 40))
        curves.append({"mode": p, "lower_hz": np.asarray(tc.frequency_lower_hz).tolist(),
                       "upper_hz": np.asarray(tc.frequency_upper_hz).tolist(),
                       "a0_m_s2": np.asarray(tc.a0_m_s2).tolist()})
    return {"frequency_hz": freqs.tolist(), "frequency_scale": "log", "a0_m_s2": a0.tolist(),
            "log10_max_multiplier": np.log10(np.maximum(mu, 1e-12)).tolist(),
            "boundaries": curves}


def envelope_panel(cfg: Config, cancel: threading.Event,
                   progress: Callable[[float], None]) -> dict | None:
    """Operating envelope over traverse speed for the configured payload and drive."""
    from fcrm.envelope import operating_envelope

    speeds = np.linspace(0.02, 1.0, 60)
    if cancel.is_set():
        return None
    env = operating_envelope(cfg, speeds, [cfg.payload.mass])
    progress(1.0)
    d = env.to_dict()
    return {"speed_m_s": d["speed_m_s"], "max_multiplier": [r[0] for r in d["max_multiplier"]],
            "tip_amplitude_mm": [r[0] for r in d["tip_amplitude_mm"]],
            "forbidden_bands": d["forbidden_bands"]}


def branch_panel(cfg: Config, mode: int, range_hz: tuple[float, float],
                 cancel: threading.Event, progress: Callable[[float], None]) -> dict | None:
    """Continuation (harmonic balance, 5 harmonics) of the parametric resonance of mode p over
    range_hz [Hz] at a0 = excitation.axial_amplitude: the full N-mode periodic branches."""
    from fcrm.continuation import trace_parametric_resonance
    from fcrm.rom import build_rom

    if cancel.is_set():
        return None
    res = trace_parametric_resonance(build_rom(cfg), mode, cfg.excitation.axial_amplitude,
                                     range_hz, max_tip_mm=0.9e3 * cfg.beam.length)
    progress(1.0)
    return {"branches": [{"kind": b.kind, "frequency_hz": np.asarray(b.parameter).tolist(),
                          "tip_amplitude_mm": np.asarray(b.tip_amplitude_mm).tolist(),
                          "stable": np.asarray(b.stable).tolist()} for b in res.branches],
            "special_points": [sp.to_dict() for sp in res.special_points]}
