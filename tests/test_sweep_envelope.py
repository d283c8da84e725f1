"""Large envelope maps through the sweep engine equal the envelope computed in one call."""

import tomllib

import numpy as np

from fcrm import load_config
from fcrm.envelope import operating_envelope
from fcrm.sweep import CAPPED, parse_spec, run_sweep

SPEC = """
[base]
"model.modes" = 2
[axes]
"drive.traverse_speed" = { start = 0.05, stop = 0.6, num = 6 }
"payload.mass" = [0.0, 0.05]
[quantity]
name = "%s"
"""


def test_envelope_quantities_match_direct_envelope(tmp_path):
    cfg = load_config(overrides={"model.modes": 2})
    speeds = np.linspace(0.05, 0.6, 6)
    env = operating_envelope(cfg, speeds, [0.0, 0.05])
    for name, ref in (("envelope_max_multiplier", env.max_multiplier),
                      ("envelope_margin", env.margin)):
        out = tmp_path / f"{name}.zarr"
        run_sweep(parse_spec(tomllib.loads(SPEC % name)), out, executor="serial", progress=False)
        ds = run_sweep(parse_spec(tomllib.loads(SPEC % name)), out, executor="serial", resume=True,
                       progress=False).open()
        got, status = ds[name].values, ds["error"].values
        capped = ~np.isfinite(ref)
        assert np.all(status[capped] == CAPPED) and np.all(got[capped] == 1e3)
        assert np.all(status[~capped] == 0)
        np.testing.assert_allclose(got[~capped], ref[~capped], rtol=1e-9)
