"""Closed-loop evaluation and the cached job: expert upper bound, hold-still floor, caching,
bad inputs, kill and resume."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from spanexp.eval.metrics import normal_halfwidth, wilson
from spanexp.pipeline import specs, stages
from tests.conftest import ROOT

QUICK = ["eval.trials_per_position=2", "eval.videos=false", "task.demos.per_position=1", "task.demos.ghosts=0",
         "trainer=smoke",
         "selection=off", "preview=false"]


def test_paper_interval_is_the_normal_approximation():
    assert round(100 * normal_halfwidth(24, 50), 1) == 18.2  # Table I: 48.0 +- 18.2 %
    lo, hi = wilson(50, 50)
    assert hi == 1.0 and 0.85 < lo < 0.92


def test_expert_scores_and_holding_still_does_not(compose_cfg):
    result, path = stages.eval_stage(compose_cfg("eval", ["policy=expert", *QUICK, "eval.videos=true"]), progress=False)
    assert result["success_rate"]["all"] >= 0.98 and len(result["trials"]) == 10
    assert result["success_rate"]["taught"] == 1.0 and result["interval_99"]["all"]["n"] == 10
    assert (path.parent / "rollout_A.mp4").stat().st_size > 1000 and (path.parent / "attention_strip.png").is_file()
    held, _ = stages.eval_stage(compose_cfg("eval", ["policy=hold", *QUICK]), progress=False)
    assert held["success_rate"]["all"] == 0.0
    assert result["outcomes"] == {"success": 10} and held["outcomes"] == {"not_lifted": 10}  # how each trial ended
    assert all(t["max_lift_m"] > 0.03 for t in result["trials"]) and all(t["max_lift_m"] < 0.01 for t in held["trials"])


def test_pick_place_categories(compose_cfg):
    result, _ = stages.eval_stage(compose_cfg("eval", ["policy=expert", "task=pick_place", "eval.trials_per_position=1",
                                                       "eval.videos=false", "eval.positions=[A,B]",
                                                       "eval.places=[C,D]"]), progress=False)
    rates = result["success_rate"]
    assert len(result["trials"]) == 4
    assert {"taught_to_taught", "taught_to_untaught", "untaught_to_taught", "untaught_to_untaught"} <= set(rates)
    assert rates["all"] == 1.0
    assert result["outcomes"] == {"success": 4} and all(t["sheet_offset_m"] < 0.035 for t in result["trials"])
    grips = np.array([t["grip_dxy_m"] for t in result["trials"]])  # the evaluation's expert grips the block's centre
    assert grips.shape == (4, 2) and np.abs(grips).max() < 0.005, grips


def test_trial_outcome_says_where_a_pick_and_place_failed():
    from spanexp.eval.outcome import classify

    rest, up = 0.031, 0.031 + 0.08  # the block's centre resting on the table and carried 8 cm up
    path = lambda *zs_xy: np.array([[x, y, z] for z, x, y in zs_xy])  # noqa: E731
    sheet = np.array([0.6, 0.1])
    assert classify(path((rest, 0.5, 0.0), (rest, 0.51, 0.0)), False, sheet)["outcome"] == "not_lifted"
    off = classify(path((rest, 0.5, 0.0), (up, 0.55, 0.05), (rest, 0.6, 0.2)), False, sheet)
    assert off["outcome"] == "off_sheet" and off["sheet_offset_m"] == pytest.approx(0.1)
    assert off["sheet_dxy_m"] == pytest.approx([0.0, 0.1]) and off["lift_step"] == 1
    late = classify(path((rest, 0.5, 0.0), (rest, 0.5, 0.0), (up, 0.55, 0.05)), False, sheet)
    assert late["outcome"] == "carried_at_end" and late["lift_step"] == 2
    held = classify(path((rest, 0.5, 0.0), (up, 0.6, 0.1), (rest + 0.002, 0.61, 0.1)), False, sheet)
    assert held["outcome"] == "on_sheet_not_released" and held["max_lift_m"] == pytest.approx(0.08)
    assert classify(path((rest, 0.5, 0.0), (up, 0.6, 0.1), (rest, 0.6, 0.1)), True, sheet)["outcome"] == "success"
    assert classify(path((rest, 0.5, 0.0), (up, 0.5, 0.0), (rest, 0.5, 0.0)), False)["outcome"] == "dropped"
    assert classify(path((rest, 0.5, 0.0), (rest, 0.5, 0.0)), False)["lift_step"] is None
    block = path((rest, 0.5, 0.0), (rest, 0.5, 0.0), (up, 0.5, 0.01), (rest, 0.6, 0.1))
    hand = np.array([[0.5, 0.1, 0.3], [0.5, 0.04, 0.03], [0.5, 0.05, 0.12], [0.6, 0.2, 0.04]])
    gripped = classify(block, False, sheet, hand)  # held 4 cm towards E of its centre at the lift (step 2)
    assert gripped["grip_dxy_m"] == pytest.approx([0.0, 0.04]) and gripped["lift_step"] == 2
    assert "grip_dxy_m" not in classify(block, False, sheet) and "grip_dxy_m" not in classify(block[:2], False, sheet, hand[:2])


def test_model_job_is_cached_and_trains_once_over_situations(compose_cfg, tmp_path, capsys):
    results = []
    for sit in ("default", "dark"):
        cfg = compose_cfg("run", [*QUICK, f"situation={sit}", "eval.positions=[A,B]", "eval.trials_per_position=1",
                                  "logger=none"])
        results.append(stages.eval_stage(cfg, progress=False))
    (r1, p1), (r2, p2) = results
    assert r1["checkpoint"] == r2["checkpoint"]  # one training, two evaluations
    assert p1 != p2 and r2["situation"] == "dark"
    train_dirs = list((tmp_path / "runs" / "train").glob("span-picking-*[!k]"))
    assert len([d for d in train_dirs if d.is_dir()]) == 1
    mtime = p1.stat().st_mtime
    again, _ = stages.eval_stage(compose_cfg("run", [*QUICK, "eval.positions=[A,B]", "eval.trials_per_position=1",
                                                     "logger=none"]), progress=False)
    assert p1.stat().st_mtime == mtime and again["trials"] == r1["trials"]  # no work redone
    for t in r1["trials"]:
        assert {"block_position", "taught", "success", "seed"} <= set(t)
    assert {"taught", "untaught", "all"} <= set(r1["success_rate"]) and "interval_99" in r1
    assert r1["provenance"]["versions"]["torch"] and "commit" in r1["provenance"]["git"]
    from spanexp.models.precision import eval_precision
    from spanexp.pipeline.evaluate import checkpoint_precision

    made = checkpoint_precision(Path(r1["checkpoint"]))
    assert made == "32-true"  # trainer=smoke, and the checkpoint says so
    assert r1["provenance"]["machine"]["eval_precision"] == eval_precision("auto", trained=[made]) == "fp32"
    # the interpolation probe on the same checkpoint: the expert's base joint is monotonic in the offset
    from spanexp.eval.probe import base_joint_table

    rows = base_joint_table(Path(r1["checkpoint"]), offsets=(-0.09, 0.0, 0.09), steps=(40,))
    assert [r["offset"] for r in rows] == [-0.09, 0.0, 0.09]
    assert rows[0]["expert@40"] < rows[1]["expert@40"] < rows[2]["expert@40"]
    assert all(np.isfinite(r["model@40"]) and np.isfinite(r["tf@40"]) for r in rows)
    # the teacher-forced readout: the same still demos, so the same predictions, with no rollout
    from spanexp.eval.probe import main as probe, teacher_forced_table

    lean = teacher_forced_table(Path(r1["checkpoint"]), ("B", "C", "D"), step=40)
    assert [r["position"] for r in lean] == ["B", "C", "D"]
    assert [r["tf@40"] for r in lean] == pytest.approx([r["tf@40"] for r in rows], abs=1e-6)
    assert [r["expert@40"] for r in lean] == pytest.approx([r["expert@40"] for r in rows], abs=1e-6)
    assert probe([r1["checkpoint"], "--teacher-forced", "--pairs", "A", "E"]) == 0
    assert "spread E-A @10:" in capsys.readouterr().out
    assert probe([r1["checkpoint"], "--teacher-forced", "--step", "10", "30"]) == 2
    assert "one --step" in capsys.readouterr().err
    # the scan: session 34's 14 places and shapes, one object each, block points only
    from spanexp.eval.scan import scan_places, scan_table

    *places, found = scan_table(Path(r1["checkpoint"]), pairs=("C",), until=3)
    assert [(r["shape"], r["pos"]) for r in places] == [(p.shape, p.pos) for p in scan_places()] and len(places) == 14
    assert [p.shape for p in scan_places()][:4] == ["sphere", "sphere", "cylinder", "cylinder"]
    assert all(np.isfinite(r["shift_px"]) and r["shift_px"] >= 0 for r in places) and set(found["block_points"]) == {"C"}
    _check_fine_tuning_from(Path(r1["checkpoint"]), compose_cfg)  # the same training as a fine-tuning's start


def test_place_stage_probe_reads_the_expert_and_a_model(compose_cfg, capsys, tmp_path):
    """The pick-and-place probe: the expert's replayed demo lifts the block and sets it on the
    sheet; a (barely trained) model's row is measured the same way."""
    from spanexp.eval.probe import place_stage_table

    cfg = compose_cfg("run", [*QUICK, "task=pick_place", "task.demos.places=[A]", "logger=none"])
    ckpt = stages.train_stage(cfg, progress=False)
    rows = place_stage_table(Path(ckpt), blocks=("A",), places=("A", "E"))
    assert [(r["block"], r["place"]) for r in rows] == [("A", "A"), ("A", "E")]
    for r in rows:
        assert r["expert_success"] and r["expert_lift_cm"] > 3 and abs(r["expert_rest_vs_sheet_cm"]) < 2
        assert abs(r["expert_hand_vs_sheet_cm"]) < 2 and abs(r["expert_held_vs_hand_cm"]) < 2  # aimed and held centred
        assert r["expert_released_at"] is not None and np.isfinite(r["model_lift_cm"])
    # the handover probe: handed over at the last step, the expert has done the whole task
    from spanexp.eval.probe import handover_table

    (row,) = handover_table(Path(ckpt), pairs=("AA",), handovers=(0, 99))
    assert row["pair"] == "AA" and row["h99"] is True and isinstance(row["h0"], bool)
    (held,) = handover_table(Path(ckpt), pairs=("AA",), handovers=(99,), grip_shift=0.025)
    assert held["h99"] is True and abs(held["along99"]) < 1.0  # gripped 2.5 cm off, the expert still centres the block
    from spanexp.eval.expert_policy import ExpertPolicy
    from spanexp.sim.env import make_env
    from spanexp.sim.situation import Situation
    from spanexp.sim.tasks import TaskSpec

    env = make_env(TaskSpec("pick_place"), Situation())
    expert = ExpertPolicy(env.physics.model.ptr, 100)
    ctx = {"block_xy": np.array([0.5, 0.0]), "sheet_xy": np.array([0.6, 0.1]), "seed": 3}
    plans = []
    for shift in (None, np.array([0.0, 0.025, 0.0])):
        expert.reset({**ctx, "grasp_shift": shift})
        plans.append(expert.expert._pos.copy())
    env.close()
    np.testing.assert_allclose(plans[1][40] - plans[0][40], [0.0, 0.025, 0.0], atol=1e-9)  # the grasp (and place) move along the block
    with pytest.raises(ValueError, match="block\\+place labels like CE"):
        handover_table(Path(ckpt), pairs=("A",))
    from spanexp.eval.probe import load_situation

    (dark,) = place_stage_table(Path(ckpt), blocks=("A",), places=("A",), situation=load_situation("dark"))
    assert dark["expert_success"]  # the scene changes, the expert's plan does not
    from spanexp.eval.probe import point_shift_table
    from spanexp.sim.situation import Situation

    (same,) = point_shift_table(Path(ckpt), Situation(), pairs=("AA",), until=5)
    (green,) = point_shift_table(Path(ckpt), load_situation("background"), pairs=("AA",), until=5)
    k = cfg.model.net.k
    assert same["default_xy"].shape == (k, 2) and np.allclose(same["shift_xy"], 0)  # same scene: nothing moves
    assert np.allclose(green["default_xy"], same["default_xy"]) and np.all(np.isfinite(green["shift_xy"]))
    assert same["same_motion"] and green["same_motion"]  # the scene changes the frames, not the expert
    with pytest.raises(ValueError, match="choose from .*'obstacles'"):
        load_situation("foggy")
    from spanexp.eval.probe import main as probe

    capsys.readouterr()
    assert probe([str(ckpt), "--point-shift", "3", "--situation", "obstacles", "--each-distractor", "--pairs", "AA"]) == 0
    heads = [line for line in capsys.readouterr().out.splitlines() if line.startswith("attention points")]
    assert [h.split(" with only ")[1].split(" rgba")[0] for h in heads] == ["box", "box", "cylinder", "sphere"]
    assert probe([str(ckpt), "--point-shift", "3", "--situation", "dark", "--each-distractor"]) == 2
    assert "has no distractors" in capsys.readouterr().err
    assert probe([str(ckpt), "--situation", "obstacles", "--each-distractor"]) == 2
    assert "goes with --point-shift" in capsys.readouterr().err
    assert probe([str(ckpt), "--scan"]) == 2
    assert "for picking models" in capsys.readouterr().err
    bad = tmp_path / "bad.ckpt"
    bad.write_bytes(b"not a checkpoint")
    assert probe([str(bad)]) == 2 and "unreadable checkpoint" in capsys.readouterr().err
    # the sheet-swap probe: one unswapped trial per pair, then one per other place and start step
    from spanexp.eval.sheet_swap import sheet_swap_table

    rows, read = sheet_swap_table(Path(ckpt), [("A", "A")], ["A", "E"], [0, 50])
    assert [(r["to"], r["from_step"]) for r in rows] == [("A", None), ("E", 0), ("E", 50)]
    assert [r["target_vs_place_cm"] for r in rows] == [0.0, 36.0, 36.0]
    assert all(r["hand_at"] in "ABCDE" and r["rest_at"] in "ABCDE" and isinstance(r["placed"], bool) for r in rows)
    assert set(read) == {"A"} and all(len(xs) == 5 for xs in read["A"]["x_px"].values())
    from spanexp.eval.probe import main as probe

    assert probe([str(ckpt), "--sheet-swap", "120"]) == 2  # a step outside the episode, named
    assert probe([str(ckpt), "--sheet-swap", "0", "--pairs", "AA", "--to", "A"]) == 0
    with pytest.raises(ValueError, match="not trained for pick_place"):
        place_stage_table(Path(stages.train_stage(compose_cfg("run", [*QUICK, "logger=none"]), progress=False)))


def test_parallel_rollouts_give_the_same_trials(compose_cfg, tmp_path):
    base = [*QUICK, "eval.positions=[A,B]", "eval.videos=true", "logger=none"]
    one, _ = stages.eval_stage(compose_cfg("run", [*base, "eval.n_workers=1", f"eval_dir={tmp_path / 'one'}"]),
                               progress=False)
    two, _ = stages.eval_stage(compose_cfg("run", [*base, "eval.n_workers=2", f"eval_dir={tmp_path / 'two'}"]),
                               progress=False)
    assert one["trials"] == two["trials"] and len(two["trials"]) == 4
    assert set(two["figures"]) == set(one["figures"]) >= {"strip", "video_A", "video_B"}
    assert (tmp_path / "two" / "attention_strip.png").is_file()


def _run_cli(module, args, **kw):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", module, *args], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=300, **kw)


def test_bad_eval_inputs_fail_clearly(tmp_path, compose_cfg):
    out = _run_cli("spanexp.eval", [f"paths.root={tmp_path}", f"ckpt_path={tmp_path}/nope.ckpt"])
    assert out.returncode == 2 and "nope.ckpt does not exist" in out.stderr
    out = _run_cli("spanexp.eval", [f"paths.root={tmp_path}", "policy=expert", "eval.positions=[A,F]"])
    assert out.returncode == 2 and "unknown position 'F'" in out.stderr and "A, B, C, D, E" in out.stderr
    out = _run_cli("spanexp.eval", [f"paths.root={tmp_path}", "policy=expert", "eval.trials_per_position=0"])
    assert out.returncode == 2 and "trials_per_position=0" in out.stderr
    from spanexp.pipeline.evaluate import eval_protocol

    with pytest.raises(specs.ConfigError, match="eval.trials_per_position='abc' must be an integer"):
        eval_protocol(compose_cfg("eval", ["policy=expert", "eval.trials_per_position=abc"]))
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "model.ckpt").write_bytes(b"")
    with pytest.raises(FileNotFoundError, match=r"is a folder, not a checkpoint file: did you mean .*run/model.ckpt"):
        stages.checkpoint_for(compose_cfg("eval", [f"ckpt_path={tmp_path / 'run'}"]))


def test_checkpoint_of_another_task_is_refused(compose_cfg):
    cfg = compose_cfg("run", [*QUICK, "logger=none"])
    ckpt = stages.train_stage(cfg, progress=False)
    bad = compose_cfg("eval", [*QUICK, f"ckpt_path={ckpt}", "task.joint_dim=9"])
    with pytest.raises(ValueError, match="takes 8 joint values"):
        stages.eval_stage(bad, progress=False)
    other = compose_cfg("eval", [*QUICK, f"ckpt_path={ckpt}", "model=mrae"])
    with pytest.raises(ValueError, match="holds a span model"):
        stages.eval_stage(other, progress=False)


def test_cli_multirun_over_situations_trains_once(tmp_path):
    """Launched as a user would, from a directory, with the default paths (root = that directory)."""
    args = ["-m", "situation=default,dark", *QUICK, "eval.positions=[A]", "eval.trials_per_position=1", "logger=none"]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("SPANEXP_ROOT", None)
    out = subprocess.run([sys.executable, "-m", "spanexp.run", *args], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    assert len(list((tmp_path / "multirun").glob("*/*/*/result.json"))) == 2
    trained = [d for d in (tmp_path / "runs" / "train").iterdir() if d.is_dir()]
    assert len(trained) == 1 and (trained[0] / "model.ckpt").is_file()
    evals = [d for d in (tmp_path / "runs" / "eval").iterdir() if d.is_dir()]
    assert len(evals) == 2


EVAL_IN_PROCESS = """
import sys
from spanexp.cli.eval import main
try:
    main()
except SystemExit as err:
    sys.exit(err.code)
print("lightning imported:", "lightning" in sys.modules)
"""


def test_an_evaluation_never_imports_lightning(tmp_path):
    """spanexp-eval and each spawned rollout worker load the bare net (models/trained.py): Lightning's
    import is ~2.5 s of a worker's start (benchmarks/policy_startup.py)."""
    ckpt = ROOT / "results/checkpoints/span-picking-384fa78f2d/model.ckpt"
    args = ["model=span", f"ckpt_path={ckpt}", "eval.videos=false", "eval.positions=[C]", "eval.trials_per_position=1",
            "eval.n_workers=1", f"paths.root={tmp_path}", f"hydra.run.dir={tmp_path / 'hydra'}"]
    out = subprocess.run([sys.executable, "-c", EVAL_IN_PROCESS, *args], cwd=ROOT, capture_output=True, text=True,
                         timeout=300, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert out.returncode == 0, out.stderr[-3000:]
    assert "all 100.0%" in out.stdout and "lightning imported: False" in out.stdout, out.stdout[-2000:]


def test_table_row_names_block_and_place_categories_for_pick_and_place():
    from spanexp.analysis.report import table_row

    iv = {"all": {"wilson": [0.4, 0.6], "normal_halfwidth": 0.1, "n": 250}}
    picking = {"model": "span", "task": "picking", "situation": "default", "interval_99": iv,
               "success_rate": {"all": 0.5, "taught": 1.0, "untaught": 0.25}}
    assert "taught 100.0%  untaught  25.0%  all  50.0%" in table_row(picking)
    place = dict(picking, task="pick_place", success_rate={
        "all": 0.5, "taught": 0.6, "untaught": 0.4, "taught_to_taught": 0.9, "taught_to_untaught": 0.3,
        "untaught_to_taught": 0.5, "untaught_to_untaught": 0.2})
    row = table_row(place)
    assert "block taught  60.0% untaught  40.0%" in row
    assert "t->t  90.0%  t->u  30.0%  u->t  50.0%  u->u  20.0%  all  50.0%" in row


def test_weight_average_is_selected_and_the_raw_weights_are_kept_beside_it(compose_cfg, tmp_path):
    import torch

    from spanexp import io
    from spanexp.pipeline.selection import SELECTED_RAW
    from tests.conftest import compose

    tiny = ["task.demos.per_position=1", "task.demos.ghosts=0",
            "trainer=smoke", "preview=false", "logger=none", "model.ema_decay=0.9",
            "selection.every_n_epochs=1", "selection.start_epoch=1", "selection.trials_per_position=1"]
    cfg = compose_cfg("run", tiny)
    final = stages.train_stage(cfg, progress=False)
    history = io.read_json(final.parent / "train.json")["selection"]["history"]
    assert [h["epoch"] for h in history] == [1, 2]
    assert all(0.0 <= h["success_raw"] <= 1.0 for h in history)  # the raw weights rolled out at every check
    assert (final.parent / SELECTED_RAW).is_file()
    key = stages.train_key(compose_cfg("run", [*tiny[:-4]]), stages.collect_stage(cfg, progress=False))
    off = stages.train_key(compose_cfg("run", [*tiny[:-4], "model.ema_decay=0"]),
                           stages.collect_stage(cfg, progress=False))
    assert key == off and "ema_decay" not in key["model"]  # off keeps the keys of earlier trainings
    # the raw weights' rollouts can be skipped; they are a diagnostic: the training key, the weights and the
    # checkpoint chosen stay the same (the same training in a second root, so the first is not its cache)
    skip = compose("run", [*tiny, "selection.raw_rollouts=false"], tmp_path / "skip")
    final_skip = stages.train_stage(skip, progress=False)
    summary = io.read_json(final_skip.parent / "train.json")["selection"]
    assert [h["epoch"] for h in summary["history"]] == [1, 2] and "best_raw" not in summary
    assert all("success_raw" not in h for h in summary["history"]) and not (final_skip.parent / SELECTED_RAW).exists()
    assert final_skip.parent.name == final.parent.name  # the same training key
    for name in ["model.ckpt", "checkpoints/last.ckpt"]:
        a, b = (torch.load(f.parent / name, weights_only=True)["state_dict"]
                for f in (final, final_skip))
        assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a), name
    with pytest.raises(ValueError, match="selection.raw_rollouts"):
        stages.train_stage(compose_cfg("run", [*tiny, "selection.raw_rollouts=sometimes", "seed=2"]), progress=False)
    # without selection model.ckpt holds the average, and last.ckpt the raw weights and the average
    plain = compose_cfg("run", [*tiny[:6], "selection=off"])
    final = stages.train_stage(plain, progress=False)
    from spanexp.models.registry import build_module
    from spanexp.pipeline import specs

    saved = torch.load(final, weights_only=True)["state_dict"]
    last = torch.load(final.parent / "checkpoints" / "last.ckpt", weights_only=True)
    names = [f"net.{n}" for n, _ in build_module(specs.plain(plain.model)).net.named_parameters()]
    averaged = last["spanexp_ema"]["weights"]
    assert len(averaged) == len(names)
    for name, avg in zip(names, averaged):
        torch.testing.assert_close(saved[name], avg)
    assert any(not torch.equal(last["state_dict"][n], saved[n]) for n in names)


def test_uniform_average_is_selected_only_from_its_epoch_and_is_out_of_the_key_when_off(compose_cfg):
    from spanexp import io
    from spanexp.pipeline import specs
    from spanexp.pipeline.selection import SELECTED_RAW

    tiny = ["task.demos.per_position=1", "task.demos.ghosts=0",
            "trainer=smoke", "trainer.max_epochs=3", "preview=false", "logger=none",
            "selection.every_n_epochs=1", "selection.start_epoch=1", "selection.trials_per_position=1"]
    cfg = compose_cfg("run", [*tiny, "+model.average_from_epoch=2"])
    final = stages.train_stage(cfg, progress=False)
    summary = io.read_json(final.parent / "train.json")["selection"]
    history = summary["history"]
    assert [h["epoch"] for h in history] == [1, 2, 3]
    assert history[0].get("before_average") and "selected" not in history[0]  # the raw weights of epoch 1
    assert not any(h.get("before_average") for h in history[1:]) and any(h.get("selected") for h in history[1:])
    assert all("success_raw" in h for h in history[1:]) and summary["best_raw"] is not None
    assert (final.parent / SELECTED_RAW).is_file()
    dataset = stages.collect_stage(cfg, progress=False)
    assert stages.train_key(cfg, dataset)["model"]["average_from_epoch"] == 2
    assert stages.train_key(compose_cfg("run", [*tiny, "+model.average_from_epoch=0"]), dataset) == \
        stages.train_key(compose_cfg("run", tiny), dataset)  # off keeps the keys of earlier trainings
    assert stages.train_key(compose_cfg("run", [*tiny, "+model.weight_decay=0"]), dataset) == \
        stages.train_key(compose_cfg("run", tiny), dataset)
    with pytest.raises(specs.ConfigError, match="average_from_epoch=4 is past trainer.max_epochs=3"):
        stages.train_stage(compose_cfg("run", [*tiny, "+model.average_from_epoch=4"]), progress=False)


def test_attention_stats_say_how_far_each_object_is_from_its_nearest_point():
    from spanexp.eval.attention import point_stats

    objects = np.tile(np.array([[10.0, 10.0], [30.0, 30.0], [50.0, 50.0]]), (12, 1, 1))  # block, hand, sheet
    points = np.tile(np.array([[10.0, 10.0], [31.0, 30.0]]), (12, 1, 1))  # one on the block, one by the hand
    stats = point_stats(points, objects, ("block", "hand", "sheet"))
    near = stats["start_nearest_point_px"]
    assert near["block"] == 0.0 and near["hand"] == 1.0 and near["sheet"] == pytest.approx(np.hypot(19, 20), abs=1e-3)
    assert stats["object_distance_px"] == [0.0, 1.0] and "start_nearest_point_px" not in point_stats(points, objects)


def test_shifted_points_move_only_what_the_lstm_reads_and_come_off_again():
    import torch

    from spanexp.eval.sheet_swap import ShiftedPoints, moving_points, nearest_label
    from spanexp.models.span import SPAN

    torch.manual_seed(0)
    net = SPAN(joint_dim=8, k=3, image_size=16).eval()
    frames = torch.rand(2, 3, 16, 16)
    with torch.no_grad():
        plain = net.control_encode(frames)
        shifter = ShiftedPoints(net, [1], np.array([[0.1, -0.2]]), start=1)
        net.control_encode = shifter
        first, second = net.control_encode(frames), net.control_encode(frames)
        stepped, _ = net.step(frames, torch.zeros(2, 8))  # the closed loop goes through the shift
    assert torch.equal(first["points"], plain["points"])  # before its start step
    assert torch.allclose(second["points"][:, 1], plain["points"][:, 1] + torch.tensor([0.1, -0.2]))
    assert torch.equal(second["points"][:, [0, 2]], plain["points"][:, [0, 2]])
    assert torch.equal(second["rnn_in"], second["points"].flatten(1))
    assert torch.allclose(stepped["enc_points"], second["points"])
    shifter.remove()
    assert "control_encode" not in vars(net)
    with torch.no_grad():
        assert torch.equal(net.control_encode(frames)["points"], plain["points"])
    seen = np.zeros((5, 3, 2))
    seen[:, 1, 0] = np.linspace(0.1, 0.6, 5)  # point 1 moves with the sheet, 0 and 2 stay
    assert moving_points(seen, lambda p: p * 63.0) == [1]
    assert [nearest_label(y) for y in (-0.2, -0.05, 0.0, 0.1, 0.3)] == ["A", "B", "C", "D", "E"]


def _check_fine_tuning_from(start: Path, compose_cfg) -> None:
    """init_ckpt: training starts from a checkpoint's weights and joint bounds (fine-tuning), in a
    training folder of its own; a missing file or another net fails before any work."""
    import torch

    from spanexp import io
    from spanexp.models.registry import load_checkpoint
    from spanexp.pipeline import specs

    base = [*QUICK, "logger=none"]
    other = [*base, "data_seed=7", "model.lr=1e-9"]  # other demos, whose own joint scale differs
    tuned = Path(stages.train_stage(compose_cfg("run", [*other, f"init_ckpt={start}"]), progress=False))
    assert tuned.parent != start.parent  # the start is in the key
    (m0, _), (m1, meta) = load_checkpoint(str(start)), load_checkpoint(str(tuned))
    assert meta["init_ckpt"]["sha256"] == io.sha256_file(start)
    from spanexp.data.datamodule import EpisodeDataModule

    own = EpisodeDataModule(str(stages.collect_stage(compose_cfg("run", other), progress=False).root))
    own.setup("fit")
    assert torch.equal(m1.joint_bounds, m0.joint_bounds) and not np.allclose(own.bounds, m0.joint_bounds.numpy())
    for a, b in zip(m0.net.parameters(), m1.net.parameters()):  # a near-zero rate: still the start's weights
        assert torch.allclose(a, b, atol=1e-6)
    with pytest.raises(specs.ConfigError, match="no such file"):
        specs.validate_model(compose_cfg("run", [*base, "init_ckpt=/no/such/model.ckpt"]))
    with pytest.raises(specs.ConfigError, match=r"model.net.hidden: 50 in the checkpoint, 20 here\): fine-tune with"):
        specs.validate_model(compose_cfg("run", [*base, f"init_ckpt={start}", "model.net.hidden=20"]))


def test_init_seed_changes_the_initial_weights_alone(compose_cfg, tmp_path):
    """init_seed splits a seed's training: at init_seed=seed the training is the seed's own bit for
    bit (only the key differs), another init_seed gives other weights, drawing them leaves the random
    state the batches and augmentation read untouched, and null keeps the key of earlier trainings."""
    import random

    import torch

    from spanexp.pipeline import specs, train
    from tests.conftest import compose

    tiny = ["task.demos.per_position=1", "task.demos.ghosts=0",
            "trainer=smoke", "preview=false", "logger=none", "selection=off", "seed=0"]
    own = compose_cfg("run", tiny)
    data = stages.collect_stage(own, progress=False)
    assert "init_seed" not in stages.train_key(own, data)
    assert stages.train_key(compose_cfg("run", [*tiny, "init_seed=null"]), data) == stages.train_key(own, data)
    weights = {}
    for name, extra in [("own", []), ("same", ["init_seed=0"]), ("other", ["init_seed=1"])]:
        cfg = compose("run", [*tiny, *extra], tmp_path / name)
        weights[name] = torch.load(stages.train_stage(cfg, progress=False), weights_only=True)["state_dict"]
    assert all(torch.equal(weights["own"][k], weights["same"][k]) for k in weights["own"])
    assert not all(torch.equal(weights["own"][k], weights["other"][k]) for k in weights["own"])
    torch.manual_seed(5), np.random.seed(5), random.seed(5)
    before = torch.get_rng_state(), np.random.get_state()[1].copy(), random.getstate()
    train.initial_weights(own, 1)
    assert torch.equal(torch.get_rng_state(), before[0]) and (np.random.get_state()[1] == before[1]).all()
    assert random.getstate() == before[2]
    with pytest.raises(specs.ConfigError, match="init_seed='x' must be an integer"):
        stages.train_key(compose_cfg("run", [*tiny, "init_seed=x"]), data)


def test_an_eval_dir_holding_another_evaluation_is_refused(compose_cfg, tmp_path):
    """A hand-given eval_dir returns its finished result only for the same evaluation; another
    scene's (or checkpoint's) result there is named, not passed off as this one's, nor overwritten."""
    base = ["policy=expert", "eval.positions=[A]", "eval.trials_per_position=1", "eval.videos=false",
            f"eval_dir={tmp_path / 'ev'}"]
    first, path = stages.eval_stage(compose_cfg("eval", base), progress=False)
    again, _ = stages.eval_stage(compose_cfg("eval", base), progress=False)
    assert again == first and first["eval_key"]
    with pytest.raises(specs.ConfigError, match="holds another evaluation .*picking/default; here None, picking/dark"):
        stages.eval_stage(compose_cfg("eval", [*base, "situation=dark"]), progress=False)
    assert json.loads(path.read_text()) == first
    legacy = {k: v for k, v in first.items() if k != "eval_key"}  # written before results kept their key
    path.write_text(json.dumps(legacy))
    assert stages.eval_stage(compose_cfg("eval", base), progress=False)[0] == legacy
    with pytest.raises(specs.ConfigError, match="holds another evaluation"):
        stages.eval_stage(compose_cfg("eval", [*base, "situation=dark"]), progress=False)
