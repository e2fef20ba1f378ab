"""The reproduction report: every reading is run, every claim gets a verdict."""

from __future__ import annotations

import json

import numpy as np
import pytest

from exoarm.reports.reproduce import READINGS, TOLERANCES, reproduce


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "reproduce"
    summary = reproduce(out, study="quick")
    return out, summary


def test_every_reading_and_tolerance_is_run(report):
    out, summary = report
    runs = {(r["reading"], r["tol"]) for r in summary["runs"]}
    assert runs == {(rd.key, tol) for rd in READINGS for tol in TOLERANCES}
    on_disk = json.loads((out / "summary.json").read_text())
    assert len(on_disk["runs"]) == len(READINGS) * len(TOLERANCES)


def test_report_table_has_a_verdict_per_claim_and_reading(report):
    out, summary = report
    text = (out / "report.md").read_text()
    for claim in ("converge to 0.25 rad", "track their desired values", "RMS(e_F4) = 0.46 N",
                  "BCMO"):
        assert claim in text
    rows = [ln for ln in text.splitlines() if ln.startswith("| ") and "hold" in ln]
    assert len(rows) == 3 * len(READINGS) * len(TOLERANCES)
    printed = next(r for r in summary["runs"]
                   if r["reading"] == "printed" and r["tol"] == "ode45 default")
    assert f"{printed['claims']['rms_eF4']:.3f} N" in text


def test_verdicts_follow_the_numbers(report):
    _, summary = report
    for r in summary["runs"]:
        c = r["claims"]
        assert c["converges"] == (c["max_final_error"] <= 0.0125)
        assert c["rms_eF4_matches"] == (abs(c["rms_eF4"] - 0.46) < 0.005)
        assert c["tracks"] == (max(c["track_ratio"]) <= 0.10)


def test_figures_are_written(report):
    out, _ = report
    assert (out / "fig5_interaction_forces.png").stat().st_size > 10_000
    for rd in READINGS:
        assert (out / "readings" / rd.key / "fig3_joint_angles.png").exists()
        assert (out / f"landscape_{rd.key}.png").stat().st_size > 10_000


def test_study_numbers_are_consistent(report):
    out, summary = report
    study = summary["study"]
    text = (out / "report.md").read_text()
    assert "Is the paper's optimum real?" in text
    for rd in study["readings"].values():
        grid = np.array(rd["grid"])
        assert grid.shape == (12, 12)
        assert rd["grid_min"] == np.min(grid)
        g = np.array(rd["grid_axis"])
        i, j = np.unravel_index(np.argmin(grid), grid.shape)
        assert rd["grid_argmin"] == [g[j], g[i]]
        assert rd["paper_point_rank"] == 1 + int(np.sum(grid < rd["at_paper_point"]))
        for name, m in rd["methods"].items():
            assert m["runs"] == 20 and m["nfev"] == 18, name
            pts = np.array(m["points"])
            assert np.all((pts >= 1) & (pts <= 500))
            assert m["best_min"] <= m["best_median"] <= m["best_max"]
            near = np.all(np.abs(pts - [101, 343]) <= 25, axis=1).sum()
            assert m["near_paper_point"] == near
        assert rd["label"] in text


def test_study_grid_value_is_the_simulated_objective(report):
    import exoarm

    _, summary = report
    rd = summary["study"]["readings"]["printed"]
    g = rd["grid_axis"]
    from exoarm.reports.optimization_study import STUDY_TOL

    r = exoarm.simulate(exoarm.load_model("paper2023", {
        **STUDY_TOL, "scenario.T": 2.0,
        "controller.H1": g[3], "controller.H2": g[7]}))
    assert rd["grid"][7][3] == pytest.approx(r.metrics.rms_eF[3], rel=1e-12)


def test_five_findings_at_the_top_follow_the_runs(report):
    out, summary = report
    text = (out / "report.md").read_text()
    head = text.split("## Findings", 1)[1].strip().split("\n\n", 1)[0].splitlines()
    assert len(head) == 5 and all(line.startswith("- ") for line in head)
    assert text.index("## Findings") < text.index("## Readings")
    conv = [r for r in summary["runs"] if r["tol"] == "converged"]
    converging = sum(r["claims"]["converges"] for r in conv)
    assert f"converge to 0.25 rad under {converging} of {len(conv)} readings" in head[1]
    printed_step = summary["controllers"]["runs"]["printed/step"]
    assert f"{printed_step['ranking'][0]} wins" in head[3] or "hybrid law wins" in head[3]
    printed = next(r for r in summary["runs"]
                   if r["reading"] == "printed" and r["tol"] == "ode45 default")
    assert f"{printed['claims']['rms_eF4']:.3f} N as the paper ran it" in head[0]
    assert "0.46 N (not matched)" in head[0]
    near = sum(rd["methods"]["BCMO"]["near_paper_point"]
               for rd in summary["study"]["readings"].values())
    assert head[4].startswith(f"- {near} of ")
    assert "tuned the same way (100 evaluations" in head[3]
    assert summary["findings"] == head


def test_run_times_exclude_compilation(report):
    _, summary = report
    for r in summary["runs"]:
        assert 0 < r["wall_time_s"] < 60 and r["compile_time_s"] >= 0


def test_the_report_goes_into_the_docs_with_its_figures(report, tmp_path):
    from exoarm.reports.publish import publish

    out, _ = report
    page = publish(out, tmp_path)
    text = page.read_text()
    assert text.split("\n", 1)[1] == (out / "report.md").read_text().replace(
        "](fig", "](reproduction/fig").replace("](landscape", "](reproduction/landscape"
                                                ).replace("](compare", "](reproduction/compare")
    shown = sorted(p.name for p in (tmp_path / "reproduction").iterdir())
    assert shown == sorted(["fig3_joint_angles.png", "fig4_joint_velocities.png",
                            "fig5_interaction_forces.png",
                            *[f"landscape_{rd.key}.png" for rd in READINGS],
                            *[f"compare_{sc}_{kind}.png" for sc in ("step", "minimum_jerk")
                              for kind in ("angles", "forces")]])


def test_controller_comparison_is_tuned_and_ranked(report):
    out, summary = report
    cmp = summary["controllers"]
    assert json.loads((out / "controllers.json").read_text())["runs"].keys() == cmp["runs"].keys()
    assert set(cmp["runs"]) == {"printed/step", "printed/minimum-jerk"}
    text = (out / "report.md").read_text()
    for c in cmp["runs"].values():
        values = [c["controllers"][k]["objective"] for k in c["ranking"]]
        assert values == sorted(values) and len(values) == 6
        for e in c["controllers"].values():
            assert e["tuning"]["BCMO"]["nfev"] == e["tuning"]["CMA-ES"]["nfev"] == 100
            assert e["objective"] == e["tuning"]["BCMO"]["objective"]
        assert f"| {c['ranking'][0]} |" in text
    assert (out / "compare_minimum_jerk_voltages.png").stat().st_size > 10_000


def test_hardware_section_is_the_sampled_runs(report):
    import exoarm
    from exoarm.reports.compare import LIBRARY
    from exoarm.reports.hardware import LOOP, PAPER, SPREAD
    from exoarm.reports.optimization_study import STUDY_TOL

    out, summary = report
    hw = summary["hardware"]
    assert json.loads((out / "hardware.json").read_text())["rows"].keys() == hw["rows"].keys()
    assert set(hw["rows"]) == {PAPER, *LIBRARY}
    assert sorted(hw["uncertain"]) == sorted(
        [f"cuffs.{c}.{f}" for c in range(1, 5) for f in "KB"]
        + [f"masses.{i}.mass" for i in range(1, 4)])
    # the paper's gains, continuous and at 1 kHz with one sample of delay, run here alone
    m = exoarm.load_model("paper2023", {**STUDY_TOL, "scenario.T": 2.0})
    cont = exoarm.simulate(m, metrics="forces").metrics.rms_eF[3]
    samp = exoarm.simulate(m.with_overrides(LOOP), metrics="forces").metrics.rms_eF[3]
    row = hw["rows"][PAPER]
    assert row["continuous"] == cont and row["sampled_nominal"] == samp and samp != cont
    tuned = summary["controllers"]["runs"]["printed/step"]["controllers"]
    for c, e in tuned.items():
        assert hw["rows"][c]["continuous"] == e["objective"]
        assert hw["rows"][c]["gains"] == e["gains"]
    for r in hw["rows"].values():
        s = r["stats"]
        assert s["q05"] <= s["median"] <= s["q95"] <= s["worst"]
    assert hw["spread"] == SPREAD and hw["samples"] == 6
    text = (out / "report.md").read_text()
    assert "## On hardware" in text and f"| {PAPER} | {cont:.4f} | {samp:.4f} |" in text
    assert f"{row['stats']['q95']:.4f} N for the paper's gains" in summary["findings"][3]


def _timeless(x):
    """x without its timings (``seconds``, wall and compile times), which differ by run."""
    if isinstance(x, dict):
        return {k: _timeless(v) for k, v in x.items()
                if k not in ("seconds", "wall_time_s", "compile_time_s")}
    if isinstance(x, list):
        return [_timeless(v) for v in x]
    return x


def test_on_a_dask_cluster_the_batches_go_there_with_the_local_numbers(report, client,
                                                                       tmp_path, monkeypatch):
    # reproduce --scheduler: the study's grids and optimizers, the comparison's tunings
    # and the hardware section's samples go to the cluster, and every number is the
    # local run's
    import exoarm.simulation.cluster as cluster

    sent = []
    real = cluster.run_batch

    def counting(c, m, rows, metrics, progress=None):
        rows = list(rows)
        sent.append((m.controller.type, m.control_loop.rate_hz, len(rows)))
        return real(c, m, rows, metrics, progress)

    monkeypatch.setattr(cluster, "run_batch", counting)
    there = reproduce(tmp_path / "r", study="quick", client=client)
    _, here = report
    for key in ("study", "controllers", "hardware"):
        assert _timeless(there[key]) == _timeless(here[key]), key
    assert there["findings"] == here["findings"]
    grids = [s for s in sent if s == ("hybrid", None, 12 * 12 + 1)]
    assert len(grids) == len(READINGS)                     # each reading's grid
    from exoarm.reports.compare import LIBRARY

    assert {c for c, rate, _ in sent if rate is None} == set(LIBRARY)  # the tunings
    assert len([s for s in sent if s[1] == 1000.0]) == 1 + len(LIBRARY)  # the hardware
