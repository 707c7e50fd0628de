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
