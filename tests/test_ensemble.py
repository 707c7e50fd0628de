"""`eval.ensemble`: several checkpoints' joint targets averaged at every closed-loop step."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from spanexp.pipeline import specs, stages


class _Fixed:
    """A policy that always sends the same targets, and counts its resets."""

    def __init__(self, value, dim=3):
        self.value, self.joint_dim, self.resets = value, dim, 0
        self.name, self.net = "span", None

    def reset(self, context=None):
        self.resets += 1

    def act(self, image, joints):
        return np.full(self.joint_dim, self.value)

    @property
    def info(self):
        return {"points": np.array([self.value])}


def test_ensemble_sends_the_mean_and_shows_the_first_nets_info():
    from spanexp.policy.ensemble import EnsemblePolicy

    a, b = _Fixed(1.0), _Fixed(4.0)
    ens = EnsemblePolicy([a, b])
    ens.reset()
    assert (a.resets, b.resets) == (1, 1)
    assert np.allclose(ens.act(np.zeros((4, 4, 3), np.uint8), np.zeros(3)), 2.5)
    assert ens.info["points"][0] == 1.0
    three = EnsemblePolicy([a, b, _Fixed(10.0)], reduce="median")
    assert np.allclose(three.act(np.zeros((4, 4, 3), np.uint8), np.zeros(3)), 4.0)  # not pulled to 5.0 by the 10
    with pytest.raises(ValueError, match="reduce='vote'"):
        EnsemblePolicy([a, b], reduce="vote")
    with pytest.raises(ValueError, match="at least 2 policies"):
        EnsemblePolicy([a])
    with pytest.raises(ValueError, match="different joint counts"):
        EnsemblePolicy([a, _Fixed(0.0, dim=4)])


def test_an_ensemble_of_one_net_twice_rolls_out_as_that_net(compose_cfg, tmp_path):
    """The pooled loop is the single net's loop (the mean of equal targets is those targets), its
    result names every checkpoint, and one net's evaluation key is what it was before the option."""
    tiny = ["task.demos.per_position=1", "task.demos.ghosts=0",
            "trainer=smoke", "trainer.max_epochs=2", "selection=off", "preview=false",
            "logger=none"]
    run_dir = stages.train_stage(compose_cfg("train", [*tiny, "trainer.keep_every_n_epochs=1"]), progress=False).parent
    first = run_dir / "checkpoints" / "epoch_001.ckpt"
    base = [f"ckpt_path={run_dir / 'model.ckpt'}", "eval.positions=[A,B]", "eval.trials_per_position=1",
            "eval.n_workers=1", "eval.videos=false"]
    one, one_path = stages.eval_stage(compose_cfg("eval", base), progress=False)
    twice, twice_path = stages.eval_stage(
        compose_cfg("eval", [*base, f"eval.ensemble=[{run_dir / 'model.ckpt'}]"]), progress=False)
    assert twice_path != one_path and twice["ensemble"] == [str(run_dir / "model.ckpt")]
    assert "ensemble" not in one
    assert twice["trials"] == one["trials"]
    pooled, _ = stages.eval_stage(compose_cfg("eval", [*base, f"eval.ensemble=[{first}]"]), progress=False)
    assert len(pooled["trials"]) == 2 and pooled["ensemble"] == [str(first)]

    from spanexp.pipeline.evaluate import eval_key

    assert "ensemble" not in eval_key(compose_cfg("eval", base), run_dir / "model.ckpt")["eval"]
    # the mean, the default, keeps the key pools had before ensemble_reduce; the median is another evaluation
    ev = eval_key(compose_cfg("eval", [*base, f"eval.ensemble=[{first}]"]), run_dir / "model.ckpt")["eval"]
    assert "ensemble_reduce" not in ev and pooled["ensemble_reduce"] == "mean"
    median = eval_key(compose_cfg("eval", [*base, f"eval.ensemble=[{first}]", "eval.ensemble_reduce=median"]),
                      run_dir / "model.ckpt")["eval"]
    assert median["ensemble_reduce"] == "median"


def test_bad_ensembles_are_refused_by_name(compose_cfg, tmp_path):
    from spanexp.pipeline.evaluate import ensemble_paths

    with pytest.raises(FileNotFoundError, match=r"eval.ensemble: .*nope.ckpt not found"):
        ensemble_paths(compose_cfg("eval", [f"eval.ensemble=[{tmp_path / 'nope.ckpt'}]"]))
    run = tmp_path / "run"
    run.mkdir()
    (run / "model.ckpt").write_bytes(b"")
    with pytest.raises(FileNotFoundError, match=r"is a folder, not a checkpoint file: did you mean .*run/model.ckpt"):
        ensemble_paths(compose_cfg("eval", [f"eval.ensemble=[{run}]"]))
    real = tmp_path / "a.ckpt"
    real.write_bytes(b"")
    with pytest.raises(specs.ConfigError, match="policy=expert: leave it empty"):
        ensemble_paths(compose_cfg("eval", ["policy=expert", f"eval.ensemble=[{real}]"]))
    with pytest.raises(specs.ConfigError, match="give a list of checkpoint files"):
        ensemble_paths(compose_cfg("eval", [f"eval.ensemble={real}"]))


def test_pool_seeds_trains_the_job_at_the_other_seeds_and_pools_those_nets(compose_cfg):
    """`eval.pool_seeds=[1]` is the job's own training plus the same config's at seed 1 (the training
    `seed=1` alone would make, so a sweep run at seeds 0 and 1 is found in the cache), rolled out as
    one policy with the pooled checkpoint's hash in the evaluation key."""
    tiny = ["task.demos.per_position=1", "task.demos.ghosts=0",
            "trainer=smoke", "trainer.max_epochs=1", "selection=off", "preview=false",
            "logger=none", "eval.positions=[B]", "eval.trials_per_position=1", "eval.n_workers=1",
            "eval.videos=false"]
    pooled, pooled_path = stages.eval_stage(compose_cfg("run", [*tiny, "eval.pool_seeds=[1]"]), progress=False)
    seed1 = stages.train_stage(compose_cfg("run", [*tiny, "seed=1"]), progress=False)
    assert pooled["ensemble"] == [str(seed1)] and pooled["pool"] == {"seeds": [1], "checkpoints": [str(seed1)]}
    alone, alone_path = stages.eval_stage(compose_cfg("run", tiny), progress=False)
    assert alone["checkpoint"] == pooled["checkpoint"] != str(seed1)
    assert alone_path != pooled_path and "ensemble" not in alone and "pool" not in alone
    again, again_path = stages.eval_stage(compose_cfg("run", [*tiny, "eval.pool_seeds=[1]"]), progress=False)
    assert again_path == pooled_path and again["trials"] == pooled["trials"]

    # archived, the pool keeps its other net (and stays apart from its first net's own result)
    from spanexp.analysis import aggregate as agg
    from spanexp.analysis.archive import archive, move

    out = pooled_path.parents[3] / "archived"
    archive(pooled_path.parents[1], out, folder="pool")
    moved = out / "history" / "pool"
    move(out / "pool", moved)
    results, _ = agg.find_results([moved])
    assert len(results) == 2
    (mine,) = [r for r in results if r.get("ensemble")]
    (link,) = mine["archived"]["ensemble"]
    copy = (Path(mine["_path"]).parent / link).resolve()
    assert copy.read_bytes() == seed1.read_bytes() and copy.with_name("train.json").is_file()


@pytest.mark.parametrize("overrides, match", [
    (["eval.pool_seeds=1"], "give a list of training seeds"),
    (["eval.pool_seeds=[0,1]"], "without the job's own"),
    (["eval.pool_seeds=[1,1]"], "each other training seed once"),
    (["eval.pool_seeds=[1]", "policy=expert"], "policy=expert: leave it empty"),
    (["eval.pool_seeds=[1]", "ckpt_path=x.ckpt"], "give the other nets' files as eval.ensemble"),
    (["eval.ensemble_reduce=vote"], "use mean or median"),
])
def test_bad_pool_seeds_are_refused_before_any_work(compose_cfg, overrides, match):
    with pytest.raises(specs.ConfigError, match=match):
        specs.validate_eval(compose_cfg("run", overrides))
