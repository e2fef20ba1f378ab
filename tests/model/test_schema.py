"""Model files: Table 2 as shipped, one clear error per kind of invalid input, and the
model as the one source of truth (overrides start from its dataclasses)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import exoarm
from exoarm.errors import ModelError
from exoarm.model.load import apply_overrides, parse_assignment
from exoarm.model.schema import build_model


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
    ({"dynamics.variant": "magic"}, "dynamics.variant",
     "unknown dynamics type 'magic' (types: paper, rigid-body)"),
    ({"solver.method": "euler"}, "solver.method", "unknown method type 'euler' (types: bs23,"),
    ({"solver.method": "rk4", "solver.step_control": "adaptive"}, "solver.step_control",
     "no error estimate"),
    ({"controller.H1": "fast"}, "controller.H1", "expected a number"),
    ({"controller.type": "pid"}, "controller.type", "unknown controller type 'pid' (types:"),
    ({"human.type": 3}, "human.type", "unknown human type 3"),
    ({"controller.a": 0.5}, "controller.a", "moved: write it as desired_force.a"),
    ({"controller.P2": -1.0}, "controller.P2", "moved: write it as force_sensor.P2"),
    ({"desired_force.c": [1, 2]}, "desired_force.c", "expected a number"),
    ({"scenario.theta_ds": [0.1, 0.2]}, "scenario.theta_ds", "expected 4 values"),
    ({"cuffs.2.K": -1.0}, "cuffs.2.K", ">= 0"),
    ({"cuffs.2.spring": 1.0}, "cuffs.2.spring", "unknown key (allowed: B, Fmax, K, axis,"),
    ({"arm.dh.1.alpha": "pi/0"}, "arm.dh.1.alpha", "divides pi by zero"),
    ({"arm.dh.1.alpha": ".pi"}, "arm.dh.1.alpha", "a multiple of pi like"),
    ({"arm.dh.1.alpha": "-.pi/2"}, "arm.dh.1.alpha", "a multiple of pi like"),
    ({"solver.rtol": 5.0}, "solver.rtol", "must be < 1"),
    ({"solver.rtol": 1.0}, "solver.rtol", "must be < 1"),
    # the name is the default run folder runs/NAME: never a path out of runs/, nor runs/
    ({"model.name": "../../victim"}, "model.name", "must be a folder name"),
    ({"model.name": "a/b"}, "model.name", "must be a folder name"),
    ({"model.name": ""}, "model.name", "must be a folder name"),
    ({"model.name": ".."}, "model.name", "must be a folder name"),
    ({"model.name": [1, 2]}, "model.name", "expected a string"),
    ({"model.name": "D:victim"}, "model.name", "must be a folder name"),
    ({"model.description": [1]}, "model.description", "expected a string"),
])
def test_invalid_fields_get_one_line_naming_them(overrides, field, problem):
    with pytest.raises(ModelError) as exc:
        exoarm.load_model("paper2023", overrides)
    msg = str(exc.value)
    assert "\n" not in msg
    assert f": {field}" in msg and problem in msg, msg


def test_a_model_file_without_a_name_is_named_by_its_file(tmp_path):
    from importlib import resources

    text = (resources.files("exoarm.model") / "models" / "paper2023.toml").read_text()
    lines = [ln for ln in text.splitlines() if not ln.startswith("name")]
    assert len(lines) == len(text.splitlines()) - 1  # the one name line of [model]
    path = tmp_path / "my arm.toml"
    path.write_text("\n".join(lines))
    assert exoarm.load_model(path).name == "my arm"  # not the path: runs/<path> was it
    bom = tmp_path / "notepad.toml"  # as Windows' Notepad saves it
    bom.write_bytes(b"\xef\xbb\xbf" + "\n".join(lines).encode())
    assert exoarm.load_model(bom).name == "notepad"
    odd = tmp_path / ".toml"  # a file name that is no folder name
    odd.write_text("\n".join(lines))
    assert exoarm.load_model(odd).name == "model"


def test_a_file_not_in_utf8_is_one_line(tmp_path):
    bad = tmp_path / "binary.toml"
    bad.write_bytes(b"\xff\xfe\x00bad")
    with pytest.raises(ModelError, match=r"binary.toml: not a text file in UTF-8 \(byte 0") as exc:
        exoarm.load_model(bad)
    assert "\n" not in str(exc.value)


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


def test_a_boolean_or_a_broken_component_file_is_named_as_written(paper, tmp_path):
    with pytest.raises(ModelError) as exc:
        paper.with_overrides({"controller.H1": True})
    assert str(exc.value).endswith("controller.H1: expected a number, got true")
    broken = tmp_path / "ctl.py"
    broken.write_text("import exoarm\n\ndef law(s)\n    return 0.0\n")
    with pytest.raises(ModelError) as exc:
        exoarm.load_model("paper2023", {"model.components": [str(broken)]})
    assert str(exc.value).endswith("model.components.1: ctl.py: SyntaxError: expected ':' "
                                   "(line 3)")
    with pytest.raises(ModelError, match="expected an integer, got false"):
        paper.with_overrides({"solver.substeps": False})


def test_a_syntax_error_in_a_module_a_component_file_imports_names_that_module(
        tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(tmp_path))
    (tmp_path / "helper_with_typo.py").write_text("x = 1\ny = (\n")
    user = tmp_path / "ctl2.py"
    user.write_text("import helper_with_typo\n")
    with pytest.raises(ModelError) as exc:
        exoarm.load_model("paper2023", {"model.components": [str(user)]})
    msg = str(exc.value)
    assert "ctl2.py: SyntaxError: " in msg and msg.endswith("(helper_with_typo.py, line 2)")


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
[desired_force]
a = 0.0
b = 0.0
c = 0.0
[force_sensor]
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
        assert m.n_joints == n and len(m.arm.dh) == n
    r = exoarm.simulate(m)  # the longest chain runs too (each structure compiles once)
    assert r.theta.shape == (1001, 7) and r.stats.status == 0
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
    mapping = paper.to_mapping()
    raw = apply_overrides(mapping, {"cuffs.3.axis": "y", "arm.friction.2": 0.5})
    assert raw["cuffs"][2]["axis"] == "y" and raw["arm"]["friction"][1] == 0.5
    assert mapping["cuffs"][2]["axis"] == [0.0, 0.0, 1.0]  # the original is untouched
    with pytest.raises(ModelError, match="index must be 1..4"):
        apply_overrides(mapping, {"cuffs.9.K": 1.0})
    m = paper.with_overrides({"cuffs.3.axis": "y", "controller.H1": 7})
    assert m.cuffs[2].axis == (0.0, 1.0, 0.0) and m.controller.H1 == 7.0


@pytest.mark.parametrize("name", ["paper2023", "planar2"])
def test_a_model_is_its_own_file(name):
    """to_mapping writes every field; building from it gives the same model, so
    overrides and worker processes need nothing but the dataclasses."""
    model = exoarm.load_model(name)
    assert build_model(model.to_mapping(), origin=name) == model
    again = model.with_overrides({"controller.H1": 7.0}).with_overrides({"controller.H1": 101.0
                                                                          if name == "paper2023"
                                                                          else 2.0})
    assert again == model


def test_components_and_their_parameters(paper):
    assert paper.controller.type == "hybrid" and paper.controller.params == {"H1": 101.0,
                                                                             "H2": 343.0}
    assert (paper.desired_force.type, paper.desired_force.c) == ("paper", 0.5)
    assert (paper.force_sensor.P1, paper.force_sensor.P2) == (1.0, -1.0)
    assert paper.human.type == "cuff-springs" and paper.cuffs[3].lever == 0.20
    assert paper.scenario.intent.type == "step" and paper.scenario.theta_ds == (0.25,) * 4
    assert paper.scenario.omega_ds == (0.0,) * 4  # declared default
    assert paper.solver.method == "dopri5" and paper.solver.step_control == "adaptive"
    assert exoarm.load_model("paper2023", {"solver.method": "rk4"}).solver.step_control == "fixed"
    with pytest.raises(AttributeError, match="no parameter 'H3'"):
        paper.controller.H3  # noqa: B018


def test_loading_compiles_nothing():
    """model/ is data and validation: a fresh process loads the paper's model without
    compiling a kernel (the simulation's kernels are still uncompiled afterwards). How
    long it takes is the benchmark's (``make bench``)."""
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent("""
        import gc
        import exoarm
        m = exoarm.load_model("paper2023")
        from numba.core.dispatcher import Dispatcher
        kernels = [d for d in gc.get_objects() if isinstance(d, Dispatcher)
                   and d.py_func.__module__.startswith("exoarm")]
        print(len(kernels), sum(len(d.overloads) for d in kernels))
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    kernels, compiled = out.stdout.split()
    assert int(kernels) > 20 and int(compiled) == 0  # the kernels exist, none is compiled


@pytest.mark.parametrize("overrides", [
    {"cuffs.2.K": 900.0, "masses.1.mass": 1.3},
    {"controller.type": "pd-gravity", "controller.Kp": 7.0},
    {"arm.friction.2": 0.5, "scenario.theta0": [0.1, 0.2, 0.3, 0.4]},
    {"control_loop.rate_hz": 500.0, "cuffs.3.axis": "y"},
])
def test_overrides_in_place_build_the_deep_copy_s_model(paper, overrides):
    from exoarm.model.load import apply_overrides
    from exoarm.model.schema import build_model

    before = paper.to_mapping()
    fast = paper.with_overrides(overrides)
    slow = build_model(apply_overrides(paper.to_mapping(), overrides), origin=paper.name)
    assert fast == slow and fast != paper
    assert paper.to_mapping() == before  # the model it came from is untouched
    mapping = paper.to_mapping()
    assert apply_overrides(mapping, overrides) is not mapping and mapping == before


@pytest.mark.parametrize("check, good, bad", [
    ("number", [0.0, -0.0, -1.5, 2e300], [math.nan, math.inf, -math.inf]),
    ("positive", [5e-324, 2.0, 1e300], [0.0, -0.0, -1.0, math.nan, math.inf]),
    ("nonnegative", [0.0, -0.0, 3.0], [-5e-324, -1.0, math.nan, math.inf]),
])
def test_vectors_of_floats_pass_and_fail_as_each_value_does(check, good, bad):
    from exoarm.model.schema import Checker

    ck = Checker("m")
    got = ck.vector(good, "arm.friction", len(good), check)
    assert [math.copysign(1.0, g) * abs(g) for g in got] == good
    assert [math.copysign(1.0, g) for g in got] == [math.copysign(1.0, v) for v in good]
    for b in bad:
        with pytest.raises(ModelError) as one:
            ck.checked(b, "arm.friction.2", check)
        with pytest.raises(ModelError) as whole:
            ck.vector([good[-1], b], "arm.friction", 2, check)
        assert str(whole.value) == str(one.value) and "arm.friction.2: " in str(one.value)


def test_a_model_of_numpy_floats_is_the_model_of_floats(paper):
    """NumPy scalars and ints take each value's own check; plain floats a shortcut."""
    def other(v):
        if isinstance(v, dict):
            return {k: other(x) for k, x in v.items()}
        if isinstance(v, list):
            return [other(x) for x in v]
        return np.float64(v) if type(v) is float else v

    def leaves(v):
        if isinstance(v, dict):
            return [x for y in v.values() for x in leaves(y)]
        if isinstance(v, list):
            return [x for y in v for x in leaves(y)]
        return [v]

    raw = paper.to_mapping()
    built = build_model(other(raw), origin="paper2023")
    assert built == build_model(raw, origin="paper2023")
    numbers = [x for x in leaves(built.to_mapping()) if isinstance(x, float)]
    assert len(numbers) > 50 and all(type(x) is float for x in numbers)  # no NumPy leaks
