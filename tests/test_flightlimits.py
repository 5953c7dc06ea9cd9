"""Issue 36, limits on every flight: which limits a goal holds, the count of flights that kept them, and the
campaigns that count at all (a campaign with neither features nor ``over`` writes what it wrote before)."""
import numpy as np

from rsm_tune.campaign import load_campaign
from rsm_tune.flightlimits import campaign_limits, count_held, held_limits
from tests.campaign_helpers import toy_campaign


def test_held_limits_and_counts():
    assert held_limits("in_range", 0.5, 5) == (0.5, 5) and held_limits("target", 1, 3) == (1, 3)
    assert held_limits("maximize", 2, 9) == (2, None) and held_limits("minimize", 2, 9) == (None, 9)
    assert held_limits("none", 1, 2) == (None, None)
    v = [0.4, 0.5, 0.7, np.nan, 6.0]
    assert count_held(v, 0.5, 5) == {"held": 2, "of": 5}  # a failed flight (NaN) breaks it
    assert count_held(v, None, 5) == {"held": 3, "of": 5} and count_held(v, 0.5, None) == {"held": 3, "of": 5}
    held = count_held(v, 0.5, 5)  # a frozen result (issue 37), its JSON the mapping above
    assert (held.held, held.of, held.summary()) == (2, 5, "2 of 5") and held.to_dict() == {"held": 2, "of": 5}


def test_only_flight_aware_campaigns_count_limits(tmp_path):
    kw = dict(target="toy_targets:valley", factors=[{"name": "x", "low": -1, "high": 2}],
              design={"type": "factorial", "levels": 3}, scenarios=[{"name": "a", "z": 0}, {"name": "b", "z": 1}])
    plain = [{"name": "y", "goal": "minimize", "upper": 2}, {"name": "clear", "goal": "in_range", "lower": 0.7,
                                                            "upper": 2}]
    assert campaign_limits(load_campaign(toy_campaign(tmp_path, "a.yaml", responses=plain, **kw))) == {}
    over = [plain[0], {**plain[1], "over": 0.9}]
    c = load_campaign(toy_campaign(tmp_path, "b.yaml", responses=over, **kw))
    assert campaign_limits(c) == {"y": (None, 2), "clear": (0.7, 2)}


def test_a_flight_check_reads_back_from_optimum_json_and_says_what_breaks_it():
    """Issue 37: optimum.json's ``flights`` entry is a FlightCheck; its to_dict() is the entry again, key for key
    in order, and its summary names the flights that break the limit, the largest breach first."""
    import json

    from rsm_tune.flightlimits import FlightCheck
    entry = {"over": "all", "limit": "c >= 0.5 m", "lower": 0.5, "upper": None, "held": 6, "of": 8, "needed": 8,
             "kept": False, "met": False,
             "broken": [{"flight": "f3", "predicted": 0.3, "by": 0.2}, {"flight": "f1", "predicted": 0.45, "by": 0.05}],
             "text": "c >= 0.5 m on 6 of 8 training flights (predicted)"}
    check = FlightCheck.from_dict(entry)
    assert (check.held, check.of, check.needed, check.kept, check.broken[0]["flight"]) == (6, 8, 8, False, "f3")
    assert json.dumps(check.to_dict()) == json.dumps(entry)
    assert check.summary() == ("c >= 0.5 m on 6 of 8 training flights (predicted); no gains in the box keep it on "
                               "enough flights: f3 by 0.2, f1 by 0.05")
    kept = FlightCheck.from_dict({**entry, "kept": True, "held": 8, "met": True, "broken": []})
    assert kept.summary() == entry["text"]
