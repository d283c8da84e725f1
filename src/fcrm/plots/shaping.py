"""Figures of fcrm.shaping (duck-typed on ShaperDesign): residual vibration against frequency
and against payload."""

from __future__ import annotations

import numpy as np


def _axes(ax):
    from fcrm.plots._axes import axes

    return axes(ax, width=7.5, height=4.5)


def plot_design(design, ax=None):
    """V(f) of every candidate at mode 1's damping; modes that matter marked (vertical
    lines, a payload range shaded), the tolerance dashed. Returns the Axes."""
    ax = _axes(ax)
    ds = design.to_xarray()
    f = ds["frequency_hz"].values
    for name, c in zip(ds["candidate"].values, design.candidates, strict=True):
        lw = 2.0 if c is design.recommended else 1.0
        ax.plot(f, 100 * ds["vibration"].sel(candidate=name).values, lw=lw,
                label=f"{name} ({1e3 * c.shaper.duration_s:.0f} ms)")
    fr = np.array([s.frequencies_hz for s in design.modes])
    for k in np.flatnonzero(design.matters):
        lo, hi = fr[:, k].min(), fr[:, k].max()
        if hi > lo:
            ax.axvspan(lo, hi, color="0.85", zorder=0)
        ax.axvline(fr[0, k], color="k", lw=0.6, ls=":")
        ax.text(fr[0, k], 102, f"mode {k + 1}", rotation=90, va="top", fontsize=7)
    ax.axhline(100 * design.tolerance, color="r", ls="--", lw=0.8, label="tolerance")
    ax.set_ylim(0, 105)
    ax.set_xlim(f[0], f[-1])
    ax.set_xlabel("mode frequency [Hz]")
    ax.set_ylabel("residual vibration V [%]")
    ax.legend(fontsize=7, loc="upper right")
    return ax


def plot_payload(design, ax=None):
    """Worst residual vibration over the modes that matter against payload [kg] for the
    robust shaper, the schedule and every candidate. Returns the Axes."""
    ax = _axes(ax)
    pay = np.array([s.payload_kg for s in design.modes])
    idx = np.flatnonzero(design.matters)

    def worst(shaper):
        return [100 * max(float(shaper.vibration(s.frequencies_hz[k], s.damping[k]))
                          for k in idx) for s in design.modes]

    for c in design.candidates:
        ax.plot(pay, worst(c.shaper), lw=0.8, label=c.shaper.label())
    if design.robust is not None:
        ax.plot(pay, worst(design.robust.shaper), "k-", lw=2, label="robust (recommended)")
    if design.payload_schedule:
        sched = [100 * max(float(c.shaper.vibration(s.frequencies_hz[k], s.damping[k]))
                           for k in idx) for s, (_, c) in zip(design.modes,
                                                              design.payload_schedule,
                                                              strict=True)]
        ax.plot(pay, sched, "ko--", ms=3, label="schedule")
    ax.axhline(100 * design.tolerance, color="r", ls="--", lw=0.8)
    ax.set_xlabel("payload [kg]")
    ax.set_ylabel("worst residual vibration V [%]")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=7)
    return ax


def plot_spectrum_shapers(frequency_hz, psd, shapers, ax=None, damping_ratios=(0.075, 0.1, 0.15)):
    """The scored PSD (left axis, normalised to its peak) and each shaper's residual vibration
    V(f) (right axis, largest over the test damping ratios); shapers: [(Shaper, highlight)] or
    [(Shaper, highlight, label)]. Returns the Axes."""
    ax = _axes(ax)
    f = np.asarray(frequency_hz, float)
    p = np.asarray(psd, float)
    peak = float(p.max()) if p.size and p.max() > 0 else 1.0
    ax.fill_between(f, p / peak, color="0.8", label="measured PSD (scored)")
    ax.plot(f, p / peak, color="0.4", lw=0.8)
    ax.axhline(1.0 / 20.0, color="0.5", ls=":", lw=0.8, label="PSD max / 20")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("PSD / max [-]")
    ax.set_ylim(0, 1.05)
    ax2 = ax.twinx()
    fd = np.linspace(f[0], f[-1], 800)
    for item in shapers:
        sh, hi = item[0], item[1]
        label = item[2] if len(item) > 2 else sh.label()
        v = np.max([sh.vibration(fd, z) for z in damping_ratios], axis=0)
        ax2.plot(fd, 100 * v, lw=2.0 if hi else 0.9, label=label)
    ax2.set_ylabel("residual vibration V [%]")
    ax2.set_ylim(0, 105)
    ax.set_xlim(f[0], f[-1])
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax2.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper right")
    return ax
