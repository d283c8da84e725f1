"""Payload identification from measured natural frequencies (tap test model update).

A payload is reported only where the arm explains the measured modes: `identify_payload`
attaches a `PayloadVerdict` (`payload_verdict`) that tests the fit's residuals against the
frequency SDs widened by a model-error floor (`MODEL_ERROR`, the Euler-Bernoulli model is not
exact) and the fitted payload against a plausible range; `Identification.to_dict` then gives
``"payload": null`` with ``"payload_reason"`` where it is not explained."""

from __future__ import annotations

from fcrm.identify._fit import Identification, identify_payload
from fcrm.identify._verdict import (
    MAX_MASS_RATIO,
    MAX_STIFFNESS_RATIO,
    MODEL_ERROR,
    P_VALUE_MIN,
    UNDETERMINED_MASS_FRACTION,
    PayloadVerdict,
    describe_arm,
    payload_verdict,
)

__all__ = ["Identification", "identify_payload", "PayloadVerdict", "payload_verdict",
           "describe_arm", "MODEL_ERROR", "P_VALUE_MIN", "MAX_MASS_RATIO",
           "UNDETERMINED_MASS_FRACTION", "MAX_STIFFNESS_RATIO"]
