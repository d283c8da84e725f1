"""Safe operating envelope of a screw-driven arm over traverse speed and payload.

At traverse speed v [m/s] the drive's ripple harmonics (see `drive_spectrum`) are periodic with
the common period T = D lead / v. For every (speed, payload):

* max_multiplier: the largest Floquet multiplier of the straight arm under the *whole* axial
  ripple spectrum Rx''(t) = sum_k a_k cos(2 pi m_k t / T + phase_k), one monodromy over T
  (`fcrm.floquet.periodic_max_multiplier_batch`); > 1 means the arm shakes itself apart.
* margin: the factor s by which all axial amplitudes can grow together before the largest
  multiplier reaches 1 (s < 1 inside a forbidden band: the ripple must shrink by s). Found on
  the ladder s = 2^j (first crossing) and refined by vectorised Illinois regula falsi on
  ln(max multiplier) vs ln s to 1e-6 relative; above `margin_cap` it is reported as inf.
* tip_amplitude_mm: forced tip response to the lateral ripple, linear (exact complex
  frequency response of M0 q'' + C q' + K q = -f Ry''), as half the peak-to-peak of the
  multi-harmonic tip signal over one period; within 10 half-power bandwidths of a mode the
  single-mode multiple-scales primary resonance (`fcrm.perturbation.primary_resonance`, upper
  branch) replaces that harmonic's linear single-mode part (flag `nonlinear`). inf where the
  straight arm is unstable (max_multiplier >= 1): there is no bounded linear steady state.
  The parametric (axial) modulation is not included in the forced response.
* forbidden_bands: contiguous speed intervals with max_multiplier > 1 per payload, edges refined
  by regula falsi in v, each labelled with its resonance (`_bands`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fcrm.config import Config
from fcrm.envelope._bands import candidates, describe, label_band
from fcrm.envelope._spectrum import (
    DriveHarmonic,
    axial_specs,
    common_period_s,
    drive_spectrum,
    harmonic_label,
    harmonic_multiples,
    rotation_frequency_hz,
)
from fcrm.errors import FcrmInputError
from fcrm.rom_types import ReducedOrderModel

__all__ = ["DriveHarmonic", "Envelope", "operating_envelope", "drive_spectrum",
           "common_period_s", "rotation_frequency_hz", "harmonic_multiples", "max_multipliers",
           "ripple_margin", "lateral_tip_response"]

LOG_MU_CAP = 700.0  # ln of an overflowing multiplier, keeps root finding finite
NL_WINDOW = 10.0  # nonlinear primary resonance within this many half-power bandwidths
UNSTABLE = 1.0 + 1e-9  # as fcrm.floquet charts: round-off of neutral multipliers is not growth


@dataclass(frozen=True, eq=False)
class Envelope:
    """Operating envelope on the grid speed_m_s (NV,) [m/s] x payload_kg (NM,) [kg].

    max_multiplier (NV, NM) [-]; margin (NV, NM) [-], inf above margin_cap; tip_amplitude_mm
    (NV, NM) [mm], inf where unstable; tip_linear_mm (NV, NM) [mm] linear forced response
    (half peak-to-peak) everywhere; tip_bound_mm (NV, NM) [mm] sum of the harmonic amplitudes
    (upper bound of the linear one); nonlinear (NV, NM) bool, near-resonance correction used;
    natural_frequencies_hz (NM, N) [Hz]; forbidden_bands: dicts (payload_kg, speed_min_m_s,
    speed_max_m_s, mode, harmonic, kind, order, label, ...)."""

    speed_m_s: np.ndarray
    payload_kg: np.ndarray
    max_multiplier: np.ndarray
    margin: np.ndarray
    tip_amplitude_mm: np.ndarray
    tip_linear_mm: np.ndarray
    tip_bound_mm: np.ndarray
    nonlinear: np.ndarray
    natural_frequencies_hz: np.ndarray
    forbidden_bands: tuple[dict, ...]
    screw_lead_m: float
    pole_pairs: int
    harmonics: tuple[dict, ...]
    margin_cap: float
    primary_bands: tuple[dict, ...] = ()  # sag-driven primary resonances (gravity only)

    def to_json_dict(self) -> dict:
        """Plain dict for JSON (inf becomes null in fcrm.cli.common.emit_json)."""
        return {
            "speed_m_s": self.speed_m_s.tolist(), "payload_kg": self.payload_kg.tolist(),
            "max_multiplier": self.max_multiplier.tolist(),
            "tip_amplitude_mm": self.tip_amplitude_mm.tolist(),
            "tip_linear_mm": self.tip_linear_mm.tolist(),
            "margin": self.margin.tolist(), "margin_cap": self.margin_cap,
            "nonlinear": self.nonlinear.tolist(),
            "natural_frequencies_hz": self.natural_frequencies_hz.tolist(),
            "forbidden_bands": [dict(b) for b in self.forbidden_bands],
            "primary_bands": [dict(b) for b in self.primary_bands],
            "drive": {"screw_lead_m": self.screw_lead_m, "pole_pairs": self.pole_pairs,
                      "harmonics": [dict(h) for h in self.harmonics]},
        }

    def to_xarray(self):
        """xarray.Dataset over (speed_m_s, payload_kg); bands in attrs (JSON string)."""
        import json

        import xarray as xr

        dims = ("speed_m_s", "payload_kg")
        ds = xr.Dataset(
            {"max_multiplier": (dims, self.max_multiplier), "margin": (dims, self.margin),
             "tip_amplitude_mm": (dims, self.tip_amplitude_mm),
             "tip_linear_mm": (dims, self.tip_linear_mm),
             "tip_bound_mm": (dims, self.tip_bound_mm), "nonlinear": (dims, self.nonlinear),
             "natural_frequencies_hz": (("payload_kg", "mode"), self.natural_frequencies_hz)},
            coords={"speed_m_s": self.speed_m_s, "payload_kg": self.payload_kg,
                    "mode": np.arange(1, self.natural_frequencies_hz.shape[1] + 1)})
        ds["max_multiplier"].attrs["units"] = "1"
        ds["tip_amplitude_mm"].attrs["units"] = "mm"
        ds.attrs.update(screw_lead_m=self.screw_lead_m, pole_pairs=self.pole_pairs,
                        margin_cap=self.margin_cap,
                        forbidden_bands=json.dumps([_jsonable(b) for b in self.forbidden_bands]))
        return ds


def _jsonable(b: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in b.items()}


# --- Floquet under the ripple spectrum ---------------------------------------------------------

def max_multipliers(rom: ReducedOrderModel, periods_s: np.ndarray,
                    specs: Sequence[np.ndarray], scale: np.ndarray | float = 1.0) -> np.ndarray:
    """Largest Floquet multiplier [-] for each (period [s], spec rows (m, a [m/s^2], phase))
    with all amplitudes times `scale`; overflow within one period gives inf."""
    from fcrm.floquet import periodic_max_multiplier_batch

    periods_s = np.asarray(periods_s, float)
    sc = np.broadcast_to(np.asarray(scale, float), periods_s.shape)
    scaled = []
    for s, sp in zip(sc, specs, strict=True):
        sp = np.array(sp, float)
        sp[:, 1] *= s
        scaled.append(sp)
    mu = np.asarray(periodic_max_multiplier_batch(rom, periods_s, scaled), float)
    return np.where(np.isfinite(mu), mu, np.inf)


def _log_mu(mu: np.ndarray) -> np.ndarray:
    return np.minimum(np.log(np.maximum(mu, 1e-300)), LOG_MU_CAP)


def _illinois(fun, xa, xb, ya, yb, rtol: float = 1e-6, maxit: int = 80) -> np.ndarray:
    """Vectorised Illinois regula falsi for roots of fun(x, idx) in [xa, xb] with ya < 0 <= yb
    (or the reverse); stops when the bracket is below rtol (relative, absolute near 0)."""
    xa, xb, ya, yb = (np.array(v, float) for v in (xa, xb, ya, yb))
    for _ in range(maxit):
        act = np.flatnonzero(np.abs(xb - xa) > rtol * np.maximum(1.0, np.abs(xb)))
        if act.size == 0:
            break
        a, b, fa, fb = xa[act], xb[act], ya[act], yb[act]
        c = b - fb * (b - a) / (fb - fa)
        bad = ~np.isfinite(c) | (c <= np.minimum(a, b)) | (c >= np.maximum(a, b))
        c[bad] = 0.5 * (a + b)[bad]
        fc = fun(c, act)
        flip = fc * fb < 0
        # Illinois: halve the retained end's value when the same end is kept twice
        na = np.where(flip, b, a)
        nfa = np.where(flip, fb, 0.5 * fa)
        xa[act], ya[act], xb[act], yb[act] = na, nfa, c, fc
        done = fc == 0
        xa[act[done]] = c[done]
    return 0.5 * (xa + xb)


def ripple_margin(rom: ReducedOrderModel, periods_s: np.ndarray, specs: Sequence[np.ndarray],
                  mu1: np.ndarray | None = None, cap: float = 1e3) -> np.ndarray:
    """Factor [-] by which all axial amplitudes can be scaled before the largest multiplier
    reaches 1 (first crossing on the ladder 2^j, refined); inf above `cap` or with no ripple."""
    periods_s = np.asarray(periods_s, float)
    n = periods_s.size
    mu1 = max_multipliers(rom, periods_s, specs) if mu1 is None else np.asarray(mu1, float)
    out = np.full(n, np.inf)
    has = np.array([np.any(np.asarray(s, float)[:, 1] != 0) for s in specs], bool)
    y1 = _log_mu(mu1)
    lo, hi = np.full(n, np.nan), np.full(n, np.nan)
    ylo, yhi = np.full(n, np.nan), np.full(n, np.nan)
    # stable points: climb s = 2, 4, ... ; unstable: descend s = 1/2, 1/4, ...
    up = np.flatnonzero(has & (y1 < 0))
    lo[up], ylo[up] = 0.0, y1[up]
    for j in range(1, int(math.ceil(math.log2(cap))) + 1):
        if up.size == 0:
            break
        y = _log_mu(max_multipliers(rom, periods_s[up], [specs[i] for i in up], 2.0**j))
        hit = y >= 0
        hi[up[hit]], yhi[up[hit]] = j * math.log(2), y[hit]
        lo[up[~hit]], ylo[up[~hit]] = j * math.log(2), y[~hit]
        up = up[~hit]
    down = np.flatnonzero(has & (y1 >= 0))
    hi[down], yhi[down] = 0.0, y1[down]
    for j in range(1, 60):
        if down.size == 0:
            break
        y = _log_mu(max_multipliers(rom, periods_s[down], [specs[i] for i in down], 2.0**-j))
        hit = y < 0
        lo[down[hit]], ylo[down[hit]] = -j * math.log(2), y[hit]
        hi[down[~hit]], yhi[down[~hit]] = -j * math.log(2), y[~hit]
        down = down[~hit]
    br = np.flatnonzero(np.isfinite(lo) & np.isfinite(hi))
    if br.size:
        def fun(x, idx):
            rows = br[idx]
            return _log_mu(max_multipliers(rom, periods_s[rows], [specs[i] for i in rows],
                                           np.exp(x)))
        out[br] = np.exp(_illinois(fun, lo[br], hi[br], ylo[br], yhi[br], rtol=1e-7))
    out[out > cap] = np.inf
    return out


# --- lateral forced response ----------------------------------------------------------------

def _half_peak_to_peak(w: np.ndarray, mult: np.ndarray) -> np.ndarray:
    """Half peak-to-peak over one period of s(theta) = Re sum_j w[..., j] exp(i m_j theta):
    sampled extrema (64 samples per period of the highest harmonic) polished by Newton steps on
    s'(theta) = 0 with the analytic derivatives (converged to round-off)."""
    if w.shape[-1] == 1:
        return np.abs(w[..., 0])
    m = mult.astype(float)
    ns = int(64 * max(int(mult.max()), 1))
    th = 2 * np.pi * np.arange(ns) / ns
    sig = np.real(w @ np.exp(1j * np.outer(m, th)))  # (..., ns)

    def extreme(sign):
        t = th[np.argmax(sign * sig, axis=-1)]
        for _ in range(6):
            e = np.exp(1j * t[..., None] * m)
            d1 = np.real(np.sum(1j * m * w * e, axis=-1))
            d2 = np.real(np.sum(-(m**2) * w * e, axis=-1))
            t = t - np.where(d2 != 0, d1 / np.where(d2 == 0, 1.0, d2), 0.0)
        return sign * np.real(np.sum(w * np.exp(1j * t[..., None] * m), axis=-1))

    return 0.5 * (extreme(1.0) + extreme(-1.0))


def lateral_tip_response(rom: ReducedOrderModel, config: Config, speeds_m_s: np.ndarray,
                         nonlinear: bool = True, direct_axial: np.ndarray | None = None
                         ) -> tuple[np.ndarray, ...]:
    """(linear half-p-p [mm], bound [mm], best estimate [mm], nonlinear flag) per speed [m/s]
    for the lateral drive harmonics of `config` acting on `rom`; with direct_axial (the sag's
    G q0 [kg^1/2], fcrm.gravity.sag) the axial harmonics' direct force a G q0 as well."""
    den, mult = harmonic_multiples(config)
    speeds = np.asarray(speeds_m_s, float)
    lat = [i for i, h in enumerate(config.drive.harmonics) if h.direction == "lateral"
           or direct_axial is not None]
    nv = speeds.size
    zero = np.zeros(nv)
    if not lat:
        return zero, zero.copy(), zero.copy(), np.zeros(nv, bool)
    spec = [drive_spectrum(config, v) for v in speeds]
    f = np.array([[spec[k][i].frequency_hz for i in lat] for k in range(nv)])
    b = np.array([[spec[k][i].amplitude_m_s2 * np.exp(1j * spec[k][i].phase) for i in lat]
                  for k in range(nv)])
    w = 2 * np.pi * f
    dyn = (rom.stiffness[None, None] - (w**2)[..., None, None] * rom.mass[None, None]
           + 1j * w[..., None, None] * rom.damping[None, None])
    force = np.array([-rom.forcing if config.drive.harmonics[i].direction == "lateral"
                      else np.asarray(direct_axial) for i in lat], dtype=complex)  # (H, N)
    rhs = np.broadcast_to(force[None, :, :, None], dyn.shape[:-1] + (1,))
    q = np.linalg.solve(dyn, rhs)[..., 0]
    wtip = 1e3 * (q @ rom.tip_shape) * b  # complex tip amplitude [mm]
    linear = _half_peak_to_peak(wtip, mult[lat])
    bound = np.abs(wtip).sum(axis=-1)
    best = linear.copy()
    flag = np.zeros(nv, bool)
    if nonlinear:
        from fcrm.perturbation import mode_coefficients, primary_resonance

        for p in range(rom.modes):
            c = mode_coefficients(rom, p + 1)
            if c.mu <= 0 or c.forcing_gain == 0:
                continue
            near = (np.abs(w - c.omega) <= NL_WINDOW * c.mu) & (np.abs(b) > 0)
            near &= np.array([config.drive.harmonics[i].direction == "lateral"
                              for i in lat])[None, :]
            for k, j in zip(*np.nonzero(near), strict=True):
                ay = float(abs(b[k, j]))
                pr = primary_resonance(rom, p + 1, ay, [float(f[k, j])])
                a_nl = max(float(np.max(br.tip_amplitude_mm)) for br in pr.branches)
                F = abs(c.forcing_gain * ay) / (2 * c.omega)
                a_lin = float(c.tip_mm(F / math.hypot(w[k, j] - c.omega, c.mu)))
                best[k] += a_nl - a_lin
                flag[k] = True
    return linear, bound, best, flag


# --- the envelope ---------------------------------------------------------------------------

def _grid(name: str, values, positive: bool, min_size: int) -> np.ndarray:
    a = np.asarray(values, float).ravel()
    if a.size < min_size:
        raise FcrmInputError(f"{name}: need at least {min_size} values (got {a.size})")
    if not np.all(np.isfinite(a)):
        raise FcrmInputError(f"{name}: values must be finite")
    if positive and np.any(a <= 0):
        raise FcrmInputError(f"{name}: values must be > 0 (got {a.min()})")
    if not positive and np.any(a < 0):
        raise FcrmInputError(f"{name}: values must be >= 0 (got {a.min()})")
    if a.size > 1 and np.any(np.diff(a) <= 0):
        raise FcrmInputError(f"{name}: values must be strictly increasing")
    return a


def _bands_for(rom, config, speeds, mu, payload, cands, names, refine: bool) -> list[dict]:
    unstable = mu > UNSTABLE
    out = []
    if not unstable.any():
        return out
    edges = np.flatnonzero(np.diff(np.concatenate([[0], unstable.astype(int), [0]])))
    runs = list(zip(edges[::2], edges[1::2] - 1, strict=True))
    lead = config.drive.screw_lead
    # refine each interior edge between a stable and an unstable grid speed
    pairs = []
    for i0, i1 in runs:
        if i0 > 0:
            pairs.append((i0 - 1, i0))
        if i1 < speeds.size - 1:
            pairs.append((i1 + 1, i1))
    edge_v = {}
    if refine and pairs:
        ia = np.array([p[0] for p in pairs])
        ib = np.array([p[1] for p in pairs])

        def fun(v, idx):
            per, sp = axial_specs(config, v)
            return _log_mu(max_multipliers(rom, per, sp))

        root = _illinois(fun, speeds[ia], speeds[ib], _log_mu(mu[ia]), _log_mu(mu[ib]),
                         rtol=1e-7)
        edge_v = {p: r for p, r in zip(pairs, root, strict=True)}
    for i0, i1 in runs:
        lo = edge_v.get((i0 - 1, i0), speeds[i0] if i0 == 0 else 0.5 * (speeds[i0 - 1]
                                                                           + speeds[i0]))
        hi = edge_v.get((i1 + 1, i1), speeds[i1] if i1 == speeds.size - 1
                        else 0.5 * (speeds[i1] + speeds[i1 + 1]))
        step = float(np.max(np.diff(speeds[max(i0 - 1, 0):i1 + 2]), initial=0.0))
        lab = label_band(float(lo), float(hi), step, cands)
        band = {"payload_kg": float(payload), "speed_min_m_s": float(lo),
                "speed_max_m_s": float(hi), "mode": lab["mode"], "harmonic": lab["harmonic"],
                "kind": lab["kind"], "order": lab["order"], "tone": lab["tone"],
                "label": describe(lab, names),
                "resonance_hz": lab["resonance_hz"],
                "speed_resonance_m_s": lab["speed_resonance_m_s"],
                "excitation_multiple": lab["multiple"],
                "rotation_hz_min": float(lo) / lead, "rotation_hz_max": float(hi) / lead,
                "max_multiplier": float(np.max(mu[i0:i1 + 1])),
                "open_low": bool(i0 == 0), "open_high": bool(i1 == speeds.size - 1)}
        out.append(band)
    return out


def operating_envelope(config: Config, speeds_m_s: Sequence[float],
                       payloads_kg: Sequence[float], *, modes: int | None = None,
                       margin_cap: float = 1e3, refine_bands: bool = True,
                       nonlinear: bool = True, rom_builder=None) -> Envelope:
    """Operating envelope of `config`'s arm and drive over traverse speed and payload.

    Parameters
    ----------
    config : Config
        The arm and its drive (``drive.screw_lead`` [m/rev], ``drive.pole_pairs``,
        ``drive.harmonics``: the ripple spectrum).
    speeds_m_s : sequence of float
        Traverse speeds [m/s], strictly increasing, > 0.
    payloads_kg : sequence of float
        Payload masses [kg], strictly increasing, >= 0.
    modes : int, optional
        Number of modes (default ``config.model.modes``).
    margin_cap : float
        Ripple margins above this factor [-] are reported as inf.
    refine_bands : bool
        Refine the edges of the forbidden speed bands (regula falsi in v).
    nonlinear : bool
        Near a lateral resonance, use the multiple-scales primary resonance for the tip.
    rom_builder : callable, optional
        ``rom_builder(config) -> ReducedOrderModel`` replaces fcrm.rom.build_rom (used for
        hand-built models); it receives the config with payload.mass set.

    Returns
    -------
    Envelope
        ``max_multiplier``, ``margin``, ``tip_amplitude_mm`` [mm] on the (speed, payload)
        grid and the labelled ``forbidden_bands``.

    Examples
    --------
    >>> import fcrm
    >>> from fcrm.envelope import operating_envelope
    >>> env = operating_envelope(fcrm.load_config(), [0.1, 0.15], [0.05])
    >>> bands = env.forbidden_bands
    """
    speeds = _grid("--speeds", speeds_m_s, True, 1)
    payloads = _grid("--payloads", payloads_kg, False, 1)
    if not (math.isfinite(margin_cap) and margin_cap > 1):
        raise FcrmInputError(f"margin_cap: must be finite and > 1 (got {margin_cap})")
    gravity = rom_builder is None and config.gravity.active
    if rom_builder is None:
        from fcrm.rom import build_rom

        def rom_builder(c):
            return build_rom(c, modes=modes)
    den, mult = harmonic_multiples(config)
    periods, specs = axial_specs(config, speeds)
    axial = [i for i, h in enumerate(config.drive.harmonics) if h.direction == "axial"]
    names = [harmonic_label(config, i + 1) for i in range(len(config.drive.harmonics))]
    nv, nm = speeds.size, payloads.size
    mu = np.empty((nv, nm))
    margin = np.empty((nv, nm))
    lin, bound, best = (np.empty((nv, nm)) for _ in range(3))
    flag = np.zeros((nv, nm), bool)
    freqs, bands, primary = [], [], []
    for j, m in enumerate(payloads):
        cfg = config.with_overrides({"payload.mass": float(m)})
        direct = None
        if gravity:
            # about the static equilibrium: prestressed, sagged arm (fcrm.gravity)
            from fcrm.gravity.charts import primary_speed_bands
            from fcrm.gravity.sag import sag_model

            sm = sag_model(cfg, modes)
            rom, direct = sm.linear_rom(), sm.direct_axial
            primary += primary_speed_bands(sm, cfg, speeds, float(m))
        else:
            rom = rom_builder(cfg)
        freqs.append(np.asarray(rom.natural_frequencies_hz, float))
        mu[:, j] = max_multipliers(rom, periods, specs)
        margin[:, j] = ripple_margin(rom, periods, specs, mu[:, j], margin_cap)
        lin[:, j], bound[:, j], best[:, j], flag[:, j] = lateral_tip_response(
            rom, cfg, speeds, nonlinear, direct_axial=direct)
        cands = candidates(freqs[-1], mult, axial, den, config.drive.screw_lead)
        bands += _bands_for(rom, cfg, speeds, mu[:, j], m, cands, names, refine_bands)
    tip = np.where(mu > UNSTABLE, np.inf, best)
    harms = tuple({"index": i + 1, "label": names[i], "order": h.order,
                   "reference": h.reference, "direction": h.direction,
                   "acceleration_m_s2": h.acceleration, "speed_ripple": h.speed_ripple,
                   "phase_rad": h.phase, "multiple": int(mult[i]), "denominator": den}
                  for i, h in enumerate(config.drive.harmonics))
    nmax = max(len(f) for f in freqs)
    fr = np.full((nm, nmax), np.nan)
    for j, f in enumerate(freqs):
        fr[j, :len(f)] = f
    for a in (mu, margin, tip, lin, bound, flag, fr):
        a.setflags(write=False)
    return Envelope(speeds, payloads, mu, margin, tip, lin, bound, flag, fr, tuple(bands),
                    float(config.drive.screw_lead), int(config.drive.pole_pairs), harms,
                    float(margin_cap), tuple(primary))
