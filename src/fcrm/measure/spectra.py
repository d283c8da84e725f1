"""Spectra of records: Welch PSD (options or Klipper's preset), full-record periodogram, and
free-decay (tap test) detection."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import signal as sps

from fcrm.measure._docs import doc
from fcrm.measure.record import Record, RecordError


@doc
@dataclass(frozen=True, eq=False)
class Spectrum:
    """One-sided power spectral density of a record channel.

    Parameters
    ----------
    frequency_hz : ndarray
        Bin frequencies [Hz].
    psd : ndarray
        PSD [(m/s^2)^2/Hz].
    axis : str
        Channel (``"xyz"``: the sum over the axes, as Klipper).
    settings : dict
        Window, segment length [samples], overlap [samples], rate [Hz], segments averaged.

    %(ex_sine)s
    >>> print(f"peak at {spec.frequency_hz[np.argmax(spec.psd)]:.1f} Hz")
    peak at 20.0 Hz
    """

    frequency_hz: np.ndarray
    psd: np.ndarray
    axis: str
    settings: dict = field(default_factory=dict)

    @property
    def resolution_hz(self) -> float:
        """Bin spacing [Hz].

        %(ex_sine)s
        >>> print(f"{spec.resolution_hz:.2f} Hz")
        1.00 Hz
        """
        return float(self.frequency_hz[1] - self.frequency_hz[0])

    def to_dict(self) -> dict:
        """Return the spectrum as a JSON-ready dict.

        Returns
        -------
        dict
            Keys frequency_hz [Hz], psd_m2_s4_hz [(m/s^2)^2/Hz], axis, settings.

        %(ex_sine)s
        >>> sorted(spec.to_dict())
        ['axis', 'frequency_hz', 'psd_m2_s4_hz', 'settings']
        """
        return {"frequency_hz": self.frequency_hz.tolist(), "psd_m2_s4_hz": self.psd.tolist(),
                "axis": self.axis, "settings": dict(self.settings)}

    def to_xarray(self):
        """Return the PSD as an xarray DataArray over dim frequency_hz, units as attrs.

        Returns
        -------
        xarray.DataArray
            PSD [(m/s^2)^2/Hz] over frequency_hz [Hz].

        %(ex_sine)s
        >>> spec.to_xarray().attrs["units"]
        '(m/s^2)^2/Hz'
        """
        import xarray as xr

        return xr.DataArray(self.psd, dims=["frequency_hz"],
                            coords={"frequency_hz": ("frequency_hz", self.frequency_hz,
                                                     {"units": "Hz"})},
                            name="psd", attrs={"units": "(m/s^2)^2/Hz", "axis": self.axis,
                                               **{k: str(v) for k, v in self.settings.items()}})

    def plot(self, ax=None):
        """Plot the PSD on a log scale over frequency [Hz].

        %(plot_ax)s

        %(ex_sine)s
        >>> ax = spec.plot()
        """
        if ax is None:
            from fcrm.plots.style import new_figure

            _, ax = new_figure()
        ax.semilogy(self.frequency_hz, self.psd, lw=1.0, label=f"PSD {self.axis}")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD [(m/s²)²/Hz]")
        return ax


def klipper_segment(rate_hz: float) -> int:
    """Klipper's Welch segment: the next power of two >= 0.5 s of samples [samples]."""
    return 1 << int(rate_hz * 0.5 - 1).bit_length()


def _welch_one(x: np.ndarray, fs: float, window: np.ndarray, noverlap: int
               ) -> tuple[np.ndarray, np.ndarray, int]:
    """Welch's average of one-sided periodograms of mean-removed, windowed segments."""
    n = window.size
    step = n - noverlap
    count = (x.size - noverlap) // step
    idx = np.arange(n)[None, :] + step * np.arange(count)[:, None]
    seg = x[idx]
    seg = window * (seg - seg.mean(axis=1, keepdims=True))
    spec = np.abs(np.fft.rfft(seg, axis=1)) ** 2 / (fs * np.sum(window**2))
    spec[:, 1:] *= 2.0
    if n % 2 == 0:
        spec[:, -1] /= 2.0  # the unpaired Nyquist bin
    return np.fft.rfftfreq(n, 1.0 / fs), spec.mean(axis=0), count


@doc
def welch_psd(record: Record, *, axis: str | None = None, klipper: bool = False,
              window: str = "hann", segment_s: float | None = None,
              overlap: float = 0.5) -> Spectrum:
    """Welch PSD of a record channel (mean removed per segment, one-sided, density).

    Parameters
    ----------
    record : Record
        A time record.
    axis : str, optional
        Channel; ``"xyz"`` sums the PSDs of all axes. Default: ``record.axis``.
    klipper : bool
        Klipper's settings: Kaiser window beta = 6 (symmetric), segments of the next power of
        two >= 0.5 s of samples, 50 % overlap, rate N / (t_last - t_first) as Klipper computes
        it; ``window``, ``segment_s`` and ``overlap`` are then ignored.
    window : str
        Name of a scipy.signal window (``"hann"``, ``"kaiser:6"`` for a Kaiser beta).
    segment_s : float, optional
        Segment length [s]. Default: the Klipper length (0.5 s rounded up to 2^k samples).
    overlap : float
        Segment overlap as a fraction in [0, 1).

    Returns
    -------
    Spectrum
        PSD in (m/s^2)^2/Hz.

    %(ex_sine)s
    >>> df = spec.resolution_hz  # Parseval: the PSD integrates to the variance, 0.5 (m/s^2)^2
    >>> print(f"{spec.psd.sum() * df:.3f} (m/s^2)^2")
    0.500 (m/s^2)^2
    """
    if record.is_psd:
        raise RecordError(f"{record.path}: already a PSD record")
    axis = record.axis if axis is None else axis
    names = list(record.channels) if axis == "xyz" else [axis]
    for nm in names:
        if nm not in record.channels:
            raise RecordError(f"{record.path}: axis {axis!r} not in the record", "axis")
    n_rec = record.samples
    if klipper:
        # Klipper: SAMPLING_FREQ = N / (t[-1] - t[0])
        fs = n_rec / ((n_rec - 1) / record.rate_hz)
        nper = klipper_segment(fs)
        win = np.kaiser(nper, 6.0)
        nover = nper // 2
        wname = "kaiser(6), symmetric"
    else:
        fs = record.rate_hz
        if not 0.0 <= overlap < 1.0:
            raise RecordError(f"overlap {overlap!r}: must be in [0, 1)", "overlap")
        nper = klipper_segment(fs) if segment_s is None else int(round(segment_s * fs))
        if nper < 8:
            raise RecordError(f"segment_s {segment_s!r}: fewer than 8 samples", "segment_s")
        name, _, beta = window.partition(":")
        try:
            win = sps.get_window((name, float(beta)) if beta else name, nper, fftbins=True)
        except (ValueError, TypeError):
            raise RecordError(f"window {window!r}: not a scipy.signal window", "window") from None
        nover = int(round(overlap * nper))
        wname = window
    if n_rec <= nper:
        raise RecordError(f"{record.path}: {n_rec} samples, fewer than one segment of {nper}",
                          "segment_s")
    total = None
    for nm in names:
        v = record.channels[nm]
        f, p, count = _welch_one(v, fs, win, nover)
        total = p if total is None else total + p
    return Spectrum(f, total, axis, {"window": wname, "segment_samples": nper,
                                     "overlap_samples": nover, "rate_hz": fs,
                                     "segments": count, "preset": "klipper" if klipper else ""})


def periodogram(x: np.ndarray, rate_hz: float) -> tuple[np.ndarray, np.ndarray]:
    """Compute the one-sided periodogram of the whole mean-removed record.

    Rectangular window: the resolution is 1 / duration, not a Welch bin.

    Parameters
    ----------
    x : numpy.ndarray
        Samples in a unit u (m/s^2 for accelerations).
    rate_hz : float
        Sampling rate [Hz].

    Returns
    -------
    frequency : numpy.ndarray
        Bin frequencies [Hz], 0 to rate_hz / 2.
    psd : numpy.ndarray
        One-sided PSD [u^2/Hz].

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.measure import periodogram
    >>> t = np.arange(0.0, 4.0, 1e-3)
    >>> f, p = periodogram(np.sin(2 * np.pi * 20.0 * t), 1000.0)
    >>> print(f"resolution {f[1]:.2f} Hz, peak at {f[np.argmax(p)]:.2f} Hz")
    resolution 0.25 Hz, peak at 20.00 Hz
    """
    x = x - x.mean()
    p = np.abs(np.fft.rfft(x)) ** 2 * (2.0 / (rate_hz * x.size))
    p[0] /= 2.0
    return np.fft.rfftfreq(x.size, 1.0 / rate_hz), p


@dataclass(frozen=True)
class DecayDetection:
    """Free-decay (tap) detection: start sample of the decay, RMS ratios behind the verdict."""

    is_decay: bool
    start: int
    onset_ratio: float  # RMS just after the tap / RMS before it
    decay_ratio: float  # RMS at the end / RMS just after the tap


def detect_decay(x: np.ndarray, rate_hz: float) -> DecayDetection:
    """Detect a tap followed by a free decay.

    A tap is a sudden onset (window RMS after the largest peak >= 5x the RMS before it, or no
    quiet part before it) and a decay (the last tenth of the record below a third of the RMS
    right after the tap).

    Parameters
    ----------
    x : numpy.ndarray
        Acceleration samples [m/s^2] (any unit: only ratios are used).
    rate_hz : float
        Sampling rate [Hz].

    Returns
    -------
    DecayDetection
        ``is_decay``, ``start`` (sample where the free decay starts), ``onset_ratio`` and
        ``decay_ratio`` [-].

    Examples
    --------
    >>> import numpy as np
    >>> from fcrm.measure import detect_decay
    >>> t = np.arange(0.0, 3.0, 1e-3)
    >>> tap = np.exp(-2.0 * (t - 0.5)) * np.sin(2 * np.pi * 20.0 * (t - 0.5))
    >>> noise = 1e-3 * np.random.default_rng(0).standard_normal(t.size)
    >>> detect_decay(np.where(t > 0.5, tap, 0.0) + noise, 1000.0).is_decay
    True
    """
    x = x - np.median(x)
    k = int(np.argmax(np.abs(x)))
    w = max(8, int(0.1 * rate_hz))
    after = float(np.sqrt(np.mean(x[k:k + w] ** 2)))
    pre = x[max(0, k - 2 * w):max(0, k - 4)]
    before = float(np.sqrt(np.mean(pre**2))) if pre.size >= 8 else 0.0
    tail = x[-max(w, x.size // 10):]
    end = float(np.sqrt(np.mean(tail**2)))
    onset = after / before if before > 0 else np.inf
    decay = end / after if after > 0 else 1.0
    # the tap itself lasts ~1 ms: the free decay starts a few samples after the peak
    start = k + max(2, int(0.002 * rate_hz))
    return DecayDetection(bool(onset >= 5.0 and decay <= 1 / 3 and k < 0.5 * x.size),
                          start, float(onset), float(decay))
