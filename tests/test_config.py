"""Config validation: defaults, overrides, every bad input -> exit 2, one line naming the key."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

import fcrm.cli
from fcrm import ConfigError, load_config
from fcrm.modal import modal_analysis


def test_defaults_are_the_paper_arm():
    c = load_config()
    assert c.beam.length == 0.4 and c.beam.density == 2030 and c.beam.youngs_modulus == 25e9
    assert c.beam.section_area == pytest.approx(1.35e-4)
    assert c.beam.section_second_moment == pytest.approx(0.0675 * 0.002**3 / 12)
    assert c.damping.ratios([1.0, 2.0]) == [0.01, 0.01]


def test_rectangular_section_and_dimensionless_damping(tmp_path):
    p = tmp_path / "arm.toml"
    p.write_text('[beam]\nwidth = 0.0675\nthickness = 0.002\n[damping]\ndimensionless = 0.1\n'
                 '[payload]\nmass = 0.05\n')
    c = load_config(p)
    assert c.beam.section_area == pytest.approx(1.35e-4)
    assert c.damping.ratios([3.5, 22.0]) == pytest.approx([0.1 / 3.5, 0.1 / 22.0])
    assert c.payload.mass == 0.05
    with pytest.raises(ValidationError):
        c.payload.mass = 1.0  # immutable


BAD = [
    ("beam.length=-1", "beam.length"),
    ("beam.length=0", "beam.length"),
    ("beam.density=nan", "beam.density"),
    ("beam.youngs_modulus=inf", "beam.youngs_modulus"),
    ("beam.length=abc", "beam.length"),
    ("payload.mass=-0.1", "payload.mass"),
    ("model.modes=0", "model.modes"),
    ("beam.colour=3", "beam.colour"),
    ("nosuch.key=3", "nosuch.key"),
    ("damping.ratio=-0.1", "damping.ratio"),
    ("model.formulation=other", "model.formulation"),
    ("beam.wall=0.001", "beam.wall"),
    ("beam.material=wood", "beam.material"),
    ("beam.section=hexagon", "beam.section"),
    ("beam.poisson_ratio=0.6", "beam.poisson_ratio"),
]


@pytest.mark.parametrize("item,key", BAD)
def test_bad_overrides_exit_2_one_line(item, key, capsys):
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(["modes", "--set", item])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and key in err and "Traceback" not in err


def test_bad_file_exits_2(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text("[beam]\nlength = 'long'\n")
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(["modes", "--config", str(p)])
    assert exc.value.code == 2 and "beam.length" in capsys.readouterr().err
    p.write_text("[beams]\nlength = 1\n")
    with pytest.raises(ConfigError, match="beams"):
        load_config(p)
    with pytest.raises(ConfigError, match="not found"):
        load_config(tmp_path / "missing.toml")


@settings(max_examples=40, deadline=None)
@given(L=st.floats(0.05, 3.0), rho=st.floats(500, 9000), E=st.floats(1e8, 3e11),
       b=st.floats(0.005, 0.2), h=st.floats(0.0005, 0.02), mt=st.floats(0, 20),
       jt=st.floats(0, 1e-2), n=st.integers(1, 8))
def test_valid_configs_give_increasing_positive_frequencies(L, rho, E, b, h, mt, jt, n):
    c = load_config(overrides={"beam.length": L, "beam.density": rho, "beam.youngs_modulus": E,
                               "beam.width": b, "beam.thickness": h, "payload.mass": mt,
                               "payload.rotary_inertia": jt, "model.modes": n})
    f = modal_analysis(c).frequencies_hz
    assert len(f) == n and np.all(f > 0) and np.all(np.diff(f) > 0)
    assert all(math.isfinite(v) for v in f)


def test_paper_arm_by_its_dimensions_one_dimension_changes_alone(capsys):
    # the built-in arm is the 67.5 mm x 2 mm rectangle: A and I exactly the paper's numbers
    b = load_config().beam
    assert (b.width, b.thickness) == (0.0675, 0.002)
    assert b.section_area == 1.35e-4 and b.section_second_moment == 4.5e-11
    thick = load_config(overrides={"beam.thickness": 0.004}).beam
    assert thick.section_second_moment == pytest.approx(0.0675 * 0.004**3 / 12, rel=1e-14)
    assert thick.section_area == pytest.approx(0.0675 * 0.004, rel=1e-14)
    with pytest.raises(SystemExit) as exc:
        fcrm.cli.main(["modes", "--set", "beam.thickness=0.004", "--json"])
    assert exc.value.code == 0
    capsys.readouterr()
    # a section given by area and second moment: one dimension is a one-line error naming
    # the keys to give; the whole section replaces it
    direct = load_config(overrides={"beam.area": 1e-4, "beam.second_moment": 1e-11})
    with pytest.raises(ConfigError, match=r"beam\.thickness: .*beam\.width and beam\.thickness"):
        direct.with_overrides({"beam.thickness": 0.003})
    whole = direct.with_overrides({"beam.thickness": 0.003, "beam.width": 0.05})
    assert whole.beam.section_area == pytest.approx(0.05 * 0.003, rel=1e-14)


def test_material_by_name_and_values_override_it():
    steel = load_config(overrides={"beam.material": "steel"}).beam
    assert (steel.density, steel.youngs_modulus) == (7850.0, 210e9)
    mixed = load_config(overrides={"beam.material": "steel", "beam.density": 7000.0}).beam
    assert (mixed.density, mixed.youngs_modulus) == (7000.0, 210e9)
    # a new material replaces the old one's properties, not the values given with it
    alu = load_config(overrides={"beam.material": "steel"}).with_overrides(
        {"beam.material": "aluminium_6061"}).beam
    assert alu.density == 2700.0 and alu.allowable_stress == 276e6
