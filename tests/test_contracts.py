"""The contracts of the plug-in points: run states, and the planner's own plug-ins meet them."""
import planner.adapter
import planner.figures
from rsm_tune.contracts import OUTCOMES, FiguresHook, RunStatus, Sampler, Target
from tests.conftest import EXPERIMENTS


def test_run_status_is_a_string_with_finished_states():
    assert RunStatus.OK == "ok" and str(RunStatus.FAILED) == "failed" and RunStatus("timeout") is RunStatus.TIMEOUT
    assert [s for s in RunStatus if s.is_finished()] == [RunStatus.OK, RunStatus.FAILED, RunStatus.TIMEOUT,
                                                         RunStatus.SUPERSEDED]
    assert OUTCOMES == ("ok", "failed", "timeout")


def test_the_planner_plugins_are_callables_of_the_contracts():
    assert isinstance(planner.adapter.evaluate, Target)
    assert isinstance(planner.adapter.random_scenarios, Sampler)
    assert isinstance(planner.figures.comparison, FiguresHook)
    # the optional declarations a target may make
    assert {"path_length", "runtime", "min_clearance_m"} <= set(planner.adapter.evaluate.response_names)
    assert callable(planner.adapter.evaluate.validate) and planner.adapter.evaluate.parameter_names
    workshop = str(EXPERIMENTS / "workshop.yaml")  # beside the tests, wherever pytest is started
    scenarios = planner.adapter.random_scenarios({"workshop": workshop}, 3, 5)
    again = planner.adapter.random_scenarios({"workshop": workshop}, 3, 5)
    assert scenarios == again and len(scenarios) == 3 and all("name" in s for s in scenarios)
