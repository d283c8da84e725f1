"""Figure of a mode identification (duck-typed on fcrm.measure.ModeIdentification): the PSD
(or the decay) with the fitted modal model and the identified peaks."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes


def plot_stabilisation(ident: Any, ax: Axes) -> Axes:
    """The stabilisation diagram: every pole per model order over frequency [Hz] (stable ones
    filled), the identified modes as vertical lines, over the record's spectrum (right
    axis, log scale)."""
    st = ident.details.get("stabilisation") or {}
    f = np.asarray(st.get("frequency_hz", []), dtype=float)
    order = np.asarray(st.get("order", []), dtype=float)
    stable = np.asarray(st.get("stable", []), dtype=bool)
    if f.size:
        ax.scatter(f[~stable], order[~stable], s=6, marker="x", color="0.7", lw=0.6,
                   label="pole")
        ax.scatter(f[stable], order[stable], s=10, marker="o", color="#d62728",
                   label="stable pole")
    for m in ident.modes:
        ax.axvline(m.frequency_hz, color="#1f77b4", lw=0.8, ls="--")
    ax.set_xscale("log")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("model order")
    d = ident.details
    x = d.get("signal")
    if x is not None and np.size(x) > 16:
        rate = ident.record.get("rate_hz", 1.0)
        spec = np.abs(np.fft.rfft(x - np.mean(x))) ** 2 * 2.0 / (rate * np.size(x))
        fr = np.fft.rfftfreq(np.size(x), 1.0 / rate)
    else:
        fr, spec = d.get("frequency_hz"), d.get("psd")
    if fr is not None and f.size:
        lo, hi = d.get("band_hz", (fr[1], fr[-1]))
        sel = (fr >= lo) & (fr <= hi) & (np.asarray(spec) > 0)
        if sel.any():
            ax2 = ax.twinx()
            ax2.semilogy(fr[sel], np.asarray(spec)[sel], lw=0.5, color="0.45")
            ax2.set_ylabel("PSD [(m/s²)²/Hz]")
    ax.set_title("stabilisation diagram", fontsize=9)
    ax.legend(loc="upper left", fontsize=7)
    return ax


def plot_identification(ident: Any, ax: Axes | None = None) -> Axes:
    """Draw `ident` (a ModeIdentification) on ax; returns the Axes of the fit.
    With no ax: a new figure of two axes, the fit (decay: acceleration [m/s^2] against time
    [s]; spectrum: PSD [(m/s^2)^2/Hz] against frequency [Hz]) beside the stabilisation
    diagram."""
    if ax is None:
        from fcrm.plots.style import new_figure

        _, axes = new_figure(ncols=2, width=12.0, height=4.2)
        ax, ax_st = axes[0, 0], axes[0, 1]
        plot_stabilisation(ident, ax_st)
    d = ident.details
    if ident.method == "decay":
        t, x, fit = d["time_s"], d["signal"], d["model"]
        i0 = d.get("fit_start", d["start"])
        fit = fit[i0 - d["start"]:]
        ax.plot(t, x, lw=0.6, color="0.55", label="record")
        ax.plot(t[i0:i0 + fit.size], fit, lw=0.9, color="#d62728", label="fitted modal decay")
        ax.axvline(t[i0], color="k", lw=0.8, ls=":", label="decay start")
        if fit.size:  # the tap's own spike would flatten the decay: scale to the decay
            top = 1.3 * float(np.max(np.abs(x[i0:i0 + fit.size])))
            ax.set_ylim(-top, top)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("acceleration [m/s²]")
        text = "\n".join(f"mode {m.index}: {m.frequency_hz:.3f} ± {m.frequency_sd_hz:.2g} Hz, "
                         f"ζ = {m.damping_ratio:.4f} ± {m.damping_sd:.1g}" for m in ident.modes)
        ax.text(0.98, 0.97, text, transform=ax.transAxes, ha="right", va="top", fontsize=8)
    else:
        f, p = d["frequency_hz"], d["psd"]
        top = max([m.frequency_hz for m in ident.modes] + [0.0])
        band = d.get("band_hz", (f[1], f[-1]))
        hi = min(band[1], 1.5 * top) if top > 0 else band[1]
        sel = (f >= band[0]) & (f <= hi)
        ax.semilogy(f[sel], p[sel], lw=0.5, color="0.6", label="periodogram")
        model_curve = d.get("model_psd")
        fits = [r for r in d.get("found", []) if "band_hz" in r and "theta" in r]
        for k, res in enumerate(fits):
            fb = f[(f >= res["band_hz"][0]) & (f <= res["band_hz"][1])]
            y = model_curve(res, fb) if model_curve is not None else None
            if y is not None:
                ax.semilogy(fb, y, color="#d62728", lw=1.2,
                            label="fitted modal PSD" if k == 0 else None)
        for m in ident.modes:
            ax.axvline(m.frequency_hz, color="#1f77b4", lw=0.8, ls="--")
            ax.annotate(f"{m.frequency_hz:.3f} Hz\nζ={m.damping_ratio:.4f}",
                        (m.frequency_hz, np.max(p[sel]) if sel.any() else 1.0),
                        fontsize=7, ha="left", va="top", xytext=(3, 0),
                        textcoords="offset points")
        ax.set_xscale("log")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD [(m/s²)²/Hz]")
    ax.set_title(f"{ident.record.get('format', '')}, axis {ident.record.get('axis', '')}: "
                 f"{len(ident.modes)} modes ({ident.method})", fontsize=9)
    ax.legend(loc="lower left", fontsize=8)
    return ax
