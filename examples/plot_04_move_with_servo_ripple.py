"""
A move with servo ripple
========================

The arm (paper's arm, 0.05 kg payload, three modes) is carried sideways by its axis: a
trapezoidal rest-to-rest move of 0.4 m at 0.5 m/s with 1 m/s^2 acceleration, driven by a ball
screw of 10 mm lead whose motor has a 2 % speed ripple once per revolution. We integrate the
nonlinear three-mode model through the move (`fcrm.simulate.simulate` with
`fcrm.simulate.point_to_point`) and read off

* the peak tip deflection while the base accelerates (the arm lags behind: a step in
  acceleration overshoots the static deflection by almost a factor 2 at 1 % damping),
* the servo ripple seen by the arm during the cruise: at 0.5 m/s the motor turns at
  v / lead = 50 Hz, and a 2 % speed ripple is an acceleration ripple of 2 pi r v^2 / lead,
* the residual vibration after the move stops: its frequency is the first natural frequency.
"""

import matplotlib.pyplot as plt
import numpy as np

import fcrm
from fcrm.simulate import point_to_point, simulate

cfg = fcrm.load_config(overrides={"payload.mass": 0.05})
rom = fcrm.build_rom(cfg, modes=3)
distance_m, speed_m_s, accel_m_s2, lead_m, ripple = 0.4, 0.5, 1.0, 0.01, 0.02
move = point_to_point(distance_m, speed_m_s, accel_m_s2, profile="trapezoidal",
                      direction="lateral", screw_lead_m=lead_m, ripple=((1, ripple),))
run = simulate(rom, 3.0, motion=move, initial_tip_m=0.0, dt_s=5e-4)
assert run.bounded, run.status
t, tip_mm = run.t, run.tip_deflection_mm
accel_end_s = speed_m_s / accel_m_s2  # 0.5 s of constant acceleration
move_end_s = move.move.duration_s

peak_accel_mm = float(np.max(np.abs(tip_mm[t <= accel_end_s])))
cruise = (t > accel_end_s + 0.02) & (t < move_end_s - accel_end_s - 0.02)
ay = run.base_lateral_acceleration_m_s2[cruise]
ripple_amplitude_m_s2 = 0.5 * float(ay.max() - ay.min())
spectrum = np.abs(np.fft.rfft(ay - ay.mean(), n=1 << 16))
ripple_frequency_hz = float(np.fft.rfftfreq(1 << 16, t[1] - t[0])[np.argmax(spectrum)])

# residual vibration: the mean spacing of upward zero crossings after the move
after = t > move_end_s + 0.2
w = tip_mm[after] - np.mean(tip_mm[after])
up = np.nonzero((w[:-1] < 0) & (w[1:] >= 0))[0]
tc = t[after][up] - w[up] * (t[1] - t[0]) / (w[up + 1] - w[up])  # linear interpolation
residual_frequency_hz = float((len(tc) - 1) / (tc[-1] - tc[0]))
residual_amplitude_mm = float(np.max(np.abs(w[: int(0.3 / (t[1] - t[0]))])))

print(f"peak tip deflection while accelerating: {peak_accel_mm:.3f} mm")
print(f"servo ripple during the cruise: {ripple_amplitude_m_s2:.3f} m/s^2 at "
      f"{ripple_frequency_hz:.2f} Hz")
print(f"residual vibration: {residual_amplitude_mm:.3f} mm at {residual_frequency_hz:.3f} Hz "
      f"(f1 = {rom.natural_frequencies_hz[0]:.3f} Hz)")

fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7, 5), sharex=True)
ax1.plot(t, run.base_speed_m_s, label="base speed [m/s]")
ax1.plot(t, 0.1 * run.base_lateral_acceleration_m_s2, lw=0.5,
         label="base acceleration / 10 [m/s^2]")
ax1.legend(fontsize=8)
ax2.plot(t, tip_mm)
ax2.set_xlabel("time t [s]")
ax2.set_ylabel("tip deflection [mm]")
plt.show()
