"""Training faults and integrity: a NaN loss stops the job clearly; checksums catch edits;
bad configs fail before any work with one message naming field, value and options."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from spanexp.pipeline import stages
from tests.conftest import ROOT

TINY = ["task.demos.per_position=1", "task.demos.ghosts=0",
        "trainer=smoke", "selection=off", "preview=false", "logger=none"]


def _cli(module, args):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", module, *args], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=300)


def test_nan_loss_stops_with_a_clear_message(tmp_path):
    out = _cli("spanexp.train", [f"paths.root={tmp_path}", *TINY, "model.lr=1e12", "trainer.max_epochs=30",
                                 "trainer.gradient_clip_val=null"])
    assert out.returncode == 2, out.stderr[-2000:]
    assert "non-finite training loss" in out.stderr
    assert not list(tmp_path.rglob("model.ckpt"))  # no final checkpoint from a broken run


def test_a_dataset_dir_without_data_is_refused_not_filled(compose_cfg, tmp_path):
    """A mistyped path to a robot's episodes must not start a simulated collection there."""
    from spanexp.pipeline import specs

    cfg = compose_cfg("train", [*TINY, f"dataset_dir={tmp_path / 'my_robt'}"])
    with pytest.raises(specs.ConfigError, match="holds no dataset.*spanexp-collect task=picking"):
        stages.train_stage(cfg, progress=False)
    assert not (tmp_path / "my_robt").exists()


def test_a_run_dir_holding_another_training_is_refused(compose_cfg, tmp_path):
    """A hand-given run_dir returns (or resumes) only its own config's training."""
    from spanexp.pipeline import specs

    run = [*TINY, f"run_dir={tmp_path / 'mine'}"]
    first = stages.train_stage(compose_cfg("train", run), progress=False)
    assert stages.train_stage(compose_cfg("train", run), progress=False) == first
    with pytest.raises(specs.ConfigError, match=r"another config .*augmentation.joint_noise \(0.2 there, 0.1 here\)"):
        stages.train_stage(compose_cfg("train", [*run, "augmentation.joint_noise=0.1"]), progress=False)
    (tmp_path / "mine" / "train.json").unlink()  # as if killed part-way: only checkpoints/last.ckpt says what it was
    first.unlink()
    with pytest.raises(specs.ConfigError, match="holds a training of another config"):
        stages.train_stage(compose_cfg("train", [*run, "augmentation.joint_noise=0.1"]), progress=False)
    assert (tmp_path / "mine" / "checkpoints" / "last.ckpt").is_file()  # nothing of it was touched


def test_altered_cached_checkpoint_is_caught(compose_cfg):
    cfg = compose_cfg("train", TINY)
    ckpt = stages.train_stage(cfg, progress=False)
    data = bytearray(ckpt.read_bytes())
    data[-100] ^= 0xFF
    ckpt.write_bytes(bytes(data))
    with pytest.raises(RuntimeError, match="checksum differs.*rm -r"):
        stages.train_stage(cfg, progress=False)


def test_a_cached_training_made_at_another_thread_count_is_reused_with_a_note(compose_cfg, capsys):
    first = stages.train_stage(compose_cfg("train", TINY), progress=False)  # trainer=smoke: 1 thread
    capsys.readouterr()
    assert stages.train_stage(compose_cfg("train", TINY), progress=False) == first
    assert "made with" not in capsys.readouterr().err  # the same machine and threads: nothing to say
    assert stages.train_stage(compose_cfg("train", [*TINY, "trainer.threads=2"]), progress=False) == first
    err = capsys.readouterr().err
    assert "made with threads 1 (here 2)" in err and f"rm -r {first.parent}" in err


@pytest.mark.parametrize("override,needle", [
    ("eval.trials_per_position=0", "trials_per_position=0"),
    ("eval.positions=[0.5]", "off the workspace"),
    ("model.net.k=0", "k=0"),
    ("situation.table_rgba=[2,0,0,1]", "table_rgba"),
    ("eval.input_mix=1.5", "input_mix=1.5"),
    ("augmentation.point_noise=-0.1", "point_noise=-0.1"),
    ("eval.n_workers=0", "n_workers=0"),
    ("task.demos.placement_noise=0.5", "task.demos.placement_noise=0.5"),
    ("+task.demos.block_spread=0.1", "task.demos.block_spread=0.1 must lie in [0, 0.025] m"),
    ("trainer.max_epochs=-1", "trainer.max_epochs=-1 must be an integer >= 1"),
])
def test_bad_config_fails_before_work(tmp_path, override, needle):
    out = _cli("spanexp.run", [f"paths.root={tmp_path}", *TINY, override])
    assert out.returncode == 2 and needle in out.stderr, out.stderr[-2000:]
    assert not (tmp_path / "runs" / "train").exists()  # nothing was trained


def test_episodes_of_other_sizes_are_refused_with_the_overrides_that_fit(compose_cfg, tmp_path):
    """A robot's own episodes (dataset_dir) with frames or joints the net is not built for."""
    import numpy as np

    from spanexp.data import eipl
    from spanexp.pipeline import specs

    src = tmp_path / "eipl"
    src.mkdir()
    np.save(src / "images.npy", np.zeros((2, 5, 48, 48, 3), np.uint8))
    np.save(src / "joints.npy", np.zeros((2, 5, 6), np.float32))
    eipl.import_eipl(src, tmp_path / "my_robot")
    cfg = compose_cfg("train", [*TINY, f"dataset_dir={tmp_path / 'my_robot'}", f"paths.root={tmp_path}"])
    with pytest.raises(specs.ConfigError, match="image_size 48 in the dataset, 64 in the model; joint_dim 6 in the "
                                                "dataset, 8 in the model.*set task.image_size=48 task.joint_dim=6"):
        stages.train_stage(cfg, progress=False)
    fits = [o for o in TINY if not o.startswith("selection=")] + ["task.image_size=48", "task.joint_dim=6"]
    cfg = compose_cfg("train", [*fits, f"dataset_dir={tmp_path / 'my_robot'}", f"paths.root={tmp_path}"])
    with pytest.raises(specs.ConfigError, match="imported .* not recorded in the simulator.*add selection=off"):
        stages.train_stage(cfg, progress=False)  # the selection's rollouts would fail 20 epochs in
    assert not (tmp_path / "runs" / "train").exists()


@pytest.mark.parametrize("override,needle", [
    ("model.lr=-1", "model.lr=-1 must be > 0"),
    ("+model.net.foo=1", "unexpected keyword argument 'foo'"),
    ("model.net.hidden=0", "model.net.hidden=0 must be >= 1"),
    ("augmentation.shift=99", "augmentation.shift=99"),
])
def test_a_bad_model_value_fails_before_lightning_is_imported(tmp_path, override, needle):
    """The model and augmentation checks need torch only: Lightning's ~4 s import comes after them."""
    code = ("import runpy, sys\n"
            "try:\n    runpy.run_module('spanexp.train', run_name='__main__')\n"
            "except SystemExit as exit_:\n    print('exit', exit_.code, 'lightning' in sys.modules)\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", code, f"paths.root={tmp_path}", *TINY, override], cwd=ROOT, env=env,
                         capture_output=True, text=True, timeout=300)
    assert needle in out.stderr, out.stderr[-2000:]
    assert out.stdout.split()[-3:] == ["exit", "2", "False"], out.stdout[-500:]


def test_a_net_of_another_task_or_model_is_refused_before_any_trial(compose_cfg, tmp_path):
    """Picking and pick-and-place nets take the same joints and frames: only the metadata tells them apart."""
    from spanexp.pipeline import specs

    picking, pick_place = (ROOT / "results/checkpoints" / name / "model.ckpt"  # committed: nothing to train
                           for name in ("span-picking-384fa78f2d", "span-pick_place-0ce3f52fc1"))
    base = [f"paths.root={tmp_path}", "logger=none", "eval.videos=false"]
    with pytest.raises(specs.ConfigError, match=r"trained for picking \(no sheet\), task=pick_place .* pass task=picking"):
        stages.eval_stage(compose_cfg("eval", [*base, f"ckpt_path={picking}", "task=pick_place"]), progress=False)
    with pytest.raises(specs.ConfigError, match=r"trained for pick-and-place .* task=picking .* pass task=pick_place"):
        stages.eval_stage(compose_cfg("eval", [*base, f"ckpt_path={pick_place}"]), progress=False)
    with pytest.raises(specs.ConfigError, match="holds a span model, but model=mrae: pass model=span"):
        stages.eval_stage(compose_cfg("eval", [*base, f"ckpt_path={picking}", "model=mrae"]), progress=False)
    with pytest.raises(specs.ConfigError, match=f"checkpoint {picking} was trained for picking"):  # a pool's nets too
        stages.eval_stage(compose_cfg("eval", [*base, f"ckpt_path={pick_place}", "task=pick_place",
                                               f"eval.ensemble=[{picking}]"]), progress=False)
    assert not (tmp_path / "runs" / "eval").exists()  # no trial ran, no folder was made


def test_disk_full_while_writing_keeps_the_previous_file(tmp_path, monkeypatch):
    import errno

    from spanexp import io

    target = tmp_path / "result.json"
    io.write_json(target, {"v": 1})

    def full(self, data):  # the disk fills up half-way through the new file
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr("pathlib.Path.write_bytes", full)
    with pytest.raises(OSError, match="No space"):
        io.write_json(target, {"v": 2})
    monkeypatch.undo()
    assert io.read_json(target) == {"v": 1}
    assert [p.name for p in tmp_path.iterdir()] == ["result.json"]  # no temp file left behind


def test_same_checkpoint_same_seeds_same_outcomes(compose_cfg, tmp_path):
    cfg = compose_cfg("train", TINY)
    ckpt = stages.train_stage(cfg, progress=False)
    outcomes = []
    for k in range(2):
        ev = compose_cfg("eval", [*TINY, f"ckpt_path={ckpt}", "eval.positions=[A,C]", "eval.trials_per_position=2",
                                  "eval.videos=false", f"eval_dir={tmp_path}/eval{k}"])
        result, _ = stages.eval_stage(ev, progress=False)
        outcomes.append([(t["seed"], t["success"], t.get("attention")) for t in result["trials"]])
    assert outcomes[0] == outcomes[1]
