"""The one step pipeline (issue 37): up to date or re-made, the manifest, and what was left out and why."""
import hashlib
import json
from functools import partial

from rsm_tune.pipeline import Made, Pipeline, Step


class Counter(Step):
    """Writes its context's text to a.txt; counts how often it is made."""

    name, writes = "a", ("a.txt",)

    def inputs(self):
        return "h-" + self.ctx["text"]

    def make(self):
        self.ctx["made"] += 1
        return Made({"a.txt": self.ctx["text"]}, "a.txt: written")


class Skipped(Step):
    name = "b"

    def left_out(self):
        return "nothing to do"

    def inputs(self):  # never asked: the step is left out first
        raise AssertionError("a left-out step has no inputs")


class Always(Step):
    """No inputs hash: made every time, recorded nowhere."""

    name = "runs"

    def __init__(self, ctx, pipeline, word="ran"):
        super().__init__(ctx, pipeline)
        self.word = word

    def inputs(self):
        return None

    def make(self):
        return Made(note=self.word)


def test_a_step_is_made_then_up_to_date_and_left_out_steps_are_recorded_with_why(tmp_path):
    ctx = {"text": "one", "made": 0}
    steps = [partial(Always, word="runs: 2"), Counter, Skipped]
    pipe = Pipeline(steps, tmp_path)
    assert pipe.run(ctx) == ["runs: 2", "a.txt: written"]
    assert pipe.left == {"b": "nothing to do"}
    manifest = json.loads((tmp_path / "manifest.json").read_text())["steps"]
    assert set(manifest) == {"a"}  # neither the step without inputs nor the left-out one is recorded
    assert manifest["a"] == {"inputs": "h-one", "files": {"a.txt": hashlib.sha256(b"one").hexdigest()[:16]}}
    assert Pipeline(steps, tmp_path).run(ctx) == ["runs: 2", "a.txt: up to date"] and ctx["made"] == 1
    assert Pipeline(steps, tmp_path, force=True).run(ctx) == ["runs: 2", "a.txt: written"] and ctx["made"] == 2
    (tmp_path / "a.txt").write_text("changed by hand")  # a file not as the step wrote it: made again
    assert Pipeline([Counter], tmp_path).run(ctx) == ["a.txt: written"] and (tmp_path / "a.txt").read_text() == "one"
    ctx["text"] = "two"  # other inputs: made again
    assert Pipeline([Counter], tmp_path).run(ctx) == ["a.txt: written"] and ctx["made"] == 4


class Hook(Step):
    """Files the step writes itself (a figures hook): recorded as they are; last time's others removed."""

    name, writes = "figures", ("figures",)

    def inputs(self):
        return "h-" + ",".join(self.ctx)

    def make(self):
        for n in self.ctx:
            (self.pipeline.folder / n).write_text(n)
        return Made(own=list(self.ctx), note=f"figures: {len(self.ctx)} drawn")


def test_files_a_step_wrote_itself_are_recorded_and_stale_ones_removed(tmp_path):
    assert Pipeline([Hook], tmp_path).run(["x.png", "y.png"]) == ["figures: 2 drawn"]
    assert Pipeline([Hook], tmp_path).run(["x.png"]) == ["figures: 1 drawn"]
    assert not (tmp_path / "y.png").exists() and (tmp_path / "x.png").exists()
    files = json.loads((tmp_path / "manifest.json").read_text())["steps"]["figures"]["files"]
    assert files == {"x.png": hashlib.sha256(b"x.png").hexdigest()[:16]}
    assert Pipeline([Hook], tmp_path).run(["x.png"]) == ["figures: up to date"]
