"""Kill -9 a real job during training and during evaluation; the re-run finishes it, and a
truncated or altered artefact is caught with its path and the command that rebuilds it."""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import ROOT

BASE = ["task.demos.per_position=1", "task.demos.ghosts=0",
        "trainer=smoke", "selection=off", "preview=false", "logger=none",
        "eval.positions=[A,B,C]", "eval.trials_per_position=2", "eval.videos=false"]


def _start(tmp_path, extra):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "spanexp.run", f"paths.root={tmp_path}", *BASE, *extra],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _wait_for(pattern: str, root: Path, timeout: float = 300) -> Path:
    deadline = time.time() + timeout
    while time.time() < deadline:
        hits = list(root.glob(pattern))
        if hits:
            return hits[0]
        time.sleep(0.05)
    raise TimeoutError(pattern)


def _finish(tmp_path, extra) -> tuple[str, dict]:
    proc = _start(tmp_path, extra)
    out = proc.communicate(timeout=600)[0]
    assert proc.returncode == 0, out[-3000:]
    results = [p for p in (tmp_path / "runs" / "eval").rglob("result.json")]
    assert len(results) == 1
    return out, json.loads(results[0].read_text())


def test_kill_during_training_resumes_from_last_checkpoint(tmp_path):
    extra = ["trainer.max_epochs=8"]
    proc = _start(tmp_path, extra)
    _wait_for("runs/train/*/checkpoints/last.ckpt", tmp_path)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not list((tmp_path / "runs").rglob("model.ckpt"))
    out, result = _finish(tmp_path, extra)
    assert "resuming training from" in out
    train_info = json.loads(next((tmp_path / "runs" / "train").glob("*/train.json")).read_text())
    assert [r["draw"] for r in train_info["resumed"]] == [0] and 1 <= train_info["resumed"][0]["epochs_done"] < 8
    assert len(result["trials"]) == 6 and set(result["success_rate"]) >= {"taught", "untaught", "all"}
    assert not list(tmp_path.rglob("*.tmp"))


@pytest.fixture(scope="module")
def killed_in_evaluation(tmp_path_factory) -> tuple[Path, str, dict]:
    """A job killed during its evaluation, then re-run to the end (its paths.root, output, result)."""
    root = tmp_path_factory.mktemp("killed_eval")
    proc = _start(root, [])
    _wait_for("runs/eval/*", root)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not list((root / "runs" / "eval").rglob("result.json"))  # no partial result, ever
    out, result = _finish(root, [])
    return root, out, result


def test_kill_during_evaluation_then_complete_result(killed_in_evaluation):
    _, out, result = killed_in_evaluation
    assert "resuming training" not in out  # the finished checkpoint was reused
    assert len(result["trials"]) == 6


def test_truncated_checkpoint_is_reported_with_path(killed_in_evaluation, tmp_path):
    root, _, result = killed_in_evaluation
    copy = tmp_path / "root"  # the shared job stays intact for any test after this one
    shutil.copytree(root / "runs" / "train", copy / "runs" / "train")
    ckpt = copy / Path(result["checkpoint"]).relative_to(root)
    ckpt.write_bytes(ckpt.read_bytes()[:1000])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    bad = subprocess.run([sys.executable, "-m", "spanexp.eval", f"paths.root={copy}", f"ckpt_path={ckpt}",
                          *BASE], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and str(ckpt) in bad.stderr and "spanexp-train" in bad.stderr


def test_resumed_training_keeps_the_csv_rows_logged_before_the_kill(tmp_path):
    from omegaconf import OmegaConf

    from spanexp.pipeline import tracking

    cfg = OmegaConf.create({"logger": {"kind": "csv"}})
    first = tracking.make_logger(cfg, tmp_path, "run", {})
    first.log_metrics({"train/loss": 0.5}, step=0)
    first.save()
    again = tracking.make_logger(cfg, tmp_path, "run", {})  # what a re-run after a kill builds
    again.log_metrics({"train/loss": 0.4, "select/success": 0.25}, step=7)  # with a key the file lacks
    again.save()
    rows = (tmp_path / "csv" / "metrics.csv").read_text().splitlines()
    assert rows[0].split(",") == ["select/success", "step", "train/loss"]
    assert rows[1:] == [",0,0.5", "0.25,7,0.4"]


class _Killed(Exception):
    pass


def _add_callback(monkeypatch, callback) -> None:
    """Every Lightning Trainer built while the patch holds gets `callback` after its own."""
    import lightning as L

    class Trainer(L.Trainer):
        def __init__(self, *args, callbacks=(), **kwargs):
            super().__init__(*args, callbacks=[*callbacks, callback], **kwargs)

    monkeypatch.setattr(L, "Trainer", Trainer)


def test_a_resumed_training_ends_with_the_weights_of_an_uninterrupted_one(compose_cfg, tiny_picking, tmp_path,
                                                                          monkeypatch, capsys):
    """A training stopped after its first epoch and re-run must end bit for bit where one run
    straight through does: the shuffle order and the input noise go on as if never stopped."""
    import torch
    from lightning.pytorch.callbacks import Callback

    from spanexp.pipeline import stages, status
    from spanexp.pipeline.train import train

    cfg = compose_cfg("train", ["task.demos.per_position=1", "trainer=smoke", "trainer.max_epochs=3", "selection=off",
                                "logger=none", "data.batch_size=2"])
    key = stages.train_key(cfg, tiny_picking)
    straight = train(cfg, tiny_picking, tmp_path / "straight", key, progress=False)

    class KillAfterFirstEpoch(Callback):
        def on_train_epoch_start(self, trainer, module):
            if trainer.current_epoch == 1:
                raise _Killed  # last.ckpt holds epoch 0, as a kill during epoch 1 would leave it

    killed = tmp_path / "runs" / "train" / "span-picking-killed"
    with monkeypatch.context() as m:
        _add_callback(m, KillAfterFirstEpoch())
        with pytest.raises(_Killed):
            train(cfg, tiny_picking, killed, key, progress=False)
    first = torch.load(killed / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=True)
    first_seconds = first["callbacks"]["FitClock"]["seconds"]
    first_cpu = first["callbacks"]["FitClock"]["cpu_seconds"]
    _check_status_of_stopped(compose_cfg, tmp_path, killed, first_seconds, capsys)
    older = torch.load(killed / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=False)
    del older["spanexp"]["max_epochs"]  # as a segment saved before the field existed
    torch.save(older, killed / "checkpoints" / "last.ckpt")
    resumed = train(cfg, tiny_picking, killed, key, progress=False)
    assert torch.load(resumed, map_location="cpu", weights_only=False)["spanexp"]["max_epochs"] == 3
    info = json.loads((killed / "train.json").read_text())
    assert info["resumed"] == [{"draw": 0, "epochs_done": 1}]
    assert info["seconds"] > first_seconds > 0  # the killed segment's fitting is counted too
    assert info["cpu_seconds"] > first_cpu > 0
    assert info["machine"]["threads"] == 1 and isinstance(info["machine"]["isa"], list)  # what else sets the bits
    assert [(s["draw"], s["from_epoch"], s["threads"]) for s in info["segments"]] == [(0, 0, 1), (0, 1, 1)]
    a, b = (torch.load(p, map_location="cpu", weights_only=False)["state_dict"] for p in (straight, resumed))
    assert a.keys() == b.keys()
    assert all(torch.equal(a[k], b[k]) for k in a), [k for k in a if not torch.equal(a[k], b[k])]
    done = status.training_status(killed)
    assert (done.state, done.epochs, done.max_epochs, done.seconds) == ("done", 3, 3, info["seconds"])
    assert done.cpu_seconds == info["cpu_seconds"]


def _check_status_of_stopped(compose_cfg, root: Path, run_dir: Path, seconds: float, capsys) -> None:
    """spanexp-status on a training killed after its first epoch: stopped at 1 of 3, with its
    fitting time; running while a job holds its lock; a broken last.ckpt named, not a crash."""
    from filelock import FileLock

    from spanexp.cli.status import run
    from spanexp.pipeline import status

    now = status.training_status(run_dir)
    assert (now.state, now.epochs, now.max_epochs, now.seed, now.draw) == ("stopped", 1, 3, 0, 0)
    assert now.seconds == round(seconds, 2) and now.error is None
    with FileLock(str(run_dir) + ".lock"):
        assert status.training_status(run_dir).state == "running"
    broken = run_dir.with_name("span-picking-broken") / "checkpoints"
    broken.mkdir(parents=True)
    (broken / "last.ckpt").write_bytes(b"not a checkpoint")
    capsys.readouterr()
    rows = run(compose_cfg("status", [f"paths.root={root}"]))
    out = capsys.readouterr().out
    assert {r.name: r.state for r in rows} == {"span-picking-killed": "stopped", "span-picking-broken": "stopped"}
    assert "span-picking-killed  stopped  1/3" in out and "unreadable: " in out and "resumes from its last" in out
    shutil.rmtree(broken.parent)


def test_last_checkpoint_is_written_at_every_epoch_end(compose_cfg, tiny_picking, tmp_path, monkeypatch):
    """With held-out episodes (a validation every 10 epochs) and a loss that need not improve,
    Lightning's `save_last` would leave no last.ckpt, or an old one, for a kill to resume from."""
    import torch
    from lightning.pytorch.callbacks import Callback

    from spanexp.pipeline import stages
    from spanexp.pipeline.train import train

    cfg = compose_cfg("train", ["task.demos.per_position=1", "trainer=smoke", "trainer.max_epochs=3", "selection=off",
                                "logger=none", "data.batch_size=2", "data.val_episodes=1"])
    run_dir = tmp_path / "run"
    saved: list[int] = []

    class ReadLast(Callback):
        def on_train_epoch_start(self, trainer, module):
            if trainer.current_epoch:
                last = torch.load(run_dir / "checkpoints" / "last.ckpt", map_location="cpu", weights_only=True)
                saved.append(last["epoch"])

    _add_callback(monkeypatch, ReadLast())
    train(cfg, tiny_picking, run_dir, stages.train_key(cfg, tiny_picking), progress=False)
    assert saved == [0, 1]
    assert not list(run_dir.rglob("*.tmp"))


def test_fit_clock_counts_cpu_time_that_a_pause_does_not_add_to():
    """A training paused with SIGSTOP (to let CI run) keeps its wall clock running; the CPU clock
    is what tells the pause apart. A segment saved before the CPU clock makes its total unknown."""
    from spanexp.pipeline.resume import FitClock

    clock = FitClock()
    clock.load_state_dict({"seconds": 10.0, "cpu_seconds": 4.0})
    clock.on_fit_start(None, None)
    time.sleep(0.3)  # waiting, as a stopped process does, costs no CPU
    assert clock.seconds() >= 10.3
    idle = clock.cpu_seconds()
    assert 4.0 <= idle < 4.2
    sum(i * i for i in range(2_000_000))  # working does
    assert clock.cpu_seconds() > idle + 0.05
    state = clock.state_dict()
    assert state["seconds"] >= 10.3 and state["cpu_seconds"] == pytest.approx(clock.cpu_seconds(), abs=0.05)
    older = FitClock()
    older.load_state_dict({"seconds": 10.0})
    assert older.cpu_seconds() is None and older.state_dict()["cpu_seconds"] is None


def test_kept_epoch_checkpoints_are_last_ckpt_as_it_was_and_leave_the_key_alone(compose_cfg, tmp_path, capsys):
    """`trainer.keep_every_n_epochs` keeps the weights a training had along the way (the selection
    keeps one checkpoint); it changes nothing the cache is keyed on, so asking for it on a finished
    training says that training has none, with how to get them."""
    import torch

    from spanexp.pipeline import stages

    tiny = ["task.demos.per_position=1", "task.demos.ghosts=0",
            "trainer=smoke", "trainer.max_epochs=3", "selection=off", "preview=false",
            "logger=none"]
    final = stages.train_stage(compose_cfg("train", [*tiny, "trainer.keep_every_n_epochs=2"]), progress=False)
    ckpts = final.parent / "checkpoints"
    assert sorted(p.name for p in ckpts.glob("epoch_*.ckpt")) == ["epoch_002.ckpt"]
    kept = torch.load(ckpts / "epoch_002.ckpt", map_location="cpu", weights_only=True)
    last = torch.load(ckpts / "last.ckpt", map_location="cpu", weights_only=True)
    assert kept["epoch"] == 1 and last["epoch"] == 2  # epochs done 2 and 3
    assert any(not torch.equal(kept["state_dict"][k], last["state_dict"][k]) for k in last["state_dict"])
    assert not list(ckpts.glob("*.tmp")) and not list(ckpts.glob(".*.tmp"))

    capsys.readouterr()
    assert stages.train_stage(compose_cfg("train", tiny), progress=False) == final  # the same cache entry
    assert "keep_every_n_epochs" not in capsys.readouterr().err
    shutil.rmtree(ckpts)
    assert stages.train_stage(compose_cfg("train", [*tiny, "trainer.keep_every_n_epochs=2"]), progress=False) == final
    err = capsys.readouterr().err
    assert "keep_every_n_epochs=2" in err and f"rm -r {final.parent}" in err


@pytest.mark.parametrize("value,needle", [("-1", "must be an integer >= 0"), ("1.5", "must be an integer >= 0"),
                                          ("true", "must be an integer >= 0"), ("151", "more than trainer.max_epochs=150")])
def test_keep_every_n_epochs_must_be_a_count_within_the_training(compose_cfg, value, needle):
    from spanexp.pipeline import specs

    with pytest.raises(specs.ConfigError, match=f"trainer.keep_every_n_epochs=.* {needle}"):
        specs.validate_trainer(compose_cfg("train", [f"trainer.keep_every_n_epochs={value}"]))
    specs.validate_trainer(compose_cfg("train", ["trainer.keep_every_n_epochs=150"]))
