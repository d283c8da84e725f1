"""Continuation in the payload mass against the linear single-mode closed form."""

import numpy as np

from fcrm import load_config
from fcrm.continuation import HarmonicBalance, continue_branch
from fcrm.modal import modal_analysis


def test_payload_mass_continuation_follows_linear_response():
    """Small lateral forcing (nearly linear): tip amplitude along m_t equals the modal
    frequency response |phi(L) f_1 a / (w^2 - W^2 + 2 i zeta w W)| of the arm rebuilt per m_t
    (one mode; the modal quantities come from fcrm.modal, not from the ROM)."""
    a, f_exc = 0.01, 3.0  # m/s^2, Hz: below f_1 for every payload in range
    cfg = load_config(overrides={"model.modes": 1, "excitation.lateral_amplitude": a,
                                 "excitation.lateral_frequency": f_exc})
    from fcrm.rom import build_rom

    rom = build_rom(cfg)
    br = continue_branch(rom, HarmonicBalance(harmonics=3), "payload.mass", (0.0, 0.08),
                         config=cfg, excitation="lateral", amplitude_m_s2=a,
                         frequency_hz=f_exc)
    m = np.asarray(br.parameter)
    assert m.min() <= 1e-9 and m.max() >= 0.08 - 1e-9 and m.size >= 5
    W = 2 * np.pi * f_exc
    for mt, tip in zip(m, br.tip_amplitude_mm, strict=True):
        c = cfg.with_overrides({"payload.mass": float(mt)})
        res = modal_analysis(c, 1)
        x = np.linspace(0, c.beam.length, 2001)
        phi = res.shapes(x)[0]
        tl = phi[-1]
        force = c.beam.mass_per_length * np.trapezoid(phi, x) + mt * tl  # f_1
        w = res.omega_rad_s[0]
        ref = abs(tl * force * a / (w**2 - W**2 + 2j * 0.01 * w * W)) * 1e3
        assert abs(tip - ref) < 2e-3 * ref, (mt, tip, ref)
