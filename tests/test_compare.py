"""The paired comparison of two evaluations on the same trials (spanexp/analysis/compare.py)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from spanexp.analysis import compare as cmp
from spanexp.eval.metrics import mcnemar_exact
from tests.conftest import ROOT


def _side(root: Path, ok: list[int], situation: str = "default", seeds=None, train_seed: int = 0,
          model: str = "span") -> Path:
    seeds = list(range(len(ok))) if seeds is None else seeds
    trials = [{"block_position": "ABCDE"[i % 5], "place_position": "C", "taught": "ABCDE"[i % 5] in "ACE",
               "place_taught": True, "success": bool(s), "seed": seed} for i, (s, seed) in enumerate(zip(ok, seeds))]
    r = {"task": "pick_place", "model": model, "situation": situation, "seed": train_seed, "trials": trials,
         "success_rate": {"all": sum(ok) / len(ok)}, "config": {"eval": {"seed": 777}}}
    (root / situation).mkdir(parents=True, exist_ok=True)
    (root / situation / "result.json").write_text(json.dumps(r))
    return root


def test_mcnemar_exact():
    assert mcnemar_exact(0, 0) == 1.0 and mcnemar_exact(3, 3) == 1.0
    assert mcnemar_exact(0, 5) == pytest.approx(2 / 32)
    assert mcnemar_exact(9, 1) == mcnemar_exact(1, 9) == pytest.approx(2 * 11 / 1024)


def test_pairs_trials_by_layout_and_counts_the_discordant_ones(tmp_path, capsys):
    base = _side(tmp_path / "base", [1, 1, 0, 0, 1, 0, 0, 0, 0, 0])
    _side(base, [1, 1], situation="dark")
    cand = _side(tmp_path / "cand", [1, 1, 1, 1, 1, 1, 1, 0, 0, 0])
    _side(cand, [0, 1], situation="dark")
    t = cmp.compare(cmp.load_side(base, "base"), cmp.load_side(cand, "candidate")).set_index("situation")
    assert list(t.index) == ["default", "dark", "all"]  # the paper's order, then the total
    d = t.loc["default"]
    assert (d.n, d["base_%"], d["candidate_%"], d["diff"], d.only_base, d.only_candidate) == (10, 30.0, 70.0, 40.0, 0, 4)
    assert d.p_mcnemar == pytest.approx(2 / 16, abs=1e-4)
    assert (t.loc["all", "n"], t.loc["all", "only_base"], t.loc["all", "only_candidate"]) == (12, 1, 4)
    by_block = cmp.compare(cmp.load_side(base, "base"), cmp.load_side(cand, "candidate"), by=["block_position"])
    assert list(by_block.block_position) == ["A", "B", "C", "D", "E", "all"]
    assert cmp.main([str(base), str(cand), "--out", str(tmp_path / "t.md")]) == 0
    assert "only_candidate" in capsys.readouterr().out and (tmp_path / "t.md").read_text().startswith("|")


def test_sides_that_cannot_be_paired_are_refused_with_the_reason(tmp_path, capsys):
    base = _side(tmp_path / "base", [1, 0, 1])
    other = _side(tmp_path / "other", [1, 0, 1], seeds=[10, 11, 12])  # another eval seed: no common layout
    with pytest.raises(cmp.CompareError, match="same eval.seed"):
        cmp.compare(cmp.load_side(base, "base"), cmp.load_side(other, "candidate"))
    twice = _side(tmp_path / "twice" / "s0", [1, 0, 1]).parent
    _side(twice / "s1", [0, 0, 1], train_seed=1)  # two trainings' trials on the same layouts
    with pytest.raises(cmp.CompareError, match="one training seed's"):
        cmp.load_side(twice, "base")
    seedless = _side(tmp_path / "seedless", [1, 0], seeds=[None, None])
    with pytest.raises(cmp.CompareError, match="no layout seed"):
        cmp.load_side(seedless, "base")
    with pytest.raises(cmp.CompareError, match="no result.json"):
        cmp.load_side(tmp_path / "empty", "base")
    with pytest.raises(cmp.CompareError, match="not a column"):
        cmp.compare(cmp.load_side(base, "base"), cmp.load_side(base, "candidate"), by=["colour"])
    assert cmp.main([str(base), str(tmp_path / "empty")]) == 2
    assert "no result.json" in capsys.readouterr().err


def test_two_runs_of_a_sweep_with_several_models_pair_model_by_model(tmp_path, capsys):
    """Table I's jobs evaluate four models on the same layouts: --per model pairs each model's trials
    with the same model's in the other run (two `make paper` runs), never SPAN's with a baseline's."""
    for side, ok_span, ok_soft in [("base", [1, 1, 0, 0, 1], [0, 0, 0, 0, 0]), ("cand", [1, 1, 1, 1, 1], [0, 0, 0, 0, 1])]:
        _side(tmp_path / side / "span", ok_span)
        _side(tmp_path / side / "softmax", ok_soft, model="softmax_lstm")
    with pytest.raises(cmp.CompareError, match="--per model$"):
        cmp.load_side(tmp_path / "base", "base")
    per = ["model"]
    base, cand = cmp.load_side(tmp_path / "base", "base", per), cmp.load_side(tmp_path / "cand", "candidate", per)
    t = cmp.compare(base, cand, per=per).set_index("model")
    assert list(t.index) == ["softmax_lstm", "span", "all"] and list(t.situation[:2]) == ["default", "default"]
    assert (t.loc["span", "n"], t.loc["span", "base_%"], t.loc["span", "candidate_%"]) == (5, 60.0, 100.0)
    assert (t.loc["softmax_lstm", "only_base"], t.loc["softmax_lstm", "only_candidate"]) == (0, 1)
    assert t.loc["all", "n"] == 10
    assert cmp.main([str(tmp_path / "base"), str(tmp_path / "cand"), "--per", "model", "--by"]) == 0
    assert "softmax_lstm" in capsys.readouterr().out
    assert cmp.main([str(tmp_path / "base"), str(tmp_path / "cand"), "--per", "colour"]) == 2
    assert "not a column to pair within" in capsys.readouterr().err


def test_committed_table3_seeds_pair_on_the_same_trials():
    """Table III's training seeds 0 and 1 were evaluated on the same 250 layouts (eval seed 100000):
    the pairing finds all of them, and its rates are the committed ones (71.6 and 57.6%)."""
    jobs = ROOT / "results" / "table3_grips" / "jobs"
    t = cmp.compare(cmp.load_side(jobs / "seed=0,situation=default", "base"),
                    cmp.load_side(jobs / "seed=1,situation=default", "candidate")).set_index("situation")
    row = t.loc["all"]
    assert (row.n, row["base_%"], row["candidate_%"]) == (250, 71.6, 57.6)
    assert row.only_base - row.only_candidate == 35 and row.p_mcnemar < 0.01
