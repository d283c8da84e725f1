"""`identify_modes`: the first modes of a record (frequency, damping ratio, each with a
standard deviation) by the method fit for its type: free decay (tap) or output-only
(chirp / ambient)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from fcrm.measure._docs import doc
from fcrm.measure.record import Record, RecordError
from fcrm.measure.spectra import detect_decay

METHODS = ("auto", "decay", "spectrum", "move")
MIN_CYCLES = 4.0  # cycles of the lowest mode searched a record must hold


@dataclass(frozen=True)
class Mode:
    """One identified mode, each value with its standard deviation.

    Parameters
    ----------
    index : int
        Mode number, 1-based, ascending in frequency.
    frequency_hz : float
        Undamped natural frequency [Hz].
    frequency_sd_hz : float
        Its standard deviation [Hz].
    damping_ratio : float
        Damping ratio zeta [-].
    damping_sd : float
        Its standard deviation [-].

    Examples
    --------
    >>> from fcrm.measure import Mode
    >>> mode = Mode(1, 20.0, 1e-4, 0.01, 5e-6)  # as in ``identify_modes(record).modes``
    >>> print(f"{mode.frequency_hz:.3f} Hz, zeta = {mode.damping_ratio:.4f}")
    20.000 Hz, zeta = 0.0100
    """

    index: int
    frequency_hz: float
    frequency_sd_hz: float
    damping_ratio: float
    damping_sd: float

    def to_dict(self) -> dict:
        """Return the mode as a JSON-ready dict.

        Returns
        -------
        dict
            Keys index, frequency_hz [Hz], frequency_sd_hz [Hz], damping_ratio [-],
            damping_sd [-].

        Examples
        --------
        >>> from fcrm.measure import Mode
        >>> Mode(1, 20.0, 1e-4, 0.01, 5e-6).to_dict()["frequency_hz"]
        20.0
        """
        return {"index": self.index, "frequency_hz": self.frequency_hz,
                "frequency_sd_hz": self.frequency_sd_hz, "damping_ratio": self.damping_ratio,
                "damping_sd": self.damping_sd}


@doc.result
class ModeIdentification:
    """Modes identified from a record, with what is needed to draw the fit.

    Parameters
    ----------
    modes : tuple of Mode
        Ascending in frequency.
    method : str
        ``"decay"`` (free decay: ESPRIT + least squares) or ``"spectrum"`` (output-only:
        modal PSD fit on the full-record periodogram).
    record : dict
        The record's summary (format, samples, rate_hz, duration_s, axis, ...).
    details : dict
        Method data for plots: spectrum (frequency_hz, psd, fits) or decay (time_s, signal,
        start index, fitted poles).

    Examples
    --------
    >>> from fcrm.measure import Mode, ModeIdentification
    >>> mode = Mode(1, 20.0, 1e-4, 0.01, 5e-6)  # `identify_modes` returns one from a record
    >>> ident = ModeIdentification((mode,), "decay", {"format": "generic", "axis": "x"})
    >>> ident.method
    'decay'
    """

    modes: tuple[Mode, ...]
    method: str
    record: dict
    details: dict = field(default_factory=dict, repr=False)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """Identified natural frequencies [Hz].

        %(ex_ident)s
        >>> ident.frequencies_hz.tolist()
        [20.0]
        """
        return np.array([m.frequency_hz for m in self.modes])

    @property
    def frequency_sds_hz(self) -> np.ndarray:
        """Their standard deviations [Hz].

        %(ex_ident)s
        >>> bool(ident.frequency_sds_hz[0] == mode.frequency_sd_hz)
        True
        """
        return np.array([m.frequency_sd_hz for m in self.modes])

    @property
    def damping_ratios(self) -> np.ndarray:
        """Identified damping ratios [-].

        %(ex_ident)s
        >>> print(f"zeta = {ident.damping_ratios[0]:.2f}")
        zeta = 0.01
        """
        return np.array([m.damping_ratio for m in self.modes])

    def to_dict(self) -> dict:
        """Return the identification as a JSON-ready dict.

        Returns
        -------
        dict
            ``record`` (summary), ``method`` and ``modes`` (see `Mode.to_dict`).

        %(ex_ident)s
        >>> ident.to_dict()["method"]
        'decay'
        """
        return {"record": dict(self.record), "method": self.method,
                "modes": [m.to_dict() for m in self.modes]}

    def to_xarray(self):
        """Return the modes as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            Over dim mode: frequency_hz, frequency_sd_hz [Hz], damping_ratio, damping_sd [-].

        %(ex_ident)s
        >>> ident.to_xarray()["frequency_hz"].attrs["units"]
        'Hz'
        """
        import xarray as xr

        idx = [m.index for m in self.modes]
        data = {k: ("mode", [getattr(m, k) for m in self.modes],
                    {"units": "Hz" if "frequency" in k else "1"})
                for k in ("frequency_hz", "frequency_sd_hz", "damping_ratio", "damping_sd")}
        return xr.Dataset(data, coords={"mode": idx},
                          attrs={"method": self.method, "format": self.record.get("format", ""),
                                 "axis": self.record.get("axis", "")})

    def plot(self, ax=None):
        """Plot the PSD (or decay) with the fitted modal model and the identified peaks.

        %(plot_ax)s

        %(ex_tap)s
        >>> from fcrm.measure import identify_modes
        >>> ident = identify_modes(rec, n_modes=1)
        >>> ax = ident.plot()
        """
        from fcrm.plots.measure import plot_identification

        return plot_identification(self, ax)


def modes_found(record: Record, found: list[dict], n_modes: int | None,
                band_hz: tuple[float, float]) -> tuple[Mode, ...]:
    """The first `n_modes` (all when None) of the fitted peaks `found` as Modes numbered from 1;
    RecordError naming n_modes when fewer were identified in `band_hz` [Hz]."""
    if n_modes is not None:
        if len(found) < n_modes:
            raise RecordError(f"{record.path}: n_modes {n_modes}: only {len(found)} modes "
                              f"identified between {band_hz[0]:g} and {band_hz[1]:g} Hz",
                              "n_modes")
        found = found[:n_modes]
    return tuple(Mode(k + 1, d["frequency_hz"], d["frequency_sd_hz"], d["damping_ratio"],
                      d["damping_sd"]) for k, d in enumerate(found))


def _noise_rms(x: np.ndarray, start: int, rate_hz: float) -> float:
    """Sensor-noise rms: the quiet part before a tap, else the differenced tail (white noise
    of rms s gives differences of rms s sqrt 2; the slow decay barely contributes), whichever
    is smaller."""
    tail = x[-max(64, x.size // 10):]
    est = float(np.std(np.diff(tail)) / np.sqrt(2))
    pre = x[: max(0, start - int(0.01 * rate_hz))]
    # the part before the largest peak is quiet before a tap, not before a clipped release
    return min(float(np.std(pre)), est) if pre.size >= 64 else est


def _channels(record: Record, axis: str | None) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The channels analysed together (all, unless one is named), each with its linear trend
    (gravity, a slow drift) removed by least squares over the good samples, and the mask of
    good samples (real, unclipped)."""
    if axis is None or axis == "xyz":
        names = list(record.channels)
    else:
        record.signal(axis)  # checks the name
        names = [axis]
    mask = getattr(record, "mask", None)
    n = record.samples
    good = np.ones(n, bool) if mask is None else np.asarray(mask, bool).copy()
    y = np.array([record.channels[k] for k in names], dtype=float)
    t = np.linspace(-1.0, 1.0, n)
    basis = np.column_stack([np.ones(n), t])
    coef = np.linalg.lstsq(basis[good], y[:, good].T, rcond=None)[0]
    y = y - (basis @ coef).T
    return names, y, good


def _clipped(record: Record) -> np.ndarray:
    """Samples inside the record's clipped runs."""
    out = np.zeros(record.samples, bool)
    for b, e in getattr(record, "clipped_s", ()) or ():
        out[int(np.floor(b * record.rate_hz)):int(np.ceil(e * record.rate_hz)) + 1] = True
    return out


MIN_COMPONENT_RMS = 0.03  # principal components weaker than this (relative) are noise


def _components(y: np.ndarray, good: np.ndarray) -> np.ndarray:
    """The channels' principal components (directions of motion) whose rms is at least
    MIN_COMPONENT_RMS of the largest one, strongest first: a turned sensor's motion spread
    over two columns becomes one or two components, a channel of sensor noise none (it
    would only add noise poles)."""
    if y.shape[0] == 1:
        return y
    val, vec = np.linalg.eigh(y[:, good] @ y[:, good].T / max(int(good.sum()), 1))
    val, vec = val[::-1], vec[:, ::-1]
    keep = np.sqrt(np.maximum(val, 0.0)) >= MIN_COMPONENT_RMS * np.sqrt(max(val[0], 1e-300))
    return vec[:, keep].T @ y


def default_band(record: Record, min_frequency_hz: float | None,
                 max_frequency_hz: float | None) -> tuple[float, float]:
    """Band searched [Hz]: from MIN_CYCLES cycles over the record (the lowest mode a record
    can tell) to 0.4 x the sampling rate; RecordError naming min_frequency_hz when the record
    is too short for the band asked."""
    fs, dur = record.rate_hz, record.duration_s
    floor = MIN_CYCLES / dur
    lo = floor if min_frequency_hz is None else float(min_frequency_hz)
    hi = 0.4 * fs if max_frequency_hz is None else float(max_frequency_hz)
    if not (0 < lo < hi <= 0.5 * fs):
        raise RecordError(f"min_frequency_hz, max_frequency_hz: need 0 < {lo:g} < {hi:g} <= "
                          f"half the sampling rate {0.5 * fs:g}", "max_frequency_hz")
    if lo < floor * (1 - 1e-9):
        raise RecordError(f"{record.path}: min_frequency_hz {lo:g}: a {dur:.3g} s record holds "
                          f"{lo * dur:.2g} cycles of it; at least {MIN_CYCLES:g} are needed "
                          f"(min_frequency_hz >= {floor:.3g} Hz, or a record of >= "
                          f"{MIN_CYCLES / lo:.3g} s)", "min_frequency_hz")
    return lo, hi


@doc
def identify_modes(record: Record, *, n_modes: int | None = None, method: str = "auto",
                   axis: str | None = None, min_frequency_hz: float | None = None,
                   max_frequency_hz: float | None = None) -> ModeIdentification:
    """Identify the first modes of an accelerometer record.

    All channels are used together (a turned sensor puts one axis' motion on another column)
    unless `axis` names one; each channel's mean and linear trend (gravity) are removed.
    Poles come from covariance-driven stochastic subspace identification (SSI-cov) band by
    band (each band decimated to about 5 x its top frequency, so a low mode weak in
    acceleration stands out in its own band), kept where a stabilisation diagram shows them
    stable across model orders (frequency within 1 %, damping ratio within 10 %, mode shape
    MAC > 0.95) and physical (0 < zeta <= 0.3).

    Parameters
    ----------
    record : Record
        From `read_record` (a time record; PSD records: see docs/measure.md). Samples its
        ``mask`` marks as bridged or clipped are left out of every estimate.
    n_modes : int, optional
        Number of modes to report (the lowest ones). Default: every mode identified.
    method : {"auto", "decay", "spectrum", "move"}
        ``"decay"``: free decay after a tap or a release (stabilised SSI poles refined by a
        least-squares fit of damped sinusoids with shared poles to every channel, on the
        real samples only). ``"spectrum"``: output-only, for a chirp, ambient or move record
        (stabilised SSI-cov; SDs from the spread over four blocks of the record and over the
        stable orders). ``"auto"``: decay if a sudden onset followed by a decay is detected,
        else move if the record holds a single move, else spectrum. ``"move"``: a single move
        (a few switches of the commanded acceleration, then a quieter end): levels and the
        modes' responses from each switch, poles, switch times and acceleration jumps fitted
        together (variable projection; see `fcrm.measure.moves`).
    axis : str, optional
        One channel to analyse alone. Default: every channel together (``"xyz"`` as well).
    min_frequency_hz, max_frequency_hz : float, optional
        Band searched [Hz]. Default: 4 cycles over the record (4 / duration) to 0.4 x the
        sampling rate. A lower `min_frequency_hz` than 4 / duration is refused: the record
        cannot tell a mode with fewer cycles in it.

    Returns
    -------
    ModeIdentification
        ``.modes``: index, frequency_hz, frequency_sd_hz, damping_ratio, damping_sd;
        ``.details["stabilisation"]``: the diagram (poles per order, stable or not).

    %(ex_tap)s
    >>> from fcrm.measure import identify_modes
    >>> ident = identify_modes(rec, n_modes=1)
    >>> print(f"{ident.frequencies_hz[0]:.3f} Hz, zeta = {ident.damping_ratios[0]:.4f}")
    20.000 Hz, zeta = 0.0100
    """
    if method not in METHODS:
        raise RecordError(f"method {method!r}: must be one of {', '.join(METHODS)}", "method")
    if n_modes is not None and (int(n_modes) != n_modes or n_modes < 1):
        raise RecordError(f"n_modes {n_modes!r}: must be an integer >= 1", "n_modes")
    if record.is_psd:
        from fcrm.measure.psdfile import identify_psd_record

        return identify_psd_record(record, n_modes=n_modes, axis=axis,
                                   min_frequency_hz=min_frequency_hz,
                                   max_frequency_hz=max_frequency_hz)
    fs = record.rate_hz
    lo, hi = default_band(record, min_frequency_hz, max_frequency_hz)
    names, y, good = _channels(record, axis)
    y = _components(y, good)
    x = y[0]
    from fcrm.measure.ssi import bad_run_lengths

    bad_len = bad_run_lengths(good, _clipped(record), fs)
    det = detect_decay(np.where(good, x, 0.0), fs)
    switches = np.zeros(0, int)
    if method == "move" or (method == "auto" and not det.is_decay):
        from fcrm.measure.moves import detect_switches

        switches = detect_switches(x, good, fs, (lo, hi))[0]
    if method == "move" and switches.size == 0:
        raise RecordError(f"{record.path}: method 'move': no single move found (a few jumps "
                          f"of the acceleration, at most 8, and a quieter end after the last "
                          f"one)", "method")
    use = method if method != "auto" else (
        "decay" if det.is_decay else "move" if switches.size else "spectrum")
    if use == "decay" and not det.is_decay:
        raise RecordError(f"{record.path}: method 'decay': no tap followed by a free decay "
                          f"found (rms after/before the largest peak {det.onset_ratio:.3g}, "
                          f"end/after {det.decay_ratio:.3g}; need >= 5 and <= 1/3)", "method")
    summary = dict(record.summary(), axis=record.axis if axis is None else axis)
    summary["channels"] = names
    with np.errstate(all="ignore"):
        if use == "decay":
            from fcrm.measure.decay import identify_decay

            start = _after_clipping(record, det.start)
            found, info = identify_decay(y, good, fs, start, (lo, hi),
                                         _noise_rms(x, det.start, fs), x, bad_len)
            details = {"time_s": record.time_s, "signal": x, "start": start,
                       "fit_start": info.get("fit_start", start),
                       "model": info.get("model", np.zeros(0)),
                       "onset_ratio": det.onset_ratio, "decay_ratio": det.decay_ratio,
                       "found": found}
        elif use == "move":
            from fcrm.measure.moves import identify_move
            from fcrm.measure.spectra import periodogram

            found, info = identify_move(y, good, fs, (lo, hi), switches)
            f_p, p_p = periodogram(np.where(good, x, 0.0), fs)
            details = {"frequency_hz": f_p, "psd": p_p, "found": found,
                       "switch_s": info["switch_samples"] / fs, "move_bands": info["move_bands"]}
        else:
            from fcrm.measure.outputonly import identify_output_only

            found, info = identify_output_only(y, bad_len, fs, (lo, hi), x)
            details = {"frequency_hz": info["frequency_hz"], "psd": info["psd"],
                       "found": found, "model_psd": info["model_psd"]}
    from fcrm.measure.ssi import stabilisation_data

    details["stabilisation"] = stabilisation_data(info["bands"])
    modes = modes_found(record, found, n_modes, (lo, hi))
    details["band_hz"] = (lo, hi)
    return ModeIdentification(modes, use, summary, details)


def _after_clipping(record: Record, start: int) -> int:
    """The decay's first sample after any clipped run that begins before it or within 0.5 s
    after it (a hand release starts clipped: the clipped part is no free decay)."""
    fs = record.rate_hz
    for b, e in getattr(record, "clipped_s", ()) or ():
        if b * fs <= start + 0.5 * fs:
            start = max(start, int(np.ceil(e * fs)) + 1)
    return min(start, record.samples - 1)
