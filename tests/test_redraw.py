"""The redraw rule: a training whose attention points miss a task object starts over from a new draw;
one that passes the check is the training it always was."""
from __future__ import annotations

import pytest
import torch

from spanexp import io
from spanexp.pipeline import redraw, specs, stages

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
    # unset objects: the task's for a model with a point loss, none (the rule off, out of the key) for the others
    base = ["task.demos.per_position=1", "task.demos.ghosts=0", "preview=false"]
    dataset = stages.collect_stage(compose_cfg("run", base), progress=False)
    key = lambda *o: stages.train_key(compose_cfg("run", [*base, *o]), dataset)["selection"].get("redraw")
    assert key() == {"objects": ["block"], "max_px": 10.0, "epoch": 20, "max_draws": 6, "until_epoch": 150}
    for other in (["model=softmax_lstm"], ["model=dsae_lstm"], ["model=mrae"], ["alpha=zero"], ["model.alpha=null"]):
        assert key(*other) is None, other
    assert key("model=softmax_lstm", "selection.redraw.objects=[block]")["objects"] == ["block"]  # named: any model
    assert key("selection.redraw.objects=[]") is None
    with pytest.raises(ValueError, match="give a list of objects"):
        key("selection.redraw.objects=block")
    place = compose_cfg("run", ["task=pick_place", "task.demos.per_position=1", "preview=false"])
    assert specs.redraw_settings(place)["objects"] == ["block", "sheet"] and place.selection.redraw.until_epoch is None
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


def _run_checks(rule, block_px_by_epoch, monkeypatch, last_draw=False):
    """Drive the selection's checks through epochs with the block point at the given distances."""
    from contextlib import nullcontext
    from types import SimpleNamespace

    from spanexp.pipeline import selection as selection_mod
    from spanexp.sim.situation import Situation
    from spanexp.sim.tasks import TaskSpec

    monkeypatch.setattr(selection_mod, "save_checkpoint", lambda trainer, path: None)
    sel = selection_mod.ClosedLoopSelection(TaskSpec(name="picking"), Situation(), ["A"], "unused.ckpt",
                                            redraw=rule, last_draw=last_draw)
    module = SimpleNamespace(net=SimpleNamespace(stage=0), has_average=False, averaged=nullcontext,
                             log=lambda *a, **k: None, selectable=lambda epoch: True)
    trainer = SimpleNamespace(should_stop=False, callback_metrics={"train/loss": 0.1}, current_epoch=0)
    for epoch, px in block_px_by_epoch.items():
        sel.rollouts = lambda m, px=px: (0.5, {"block": px, "hand": 1.0})
        trainer.current_epoch = epoch - 1
        sel.on_train_epoch_end(trainer, module)
        if trainer.should_stop:
            break
    return sel, trainer


def test_until_epoch_repeats_the_check_so_a_block_point_lost_late_starts_the_draw_over(monkeypatch):
    """Session 52's failed picking draw kept its block point to epoch 70 and lost it by epoch 90: a check at
    epoch 20 alone passes it; with until_epoch every selection check up to that epoch is a redraw check."""
    lost_late = {20: 2.3, 30: 3.6, 40: 2.1, 50: 18.0, 60: 17.0}
    once = redraw.rule({"objects": ["block"]}, ("block", "hand"), 10, 20)
    sel, trainer = _run_checks(once, lost_late, monkeypatch)
    assert not trainer.should_stop and sel.rejected is None and [h["epoch"] for h in sel.history] == [20, 30, 40, 50, 60]
    assert [h["epoch"] for h in sel.history if "redraw" in h] == [20]
    repeated = redraw.rule({"objects": ["block"], "until_epoch": 60}, ("block", "hand"), 10, 20)
    assert [e for e in (10, 20, 30, 60, 70) if repeated.checks(e)] == [20, 30, 60]
    sel, trainer = _run_checks(repeated, lost_late, monkeypatch)
    assert trainer.should_stop and sel.rejected == {"block": 18.0} and sel.rejected_epoch == 50
    # a loss after until_epoch is not checked; the last allowed draw is trained on whatever it shows
    sel, trainer = _run_checks(redraw.rule({"objects": ["block"], "until_epoch": 40}, ("block", "hand"), 10, 20),
                               lost_late, monkeypatch)
    assert not trainer.should_stop and "redraw" not in sel.history[-1]
    sel, trainer = _run_checks(repeated, lost_late, monkeypatch, last_draw=True)
    assert not trainer.should_stop and sel.history[3]["redraw"]["missed"] == {"block": 18.0}
    # a resume of a draw stopped at a later check (killed before it was recorded) is stopped again
    resumed = type(sel)(sel.task, sel.situation, ["A"], "unused.ckpt", redraw=repeated, last_draw=False)
    resumed.load_state_dict({"best": [0.5, -0.1], "history": sel.history[:4]})
    stop = type(trainer)(should_stop=False)
    resumed.on_train_start(stop, None)
    assert stop.should_stop and resumed.rejected_epoch == 50


def test_until_epoch_is_checked_and_stays_out_of_keys_when_unset(compose_cfg):
    with pytest.raises(ValueError, match="until_epoch=10 is before"):
        redraw.rule({"objects": ["block"], "until_epoch": 10}, ("block", "hand"), 10, 20)
    assert "until_epoch" not in redraw.settings({"objects": ["sheet"], "until_epoch": None})
    assert redraw.settings({"objects": ["block"], "until_epoch": 150})["until_epoch"] == 150
    place = compose_cfg("run", ["task=pick_place", "task.demos.per_position=1", "preview=false"])
    assert place.selection.redraw.until_epoch is None
    assert "until_epoch" not in stages.train_key(place, stages.collect_stage(place, progress=False))["selection"]["redraw"]
