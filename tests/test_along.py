"""`python -m spanexp.eval.along`: the kept checkpoints of one training, each evaluated as spanexp-eval would."""
from __future__ import annotations

import pytest


def test_along_evaluates_each_kept_checkpoint_and_model_ckpt_once(compose_cfg, tmp_path, capsys):
    from spanexp.eval import along
    from spanexp.pipeline import stages

    tiny = ["task.demos.per_position=1", "task.demos.ghosts=0",
            "trainer=smoke", "trainer.max_epochs=2", "selection=off", "preview=false",
            "logger=none"]
    run_dir = stages.train_stage(compose_cfg("train", [*tiny, "trainer.keep_every_n_epochs=1"]), progress=False).parent
    extra = [f"paths.root={tmp_path}", "eval.trials_per_position=1", "eval.n_workers=1", "eval.positions=[A,B]"]
    rows = along.along(run_dir, extra=extra)
    assert [r["epoch"] for r in rows] == [1, 2, "model"]
    assert all(r["A"][1] == 1 and r["B"][1] == 1 and "C" not in r for r in rows)
    printed = capsys.readouterr().out.splitlines()
    assert len(printed) == 3 and printed[0].split()[0] == "1" and "A " in printed[0]
    evals = sorted(p for p in (tmp_path / "runs" / "eval").iterdir() if p.is_dir())
    assert len(evals) == 3                                   # one cached evaluation per checkpoint
    assert [r["epoch"] for r in along.along(run_dir, first=2, extra=extra)] == [2, "model"]
    assert sorted(p for p in (tmp_path / "runs" / "eval").iterdir() if p.is_dir()) == evals   # read back from the cache
    cfg = along.eval_config(run_dir / "model.ckpt", "dark", 5, [*extra, "task=pick_place"])  # the user's task wins
    assert (cfg.task.name, cfg.situation.name, cfg.eval.seed, cfg.model.name) == ("pick_place", "dark", 5, "span")


@pytest.mark.parametrize("argv, needle", [
    (["{missing}"], "has no checkpoints/ folder"),
    (["{run}", "--from", "5"], "no kept checkpoint epoch_NNN.ckpt in epochs 5-end (kept: 1-1)"),
    (["{run}", "--seed", "100000"], "the tables' evaluation seed"),
])
def test_along_refuses_what_it_cannot_read_and_the_tables_seed(tmp_path, capsys, argv, needle):
    from spanexp.eval import along

    run = tmp_path / "run"
    (run / "checkpoints").mkdir(parents=True)
    (run / "checkpoints" / "epoch_001.ckpt").write_bytes(b"")
    args = [a.format(missing=tmp_path / "nothing", run=run) for a in argv]
    assert along.main(args) == 2
    assert needle in capsys.readouterr().err
