"""Model files: Table 2 as shipped, and one clear error per kind of invalid input."""

from __future__ import annotations

import math

import numpy as np
import pytest

import exoarm
from exoarm.errors import ModelError
from exoarm.model.load import apply_overrides, parse_assignment


def test_shipped_models_are_listed():
    assert {"paper2023", "planar2"} <= set(exoarm.shipped_models())


def test_paper_model_holds_table_2(paper):
    assert paper.n_joints == 4
    assert [r.a for r in paper.arm.dh] == [0.0, 0.30, 0.40, 0.20, 0.0]
    assert paper.arm.dh[4].fixed and not any(r.fixed for r in paper.arm.dh[:4])
    assert [m.mass for m in paper.arm.masses] == [0.50, 0.3, 0.5]
    assert paper.arm.link_inertia == (0.0, 0.30, 0.40, 0.20)
    assert paper.arm.motor_inertia == (0.80, 0.50, 0.40, 0.60)
    assert [c.K for c in paper.cuffs] == [1.0e4] * 4   # "10e3" is a MATLAB literal
    assert [c.B for c in paper.cuffs] == [1.0e2] * 4
    assert [c.Fmax for c in paper.cuffs] == [2.0, 3.0, 2.0, 1.0]
    assert (paper.controller.H1, paper.controller.H2) == (101.0, 343.0)
    assert paper.variant == "paper" and paper.cuffs[2].axis == (0.0, 0.0, 1.0)
    assert paper.scenario.t_switch == 0.0 and paper.scenario.before_switch == "open"
    assert (paper.solver.rtol, paper.solver.atol) == (1e-3, 1e-6)


def test_stall_torques_agree_with_table_2(paper):
    # Table 2 prints s = [2, 3, 2, 1] N m, independently of Eq. (13)'s s = mu Umax kt / Ra.
    np.testing.assert_allclose(paper.motors.stall_torque, [2.0, 3.0, 2.0, 1.0], rtol=1e-12)


def test_pi_strings_in_dh(paper):
    assert paper.arm.dh[0].alpha == pytest.approx(math.pi / 2)
    assert paper.arm.dh[3].alpha == pytest.approx(-math.pi / 2)
    assert paper.arm.dh[1].offset == pytest.approx(-math.pi / 2)


@pytest.mark.parametrize(("overrides", "field", "problem"), [
    ({"controller.H3": 1.0}, "controller.H3", "unknown key"),
    ({"bogus": {}}, "bogus", "unknown key"),
    ({"arm.friction": [0.3, 0.3]}, "arm.friction", "expected 4 values"),
    ({"controller.H1": float("nan")}, "controller.H1", "finite"),
    ({"controller.H2": float("inf")}, "controller.H2", "finite"),
    ({"masses.2.mass": 0.0}, "masses.2.mass", "> 0"),
    ({"masses.1.mass": -1.0}, "masses.1.mass", "> 0"),
    ({"cuffs.4.Fmax": 0.0}, "cuffs.4.Fmax", "> 0"),
    ({"motors.Ra": [3.0, 0.0, 3.0, 3.0]}, "motors.Ra.2", "> 0"),
    ({"motors.mu": [250.0, 250.0, -1.0, 250.0]}, "motors.mu.3", "> 0"),
    ({"scenario.T": 0.0}, "scenario.T", "> 0"),
    ({"scenario.T": -5.0}, "scenario.T", "> 0"),
    ({"cuffs.3.link": 5}, "cuffs.3.link", "no link 5"),
    ({"cuffs.1.axis": "w"}, "cuffs.1.axis", "x, y, z"),
    ({"dynamics.variant": "magic"}, "dynamics.variant", "one of"),
    ({"solver.method": "euler"}, "solver.method", "one of"),
    ({"controller.H1": "fast"}, "controller.H1", "expected a number"),
    ({"arm.motor_inertia": [0.0, 0.0, 0.0, 0.0], "arm.link_inertia": [0.0, 0.0, 0.0, 0.0]},
     "arm", "not positive definite"),
])
def test_invalid_fields_get_one_line_naming_them(overrides, field, problem):
    with pytest.raises(ModelError) as exc:
        exoarm.load_model("paper2023", overrides)
    msg = str(exc.value)
    assert "\n" not in msg
    assert f": {field}" in msg and problem in msg, msg


def test_paper_variant_needs_the_paper_arm(planar):
    with pytest.raises(ModelError, match="dynamics.variant: 'paper' needs the paper's 4-joint"):
        planar.with_overrides({"dynamics.variant": "paper"})


def test_unknown_model_and_bad_toml(tmp_path):
    with pytest.raises(ModelError, match="no such file"):
        exoarm.load_model("nope")
    bad = tmp_path / "bad.toml"
    bad.write_text("[arm\n")
    with pytest.raises(ModelError, match="not valid TOML"):
        exoarm.load_model(bad)


def test_any_chain_of_one_to_seven_joints_loads(tmp_path):
    def chain(n):
        twist = ('"pi/2"', "0.0")
        rows = "\n".join(f"  {{ a = 0.2, alpha = {twist[i % 2]} }}," for i in range(n))
        return f"""
[arm]
dh = [
{rows}
]
motor_inertia = 0.1
[[masses]]
link = {n}
mass = 1.0
[motors]
kt = 0.002
ke = 0.001
Ra = 3.0
mu = 100.0
Umax = 12.0
[controller]
H1 = 1.0
H2 = 1.0
a = 0.0
b = 0.0
c = 0.0
P1 = 1.0
P2 = -1.0
[scenario]
theta_ds = 0.1
T = 1.0
"""
    for n in range(1, 8):
        f = tmp_path / f"chain{n}.toml"
        f.write_text(chain(n))
        m = exoarm.load_model(f)
        assert m.n_joints == n
        r = exoarm.simulate(m)
        assert r.theta.shape == (1001, n)
    f = tmp_path / "chain8.toml"
    f.write_text(chain(8))
    with pytest.raises(ModelError, match="arm.dh: needs 1 to 7"):
        exoarm.load_model(f)


def test_set_parsing_and_paths(paper):
    assert parse_assignment("controller.H1=120") == ("controller.H1", 120)
    assert parse_assignment("arm.friction=[0.1, 0.2, 0.3, 0.4]")[1] == [0.1, 0.2, 0.3, 0.4]
    assert parse_assignment("dynamics.variant=rigid-body")[1] == "rigid-body"
    with pytest.raises(ModelError, match="expected PATH=VALUE"):
        parse_assignment("controller.H1")
    raw = apply_overrides(paper.source, {"cuffs.3.axis": "y", "arm.friction.2": 0.5})
    assert raw["cuffs"][2]["axis"] == "y" and raw["arm"]["friction"][1] == 0.5
    assert paper.source["cuffs"][2]["axis"] == "z"  # the original is untouched
    with pytest.raises(ModelError, match="index must be 1..4"):
        apply_overrides(paper.source, {"cuffs.9.K": 1.0})
    m = paper.with_overrides({"cuffs.3.axis": "y", "controller.H1": 7})
    assert m.cuffs[2].axis == (0.0, 1.0, 0.0) and m.controller.H1 == 7.0
