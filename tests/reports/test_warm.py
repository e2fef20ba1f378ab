from exoarm.model.load import load_model
from exoarm.reports import reproduce, warm
from exoarm.reports.compare import LIBRARY
from exoarm.simulation.choice import loop_choice


def _readings() -> set:
    """The loops of the study's readings, at every tolerance the job runs."""
    return {loop_choice(reproduce._model("paper2023", r, tol))
            for r in reproduce.READINGS for tol in reproduce.TOLERANCES}


def test_the_child_warms_exactly_the_loops_the_job_runs():
    warmed = [loop_choice(m) for m in warm.loops("paper2023")]
    readings = _readings()
    laws = {loop_choice(load_model("paper2023", {"controller.type": c})) for c in LIBRARY}
    assert len(set(warmed)) == 3 and readings | laws == set(warmed)


def test_for_the_full_study_it_also_warms_the_comparisons_lagrangian_loops():
    warmed = [loop_choice(m) for m in warm.loops("paper2023", "full")]
    readings = _readings()
    laws = {loop_choice(load_model("paper2023", {**r.overrides, "controller.type": c}))
            for r in reproduce.READINGS for c in LIBRARY}
    assert len(set(warmed)) == 4 and readings | laws == set(warmed)
    assert warmed[:3] == [loop_choice(m) for m in warm.loops("paper2023")]
