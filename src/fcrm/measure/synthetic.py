"""Synthetic accelerometer records of a configured arm, for tests, docs and trying the
identification: a lateral base chirp (Klipper's resonance test), white-noise (ambient) base
excitation, or a tip tap.

The response is a linear superposition of the arm's modes (fcrm.modal: frequencies, tip
value phi_k(L) and participation Gamma_k = int rho A phi_k dx + m_t phi_k(L)), computed
independently of the identifier: the chirp through each mode's exactly discretised transfer
function (first-order hold, poles mapped exactly z = exp(s dt)), the tap in closed form.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal as sps

from fcrm.config import Config
from fcrm.measure.record import G0


@dataclass(frozen=True, eq=False)
class SyntheticRecord:
    """A synthetic record: time [s] (with offset), accelerations x, y, z [m/s^2] (gravity on
    z), and the truth: undamped natural frequencies [Hz] and damping ratios per mode."""

    time_s: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray

    def write_klipper(self, path: str | Path) -> Path:
        """Write as Klipper's raw accelerometer CSV (``#time,accel_x,accel_y,accel_z``,
        mm/s^2, six decimals as Klipper prints them)."""
        path = Path(path)
        data = np.column_stack([self.time_s, 1e3 * self.x, 1e3 * self.y, 1e3 * self.z])
        _write(path, "#time,accel_x,accel_y,accel_z", data, "%.6f")
        return path

    def write_generic(self, path: str | Path, units: str = "g") -> Path:
        """Write a generic CSV ``t,acc`` with the x acceleration in ``units`` (m/s2, mm/s2, g)."""
        scale = {"m/s2": 1.0, "mm/s2": 1e3, "g": 1 / G0}[units]
        path = Path(path)
        _write(path, "t,acc", np.column_stack([self.time_s, scale * self.x]), "%.9g")
        return path


def _write(path: Path, header: str, data: np.ndarray, fmt: str) -> None:
    """CSV writer: one %-format over all rows at once (np.savetxt loops in Python per row)."""
    row = ",".join([fmt] * data.shape[1]) + "\n"
    path.write_text(header + "\n" + (row * data.shape[0]) % tuple(data.ravel().tolist()))


def arm_modes(config: Config, modes: int = 8) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Natural frequencies [Hz], tip values phi_k(L) [kg^-1/2] and base participations
    Gamma_k [kg^1/2] of the configured arm's first `modes` modes."""
    from fcrm.modal import modal_analysis
    from fcrm.quadrature import composite_gauss

    res = modal_analysis(config, modes)
    L = config.beam.length
    x, w = composite_gauss(L, panels=max(8, 2 * modes), order=16)
    tip = res.shapes(np.array([L]))[:, 0]
    gamma = config.beam.mass_per_length * (res.shapes(x) * w).sum(axis=1) \
        + config.payload.mass * tip
    return res.frequencies_hz, tip, gamma


def _ratios(damping, n: int) -> np.ndarray:
    z = np.broadcast_to(np.asarray(damping, dtype=float), (n,)) if np.ndim(damping) == 0 \
        else np.asarray(list(damping) + [damping[-1]] * (n - len(damping)), dtype=float)[:n]
    return np.array(z, dtype=float)


def _sensor(rng, n: int, noise_g: float, gravity_axis: str):
    sigma = noise_g * G0
    noise = {a: sigma * rng.standard_normal(n) for a in "xyz"}
    noise[gravity_axis] = noise[gravity_axis] + G0
    return noise


def chirp_record(config: Config, *, damping=0.01, f_start_hz: float = 1.0,
                 f_stop_hz: float = 150.0, sweep_hz_per_s: float = 1.0,
                 accel_per_hz: float = 0.06, rate_hz: float = 3200.0, noise_g: float = 0.005,
                 tail_s: float = 1.0, time_offset_s: float = 1234.5678, modes: int = 8,
                 seed: int = 0) -> SyntheticRecord:
    """Tip acceleration of the arm under a lateral (x) base chirp.

    Parameters
    ----------
    config : Config
        The arm.
    damping : float or sequence of float
        Modal damping ratios [-] (the last value repeats).
    f_start_hz, f_stop_hz, sweep_hz_per_s : float
        Linear chirp from f_start to f_stop [Hz] at a sweep rate [Hz/s].
    accel_per_hz : float
        Base acceleration amplitude per Hz of the instantaneous frequency [m/s^2/Hz]
        (Klipper's default 60 mm/s^2 per Hz).
    rate_hz : float
        Sampling rate [Hz].
    noise_g : float
        Sensor noise, rms per axis [g].
    tail_s : float
        Recording time after the chirp ends [s].
    time_offset_s : float
        Time stamp of the first sample [s].
    modes : int
        Modes superposed.
    seed : int
        Noise seed.

    Returns
    -------
    SyntheticRecord
        Absolute tip acceleration on x, noise on y, gravity + noise on z.
    """
    f, tip, gamma = arm_modes(config, modes)
    zeta = _ratios(damping, modes)
    dt = 1.0 / rate_hz
    t_sweep = (f_stop_hz - f_start_hz) / sweep_hz_per_s
    t = np.arange(int(round((t_sweep + tail_s) * rate_hz))) * dt
    inst = np.where(t < t_sweep, f_start_hz + sweep_hz_per_s * t, 0.0)
    phase = 2 * np.pi * (f_start_hz * t + 0.5 * sweep_hz_per_s * t**2)
    base = np.where(t < t_sweep, accel_per_hz * inst * np.sin(phase), 0.0)
    y = base_response(f, tip * gamma, zeta, base, dt)
    rng = np.random.default_rng(seed)
    n = _sensor(rng, t.size, noise_g, "z")
    return SyntheticRecord(t + time_offset_s, y + n["x"], n["y"], n["z"], f, zeta)


def base_response(f: np.ndarray, c: np.ndarray, zeta: np.ndarray, base: np.ndarray,
                  dt: float) -> np.ndarray:
    """Absolute tip acceleration [m/s^2] for a sampled lateral base acceleration [m/s^2]:
    modes of frequencies f [Hz], tip participations c_k = phi_k(L) Gamma_k, ratios zeta."""
    # absolute tip acceleration / base acceleration = 1 - sum c_k
    #   + sum c_k (2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2)
    y = (1.0 - c.sum()) * base
    for k in range(f.size):
        w = 2 * np.pi * f[k]
        num = [c[k] * 2 * zeta[k] * w, c[k] * w**2]
        den = [1.0, 2 * zeta[k] * w, w**2]
        b, a, _ = sps.cont2discrete((num, den), dt, method="foh")
        y += sps.lfilter(np.ravel(b), a, base)
    return y


def ambient_record(config: Config, *, damping=0.01, rms_m_s2: float = 1.0,
                   duration_s: float = 120.0, rate_hz: float = 3200.0, noise_g: float = 0.005,
                   time_offset_s: float = 1234.5678, modes: int = 8,
                   seed: int = 0) -> SyntheticRecord:
    """Tip acceleration under a white-noise lateral base acceleration of rms `rms_m_s2`
    [m/s^2] (ambient / operational excitation). Other parameters as `chirp_record`."""
    f, tip, gamma = arm_modes(config, modes)
    zeta = _ratios(damping, modes)
    rng = np.random.default_rng(seed)
    n_s = int(round(duration_s * rate_hz))
    base = rms_m_s2 * rng.standard_normal(n_s)
    y = base_response(f, tip * gamma, zeta, base, 1.0 / rate_hz)
    n = _sensor(rng, n_s, noise_g, "z")
    t = np.arange(n_s) / rate_hz + time_offset_s
    return SyntheticRecord(t, y + n["x"], n["y"], n["z"], f, zeta)


def tap_record(config: Config, *, damping=0.01, impulse_n_s: float = 0.01,
               pulse_s: float = 1e-3, pre_s: float = 0.5, duration_s: float = 6.0,
               rate_hz: float = 3200.0, noise_g: float = 0.005,
               time_offset_s: float = 1234.5678, modes: int = 8,
               seed: int = 0) -> SyntheticRecord:
    """Tip acceleration after a lateral (x) tap at the tip, base at rest.

    The tap is a half-sine force pulse of duration `pulse_s` [s] and impulse `impulse_n_s`
    [N s] starting `pre_s` [s] into a record of `duration_s` [s]; each mode's response is the
    closed-form convolution with its impulse response. Other parameters as `chirp_record`.
    """
    f, tip, _ = arm_modes(config, modes)
    zeta = _ratios(damping, modes)
    t = np.arange(int(round(duration_s * rate_hz))) / rate_hz
    u = t - (pre_s + 0.37 / rate_hz)  # the tap falls between samples
    a = np.pi / pulse_s
    peak = impulse_n_s * a / 2  # int_0^tau P sin(a u) du = 2 P / a
    y = np.zeros_like(t)
    on = u >= 0
    uu = np.minimum(u[on], pulse_s)
    force = np.where(u[on] < pulse_s, peak * np.sin(a * uu), 0.0)
    for k in range(modes):
        w = 2 * np.pi * f[k]
        s = complex(-zeta[k] * w, w * np.sqrt(1 - zeta[k] ** 2))
        # I(t) = int_0^min(t, tau) P sin(a v) exp(-s v) dv
        integral = peak * (a - np.exp(-s * uu) * (s * np.sin(a * uu) + a * np.cos(a * uu))) \
            / (s**2 + a**2)
        # q'' = phi/w_d Im(s^2 e^{s t} I(t)) + phi F(t)
        qdd = tip[k] / s.imag * np.imag(s**2 * np.exp(s * u[on]) * integral) + tip[k] * force
        y[on] += tip[k] * qdd
    rng = np.random.default_rng(seed)
    n = _sensor(rng, t.size, noise_g, "z")
    return SyntheticRecord(t + time_offset_s, y + n["x"], n["y"], n["z"], f, zeta)
