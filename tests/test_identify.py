"""Modes first; a payload only where the arm explains them (fcrm.identify.payload_verdict and
`fcrm identify --record`).

The truth is independent of fcrm: the natural frequencies of a clamped-free Euler-Bernoulli
arm with a tip mass M from its frequency equation
1 + cos(l) cosh(l) + (M / (rho A L)) l (cos(l) sinh(l) - sin(l) cosh(l)) = 0 (scipy brentq),
and the tap records are sums of damped cosines written by the test itself."""

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.stats import chi2 as chi2_dist

import fcrm
import fcrm.cli
from fcrm.identify import MODEL_ERROR, P_VALUE_MIN, identify_payload, payload_verdict

REAL = Path(__file__).resolve().parents[2] / "shared" / "real"
PAPER = fcrm.load_config()  # the built-in arm: L 0.4 m, rho 2030, E 25 GPa, A 1.35e-4, I 4.5e-11


def tip_mass_frequencies(cfg, mass, n=3):
    """The first n natural frequencies [Hz] of cfg's arm with a point tip mass [kg]."""
    b = cfg.beam
    mu = mass / (b.mass_per_length * b.length)

    def g(lam):
        return (1 + np.cos(lam) * np.cosh(lam)
                + mu * lam * (np.cos(lam) * np.sinh(lam) - np.sin(lam) * np.cosh(lam)))

    grid = np.linspace(0.05, 4.0 * n + 2.0, 4000)
    vals = g(grid)
    roots = [brentq(g, a, c, xtol=1e-14) for a, c, va, vc in
             zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True) if va * vc < 0][:n]
    scale = np.sqrt(b.bending_stiffness / b.mass_per_length) / b.length**2 / (2 * np.pi)
    return np.array(roots) ** 2 * scale


def write_tap(path, freqs, zetas, amps, rate_hz=1000.0, duration_s=3.0, noise=0.02, seed=5):
    """A tap test's acceleration record [m/s^2]: damped cosines and white noise, generic CSV."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(rate_hz * duration_s)) / rate_hz
    a = noise * rng.standard_normal(t.size)
    for f, z, amp in zip(freqs, zetas, amps, strict=True):
        w = 2 * np.pi * f
        a += amp * np.exp(-z * w * t) * np.cos(w * np.sqrt(1 - z * z) * t)
    path.write_text("time,acc\n" + "".join(f"{ti:.6f},{ai:.6f}\n" for ti, ai in zip(t, a,
                                                                                    strict=True)))
    return path


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def test_closed_form_truth_is_the_paper_arm():
    """The test's frequency equation gives the textbook bare-arm root 1.8751 (sanity)."""
    f = tip_mass_frequencies(PAPER, 0.0, 2)
    b = PAPER.beam
    bare = 1.87510407**2 / b.length**2 * np.sqrt(b.bending_stiffness / b.mass_per_length)
    assert f[0] == pytest.approx(bare / (2 * np.pi), rel=1e-8)
    assert f[1] / f[0] == pytest.approx((4.69409113 / 1.87510407) ** 2, rel=1e-7)


def test_payload_explained_on_its_own_arm():
    """50 g: the frequencies with 0.05 % SDs give the payload within 3 % (here 1e-4), and the
    arm explains them (every |z| < 1, p-value near 1)."""
    f = tip_mass_frequencies(PAPER, 0.05)
    fit = identify_payload(PAPER, list(f), frequency_sd_hz=list(5e-4 * f))
    assert fit.mass == pytest.approx(0.05, rel=1e-4)
    v = fit.verdict
    assert v.explained and fit.explained and v.reason is None and v.builtin_arm
    assert v.dof == 2 and max(abs(z) for z in v.z_scores) < 1.0 and v.p_value > 0.5
    d = fit.to_dict()
    assert d["payload"]["mass"] == pytest.approx(0.05, rel=1e-4) and d["payload_reason"] is None
    assert d["payload_fit"]["explained"] and "built-in paper arm (L 0.4 m" in v.arm


def test_printer_modes_are_not_a_payload():
    """A printer's modes (42.9, 58.3 Hz) on the paper arm: payload null with the reason. The
    fit holds the payload at its bound 0, so the model is the bare arm: z-scores and the
    chi-square p-value checked against the closed-form bare-arm frequencies."""
    meas, sd = np.array([42.9, 58.3]), np.array([0.3, 0.4])
    fit = identify_payload(PAPER, list(meas), frequency_sd_hz=list(sd))
    v = fit.verdict
    assert not fit.explained and fit.to_dict()["payload"] is None
    assert "does not explain the measured modes" in fit.to_dict()["payload_reason"]
    bare = tip_mass_frequencies(PAPER, 0.0, 2)
    z = (bare - meas) / np.sqrt(sd**2 + (MODEL_ERROR * meas) ** 2)
    np.testing.assert_allclose(v.z_scores, z, rtol=1e-6)
    assert v.dof == 2  # the payload sits at its bound: no parameter is free
    assert v.p_value == pytest.approx(chi2_dist.sf(np.sum(z**2), 2), abs=1e-300)
    assert v.p_value < P_VALUE_MIN and v.worst_mode == 1
    # one mode above the bare arm's first: the same verdict
    assert not identify_payload(PAPER, [42.9], frequency_sd_hz=[0.3]).explained


def test_model_error_floor_and_implausible_payloads():
    f = tip_mass_frequencies(PAPER, 0.05, 2)
    sd = 1e-6 * f  # SDs far below the model's own accuracy
    # 0.3 % off on mode 2: within the 0.5 % model-error floor
    assert identify_payload(PAPER, list(f * [1, 1.003]), frequency_sd_hz=list(sd)).explained
    off = identify_payload(PAPER, list(f * [1, 1.03]), frequency_sd_hz=list(sd))
    assert not off.explained and "does not explain" in off.verdict.reason
    # a 10 kg payload on a 0.11 kg arm: explained by the modes, implausible (> 50 arm masses)
    heavy = tip_mass_frequencies(PAPER, 10.0, 2)
    fit = identify_payload(PAPER, list(heavy), frequency_sd_hz=list(1e-4 * heavy))
    assert fit.mass == pytest.approx(10.0, rel=1e-3)
    assert not fit.explained and "not a plausible payload" in fit.verdict.reason
    # one mode with a wide SD: the payload's SD exceeds its value and a tenth of the arm's mass
    one = identify_payload(PAPER, [6.9], frequency_sd_hz=[1.5])
    assert one.sd["mass"] > max(one.mass, 0.011)
    assert not one.explained and "do not determine" in one.verdict.reason
    # the same 3 % misfit is within a 5 % floor
    assert payload_verdict(PAPER, off, model_error=0.05).explained


def test_verdict_names_a_configured_arm():
    cfg = fcrm.load_config(overrides={"beam.length": 0.5})
    f = tip_mass_frequencies(cfg, 0.02)
    fit = identify_payload(cfg, list(f), frequency_sd_hz=list(1e-3 * f))
    assert fit.explained and fit.mass == pytest.approx(0.02, rel=1e-3)
    assert fit.verdict.arm.startswith("the configured arm (L 0.5 m") and not fit.verdict.builtin_arm


@pytest.fixture(scope="module")
def records(tmp_path_factory):
    d = tmp_path_factory.mktemp("identify")
    f = tip_mass_frequencies(PAPER, 0.05)
    tap = write_tap(d / "tap.csv", f, [0.01, 0.015, 0.02], [1.0, 2.0, 1.5])
    printer = write_tap(d / "printer.csv", [42.9, 58.3], [0.05, 0.06], [3.0, 2.0],
                        duration_s=2.0)
    return f, tap, printer


def test_cli_tap_record_payload_within_3_percent(records, capsys):
    f, tap, _ = records
    code, out, err = run(["identify", "--record", str(tap), "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert [m["index"] for m in d["modes"]][:3] == [1, 2, 3]
    np.testing.assert_allclose([m["frequency_hz"] for m in d["modes"][:3]], f, rtol=2e-3)
    assert d["payload"]["mass"] == pytest.approx(0.05, rel=0.03)
    assert {"mass", "mass_sd", "rotary_inertia"} <= set(d["payload"])
    assert {"model_hz", "residuals", "measured_hz", "fitted", "chi2"} <= set(d)
    assert d["payload_reason"] is None and d["payload_fit"]["explained"]
    # the table's payload lines for this fit: the arm in one line, then the payload
    from rich.console import Console

    from fcrm.cli.measure_cmds import print_payload

    sds = [m["frequency_sd_hz"] for m in d["modes"]]
    fit = identify_payload(PAPER, d["measured_hz"], frequency_sd_hz=sds)
    con = Console(width=400, record=True)
    with con.capture() as cap:
        print_payload(con, fit)
    lines = cap.get().splitlines()
    assert lines[0].startswith("payload fit       the built-in paper arm (L 0.4 m")
    assert lines[0].endswith("explains the modes") and lines[1].startswith("payload mass")


def test_cli_printer_record_reports_modes_alone(records, tmp_path, capsys):
    _, _, printer = records
    toml = tmp_path / "arm.toml"
    code, out, err = run(["identify", "--record", str(printer), "--json", "--write-config",
                          str(toml)], capsys)
    assert code == 0, err
    d = json.loads(out)
    np.testing.assert_allclose([m["frequency_hz"] for m in d["modes"]], [42.9, 58.3],
                               rtol=2e-3)
    assert d["payload"] is None and "does not explain" in d["payload_reason"]
    assert not d["payload_fit"]["explained"] and d["payload_fit"]["builtin_arm"]
    # --write-config: the measured damping, the arm's own payload, said on stderr
    written = fcrm.load_config(toml)
    assert written.payload.mass == PAPER.payload.mass
    assert written.damping.ratio == pytest.approx([m["damping_ratio"] for m in d["modes"]])
    assert "no payload" in err
    code, out, _ = run(["identify", "--record", str(printer)], capsys)
    assert code == 0 and "payload mass" not in out
    assert "not reported" in out and "does not explain" in out and "model [Hz]" not in out


def test_cli_real_printer_psd(capsys):
    """A real printer's resonance test (Klipper PSD): modes, no payload on the paper arm."""
    path = REAL / "klipper" / "rootiest-zippy-klipper_config" / "resonances_y_20220317_143943.csv"
    if not path.exists():
        pytest.skip("../shared/real absent: the real Klipper resonance files are not here")
    code, out, err = run(["identify", "--record", str(path), "--json"], capsys)
    assert code == 0, err
    d = json.loads(out)
    assert d["modes"] and d["payload"] is None and d["payload_reason"]


def test_psd_axis_name_reaches_the_reader(records, capsys):
    """`fcrm psd --axis-name y`: the record is the printer's Y axis (read_record(axis_name=))."""
    _, tap, _ = records
    code, out, err = run(["psd", "--record", str(tap), "--axis-name", "y", "--json"], capsys)
    assert code == 0, err
    assert json.loads(out)["record"]["axis_name"] == "y"
    code, out, _ = run(["psd", "--record", str(tap), "--json"], capsys)
    assert json.loads(out)["record"]["axis_name"] is None  # tap.csv names no axis
