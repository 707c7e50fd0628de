"""The redraw rule: a training whose attention points miss a task object starts over from a new draw;
one that passes the check is the training it always was."""
from __future__ import annotations

import pytest
import torch

from spanexp import io
from spanexp.pipeline import redraw, stages

TINY = ["task=pick_place", "task.demos.per_position=1", "task.demos.places=[A]", "trainer=smoke", "preview=false",
        "logger=none", "selection.every_n_epochs=1", "selection.start_epoch=1", "selection.trials_per_position=1",
        "selection.raw_rollouts=false", "selection.redraw.epoch=1"]


def _weights(path):
    return torch.load(path, weights_only=True)["state_dict"]


def test_a_draw_whose_points_miss_the_sheet_starts_over_and_one_that_passes_is_unchanged(compose_cfg):
    # every point "misses" at a limit of 1e-6 px: draw 0 is stopped at the check, draw 1 (the last) runs on
    miss = compose_cfg("run", [*TINY, "selection.redraw.max_px=1e-6", "selection.redraw.max_draws=2"])
    final = stages.train_stage(miss, progress=False)
    info = io.read_json(final.parent / "train.json")
    assert info["draws"]["used"] == 1 and info["draws"]["seed"] == redraw.draw_seed(0, 1) != 0
    (entry,) = info["draws"]["rejected"]
    assert entry["draw"] == 0 and entry["seed"] == 0 and set(entry["missed_px"]) == {"block", "sheet"}
    assert [h["epoch"] for h in entry["history"]] == [1]  # stopped at the check, not trained on
    history = info["selection"]["history"]
    assert [h["epoch"] for h in history] == [1, 2] and history[0]["redraw"]["missed"]  # the last draw: on anyway
    assert all(set(h["start_nearest_point_px"]) == {"block", "hand", "sheet"} for h in history)
    meta = torch.load(final, weights_only=False)["spanexp"]
    assert meta["draw"] == {"draw": 1, "seed": redraw.draw_seed(0, 1)}
    assert io.read_json(final.parent / redraw.DRAWS)["rejected"][0]["draw"] == 0
    # points within the limit: no redraw, and the same weights as a training without the rule
    passing = stages.train_stage(compose_cfg("run", [*TINY, "selection.redraw.max_px=1e6"]), progress=False)
    off = stages.train_stage(compose_cfg("run", [*TINY, "selection.redraw.objects=[]"]), progress=False)
    assert io.read_json(passing.parent / "train.json")["draws"] == {"used": 0, "seed": 0, "rejected": []}
    assert "draws" not in io.read_json(off.parent / "train.json") and passing.parent != off.parent
    a, b = _weights(passing), _weights(off)
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_redraw_settings_are_checked_and_stay_out_of_keys_where_off(compose_cfg):
    with pytest.raises(ValueError, match="not among this task's objects"):
        redraw.rule({"objects": ["sheet"]}, ("block", "hand"), 10, 20)
    with pytest.raises(ValueError, match="is not a selection check"):
        redraw.rule({"objects": ["sheet"], "epoch": 25}, ("block", "hand", "sheet"), 10, 20)
    with pytest.raises(ValueError, match="max_px"):
        redraw.rule({"objects": ["sheet"], "max_px": 0}, ("block", "hand", "sheet"), 10, 20)
    with pytest.raises(ValueError, match="max_draws"):
        redraw.rule({"objects": ["sheet"], "max_draws": 0}, ("block", "hand", "sheet"), 10, 20)
    r = redraw.rule({"objects": ["block", "sheet"], "max_px": 10}, ("block", "hand", "sheet"), 10, 20)
    assert r.missed({"block": 2.0, "hand": 30.0, "sheet": 17.7}) == {"sheet": 17.7}
    assert redraw.draw_seed(7, 0) == 7 and len({redraw.draw_seed(7, d) for d in range(4)}) == 4
    # picking names no objects: the rule is off and its keys are those of earlier trainings
    cfg = compose_cfg("run", ["task.demos.per_position=1", "preview=false"])
    assert cfg.selection.redraw.objects == [] and "redraw" not in stages.train_key(cfg, stages.collect_stage(cfg, progress=False))["selection"]
    place = compose_cfg("run", ["task=pick_place", "task.demos.per_position=1", "preview=false"])
    assert list(place.selection.redraw.objects) == ["block", "sheet"]
    with pytest.raises(ValueError, match="selection.redraw.objects"):
        stages.train_stage(compose_cfg("run", ["task.demos.per_position=1", "preview=false", "trainer=smoke",
                                               "logger=none", "selection.redraw.objects=[sheet]"]), progress=False)


@pytest.mark.parametrize("overrides", [[], ["threads=one"], ["task=pick_place", "threads=one"]])
def test_spanexp_train_alone_keys_a_training_as_spanexp_run_does(compose_cfg, overrides):
    """`spanexp-train` has no eval group (with threads=one, one holding only the thread count): its
    selection must still roll out, and key, as `spanexp-run`'s does (it crashed, or keyed apart)."""
    from types import SimpleNamespace

    dataset = SimpleNamespace(manifest={"key": "demos"})
    alone, run = compose_cfg("train", overrides), compose_cfg("run", overrides)
    assert stages.train_key(alone, dataset) == stages.train_key(run, dataset)
    assert stages.train_key(alone, dataset)["selection"]["input_mix"] == 1.0


def test_a_resumed_draw_that_had_failed_its_check_is_stopped_again():
    """Killed between the check's stop and the rejection's record, a draw's last.ckpt holds the failed
    check: the resume must not train that draw on."""
    from types import SimpleNamespace

    from spanexp.pipeline.selection import ClosedLoopSelection
    from spanexp.sim.situation import Situation
    from spanexp.sim.tasks import TaskSpec

    rule = redraw.rule({"objects": ["sheet"]}, ("block", "hand", "sheet"), 10, 20)
    state = {"best": [0.0, -0.1], "history": [{"epoch": 20, "success": 0.0, "redraw": {"missed": {"sheet": 18.2}}}]}
    for last_draw, stops in ((False, True), (True, False)):
        sel = ClosedLoopSelection(TaskSpec(name="pick_place"), Situation(), ["A"], "unused.ckpt",
                                  redraw=rule, last_draw=last_draw)
        sel.load_state_dict(state)
        trainer = SimpleNamespace(should_stop=False)
        sel.on_train_start(trainer, None)
        assert trainer.should_stop is stops and (sel.rejected == {"sheet": 18.2}) is stops
