"""Compare fcrm's identification with pyOMA2's SSI-cov on the real steel cantilever and the
realistic generator's records (tests/records_realistic.py).

pyOMA2 is not an fcrm dependency: run this with a separate interpreter that has it, e.g.
    python3 -m venv /tmp/venv-oma && /tmp/venv-oma/bin/pip install pyOMA-2 sdypy-EMA
    /tmp/venv-oma/bin/python validation/oma_comparison.py   (fcrm's own part: .venv/bin/python)
For pyOMA2 the stable poles (its own criteria: 5 % in f, 10 % in zeta, 5 % MAC) at the
highest order are matched to the truth; reported: frequency / damping errors, stable poles
that match no true mode (within 2 %), wall time.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
LVM = ROOT.parent / "shared/real/cantilever/PujaChowdhury-steel-cantilever/timeseries_data.lvm"


def cases():
    import records_realistic as rr

    out = []
    for gen in (rr.tap_record(), rr.release_record(), rr.move_record(), rr.ambient_record()):
        fs = 1.0 / np.median(np.diff(gen.time_s))
        t = np.arange(round((gen.time_s[-1] - gen.time_s[0]) * fs) + 1) / fs
        acc = np.column_stack([np.interp(t, gen.time_s - gen.time_s[0], a) for a in gen.acc.T])
        out.append((gen.kind, acc, fs, gen.frequencies_hz, gen.damping_ratios))
    if LVM.is_file():
        import lvm_read

        d = lvm_read.read(str(LVM), read_from_pickle=False, dump_file=False)[0]["data"]
        out.append(("cantilever", d[:, 1:2] * 9.80665, 1 / np.median(np.diff(d[:, 0])),
                    np.array([6.62, 41.4, 117.5]), None))
    return out


def pyoma2_ssi(acc, fs, fmax):
    from pyoma2.algorithms import SSI
    from pyoma2.setup import SingleSetup

    q = max(1, int(fs / (2.5 * fmax)))
    setup = SingleSetup(acc - acc.mean(axis=0), fs=fs)
    if q > 1:
        setup.decimate_data(q=q)
    alg = SSI(name="ssicov", method="cov", br=40, ordmax=60)
    setup.add_algorithms(alg)
    setup.run_all()
    res = alg.result
    lab = np.asarray(res.Lab)[:, -1] if res.Lab is not None else None
    fn, xi = np.asarray(res.Fn_poles)[:, -1], np.asarray(res.Xi_poles)[:, -1]
    ok = np.isfinite(fn) & (lab == 1 if lab is not None else True)
    return fn[ok], xi[ok]


def report(name, f, z, truth_f, truth_z, dt):
    errs = []
    for k, ft in enumerate(truth_f):
        if f.size == 0:
            errs.append("missed")
            continue
        j = int(np.argmin(np.abs(f / ft - 1)))
        e = f[j] / ft - 1
        if abs(e) > 0.02:
            errs.append("missed")
            continue
        ez = "" if truth_z is None else f", zeta {z[j] / truth_z[k] - 1:+.0%}"
        errs.append(f"{e:+.2%}{ez}")
    spurious = [x for x in f if np.min(np.abs(x / truth_f - 1)) > 0.02 and x < 1.1 * truth_f[-1]]
    print(f"  {name:8s} {dt:6.2f} s  modes: {'; '.join(errs)}  spurious below the top: "
          f"{len(spurious)}")


def main():
    try:
        import pyoma2  # noqa: F401
        have_oma = True
    except ImportError:
        have_oma = False
    try:
        from fcrm.measure import identify_modes
        from fcrm.measure.record import record_from_arrays
        have_fcrm = True
    except ImportError:
        have_fcrm = False
    for name, acc, fs, tf, tz in cases():
        print(name, f"truth {np.round(tf, 2).tolist()} Hz")
        if have_fcrm:
            t0 = time.perf_counter()
            rec = record_from_arrays(np.arange(acc.shape[0]) / fs,
                                     {c: acc[:, i] for i, c in enumerate("xyz"[:acc.shape[1]])})
            ident = identify_modes(rec)
            report("fcrm", ident.frequencies_hz, ident.damping_ratios, tf, tz,
                   time.perf_counter() - t0)
        if have_oma:
            t0 = time.perf_counter()
            try:
                f, z = pyoma2_ssi(acc, fs, 1.5 * tf[-1])
                report("pyOMA2", f, z, tf, tz, time.perf_counter() - t0)
            except Exception as exc:  # report, do not hide
                print(f"  pyOMA2 failed: {type(exc).__name__}: {exc}")


if __name__ == "__main__":
    main()
