"""The README's config example is a valid fcrm config (documentation that cannot rot)."""

import re
from pathlib import Path

from fcrm import load_config


def test_readme_config_example_loads(tmp_path):
    text = (Path(__file__).parents[1] / "README.md").read_text()
    block = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    p = tmp_path / "arm.toml"
    p.write_text(block)
    cfg = load_config(p)
    assert cfg.payload.mass == 0.05 and cfg.beam.section_area == 0.0675 * 0.002
    assert cfg.model.formulation == "consistent" and cfg.drive.screw_lead == 0.01
