"""`auto` precision: bfloat16 only where the CPU has bfloat16 units, and the keys of bf16 trainings kept."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from spanexp.models import precision
from spanexp.pipeline import specs, stages

AMX = frozenset({"avx2", "avx512f", "amx_bf16", "amx_tile"})
AVX2 = frozenset({"avx2", "fma"})


def test_auto_picks_bfloat16_only_with_bfloat16_units():
    assert precision.train_precision("auto", AMX) == "bf16-mixed"
    assert precision.train_precision("auto", {"avx512_bf16"}) == "bf16-mixed"
    assert precision.train_precision("auto", AVX2) == "32-true"
    assert precision.train_precision("auto", {"avx512f"}) == "32-true"   # AVX-512 without its bf16 extension
    assert precision.eval_precision("auto", AMX) == "bf16"
    assert precision.eval_precision("auto", AVX2) == "fp32"
    for value in ("bf16-mixed", "32-true", "bf16-true"):                  # explicit values pass through
        assert precision.train_precision(value, AVX2) == value
    assert precision.eval_precision("bf16", AVX2) == "bf16"


def test_this_cpu_is_read():
    model, flags = precision.cpu_info()
    assert isinstance(model, str) and isinstance(flags, frozenset)
    assert precision.native_bf16() == any(u in flags for u in precision.BF16_UNITS)


def test_a_bad_eval_precision_fails_naming_the_field(compose_cfg):
    cfg = compose_cfg("eval", ["eval.precision=fp16"])
    with pytest.raises(specs.ConfigError, match=r"eval.precision='fp16': use auto, bf16, fp32"):
        specs.validate_eval(cfg)


def test_auto_keeps_the_key_of_bf16_trainings_where_the_cpu_has_the_units(compose_cfg, cpu):
    def key(*overrides):
        return stages.train_key(compose_cfg("train", ["task=pick_place", *overrides]),
                                SimpleNamespace(manifest={"key": "d"}))

    cpu(AMX)
    auto = key()
    assert auto == key("trainer.precision=bf16-mixed")
    assert auto["trainer"]["precision"] == "bf16-mixed" and auto["selection"]["precision"] == "bf16"
    cpu(AVX2)
    fp32 = key()
    assert fp32 == key("trainer.precision=32-true", "+eval.precision=fp32")
    assert fp32["trainer"]["precision"] == "32-true" and fp32["selection"]["precision"] == "fp32"
    assert fp32 != auto


def test_the_policy_runs_what_auto_resolves_to(compose_cfg, cpu):
    from spanexp.models.registry import build_module
    from spanexp.policy.model_policy import ModelPolicy

    module = build_module(specs.plain(compose_cfg("train", ["model.net.k=2"]).model))
    module.set_bounds(np.stack([np.zeros(8), np.ones(8)]))
    cpu(AVX2)
    assert not ModelPolicy(module).bf16
    cpu(AMX)
    assert ModelPolicy(module).bf16 and not ModelPolicy(module, precision="fp32").bf16
    with pytest.raises(ValueError, match="eval.precision='half'"):
        ModelPolicy(module, precision="half")


def test_auto_evaluates_float32_nets_in_float32_on_any_cpu():
    """A net trained in float32 (on a CPU without bfloat16 units, or with trainer.precision=32-true)
    was selected in float32 and its committed rows are float32 ones; auto does not move it to bf16."""
    assert precision.eval_precision("auto", AMX, trained=["32-true"]) == "fp32"
    assert precision.eval_precision("auto", AMX, trained=["bf16-mixed"]) == "bf16"
    assert precision.eval_precision("auto", AMX, trained=[None]) == "bf16"           # unknown: the CPU decides
    assert precision.eval_precision("auto", AMX, trained=["bf16-mixed", "32-true"]) == "fp32"  # a mixed pool
    assert precision.eval_precision("auto", AVX2, trained=["bf16-mixed"]) == "fp32"   # no units: never emulated
    assert precision.eval_precision("bf16", AMX, trained=["32-true"]) == "bf16"       # an explicit value is kept


def test_a_checkpoint_says_what_it_was_trained_in(tmp_path, compose_cfg, cpu):
    """From its own metadata (since session 50), else from its training's train.json (beside a
    model.ckpt, or above checkpoints/), and only the train.json of the training that wrote it."""
    import json

    import torch

    from spanexp import io
    from spanexp.pipeline import evaluate

    def ckpt(path, **meta):
        path.parent.mkdir(parents=True, exist_ok=True)
        torch.save({"spanexp": meta, "state_dict": {}}, path)
        return path

    key = {"trainer": {"precision": "32-true"}, "seed": 0}
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "train.json").write_text(json.dumps({"key": key}))
    new = ckpt(tmp_path / "new" / "model.ckpt", precision="bf16-mixed")
    old = ckpt(tmp_path / "run" / "model.ckpt", train_key=io.config_hash(key))
    kept = ckpt(tmp_path / "run" / "checkpoints" / "epoch_010.ckpt", train_key=io.config_hash(key))
    stranger = ckpt(tmp_path / "run" / "other.ckpt", train_key="0123456789")
    lone = ckpt(tmp_path / "lone" / "model.ckpt")
    assert evaluate.checkpoint_precision(new) == "bf16-mixed"
    assert evaluate.checkpoint_precision(old) == "32-true"
    assert evaluate.checkpoint_precision(kept) == "32-true"
    assert evaluate.checkpoint_precision(stranger) is None
    assert evaluate.checkpoint_precision(lone) is None

    cpu(AMX)
    cfg = compose_cfg("eval", [f"ckpt_path={new}"])
    assert evaluate.eval_key(cfg, new)["eval"]["precision"] == "bf16"
    assert evaluate.eval_key(cfg, old)["eval"]["precision"] == "fp32"
    pool = compose_cfg("eval", [f"ckpt_path={new}", f"eval.ensemble=[{old}]"])
    assert evaluate.eval_key(pool, new)["eval"]["precision"] == "fp32"


def test_a_damaged_checkpoint_has_no_precision_and_is_left_to_the_loader(tmp_path):
    """Reading the precision must not pre-empt load_checkpoint's error, which names the file and the fix."""
    from spanexp.pipeline import evaluate

    bad = tmp_path / "model.ckpt"
    bad.write_bytes(b"PK\x03\x04 not a whole checkpoint")
    assert evaluate.checkpoint_precision(bad) is None
