"""Realistic accelerometer records, written independently of fcrm (numpy / scipy only), with
the truth (natural frequencies, damping ratios) returned beside the data.

A base-excited modal model: the sensor sits on a frame (printer toolhead, cantilever tip)
whose modes k have natural frequency f_k, damping ratio zeta_k, participation c_k and a
direction of motion d_k in the machine frame (x, y, z). Absolute acceleration at the sensor:

    a(t) = a_base(t) e_move + sum_k d_k c_k r_k(t),

r_k the modal response: for a base acceleration through the transmissibility
(2 zeta w s + w^2) / (s^2 + 2 zeta w s + w^2) - 1 (exactly discretised, zero-order hold on a
10x finer grid, then sampled), for a free decay in closed form (released from rest at a
displacement, or struck: an initial velocity). The sensor: turned (rotation about z, gravity
stays on its z axis), cross-axis leakage (a coupling matrix), range +-2 g with clipping,
ADXL345-like quantisation (3.9 mg per LSB) and white noise; bus stalls drop 5-8 ms of samples
every few hundred ms (the time stamps show the gaps). `write_klipper_2020` writes what
Klipper's accelerometer dump of 2020 writes (``##drops=...`` line, ``#time,accel_x,...``,
mm/s^2).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import signal as sps

G = 9.80665
LSB = 3.9e-3 * G  # ADXL345 full resolution, +-2 g [m/s^2]
RANGE = 2.0 * G


@dataclass
class Realistic:
    """Samples (time [s] with gaps, accelerations x, y, z [m/s^2]) and the truth."""

    time_s: np.ndarray
    acc: np.ndarray  # (samples, 3)
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    kind: str

    def write_klipper_2020(self, path: Path) -> Path:
        rows = np.column_stack([self.time_s, 1e3 * self.acc])
        body = "".join(f"{r[0]:.6f},{r[1]:.6f},{r[2]:.6f},{r[3]:.6f}\n" for r in rows)
        path.write_text("##drops=0,overflows=0,duration=0.0,speed=0.0,max_delay=0.0\n"
                        "#time,accel_x,accel_y,accel_z\n" + body)
        return path


def _rotation_z(deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])


def _sensor(motion: np.ndarray, rng, *, turn_deg: float, leak: float, noise_g: float,
            gravity: bool = True) -> np.ndarray:
    """Machine-frame motion (n, 3) -> what a turned, leaky, quantised, clipped sensor
    reads (n, 3) [m/s^2]."""
    couple = np.eye(3) + leak * np.array([[0, 1, -1], [-1, 0, 1], [1, -1, 0]], float)
    a = motion @ (couple @ _rotation_z(turn_deg)).T
    if gravity:
        a[:, 2] += G
    a = a + noise_g * G * rng.standard_normal(a.shape)
    a = np.clip(a, -RANGE, RANGE - LSB)
    return np.round(a / LSB) * LSB


def _stalls(n: int, rate_hz: float, rng, every_s=(0.2, 0.4), stall_s=(0.005, 0.008)
            ) -> np.ndarray:
    """Indices of the samples kept after bus stalls (runs of 5-8 ms dropped)."""
    keep = np.ones(n, bool)
    t = rng.uniform(*every_s)
    while t * rate_hz < n - 1:
        i, w = int(t * rate_hz), int(rng.uniform(*stall_s) * rate_hz)
        keep[i:i + w] = False
        t += rng.uniform(*every_s)
    keep[0] = keep[-1] = True
    return np.flatnonzero(keep)


def _base_response(f, zeta, c, base, dt, sub=10):
    """Relative modal responses (n, K) to a base acceleration sampled at dt, through each
    mode's transmissibility minus one, exactly discretised (ZOH on dt / sub)."""
    fine = np.repeat(base, sub)
    out = np.empty((base.size, len(f)))
    for k, (fk, zk, ck) in enumerate(zip(f, zeta, c, strict=True)):
        w = 2 * np.pi * fk
        # transmissibility - 1 = -s^2 / (s^2 + 2 zeta w s + w^2)
        b, a, _ = sps.cont2discrete(([-ck, 0.0, 0.0], [1.0, 2 * zk * w, w * w]), dt / sub,
                                    method="zoh")
        out[:, k] = sps.lfilter(np.ravel(b), a, fine)[::sub]
    return out


def _free(f, zeta, amp, t, struck: bool):
    """Modal accelerations (n, K) of a free decay from t = 0: released from rest at
    displacements amp (hand release) or struck with velocities amp (tap)."""
    w = 2 * np.pi * np.asarray(f)
    z = np.asarray(zeta)
    s = w * (-z + 1j * np.sqrt(1 - z * z))
    wd = s.imag
    cc = -1j * np.asarray(amp) / wd if struck else np.asarray(amp) * (1 + 1j * s.real / wd)
    tt = np.maximum(t, 0.0)[:, None]
    return np.where(t[:, None] >= 0, np.real(cc * s * s * np.exp(s * tt)), 0.0)


def move_record(*, f=(24.0, 31.0), zeta=(0.12, 0.18), rate_hz=3200.0, duration_s=1.1,
                accel=5.0, turn_deg=30.0, seed=0) -> Realistic:
    """A single trapezoidal move along machine x (accelerate, cruise, decelerate) and the
    frame ringing after it: two heavily damped modes 20-40 % apart, both moving along x and
    partly y, seen by a turned sensor."""
    rng = np.random.default_rng(seed)
    n = int(duration_s * rate_hz)
    t = np.arange(n) / rate_hz
    ta, tc, t0 = 0.06, 0.1, 0.05
    base = np.select([(t >= t0) & (t < t0 + ta), (t >= t0 + ta + tc) & (t < t0 + 2 * ta + tc)],
                     [accel, -accel], 0.0)
    r = _base_response(f, zeta, [1.0, 0.6], base, 1 / rate_hz)
    dirs = np.array([[1.0, 0.2, 0.0], [0.8, -0.6, 0.1]])
    motion = base[:, None] * np.array([1.0, 0.0, 0.0]) + r @ dirs
    acc = _sensor(motion, rng, turn_deg=turn_deg, leak=0.03, noise_g=0.002)
    keep = _stalls(n, rate_hz, rng)
    return Realistic(t[keep] + 5432.1, acc[keep], np.array(f), np.array(zeta), "move")


def ambient_record(*, f=(38.0, 49.0, 71.0), zeta=(0.10, 0.15, 0.25), rate_hz=3200.0,
                   duration_s=20.0, turn_deg=35.0, seed=1) -> Realistic:
    """Broadband random base excitation (a chirp-like test or machine operation): three
    broad modes (two 29 % apart), turned sensor, leakage, non-white excitation (pink)."""
    rng = np.random.default_rng(seed)
    n = int(duration_s * rate_hz)
    white = rng.standard_normal(n)
    b, a = sps.butter(1, 20.0 / (0.5 * rate_hz), "high")
    base = 3.0 * sps.lfilter(b, a, np.cumsum(white) * 0.02 + white)
    r = _base_response(f, zeta, [1.0, 0.7, 0.5], base, 1 / rate_hz)
    dirs = np.array([[1.0, 0.1, 0.0], [0.2, 1.0, 0.0], [0.7, 0.7, 0.1]])
    motion = base[:, None] * np.array([0.7, 0.7, 0.0]) + r @ dirs
    acc = _sensor(motion, rng, turn_deg=turn_deg, leak=0.03, noise_g=0.002)
    keep = _stalls(n, rate_hz, rng)
    return Realistic(t_grid(n, rate_hz)[keep], acc[keep], np.array(f), np.array(zeta),
                     "ambient")


def t_grid(n: int, rate_hz: float) -> np.ndarray:
    return np.arange(n) / rate_hz + 100.0


def release_record(*, f=(8.5, 52.0, 148.0), zeta=(0.012, 0.02, 0.025), x0=(0.008, 5e-5, 2e-6),
                   rate_hz=4000.0, duration_s=20.0, pre_s=0.0, seed=2) -> Realistic:
    """A cantilever with a tip mass released by hand: displacement x0 [m] per mode, the first
    mode dominant in acceleration, its motion along the sensor's z axis, where gravity is;
    clipped at +-2 g at the start; bus stalls of 5-8 ms every 200-400 ms; 20 s with no quiet
    part before the release when pre_s = 0."""
    rng = np.random.default_rng(seed)
    n = int(duration_s * rate_hz)
    t = np.arange(n) / rate_hz
    q = _free(f, zeta, x0, t - pre_s, struck=False)
    dirs = np.array([[0.05, 0.0, 1.0], [0.1, 0.05, 1.0], [0.0, 0.2, 1.0]])
    acc = _sensor(q @ dirs, rng, turn_deg=0.0, leak=0.02, noise_g=0.002)
    keep = _stalls(n, rate_hz, rng)
    return Realistic(t[keep] + 77.0, acc[keep], np.array(f), np.array(zeta), "release")


def tap_record(*, f=(3.73, 33.5, 103.5), zeta=(0.015, 0.015, 0.015), rate_hz=3200.0,
               duration_s=8.0, pre_s=0.5, noise_g=0.005, seed=3) -> Realistic:
    """A tap on a 0.4 m arm with a 70 g payload: the first mode about ten times weaker than
    the second in acceleration (tip velocities from the tap alike, accelerations ~ w v);
    5 mg noise, gravity on z, 8 s."""
    rng = np.random.default_rng(seed)
    n = int(duration_s * rate_hz)
    t = np.arange(n) / rate_hz
    w = 2 * np.pi * np.array(f)
    v = np.array([0.04, 0.045, 0.0125])  # tip velocity per mode [m/s]
    a = _free(f, zeta, v, t - pre_s - 0.37 / rate_hz, struck=True)
    ratio = (w[1] * v[1]) / (w[0] * v[0])
    assert ratio > 8, ratio
    motion = a.sum(axis=1)[:, None] * np.array([1.0, 0.0, 0.0])
    acc = _sensor(motion, rng, turn_deg=0.0, leak=0.0, noise_g=noise_g)
    return Realistic(t + 12.5, acc, np.array(f), np.array(zeta), "tap")
