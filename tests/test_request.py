"""planner.request: one flight as `rsm-tune plan` asks for it (issue 37: the command's logic in the planner)."""
import pytest
import yaml

from planner.errors import PlanInputError
from planner.request import plan_request
from tests.conftest import EXPERIMENTS, small_workshop

REF = EXPERIMENTS / "workshop.yaml"


def test_the_method_comes_from_the_tuned_file_and_its_unread_parameters_are_said_in_order(tmp_path):
    chosen = tmp_path / "chosen.yaml"
    chosen.write_text(yaml.safe_dump({"params": {"planner": "astar", "k_att": 20.0, "max_turn_deg": 60.0}}))
    said = []
    planned = plan_request(REF, params_file=chosen, param_texts=["max_pitch_deg=30"], say=said.append)
    assert said == [f"warning: {chosen}: params.k_att: astar does not read it (ignored)"]
    assert planned.method == "astar" and planned.result.ok
    # the tuned value and the override reach the plan, as numbers
    assert planned.result.params["max_turn_deg"] == 60.0 and planned.result.params["max_pitch_deg"] == 30.0
    assert planned.to_dict()["world"]["obstacles"] == 23  # experiments/workshop.yaml's 23 boxes


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"param_texts": ["k_att"]}, "--param: expected NAME=VALUE, got 'k_att'"),
    ({"method": "astar", "param_texts": ["k_att=3"]}, "--param: unknown parameter 'k_att' for astar"),
])
def test_bad_overrides_are_plan_input_errors_naming_the_option(kwargs, message):
    with pytest.raises(PlanInputError, match=message):
        plan_request(REF, say=pytest.fail, **kwargs)


def test_a_method_other_than_the_tuned_files_is_refused(tmp_path):
    chosen = tmp_path / "chosen.yaml"
    chosen.write_text(yaml.safe_dump({"params": {"planner": "astar"}}))
    with pytest.raises(PlanInputError, match=r"--method apfa: .* was tuned for astar \(params.planner\)"):
        plan_request(REF, method="apfa", params_file=chosen)


def test_no_path_draws_no_figure(tmp_path):
    """A wall across the whole workshop: no path, and no figure of it (the command then exits 3)."""
    ws = tmp_path / "walled.yaml"
    ws.write_text(yaml.safe_dump(small_workshop(obstacles=[{"name": "wall", "min": [5, 0, 0], "max": [5.5, 10, 6]}])))
    planned = plan_request(ws, method="astar")
    assert not planned.result.ok and len(planned.result.path) < 2
    assert planned.write_figure(tmp_path / "p.png") is False and not (tmp_path / "p.png").exists()
