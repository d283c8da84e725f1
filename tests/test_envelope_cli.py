"""CLI: fcrm envelope (JSON keys, figure, bad input -> exit 2)."""

import json
import math

import pytest

import fcrm.cli


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


BAND = ["--set", 'drive.harmonics=[{order=1, acceleration=40.0}, '
        '{order=1, direction="lateral", acceleration=0.2}]', "--set", "model.modes=2"]


def test_envelope_json_and_plot(capsys, tmp_path):
    png = tmp_path / "envelope.png"
    code, out, _ = run(["envelope", "--speeds", "0.12", "0.16", "17", "--payloads", "0", "0.01",
                        "2", "--plot", str(png), "--json", *BAND], capsys)
    assert code == 0 and png.stat().st_size > 20_000
    d = json.loads(out)
    assert d["speed_m_s"][0] == 0.12 and len(d["speed_m_s"]) == 17
    assert d["payload_kg"] == [0.0, 0.01]
    assert len(d["max_multiplier"]) == 17 and len(d["max_multiplier"][0]) == 2
    assert len(d["tip_amplitude_mm"]) == 17
    bands = d["forbidden_bands"]
    assert [b["payload_kg"] for b in bands] == [0.0, 0.01]
    for b in bands:
        assert set(b) >= {"payload_kg", "speed_min_m_s", "speed_max_m_s", "mode", "harmonic",
                          "kind"}
        assert b["kind"] == "principal" and b["mode"] == [1] and b["harmonic"] == [1]
        # principal 2 f1: v* = 2 f1 lead inside the band
        f1 = d["natural_frequencies_hz"][bands.index(b)][0]
        assert b["speed_min_m_s"] < 2 * f1 * 0.01 < b["speed_max_m_s"]
    # unstable points have no bounded tip amplitude (null), their margin is < 1
    for row_mu, row_tip, row_m in zip(d["max_multiplier"], d["tip_amplitude_mm"], d["margin"],
                                      strict=True):
        for mu, tip, m in zip(row_mu, row_tip, row_m, strict=True):
            assert (tip is None) == (mu > 1)
            assert (m < 1) == (mu > 1)


def test_envelope_text_default_payload(capsys):
    code, out, _ = run(["envelope", "--speeds", "0.05", "0.2", "4"], capsys)
    assert code == 0 and "no forbidden band" in out and "m_t = 0 kg" in out


@pytest.mark.parametrize("args, flag", [
    (["--speeds", "0", "1", "5"], "--speeds"),
    (["--speeds", "-0.1", "1", "5"], "--speeds"),
    (["--speeds", "0.1", "1", "1"], "--speeds"),
    (["--speeds", "0.1", "1", "2.5"], "--speeds"),
    (["--speeds", "nan", "1", "5"], "--speeds"),
    (["--speeds", "0.1", "inf", "5"], "--speeds"),
    (["--speeds", "0.5", "0.1", "5"], "--speeds"),
    (["--speeds", "0.1", "1", "5", "--payloads", "-1", "0", "2"], "--payloads"),
    (["--speeds", "0.1", "1", "5", "--payloads", "0", "nan", "2"], "--payloads"),
    (["--speeds", "0.1", "1", "5", "--set", "drive.screw_lead=0"], "drive.screw_lead"),
    (["--speeds", "0.1", "1", "5", "--set",
      f'drive.harmonics=[{{order={math.pi}, acceleration=1.0}}]'], "drive.harmonics"),
])
def test_envelope_bad_input_exit_2(capsys, args, flag):
    code, out, err = run(["envelope", *args], capsys)
    assert code == 2 and out == ""
    assert err.startswith("error: ") and flag in err and err.count("\n") == 1
