"""The reproduction report: every reading is run, every claim gets a verdict."""

from __future__ import annotations

import json

import pytest

from exoarm.reports.reproduce import READINGS, TOLERANCES, reproduce


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep") / "reproduce"
    summary = reproduce(out)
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
