"""Covariance-driven stochastic subspace identification (SSI-cov) with a stabilisation
diagram, band by band, on all channels of a record together.

Each band [f_a, f_b) is processed at a rate of about 5 f_b (polyphase low-pass decimation):
the modes above it are filtered out, so a mode ten times weaker than the next one in
acceleration still dominates its own band, and the block Hankel matrix spans a few periods of
f_a with a few tens of block rows. Output covariances R_k = E[y(t + k) y(t)^T] are estimated
from pairs of real samples only (a mask leaves bridged gap samples and clipped ones out), so
bus stalls do not corrupt them. For a free decay the same covariances hold exactly
R_k = C A^k G, so the method serves decays as well (their poles then seed a least-squares
fit). Poles are computed for model orders 2, 4, ..., n_max; a pole is stable when the next
lower order has one within 1 % in frequency, 10 % (or 0.001) in damping ratio and, for
several channels, a modal assurance criterion (MAC) above 0.95. Clusters of stable poles
that persist over 40 % of the orders are the modes (frequency and damping ratio: the
cluster's median; their spread across orders is a part of the uncertainty).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.fft import irfft, next_fast_len, rfft
from scipy.signal import firwin, resample_poly

MAX_ZETA = 0.3  # a pole more damped than this is not taken for a structural mode
BAND_RATIO = 4.0  # f_b / f_a of one band
OVERSAMPLE = 5.0  # decimated rate / f_b
TOL_F, TOL_ZETA, MIN_MAC = 0.01, 0.10, 0.95
TOL_ZETA_ABS = 0.001  # lightly damped modes: damping ratios scatter by this much
CLUSTER_GAP = 0.015  # stable poles further apart than this (relative) are different modes
MAX_ORDER = 40
BRIDGE_PERIODS = 0.25
MAX_COLUMNS = 12_000  # Hankel columns (windows) used for a decay
MIN_PERSISTENCE = 0.4  # a mode's stable poles span at least this fraction of the orders


@dataclass(frozen=True)
class Band:
    """One processing band: [lo_hz, hi_hz) searched at rate_hz = full rate / q."""

    lo_hz: float
    hi_hz: float
    q: int
    rate_hz: float


def band_plan(lo_hz: float, hi_hz: float, rate_hz: float) -> list[Band]:
    """Bands of ratio BAND_RATIO from hi_hz down to lo_hz [Hz], ascending, each with its
    decimation factor (rate about OVERSAMPLE x its top frequency)."""
    out = []
    fb = hi_hz
    while fb > lo_hz * (1 + 1e-9):
        fa = max(lo_hz, fb / BAND_RATIO)
        if fa > lo_hz and fa < lo_hz * 1.5:  # no sliver band at the bottom
            fa = lo_hz
        q = max(1, int(rate_hz / (OVERSAMPLE * fb) + 1e-9))
        out.append(Band(fa, fb, q, rate_hz / q))
        fb = fa
    return out[::-1]


FIR_HALF = 5  # decimation filter half-length [decimated samples]


def decimate(y: np.ndarray, good: np.ndarray, q: int) -> tuple[np.ndarray, np.ndarray]:
    """Low-pass (Kaiser-windowed FIR, cut-off 0.8 x the new Nyquist frequency) and keep every
    q-th sample of y (channels, samples); a decimated sample is good when no bad input sample
    lies within +-q of it and it is clear of the filter's edge transients."""
    if q == 1:
        return y, good.copy()
    taps = firwin(2 * FIR_HALF * q + 1, 0.8 / q, window=("kaiser", 5.0))
    yd = resample_poly(y, 1, q, axis=-1, window=taps)
    bad = np.convolve((~good).astype(float), np.ones(2 * q + 1), mode="same") > 0.5
    gd = ~bad[::q][: yd.shape[-1]]
    gd[:FIR_HALF] = False
    gd[-FIR_HALF:] = False
    return yd, gd


def bad_run_lengths(good: np.ndarray, clipped: np.ndarray, rate_hz: float) -> np.ndarray:
    """Per sample: 0 where good, inf where clipped, else the length [s] of the bridged run
    (a gap in the time stamps, interpolated) it belongs to."""
    out = np.zeros(good.size)
    bad = ~good
    if not bad.any():
        return out
    edges = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(np.int8), [0]])))
    for b, e in zip(edges[::2], edges[1::2], strict=True):
        out[b:e] = np.inf if clipped[b:e].any() else (e - b + 1) / rate_hz
    return out


def masked_covariances(y: np.ndarray, good: np.ndarray, lags: int) -> tuple[np.ndarray, float]:
    """R_k[a, b] = mean over good pairs of y_a(t + k) y_b(t), k = 0..lags; (lags + 1, l, l),
    and the number of good samples."""
    n = y.shape[-1]
    nfft = next_fast_len(n + lags + 1, real=True)
    g = good.astype(float)
    yf = rfft(y * g, nfft, axis=-1)
    gf = rfft(g, nfft)
    r = irfft(yf[:, None, :] * np.conj(yf[None, :, :]), nfft, axis=-1)[..., : lags + 1]
    cnt = irfft(gf * np.conj(gf), nfft)[: lags + 1]
    r = r / np.maximum(np.round(cnt), 1.0)
    return np.moveaxis(r, -1, 0), float(g.sum())


def _hankel(r: np.ndarray, rows: int) -> np.ndarray:
    idx = np.add.outer(np.arange(rows), np.arange(rows)) + 1
    l = r.shape[1]
    return r[idx].transpose(0, 2, 1, 3).reshape(rows * l, rows * l)


def poles_at_orders(u: np.ndarray, sv: np.ndarray, l: int, rate_hz: float, orders
                    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(frequency [Hz], damping ratio, mode shapes (l, poles)) per model order, from the
    left singular vectors u and values sv of the block Hankel matrix (l channels)."""
    out = []
    for n in orders:
        obs = u[:, :n] * np.sqrt(sv[:n])
        a = np.linalg.lstsq(obs[:-l], obs[l:], rcond=None)[0]
        z, psi = np.linalg.eig(a)
        keep = (z.imag > 1e-9) & (np.abs(z) > 1e-9) & (np.abs(z) < 1.0)
        z, psi = z[keep], psi[:, keep]
        s = np.log(z) * rate_hz
        w = np.abs(s)
        out.append((w / (2 * np.pi), -s.real / w, obs[:l] @ psi))
    return out


def _mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC between the columns of a (l, m) and b (l, k): (m, k)."""
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / np.maximum(den, 1e-300)


@dataclass
class BandResult:
    """Stabilisation data of one band: every pole (order, frequency [Hz], damping ratio,
    stable) in the band and the clusters found (modes)."""

    band: Band
    order: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    stable: np.ndarray
    modes: list[dict] = field(default_factory=list)


def _robust_sd(v: np.ndarray) -> float:
    """1.4826 x the median absolute deviation: the SD of the stable poles' scatter, not
    pulled by the odd pole a loose tolerance let in."""
    return float(1.4826 * np.median(np.abs(v - np.median(v))))


def stabilise(per_order, orders, band: Band, l: int) -> BandResult:
    """Stable poles across consecutive orders and their clusters (the modes of the band)."""
    rows_o, rows_f, rows_z, rows_s, shapes = [], [], [], [], []
    prev = None
    for n, (f, z, phi) in zip(orders, per_order, strict=True):
        inb = (f >= band.lo_hz) & (f < band.hi_hz) & (z > 0) & (z <= MAX_ZETA)
        stable = np.zeros(f.size, bool)
        if prev is not None and prev[0].size and f.size:
            pf, pz, pphi = prev
            df = np.abs(f[:, None] / pf[None, :] - 1)
            dz = np.abs(z[:, None] - pz[None, :])
            # heavily damped poles scatter more: tolerances grow with zeta (0.1 zeta in f)
            tol_f = np.maximum(TOL_F, 0.1 * z)[:, None]
            ok = (df < tol_f) & (dz < np.maximum(TOL_ZETA * z, TOL_ZETA_ABS)[:, None])
            if l > 1:
                ok &= _mac(phi, pphi) > MIN_MAC
            stable = ok.any(axis=1)
        prev = (f, z, phi)
        rows_o.append(np.full(inb.sum(), n))
        rows_f.append(f[inb])
        rows_z.append(z[inb])
        rows_s.append(stable[inb] & inb[inb])
        shapes.append(phi[:, inb])
    res = BandResult(band, np.concatenate(rows_o), np.concatenate(rows_f),
                     np.concatenate(rows_z), np.concatenate(rows_s))
    sel = np.flatnonzero(res.stable)
    if sel.size == 0:
        return res
    sel = sel[np.argsort(res.frequency_hz[sel])]
    fs = res.frequency_hz[sel]
    cuts = np.flatnonzero(np.diff(fs) / fs[:-1] > CLUSTER_GAP) + 1
    need = max(3, int(np.ceil(MIN_PERSISTENCE * len(orders))))
    phis = np.concatenate(shapes, axis=1)
    for grp in np.split(sel, cuts):
        if np.unique(res.order[grp]).size < need:
            continue
        f, z = res.frequency_hz[grp], res.damping_ratio[grp]
        fm, zm = float(np.median(f)), float(np.median(z))
        best = grp[np.argmin(np.abs(f / fm - 1) + np.abs(z / zm - 1))]
        res.modes.append({"frequency_hz": fm, "damping_ratio": zm,
                          "frequency_spread_hz": _robust_sd(f),
                          "damping_spread": _robust_sd(z),
                          "orders": int(np.unique(res.order[grp]).size),
                          "order": int(res.order[best]), "shape": phis[:, best],
                          "band_hz": (band.lo_hz, band.hi_hz)})
    return res


def _data_hankel_basis(yd: np.ndarray, gd: np.ndarray, rows: int
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Left singular vectors and values of the block Hankel matrix of the samples themselves
    (a free decay: y(t) = C A^t x0 exactly), columns = windows of `rows` good samples."""
    l, n = yd.shape
    c = np.concatenate([[0], np.cumsum(~gd)])
    ok = (c[rows:] - c[:-rows]) == 0  # windows without a bad sample
    cols = np.flatnonzero(ok[: n - rows + 1])
    if cols.size > MAX_COLUMNS:  # the poles only seed a fit: a subset of windows will do
        cols = cols[:: int(np.ceil(cols.size / MAX_COLUMNS))]
    win = sliding_window_view(yd, rows, axis=-1)[:, cols]  # (l, K, rows)
    m = win.transpose(2, 0, 1).reshape(rows * l, -1)
    val, vec = np.linalg.eigh(m @ m.T)
    return vec[:, ::-1], np.sqrt(np.maximum(val[::-1], 0.0))


def ssi_band(y: np.ndarray, good: np.ndarray, band: Band, blocks: int = 0,
             decay: bool = False) -> BandResult | None:
    """SSI-cov stabilisation on one band of y (channels, samples at the full rate) with the
    good-sample mask (bool), or the length [s] of the bad run each sample belongs to (0: a
    good sample, inf: clipped; a bridged gap shorter than BRIDGE_PERIODS of the band's
    highest frequency is interpolated accurately enough to count as good there); `blocks`
    > 1 adds each mode's frequency and damping ratio estimated on that many consecutive
    blocks of the record ("block_frequency_hz", "block_damping").
    `decay`: the Hankel matrix of the samples themselves (a free decay, whose covariances
    over a finite record are biased by its truncation) instead of their covariances."""
    if good.dtype != bool:  # bad-run lengths [s]: bridges short for this band count as good
        good = good < BRIDGE_PERIODS / band.hi_hz
    yd, gd = decimate(y, good, band.q)
    l = yd.shape[0]
    n_good = int(gd.sum())
    # 2 periods of the band's lowest frequency, and room for the highest model order
    rows = int(max(np.ceil(2.0 * band.rate_hz / band.lo_hz), np.ceil((MAX_ORDER + 8) / l)))
    rows = int(min(rows, max(6, n_good // 5), 240 // l + 8))
    if rows < 4 or n_good < 5 * rows:
        return None
    if decay:
        u, sv = _data_hankel_basis(yd, gd, rows)
    else:
        u, sv, _ = np.linalg.svd(_hankel(masked_covariances(yd, gd, 2 * rows)[0], rows))
    orders = list(range(2, int(min(MAX_ORDER, rows * l - l)) + 1, 2))
    if len(orders) < 3:
        return None
    res = stabilise(poles_at_orders(u, sv, l, band.rate_hz, orders), orders, band, l)
    if blocks > 1 and res.modes:
        edges = np.linspace(0, yd.shape[-1], blocks + 1).astype(int)
        for m in res.modes:
            m["block_frequency_hz"], m["block_damping"] = [], []
        for b0, b1 in zip(edges[:-1], edges[1:], strict=True):
            if gd[b0:b1].sum() < 8 * rows:
                continue
            rb, _ = masked_covariances(yd[:, b0:b1], gd[b0:b1], 2 * rows)
            ub, sb, _ = np.linalg.svd(_hankel(rb, rows))
            for m in res.modes:
                f, z, phi = poles_at_orders(ub, sb, l, band.rate_hz, [m["order"]])[0]
                if f.size == 0:
                    continue
                score = np.abs(f / m["frequency_hz"] - 1)
                if l > 1:
                    score = score + 0.1 * (1 - _mac(phi, m["shape"][:, None])[:, 0])
                j = int(np.argmin(score))
                if abs(f[j] / m["frequency_hz"] - 1) < 0.1 and 0 < z[j] <= MAX_ZETA:
                    m["block_frequency_hz"].append(float(f[j]))
                    m["block_damping"].append(float(z[j]))
    return res


def merge_modes(results: list[BandResult]) -> list[dict]:
    """The modes of every band, ascending in frequency; of two within CLUSTER_GAP (a mode on
    a band edge found by both bands), the one stable over more orders."""
    modes = sorted((m for r in results for m in r.modes), key=lambda m: m["frequency_hz"])
    out: list[dict] = []
    for m in modes:
        if out and m["frequency_hz"] / out[-1]["frequency_hz"] - 1 < 2 * CLUSTER_GAP:
            if m["orders"] > out[-1]["orders"]:
                out[-1] = m
            continue
        out.append(m)
    return out


def stabilisation_data(results: list[BandResult]) -> dict:
    """The diagram's data as JSON-ready lists: order, frequency_hz, damping_ratio, stable."""
    keys = ("order", "frequency_hz", "damping_ratio", "stable")
    if not results:
        return {k: [] for k in keys} | {"bands_hz": []}
    return {k: np.concatenate([getattr(r, k) for r in results]).tolist() for k in keys} | {
        "bands_hz": [[r.band.lo_hz, r.band.hi_hz, r.band.rate_hz] for r in results]}
