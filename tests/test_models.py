"""The four models: configs, Lightning fit, checkpoints, overfitting, batched == step-wise."""
from __future__ import annotations

import lightning as L
import numpy as np
import pytest
import torch

from spanexp.data.datamodule import EpisodeDataModule
from spanexp.models.registry import build_module, load_checkpoint, load_trained
from spanexp.pipeline import specs

MODELS = ["span", "softmax_lstm", "dsae_lstm", "mrae"]


def model_cfg(compose_cfg, name, *overrides):
    cfg = compose_cfg("train", [f"model={name}", *overrides])
    return specs.plain(cfg.model)


@pytest.mark.parametrize("name", MODELS)
def test_fast_dev_run_and_checkpoint_round_trip(compose_cfg, synthetic, tmp_path, name):
    module = build_module(model_cfg(compose_cfg, name))
    dm = EpisodeDataModule(str(synthetic.root), batch_size=2)
    dm.setup("fit")
    module.set_bounds(dm.bounds)
    module.spanexp_meta = {"model": model_cfg(compose_cfg, name)}
    trainer = L.Trainer(accelerator="cpu", fast_dev_run=True, logger=False, enable_progress_bar=False,
                        enable_checkpointing=False, default_root_dir=str(tmp_path), enable_model_summary=False)
    trainer.fit(module, datamodule=dm)
    path = tmp_path / "m.ckpt"
    trainer.save_checkpoint(path)
    torch.load(path, weights_only=True)  # plain containers only
    back, meta = load_checkpoint(str(path))
    np.testing.assert_allclose(back.joint_bounds.numpy(), dm.bounds)
    x = torch.rand(1, 3, 64, 64)
    j = torch.rand(1, 8)
    module.eval()
    assert torch.allclose(back.net.step(x, j)[0]["joints"], module.net.step(x, j)[0]["joints"])
    bare, _ = load_trained(str(path))  # what evaluations load: the same net without Lightning, the same outputs
    assert bare.name == back.name and torch.equal(bare.joint_bounds, back.joint_bounds) and bool(bare.bounds_set)
    assert all(torch.equal(a, b) for a, b in zip(bare.net.step(x, j)[0].values(), back.net.step(x, j)[0].values()))


# Bound on the joint MSE (normalised joints) after 120 full-batch Adam steps on 4 tiny
# 32x32 episodes (the untrained nets start at ~0.1-0.4).
OVERFIT_BOUND = 0.02


@pytest.mark.parametrize("name", MODELS)
def test_each_model_overfits_a_tiny_dataset(compose_cfg, synthetic32, name):
    torch.manual_seed(0)
    module = build_module(model_cfg(compose_cfg, name, "model.lr=3e-3", "task.image_size=32"))
    dm = EpisodeDataModule(str(synthetic32.root), batch_size=4)
    dm.setup("fit")
    images, joints = module._batch(next(iter(dm.train_dataloader())))
    if hasattr(module.net, "set_stage"):
        module.net.set_stage(0)  # joint training of both stages for this check
    opt = torch.optim.Adam([p for p in module.parameters() if p.requires_grad], lr=3e-3)
    first = None
    for _ in range(120):
        loss, terms, _ = module.compute_loss(images, joints)
        opt.zero_grad()
        loss.backward()
        opt.step()
        first = first if first is not None else float(terms["joints"].detach())
    last = float(terms["joints"].detach())
    assert last < OVERFIT_BOUND < first, (first, last)


def test_gradients_reach_both_span_encoders(compose_cfg):
    module = build_module(model_cfg(compose_cfg, "span"))
    images, joints = torch.rand(2, 4, 3, 64, 64), torch.rand(2, 4, 8)
    loss, _, _ = module.compute_loss(images, joints)
    loss.backward()
    for enc in (module.net.image_encoder, module.net.key_encoder):
        grads = [p.grad for p in enc.parameters()]
        assert all(g is not None and g.abs().sum() > 0 for g in grads)


@pytest.mark.parametrize("name", MODELS)
def test_batched_equals_stepwise(compose_cfg, name):
    torch.manual_seed(1)
    module = build_module(model_cfg(compose_cfg, name))
    net = module.net.eval()
    images, joints = torch.rand(2, 7, 64, 64, 3).movedim(-1, -3), torch.rand(2, 7, 8)
    batched = net(images, joints, chunk=5)
    stepwise = net.forward_stepwise(images, joints)
    for key in batched:
        torch.testing.assert_close(batched[key], stepwise[key], atol=1e-5, rtol=1e-4)
    # and the closed-loop step (no grad, no decoder, control_encode) gives the same joints and points
    state, outs, points = None, [], []
    for t in range(6):
        out, state = net.step(images[:, t], joints[:, t], state)
        outs.append(out["joints"])
        points.append(out.get("enc_points"))
    torch.testing.assert_close(torch.stack(outs, 1), batched["joints"], atol=1e-5, rtol=1e-4)
    if "enc_points" in batched:
        torch.testing.assert_close(torch.stack(points, 1), batched["enc_points"][:, :6], atol=1e-5, rtol=1e-4)
    # gradients agree too
    g = []
    for fn in (lambda: net(images, joints, chunk=5), lambda: net.forward_stepwise(images, joints)):
        module.zero_grad()
        out = fn()
        sum(net.loss_terms(out, images, joints).values()).backward()
        g.append(torch.cat([p.grad.flatten() for p in net.parameters() if p.grad is not None]))
    torch.testing.assert_close(g[0], g[1], atol=1e-5, rtol=1e-3)


@pytest.mark.parametrize("name", ["span", "mrae"])
def test_joint_feedback_matches_a_closed_loop_of_steps(compose_cfg, name):
    """Training with joint_feedback=f feeds (1-f)*recorded + f*predicted joints, exactly what
    a closed loop with eval.input_mix = 1-f does step by step."""
    torch.manual_seed(2)
    net = build_module(model_cfg(compose_cfg, name)).net.eval()
    images, joints = torch.rand(2, 6, 64, 64, 3).movedim(-1, -3), torch.rand(2, 6, 8)
    f = 0.7
    batched = net(images, joints, chunk=4, feedback=f)
    state, pred, outs = None, None, []
    for t in range(5):
        j = joints[:, t] if pred is None else (1 - f) * joints[:, t] + f * pred
        out, state = net.step(images[:, t], j, state)
        pred = out["joints"]
        outs.append(pred)
    torch.testing.assert_close(torch.stack(outs, 1), batched["joints"], atol=1e-5, rtol=1e-4)
    teacher = net(images, joints, chunk=4)
    assert not torch.allclose(teacher["joints"][:, 1:], batched["joints"][:, 1:], atol=1e-4)


@pytest.mark.parametrize("override,needle", [
    (["model.net.k=0"], "k=0"),
    (["model.alpha=-1"], "alpha=-1"),
    (["task.image_size=8"], "image_size=8"),
    (["+model.joint_feedback=1.5"], "joint_feedback=1.5"),
])
def test_bad_model_values_fail_clearly(compose_cfg, override, needle):
    from spanexp.models.registry import check_model

    cfg = model_cfg(compose_cfg, "span", *override)
    with pytest.raises(ValueError, match=needle):
        check_model(cfg)  # the Lightning-free check the CLIs run first
    with pytest.raises(ValueError, match=needle):
        build_module(cfg)


def test_unknown_model_lists_options(compose_cfg):
    from hydra.errors import MissingConfigException

    with pytest.raises(MissingConfigException) as err:
        compose_cfg("train", ["model=transformer"])
    assert "span" in str(err.value) or "model/transformer" in str(err.value)


def test_learned_initial_state_trains_and_round_trips(compose_cfg, synthetic, tmp_path):
    cfg = model_cfg(compose_cfg, "span", "model.initial_state=learned")
    module = build_module(cfg)
    net = module.net
    images, joints = torch.rand(2, 5, 3, 64, 64), torch.rand(2, 5, 8)
    loss, _, _ = module.compute_loss(images, joints)
    loss.backward()
    assert net.recurrent.h0.grad.abs().sum() > 0 and net.recurrent.c0.grad.abs().sum() > 0
    with torch.no_grad():
        net.recurrent.h0.add_(0.5)  # a non-zero start must give the same numbers both ways
    net.eval()
    torch.testing.assert_close(net(images, joints, chunk=3)["joints"], net.forward_stepwise(images, joints)["joints"],
                               atol=1e-5, rtol=1e-4)
    module.set_bounds(np.stack([np.zeros(8), np.ones(8)]))
    module.spanexp_meta = {"model": cfg}
    trainer = L.Trainer(accelerator="cpu", fast_dev_run=True, logger=False, enable_progress_bar=False,
                        enable_checkpointing=False, default_root_dir=str(tmp_path), enable_model_summary=False)
    trainer.fit(module, datamodule=EpisodeDataModule(str(synthetic.root), batch_size=2))
    trainer.save_checkpoint(tmp_path / "m.ckpt")
    back, _ = load_checkpoint(str(tmp_path / "m.ckpt"))
    torch.testing.assert_close(back.net.recurrent.h0, module.net.recurrent.h0)
    torch.testing.assert_close(load_trained(str(tmp_path / "m.ckpt"))[0].net.recurrent.h0, module.net.recurrent.h0)
    with pytest.raises(ValueError, match="initial_state"):
        build_module(model_cfg(compose_cfg, "span", "model.initial_state=random"))


def tiny_fit(cfg: dict, synthetic, tmp_path, epochs: int, batches: int, callbacks: tuple = ()):
    """A Lightning fit of a few batches on the synthetic episodes, no checkpoints, no validation."""
    module = build_module(cfg)
    dm = EpisodeDataModule(str(synthetic.root), batch_size=2)
    dm.setup("fit")
    module.set_bounds(dm.bounds)
    module.spanexp_meta = {"model": cfg}
    trainer = L.Trainer(accelerator="cpu", max_epochs=epochs, logger=False, enable_progress_bar=False,
                        enable_checkpointing=False, default_root_dir=str(tmp_path), enable_model_summary=False,
                        limit_train_batches=batches, num_sanity_val_steps=0, limit_val_batches=0,
                        callbacks=list(callbacks))
    trainer.fit(module, datamodule=dm)
    return module, trainer


def test_cosine_lr_schedule_falls_to_one_percent_and_bad_name_fails(compose_cfg, synthetic, tmp_path):
    cfg = model_cfg(compose_cfg, "span", "+model.lr_schedule=cosine", "model.net.k=2", "model.net.hidden=8")
    module, trainer = tiny_fit(cfg, synthetic, tmp_path, epochs=4, batches=1)
    lr = trainer.optimizers[0].param_groups[0]["lr"]
    assert lr == pytest.approx(0.01 * cfg["lr"], rel=1e-6)
    assert build_module(model_cfg(compose_cfg, "span")).lr_schedule == "constant"  # the default is unchanged
    with pytest.raises(ValueError, match="lr_schedule"):
        build_module(model_cfg(compose_cfg, "span", "+model.lr_schedule=step"))


def test_weight_average_follows_the_weights_swaps_back_and_survives_a_resume(compose_cfg, synthetic, tmp_path):
    cfg = model_cfg(compose_cfg, "span", "model.ema_decay=0.9", "model.net.k=2", "model.net.hidden=8")
    module, trainer = tiny_fit(cfg, synthetic, tmp_path, epochs=3, batches=2)
    assert module._ema_updates == 6
    raw = [p.detach().clone() for p in module.net.parameters()]
    with module.averaged():
        averaged = [p.detach().clone() for p in module.net.parameters()]
    assert any(not torch.equal(a, r) for a, r in zip(averaged, raw))  # the average lags the weights
    assert all(torch.equal(p, r) for p, r in zip(module.net.parameters(), raw))  # and the weights come back
    path = tmp_path / "m.ckpt"
    trainer.save_checkpoint(path)
    ckpt = torch.load(path, weights_only=True)
    assert ckpt["spanexp_ema"]["updates"] == 6
    resumed = build_module(cfg)
    resumed.on_load_checkpoint(ckpt)
    for a, b in zip(resumed._ema, averaged):
        torch.testing.assert_close(a, b)
    with pytest.raises(ValueError, match="ema_decay"):
        build_module(model_cfg(compose_cfg, "span", "model.ema_decay=1.0"))


def test_uniform_average_is_the_mean_of_the_epochs_ends_from_its_epoch(compose_cfg, synthetic, tmp_path):
    """model.average_from_epoch=2 over 4 epochs: the mean of the weights at the ends of epochs 2, 3 and 4,
    already holding an epoch's weights when the callbacks' epoch-end hooks (selection, last.ckpt) run."""

    class EpochEnds(L.Callback):
        def __init__(self):
            self.weights, self.means = [], []

        def on_train_epoch_end(self, trainer, pl_module):
            self.weights.append([p.detach().clone() for p in pl_module.net.parameters()])
            self.means.append(pl_module._ema_updates)

    ends = EpochEnds()
    cfg = model_cfg(compose_cfg, "span", "+model.average_from_epoch=2", "model.net.k=2", "model.net.hidden=8")
    module, trainer = tiny_fit(cfg, synthetic, tmp_path, epochs=4, batches=2, callbacks=(ends,))
    assert ends.means == [0, 1, 2, 3]  # epoch 1 not in the mean; each later epoch in it by its own end
    with module.averaged():
        averaged = [p.detach().clone() for p in module.net.parameters()]
    for i, avg in enumerate(averaged):
        torch.testing.assert_close(avg, torch.stack([w[i] for w in ends.weights[1:]]).mean(0))
    assert all(torch.equal(p, w) for p, w in zip(module.net.parameters(), ends.weights[-1]))  # raw weights back
    path = tmp_path / "m.ckpt"
    trainer.save_checkpoint(path)
    resumed = build_module(cfg)
    resumed.on_load_checkpoint(torch.load(path, weights_only=True))
    assert resumed._ema_updates == 3
    for a, b in zip(resumed._ema, averaged):
        torch.testing.assert_close(a, b)
    assert not resumed.selectable(1) and resumed.selectable(2)


@pytest.mark.parametrize("extra, needle", [(("+model.average_from_epoch=-1",), "integer >= 0"),
                                           (("+model.average_from_epoch=1.5",), "integer >= 0"),
                                           (("+model.average_from_epoch=10", "model.ema_decay=0.9"), "keep one")])
def test_uniform_average_bad_values_fail(compose_cfg, extra, needle):
    with pytest.raises(ValueError, match=f"average_from_epoch.*{needle}"):
        build_module(model_cfg(compose_cfg, "span", *extra))


def test_weight_decay_shrinks_the_conv_and_linear_weights_only_and_off_is_plain_adam(compose_cfg):
    on = build_module(model_cfg(compose_cfg, "span", "+model.weight_decay=0.5", "model.net.k=2", "model.net.hidden=8"))
    optimizer = on.configure_optimizers()
    assert isinstance(optimizer, torch.optim.AdamW)
    decayed, kept = optimizer.param_groups
    assert decayed["weight_decay"] == 0.5 and kept["weight_decay"] == 0.0
    assert all(p.dim() >= 2 for p in decayed["params"]) and all(p.dim() < 2 for p in kept["params"])
    assert len(decayed["params"]) + len(kept["params"]) == len(list(on.parameters()))
    before = [p.detach().clone() for p in decayed["params"]]
    for p in on.parameters():
        p.grad = torch.zeros_like(p)
    optimizer.step()  # zero gradients: only the decay moves a weight, by lr * weight_decay of itself
    for b, p in zip(before, decayed["params"]):
        torch.testing.assert_close(p.detach(), b * (1.0 - on.lr * 0.5))
    off = build_module(model_cfg(compose_cfg, "span", "model.net.k=2", "model.net.hidden=8")).configure_optimizers()
    assert type(off) is torch.optim.Adam and off.param_groups[0]["weight_decay"] == 0
    for bad in ("-1.0", "abc"):
        with pytest.raises(ValueError, match=f"weight_decay={bad} must be >= 0"):
            build_module(model_cfg(compose_cfg, "span", f"+model.weight_decay={bad}"))


def test_weight_average_is_a_two_point_lerp():
    from spanexp.models.module import SequenceModule

    module = build_module({"name": "span", "net": {"_target_": "spanexp.models.span.SPAN", "joint_dim": 2, "k": 2,
                                                   "hidden": 4, "image_size": 32}, "ema_decay": 0.5})
    assert isinstance(module, SequenceModule)
    first = [p.detach().clone() for p in module.net.parameters()]
    module.on_train_batch_end(None, None, 0)  # the first update copies the weights
    with torch.no_grad():
        for p in module.net.parameters():
            p.add_(1.0)
    module.on_train_batch_end(None, None, 1)  # decay min(0.5, 2/11): the average moves 9/11 of the way
    for avg, w in zip(module._ema, first):
        torch.testing.assert_close(avg, w + 9.0 / 11.0)


def test_the_training_benchmark_builds_spans_default_config():
    """benchmarks/train_step.py reads conf/model/span.yaml unresolved and fills in what the task would;
    a new interpolated option there must be filled in too, or the benchmark breaks outside the test run."""
    import importlib.util

    from tests.conftest import ROOT

    spec = importlib.util.spec_from_file_location("train_step", ROOT / "benchmarks" / "train_step.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    module = bench._module()
    assert module.net.k == 5 and module.ema_decay == 0.0
