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
  branch) replaces that harmonic's linear single-mode part (flag `nonlinear`). NaN (and
  `bounded` False) where the straight arm is unstable (max_multiplier >= 1): there is no
  bounded linear steady state. The parametric (axial) modulation is not included in the
  forced response.
* forbidden_bands: contiguous speed intervals with max_multiplier > 1 per payload, edges refined
  by regula falsi in v, each labelled with its resonance (`_bands`).

The per-point functions `max_multipliers`, `ripple_margin` and `lateral_tip_response` also take
the ripple as `fcrm.excitation.BaseMotion` objects (``excitation=[drive_motion(config, v) for v
in speeds]``, or any periodic harmonic motion); `operating_envelope` sweeps speed and payload
and so takes the drive (config) itself.

`operating_envelope_planes` (``model.planes = 2``): the envelope of each bending plane (the
planes do not couple linearly), the arm's margin (the smaller), and whether a planar
parametric response excited by an axial harmonic whirls (multiple scales, `WhirlVerdict`).
"""

from fcrm.envelope._forced import lateral_tip_response
from fcrm.envelope._margin import max_multipliers, ripple_margin
from fcrm.envelope._operating import operating_envelope
from fcrm.envelope._planes import PlanesEnvelope, operating_envelope_planes
from fcrm.envelope._result import Envelope
from fcrm.envelope._spectrum import (
    DriveHarmonic,
    common_period_s,
    drive_motion,
    drive_spectrum,
    harmonic_multiples,
    rotation_frequency_hz,
)
from fcrm.envelope._whirl import WhirlVerdict

__all__ = ["DriveHarmonic", "Envelope", "operating_envelope", "drive_spectrum", "drive_motion",
           "common_period_s", "rotation_frequency_hz", "harmonic_multiples", "max_multipliers",
           "ripple_margin", "lateral_tip_response", "PlanesEnvelope", "WhirlVerdict",
           "operating_envelope_planes"]
