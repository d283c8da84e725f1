"""Vibration control: input shapers for the arm's commanded motion.

Pulse trains (ZV, MZV, ZVD, EI, 2-hump and 3-hump EI, specified-insensitivity), their residual
vibration V(f, zeta), Klipper's smoothing and maximum acceleration, multi-mode convolution;
modes from the model (any payload) or a measured record; the recommendation for the arm
(every mode that matters at V <= tolerance, least duration), one robust shaper over a payload
range and a per-payload schedule; the linear prediction of a shaped move's residual vibration;
Klipper's estimator and picking on a measured PSD (fcrm.shaping.klipper) and shapers designed
against the measured PSD (fcrm.shaping.spectrum). See docs/shaping.md.
"""

from fcrm.shaping.design import (
    Candidate,
    ShaperDesign,
    candidate,
    choose,
    design_shapers,
    evaluate,
)
from fcrm.shaping.klipper import (
    KlipperFit,
    KlipperPick,
    klipper_pick,
    klipper_psd,
    klipper_remaining_vibrations,
    klipper_score,
)
from fcrm.shaping.modes import (
    ModeSet,
    axial_frequencies,
    calibrated_modes,
    identify_record,
    merge_mode_sets,
    model_modes,
    record_band_hz,
    record_modes,
)
from fcrm.shaping.shapers import (
    ALL_TYPES,
    STANDARD_TYPES,
    Shaper,
    convolve,
    klipper_config,
    max_acceleration,
    residual_vibration,
    shaper_smoothing,
    standard_shaper,
)
from fcrm.shaping.si import si_shaper
from fcrm.shaping.spectrum import SpectrumDesign, design_for_spectrum

__all__ = ["ALL_TYPES", "Candidate", "KlipperFit", "KlipperPick", "ModeSet", "STANDARD_TYPES",
           "merge_mode_sets",
           "Shaper", "ShaperDesign", "SpectrumDesign", "axial_frequencies", "calibrated_modes",
           "candidate", "choose", "convolve", "design_for_spectrum", "design_shapers",
           "evaluate", "identify_record", "klipper_config", "klipper_pick", "klipper_psd",
           "klipper_remaining_vibrations", "klipper_score", "max_acceleration", "model_modes",
           "record_band_hz", "record_modes", "residual_vibration", "shaper_smoothing",
           "si_shaper", "standard_shaper"]
