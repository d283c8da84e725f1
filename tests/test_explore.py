"""Explorer: API behaviour, and an end-to-end run in headless Chromium (Selenium)."""

import http.client
import json
import os
import shutil
import threading
import time
import urllib.request
from pathlib import Path

import pytest

from fcrm import load_config
from fcrm.explore import create_server


@pytest.fixture(scope="module")
def server():
    srv = create_server(load_config(), port=0)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{srv.server_address[1]}"
    srv.shutdown()


def post(url, body, sid="s1"):
    req = urllib.request.Request(url, data=json.dumps(body).encode(),
                                 headers={"X-Session": sid, "Content-Type": "application/json"})
    return json.loads(urllib.request.urlopen(req, timeout=60).read())


def defaults(url):
    return json.loads(urllib.request.urlopen(url + "/api/defaults").read())["controls"]


def test_panels_fast_and_errors_match_cli(server, capsys):
    d = defaults(server)
    r = post(server + "/api/panels", dict(d, payload_mass="0.05"))
    assert r["ok"] and r["modes"]["frequencies_hz"][0] < 5.0
    bad = post(server + "/api/panels", dict(d, payload_mass="-1"))
    assert not bad["ok"] and bad["control"] == "payload_mass"
    import fcrm.cli

    with pytest.raises(SystemExit):
        fcrm.cli.main(["modes", "--set", "payload.mass=-1"])
    assert capsys.readouterr().err.strip() == f"error: {bad['error']}"
    for raw, ctl in (("nan", "payload_mass"), ("abc", "payload_mass")):
        assert post(server + "/api/panels", dict(d, payload_mass=raw))["control"] == ctl
    assert post(server + "/api/panels", dict(d, mode="7"))["control"] == "mode"
    assert post(server + "/api/panels", d)["ok"]  # still serving


def test_initial_values_as_a_person_writes_them(server):
    """The page opens with a0 = 1.2x mode 1's threshold to 3 significant digits (24.2 m/s^2
    on the built-in arm, whose threshold is 20.19 m/s^2: not 24.22941754), and every other
    initial value without float noise; the first screen is still above the threshold."""
    import re

    from fcrm.perturbation import critical_a0
    from fcrm.rom import build_rom

    d = defaults(server)
    a0c = critical_a0(build_rom(load_config()), 1)
    assert d["axial_amplitude"] == float(f"{1.2 * a0c:.3g}") == 24.2
    for name, v in d.items():
        if isinstance(v, float):
            digits = re.sub(r"e.*$|[-.]", "", repr(v)).strip("0")
            assert len(digits) <= 6, (name, v)
    r = post(server + "/api/panels", d)
    assert r["ok"] and r["frc"]["above_threshold"]


def _wait_job(server, sid, kind, timeout=60):
    t0 = time.time()
    while time.time() - t0 < timeout:
        req = urllib.request.Request(server + f"/api/job/{kind}", headers={"X-Session": sid})
        j = json.loads(urllib.request.urlopen(req).read())
        if j["done"]:
            return j
        time.sleep(0.05)
    raise AssertionError("job did not finish")


def test_chart_sessions_are_independent_and_cancel(server):
    d = defaults(server)
    post(server + "/api/chart", dict(d, _n=20), sid="A")
    first = post(server + "/api/chart", dict(d, _n=100, payload_mass=0.1), sid="A")  # cancels
    post(server + "/api/chart", dict(d, _n=20, payload_mass=0.0), sid="B")
    ja, jb = _wait_job(server, "A", "chart"), _wait_job(server, "B", "chart")
    assert ja["seq"] == first["seq"] and len(ja["result"]["frequency_hz"]) == 100
    assert len(jb["result"]["frequency_hz"]) == 20


CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
DRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"


def test_end_to_end_in_headless_chromium(server, tmp_path):
    assert Path(CHROMIUM).exists() and Path(DRIVER).exists(), (
        "the end-to-end test needs Debian's chromium and chromium-driver "
        "(make test installs them: scripts/ensure-chromium.sh)")
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import WebDriverWait

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic",
              "--no-first-run", "--disable-background-networking", "--disable-component-update",
              "--disable-sync", "--window-size=1400,900", f"--user-data-dir={tmp_path / 'u'}"):
        opts.add_argument(a)
    drv = webdriver.Chrome(service=Service(DRIVER), options=opts)
    try:
        drv.get(server + "/")
        wait = WebDriverWait(drv, 60)

        def f1():  # read in one script call: panels are redrawn (replaced) on every update
            v = drv.execute_script("return document.getElementById('freq1').dataset.f1 || null")
            return float(v) if v else None

        def shape_d():
            return drv.execute_script(
                "const p = document.querySelector('#modes_plot path.modeshape');"
                "return p ? p.getAttribute('d') : null")

        wait.until(lambda d: f1() is not None)
        f_before = f1()
        d_before = shape_d()
        slider = drv.find_element(By.ID, "payload_mass_s")
        slider.click()
        for _ in range(10):
            slider.send_keys(Keys.ARROW_RIGHT)
        wait.until(lambda d: f1() is not None and f1() < f_before - 1.0)
        d_after = shape_d()
        assert d_after != d_before
        box = drv.find_element(By.ID, "payload_mass")
        box.clear()
        box.send_keys("abc", Keys.TAB)
        wait.until(lambda d: "must be a number" in d.find_element(By.ID, "payload_mass_err").text)
        box.clear()
        box.send_keys("-0.2", Keys.TAB)
        wait.until(lambda d: "greater than or equal to 0" in
                   d.find_element(By.ID, "payload_mass_err").text)
        box.clear()
        box.send_keys("0.1", Keys.TAB)
        wait.until(lambda d: d.find_element(By.ID, "payload_mass_err").text == "")
        wait.until(lambda d: "done" in d.find_element(By.ID, "chartstat").text)
        # the screenshot stays under tmp_path unless FCRM_ARTIFACTS names a folder to keep it
        art = Path(os.environ.get("FCRM_ARTIFACTS", tmp_path / "artifacts"))
        art.mkdir(parents=True, exist_ok=True)
        drv.save_screenshot(str(art / "explorer.png"))
        assert (art / "explorer.png").stat().st_size > 20_000
    finally:
        drv.quit()


def test_continuation_branch_job(server):
    d = defaults(server)
    body = dict(d, payload_mass=0.05, axial_amplitude=12.0, modes=2, _f_lo=8.2, _f_hi=8.6)
    assert post(server + "/api/branch", body, sid="D")["ok"]
    j = _wait_job(server, "D", "branch", timeout=120)
    kinds = [b["kind"] for b in j["result"]["branches"]]
    assert "trivial" in kinds and len(kinds) >= 2
    bps = [p["parameter"] for p in j["result"]["special_points"] if p["type"] == "branch_point"]
    # the branch points of the trivial state are the multiple-scales tongue edges (first order)
    fr = post(server + "/api/panels", dict(d, payload_mass=0.05, axial_amplitude=12.0, modes=2))
    width = fr["frc"]["transition_width_hz"]
    assert abs((max(bps) - min(bps)) - width) < 0.05 * width


def _post_raw(server, path, body: bytes, headers=None):
    host, port = server.removeprefix("http://").split(":")
    conn = http.client.HTTPConnection(host, int(port), timeout=60)
    conn.request("POST", path, body=body, headers={"X-Session": "E", **(headers or {})})
    r = conn.getresponse()
    out = r.status, json.loads(r.read())
    conn.close()
    return out


def test_request_sizes_are_bounded(server):
    d = defaults(server)
    for n in (401, 1, 2.5, "abc", True, 10**9):
        r = post(server + "/api/chart", dict(d, _n=n), sid="E")
        assert not r["ok"] and r["control"] == "_n" and "2..400" in r["error"], n
    for lo, hi in ((8.6, 8.2), (-1, 2), ("nan", 3)):
        r = post(server + "/api/branch", dict(d, _f_lo=lo, _f_hi=hi), sid="E")
        assert not r["ok"] and r["control"] == "_f_lo", (lo, hi)
    # an oversized body is refused from its Content-Length, before it is read
    status, r = _post_raw(server, "/api/panels", b"{}",
                          {"Content-Length": str((1 << 20) + 1)})
    assert status == 413 and "Content-Length" in r["error"] and "1048576" in r["error"]
    status, r = _post_raw(server, "/api/panels", b"[" * 5000 + b"]" * 5000)
    assert status == 400 and not r["ok"]
    assert post(server + "/api/panels", d)["ok"]  # still serving


def test_first_screen_shows_the_resonance(server):
    """Defaults: a0 = 1.2 x mode 1's threshold (to 3 significant digits), so the trivial
    state is unstable at 2 f1."""
    import numpy as np

    from fcrm.explore.compute import chart_grid
    from fcrm.floquet import max_multiplier_grid
    from fcrm.rom import build_rom

    d = defaults(server)
    cfg = load_config()
    rom = build_rom(cfg)
    fr = post(server + "/api/panels", d)["frc"]
    assert d["axial_amplitude"] == float(f"{1.2 * fr['critical_a0_m_s2']:.3g}")
    assert fr["above_threshold"] and fr["transition_width_hz"] > 0
    # a second method: Floquet at the tongue's centre (2 f1) and at the default a0 is unstable
    f1 = rom.natural_frequencies_hz[0]
    mu = max_multiplier_grid(rom, np.array([2 * f1]), np.array([d["axial_amplitude"]]))
    assert mu[0, 0] > 1.0
    # and the same Floquet below the threshold (0.8x) is stable: the default is not arbitrary
    mu = max_multiplier_grid(rom, np.array([2 * f1]), np.array([0.8 * fr["critical_a0_m_s2"]]))
    assert mu[0, 0] < 1.0
    freqs, a0 = chart_grid(rom, cfg, 50)
    ratio = freqs[1:] / freqs[:-1]
    assert np.allclose(ratio, ratio[0], rtol=1e-12) and ratio[0] > 1  # geometric
    assert freqs[0] == pytest.approx(0.2 * f1) and a0[0] == 0.0
