"""rsm_tune.preview: a campaign file's design before it runs (issue 37: `design` and `evaluate` in the library)."""
import io

import pandas as pd

from rsm_tune.preview import design_preview, evaluate_preview
from tests.campaign_helpers import toy_campaign


def test_the_design_preview_of_a_rotatable_ccd(tmp_path):
    """Two factors, a rotatable CCD with 5 centre runs: 4 factorial + 4 axial (at +-sqrt 2, outside [low, high])
    + 5 centre = 13 runs; nothing runs."""
    preview = design_preview(toy_campaign(tmp_path))
    assert len(preview.runs) == 13 and preview.outside == ["x", "y"] and preview.aliases is None
    assert (preview.runs["point_type"] == "center").sum() == 5
    assert sorted(abs(preview.runs["x_coded"]).round(6).unique()) == [0, 1, round(2 ** 0.5, 6)]
    csv = pd.read_csv(io.StringIO(preview.to_csv()))
    assert "point_type" not in csv and len(csv) == 13
    lines = preview.summary(rows=5).splitlines()
    assert lines[0] == "toy: ccd design, 13 runs (1 replicate(s), 1 scenario(s))"
    assert lines[-2] == "... and 8 more runs (--format csv or json prints every run)" and len(lines) == 9
    assert preview.to_dict()["outside_levels"] == ["x", "y"] and not (tmp_path / "out").exists()


def test_the_evaluation_preview_names_its_campaign(tmp_path):
    done = evaluate_preview(toy_campaign(tmp_path))
    assert done.to_dict()["campaign"] == "toy" and done.summary().startswith("toy: ccd design\n")
