"""Sweeps compose to their stated job counts; tiny multiruns really run through joblib and
submitit_local (and Ray, where its plugin is installed); aggregation builds a table; malformed results are skipped; notebooks run."""
from __future__ import annotations

import importlib.util
import itertools
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from spanexp.analysis import aggregate as agg
from tests.conftest import CONF, ROOT

SWEEPS = ROOT / "sweeps"


def compose_sweep(name: str, root: Path, overrides: tuple = ()):
    """As `spanexp-run -cd sweeps -cn <name>` composes it: sweeps/ first, conf/ on the search path."""
    from hydra import compose, initialize_config_dir

    with initialize_config_dir(version_base="1.3", config_dir=str(SWEEPS)):
        return compose(config_name=name, return_hydra_config=True,
                       overrides=[f"hydra.searchpath=[file://{CONF}]", f"paths.root={root}", *overrides])


@pytest.mark.parametrize("name", ["table1", "table2", "table2_pool", "table3", "table3_pool", "alpha", "genmap", "seeds"])
def test_sweep_composes_to_stated_job_count(name, tmp_path):
    cfg = compose_sweep(name, tmp_path)
    params = cfg.hydra.sweeper.params
    counts = [len(str(v).split(",")) for v in params.values()]
    jobs = 1
    for c in counts:
        jobs *= c
    stated = int(re.search(r"# Jobs: (\d+)", (SWEEPS / f"{name}.yaml").read_text()).group(1))
    assert jobs == stated
    assert cfg.sweep_name == name and cfg.trainer.max_epochs >= 100 and cfg.eval.trials_per_position == 10
    # every job's override composes too
    for combo in itertools.product(*[str(v).split(",") for v in params.values()]):
        job = compose_sweep(name, tmp_path, tuple(f"{k}={v}" for k, v in zip(params.keys(), combo)))
        assert job.model.name and job.situation.name


TINY = ["task.demos.per_position=1", "trainer=smoke", "selection=off", "preview=false", "eval.positions=[A,B]",
        "eval.trials_per_position=1", "eval.videos=false", "logger=csv", "threads=one"]


def _multirun(tmp_path, launcher: str, sweep_dir: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "spanexp.run", "-m", "model=span,softmax_lstm", f"hydra/launcher={launcher}",
           f"paths.root={tmp_path}", f"hydra.sweep.dir={sweep_dir}", "sweep_name=tiny", *TINY]
    return subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)


HAVE_RAY = importlib.util.find_spec("ray") is not None and \
    importlib.util.find_spec("hydra_plugins.hydra_ray_launcher") is not None


@pytest.mark.parametrize("launcher", ["local", pytest.param("local_submitit", marks=pytest.mark.slow), pytest.param(
    "ray_cluster", marks=pytest.mark.skipif(not HAVE_RAY, reason='the Ray launcher: pip install -e ".[ray]"'))])
def test_tiny_multirun_end_to_end_and_aggregate(tmp_path, launcher):
    sweep_dir = tmp_path / "multirun" / "tiny"
    out = _multirun(tmp_path, launcher, sweep_dir)
    assert out.returncode == 0, out.stderr[-3000:]
    results = sorted(sweep_dir.rglob("result.json"))
    assert len([p for p in results if "runs" not in p.parts]) == 2
    (sweep_dir / "broken").mkdir()
    (sweep_dir / "broken" / "result.json").write_text("{not json")
    summary = agg.aggregate([str(sweep_dir)], tmp_path / "results")
    assert summary["results"] == 2
    assert [p for p, _ in summary["skipped"]] == [str(sweep_dir / "broken" / "result.json")]
    table = (tmp_path / "results" / "tables" / "table1.csv").read_text()
    assert "span" in table and "softmax_lstm" in table and "paper_taught_%" in table
    if launcher == "local":
        _archive_and_reevaluate(tmp_path, sweep_dir)


def _archive_and_reevaluate(tmp_path: Path, sweep_dir: Path) -> None:
    """The committed form of a sweep: archived results + checkpoints, and `spanexp-eval` on an
    archived checkpoint (in a fresh root, so nothing is cached) gives the same trials."""
    from spanexp.analysis.archive import archive

    out = tmp_path / "archived"
    jobs = archive(tmp_path / "multirun", out)
    assert len(jobs) == 2, jobs  # the malformed file is skipped
    results = [json.loads((j / "result.json").read_text()) for j in jobs]
    job, result = next((j, r) for j, r in zip(jobs, results) if r["model"] == "span")
    ckpt = (job / result["archived"]["checkpoint"]).resolve()
    assert ckpt.is_file() and ckpt.read_bytes() == Path(result["checkpoint"]).read_bytes()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    fresh = tmp_path / "fresh"
    cmd = [sys.executable, "-m", "spanexp.eval", "model=span", f"ckpt_path={ckpt}", f"paths.root={fresh}", *TINY]
    run = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    again = json.loads(next((fresh / "runs" / "eval").rglob("result.json")).read_text())
    assert [t["success"] for t in again["trials"]] == [t["success"] for t in result["trials"]]


def test_notebooks_execute(tmp_path):
    import jupytext
    import nbclient

    fixture = tmp_path / "results"
    _fixture_results(fixture)
    for name in ("aggregate", "attention"):
        nb = jupytext.read(ROOT / "notebooks" / f"{name}.py")
        os.environ["SPANEXP_RESULTS"] = str(fixture)
        os.environ["SPANEXP_RESULT"] = str(fixture / "a" / "result.json")
        nbclient.NotebookClient(nb, timeout=120, kernel_name="python3",
                                resources={"metadata": {"path": str(ROOT)}}).execute()
        assert any(c.get("outputs") for c in nb.cells if c.cell_type == "code")


def test_alpha_sweep_jobs_do_not_pool_into_the_paper_tables(tmp_path):
    _fixture_results(tmp_path, extra=(("c", "span", [1, 0, 1, 0, 1], 0.0),))
    df = agg.trials_frame(agg.find_results([tmp_path])[0])
    t1 = agg.table1(df).set_index("model")
    assert t1.loc["softmax_lstm", "n"] == 5  # a baseline records alpha 0 and stays in
    assert t1.loc["span", "n"] == 5 and t1.loc["span", "untaught_%"] == 100.0  # alpha 1.0 only
    assert set(agg.genmap_table(df).query("model == 'span'").n) == {1}
    alpha = agg.alpha_table(df).set_index("alpha")
    assert alpha.loc[0.0, "untaught_%"] == 0.0 and alpha.loc[1.0, "untaught_%"] == 100.0


def test_a_maps_trials_at_a_to_e_stay_out_of_the_paper_tables(tmp_path):
    """The genmap's offsets include A..E, with trials of their own: a whole run's aggregate must give
    Table I and the alpha row from the tables' jobs alone, and the map from the map's jobs alone."""
    _fixture_results(tmp_path)
    offsets = [-0.045, 0.0, 0.045]  # 0.0 is C, so its trials are labelled "C"
    trials = [{"block_position": "C" if x == 0 else f"{x:.3f}", "block_offset": x, "taught": x == 0, "success": False,
               "seed": 100 + i} for i, x in enumerate(offsets)]
    r = {"task": "picking", "model": "span", "situation": "default", "alpha": 1.0, "seed": 0, "trials": trials,
         "success_rate": {"all": 0.0}, "config": {"eval": {"trials_per_position": 1, "positions": offsets}},
         "figures": {}, "sweep": "genmap"}
    (tmp_path / "map").mkdir()
    (tmp_path / "map" / "result.json").write_text(json.dumps(r))
    df = agg.trials_frame(agg.find_results([tmp_path])[0])
    t1 = agg.table1(df).set_index("model")
    assert t1.loc["span", "n"] == 5 and t1.loc["span", "all_%"] == 100.0  # not 6 trials, one failed at C
    assert agg.alpha_table(df).set_index("alpha").loc[1.0, "n"] == 5
    span_map = agg.genmap_table(df).query("model == 'span'")
    assert list(span_map.offset_cm) == [-4.5, 0.0, 4.5] and set(span_map.n) == {1} and set(span_map.k) == {0}


def test_pooled_nets_trials_stay_out_of_the_single_nets_rows(tmp_path):
    """table2_pool's jobs beside table2's in one aggregate: Table II stays the single net's; alone, the pool's."""
    _fixture_results(tmp_path)
    pool = json.loads((tmp_path / "a" / "result.json").read_text())
    pool.update(ensemble=["other.ckpt"], trials=[dict(t, success=False) for t in pool["trials"]])
    (tmp_path / "pool").mkdir()
    (tmp_path / "pool" / "result.json").write_text(json.dumps(pool))
    both = agg.trials_frame(agg.find_results([tmp_path])[0])
    assert agg.table2(both).iloc[0][["all_%", "n"]].tolist() == [100.0, 5]
    assert agg.alpha_table(both).set_index("alpha").loc[1.0, "n"] == 5
    alone = agg.trials_frame(agg.find_results([tmp_path / "pool"])[0])
    assert agg.table2(alone).iloc[0][["all_%", "n"]].tolist() == [0.0, 5]


def test_aggregate_writes_only_the_tables_asked_for(tmp_path):
    _fixture_results(tmp_path / "jobs")
    summary = agg.aggregate([str(tmp_path / "jobs")], tmp_path / "out", figures=False, tables=["table1"])
    assert set(summary["tables"]) == {"table1"}
    assert sorted(p.name for p in (tmp_path / "out" / "tables").iterdir()) == ["table1.csv", "table1.md"]
    assert {"table1", "alpha", "genmap"} <= set(agg.aggregate([str(tmp_path / "jobs")], tmp_path / "all",
                                                              figures=False)["tables"])
    with pytest.raises(ValueError, match="unknown table kind.*'tabel2'.*choose from"):
        agg.aggregate([str(tmp_path / "jobs")], tmp_path / "bad", tables=["tabel2"])
    assert not (tmp_path / "bad").exists()
    (tmp_path / "empty").mkdir()  # a sweep that wrote nothing: named, not an empty set of tables
    out = subprocess.run([sys.executable, "-m", "spanexp.aggregate", f"inputs=[{tmp_path / 'empty'}]",
                          f"out={tmp_path / 'none'}"], cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "hold no result.json" in out.stderr and not (tmp_path / "none").exists()


def test_archive_keeps_both_trainings_of_one_config(tmp_path):
    """A second training of the same key (another draw) must not overwrite the committed
    checkpoint that earlier results name."""
    from spanexp.analysis.archive import archive

    links = []
    for run, weights in (("first", b"weights-1"), ("second", b"weights-2")):
        train = tmp_path / run / "train" / "span-picking-0123456789"
        train.mkdir(parents=True)
        (train / "model.ckpt").write_bytes(weights)
        (train / "train.json").write_text("{}")
        job = tmp_path / run / "multirun" / "table1" / "model=span"
        job.mkdir(parents=True)
        (job / "result.json").write_text(json.dumps({"sweep": "table1", "trials": [], "figures": {},
                                                     "checkpoint": str(train / "model.ckpt")}))
        dest = archive(tmp_path / run / "multirun", tmp_path / "results", folder=f"{run}_run")[0]
        links.append((dest / json.loads((dest / "result.json").read_text())["archived"]["checkpoint"]).resolve())
    assert [p.read_bytes() for p in links] == [b"weights-1", b"weights-2"]
    assert links[0].parent.name == "span-picking-0123456789" and links[1].parent.name.startswith(links[0].parent.name + "-")
    assert links[1].with_name("train.json").is_file()


def test_archive_takes_spanexp_eval_results_only_into_a_named_folder(tmp_path, capsys):
    """A one-off `spanexp-eval` (eval_dir=...) has no sweep: archived only with --as, each job
    named after its eval_dir, its checkpoint linked like a sweep job's."""
    from spanexp.analysis.archive import main

    train = tmp_path / "train" / "span-pick_place-0123456789"
    train.mkdir(parents=True)
    (train / "model.ckpt").write_bytes(b"weights")
    (train / "train.json").write_text("{}")
    for name in ("seed0", "seed1"):
        (tmp_path / "evals" / name).mkdir(parents=True)
        (tmp_path / "evals" / name / "result.json").write_text(json.dumps(
            {"trials": [], "figures": {}, "checkpoint": str(train / "model.ckpt")}))
    results = tmp_path / "results"
    assert main([str(tmp_path / "evals"), str(results)]) == 0
    assert "pass --as FOLDER" in capsys.readouterr().err and not results.exists()
    assert main([str(tmp_path / "evals"), str(results), "--as", "grips"]) == 0
    for name in ("seed0", "seed1"):
        r = json.loads((results / "grips" / "jobs" / name / "result.json").read_text())
        assert r["sweep"] == "grips" and "first_evaluated_for" not in r["archived"]
        assert (results / "grips" / "jobs" / name / r["archived"]["checkpoint"]).resolve().read_bytes() == b"weights"


def test_move_keeps_a_committed_runs_checkpoint_links(tmp_path):
    """Replacing a committed table moves the old one to history/: its links must still resolve,
    and a move onto an existing folder must leave both folders as they were."""
    from spanexp.analysis.archive import archive, move

    train = tmp_path / "train" / "span-picking-0123456789"
    train.mkdir(parents=True)
    (train / "model.ckpt").write_bytes(b"weights")
    (train / "train.json").write_text("{}")
    job = tmp_path / "multirun" / "table1" / "model=span"
    job.mkdir(parents=True)
    (job / "result.json").write_text(json.dumps({"sweep": "table1", "trials": [], "figures": {},
                                                 "checkpoint": str(train / "model.ckpt")}))
    results = tmp_path / "results"
    archive(tmp_path / "multirun", results)
    (results / "history" / "taken").mkdir(parents=True)
    with pytest.raises(FileExistsError, match="exists already"):
        move(results / "table1", results / "history" / "taken")
    assert (results / "table1" / "jobs" / "model=span" / "result.json").is_file()
    moved = move(results / "table1", results / "history" / "table1_old")
    assert not (results / "table1").exists() and len(moved) == 1
    link = json.loads(moved[0].read_text())["archived"]["checkpoint"]
    assert (moved[0].parent / link).resolve().read_bytes() == b"weights"


def test_place_grid_shows_each_block_place_combination(tmp_path):
    trials = [{"block_position": b, "place_position": q, "taught": b in "ACE", "place_taught": q in "ACE",
               "success": b == q, "seed": i} for i, (b, q) in enumerate([("A", "A"), ("A", "E"), ("B", "A")] * 2)]
    r = {"task": "pick_place", "model": "span", "situation": "default", "alpha": 1.0, "seed": 0, "trials": trials,
         "success_rate": {"all": 1 / 3}, "config": {"eval": {"trials_per_position": 2}}}
    (tmp_path / "j").mkdir()
    (tmp_path / "j" / "result.json").write_text(json.dumps(r))
    df = agg.trials_frame(agg.find_results([tmp_path])[0])
    assert agg.outcomes_table(df).empty  # results made before outcomes were recorded have none
    grid = agg.place_grids(df)["default"]
    assert grid.loc["A", "A"] == 100.0 and grid.loc["A", "E"] == 0.0 and grid.loc["B", "A"] == 0.0
    figs = agg.write_figures(df, tmp_path / "figures")
    assert figs["place_grid"].stat().st_size > 1000
    for t, end in zip(trials, ["success", "off_sheet", "not_lifted"] * 2):
        t["outcome"] = end
    (tmp_path / "j" / "result.json").write_text(json.dumps(r))
    ends = agg.outcomes_table(agg.trials_frame(agg.find_results([tmp_path])[0])).set_index("block_position")
    assert ends.loc["all", "n"] == 6 and ends.loc["A", "success_%"] == 50.0 and ends.loc["A", "off_sheet_%"] == 50.0
    assert ends.loc["B", "not_lifted_%"] == 100.0 and "dropped_%" not in ends


def test_placement_table_says_where_the_block_was_set_down(tmp_path):
    """Per block and place: the median end offset from the sheet over the lifted trials, in cm
    along the A..E line and across it; a trial that never lifted the block does not count."""
    ends = [("A", "A", "success", [0.01, 0.002]), ("A", "A", "off_sheet", [0.03, 0.09]),
            ("A", "A", "off_sheet", [0.02, 0.11]), ("B", "C", "not_lifted", [0.0, -0.09]),
            ("B", "C", "off_sheet", [-0.01, -0.05])]
    trials = [{"block_position": b, "place_position": q, "taught": b in "ACE", "place_taught": q in "ACE",
               "success": end == "success", "outcome": end, "sheet_dxy_m": dxy, "seed": i}
              for i, (b, q, end, dxy) in enumerate(ends)]
    r = {"task": "pick_place", "model": "span", "situation": "dark", "alpha": 1.0, "seed": 3, "trials": trials,
         "success_rate": {"all": 0.2}, "config": {"eval": {"trials_per_position": 1}}}
    (tmp_path / "j").mkdir()
    (tmp_path / "j" / "result.json").write_text(json.dumps(r))
    df = agg.trials_frame(agg.find_results([tmp_path])[0])
    t = agg.placement_table(df).set_index(["block_position", "place_position"])
    assert t.loc[("A", "A"), "n"] == 3 and t.loc[("A", "A"), "along_cm"] == pytest.approx(9.0)
    assert t.loc[("A", "A"), "across_cm"] == pytest.approx(2.0) and t.loc[("A", "A"), "success_%"] == pytest.approx(100 / 3)
    assert t.loc[("B", "C"), "lifted_%"] == 50.0 and t.loc[("B", "C"), "along_cm"] == pytest.approx(-5.0)
    assert set(t.situation) == {"dark"} and set(t.seed) == {3}
    written = agg.write_tables(df, tmp_path / "tables", ["placement"])
    assert "along_cm" in written["placement"].read_text() and "grip_cm" not in t  # no grips recorded: no column
    for tr, grip in zip(trials, [[0.0, 0.01], [0.0, -0.04], [0.0, -0.02], None, [0.0, 0.03]]):
        if grip is not None:
            tr["grip_dxy_m"] = grip
    (tmp_path / "j" / "result.json").write_text(json.dumps(r))
    t = agg.placement_table(agg.trials_frame(agg.find_results([tmp_path])[0])).set_index(["block_position", "place_position"])
    assert t.loc[("A", "A"), "grip_cm"] == pytest.approx(-2.0) and t.loc[("B", "C"), "grip_cm"] == pytest.approx(3.0)
    for tr in trials:
        del tr["sheet_dxy_m"]
    (tmp_path / "j" / "result.json").write_text(json.dumps(r))
    assert agg.placement_table(agg.trials_frame(agg.find_results([tmp_path])[0])).empty  # older results have none


def _fixture_results(root: Path, extra: tuple = ()) -> None:
    """Small result files with the real schema (hand-made: the notebooks only read them)."""
    jobs = [("a", "span", [1, 1, 1, 1, 1], 1.0), ("b", "softmax_lstm", [1, 0, 1, 0, 0], 0.0), *extra]
    for sub, model, ok, alpha in jobs:
        trials = [{"block_position": p, "block_offset": (i - 2) * 0.09, "taught": p in "ACE", "success": bool(s),
                   "seed": i, "attention": {"mean_object_distance_px": 2.0, "mean_jitter_px": 0.5}}
                  for i, (p, s) in enumerate(zip("ABCDE", ok))]
        r = {"task": "picking", "model": model, "situation": "default", "alpha": alpha, "seed": 0, "trials": trials,
             "success_rate": {"all": sum(ok) / 5}, "config": {"eval": {"trials_per_position": 1}}, "figures": {}}
        (root / sub).mkdir(parents=True)
        (root / sub / "result.json").write_text(json.dumps(r))


def test_committed_results_point_at_committed_checkpoints():
    """Every archived result.json under results/ (history included) names a checkpoint that is
    committed, with its train.json beside it, so `spanexp-eval ckpt_path=...` can replay it."""
    results = sorted((ROOT / "results").glob("**/jobs/**/result.json"))
    assert results, "no archived results under results/"
    missing = []
    for path in results:
        archived = json.loads(path.read_text()).get("archived", {})
        for rel in [archived.get("checkpoint"), *archived.get("ensemble", [])]:
            if rel is None:
                continue
            ckpt = (path.parent / rel).resolve()
            if not (ckpt.is_file() and ckpt.with_name("train.json").is_file()):
                missing.append(f"{path.relative_to(ROOT)} -> {rel}")
    assert not missing, "archived checkpoint links that do not resolve:\n" + "\n".join(missing)


def _as_on_the_cpu_it_was_made_on(cpu, key: dict) -> None:
    """Precision `auto` keys bf16 on a CPU with bfloat16 units and float32 elsewhere: pretend to be the
    kind of CPU a committed training (its key) was made on."""
    made_in = key["trainer"]["precision"]
    assert made_in in ("bf16-mixed", "32-true"), made_in
    cpu({"amx_bf16"} if made_in == "bf16-mixed" else {"avx2"})


@pytest.mark.parametrize("folder, job", [("table1", "model=span"), ("table1", "model=softmax_lstm"),
                                         ("seeds", "seed=1"), ("seeds", "seed=2"),
                                         ("table3", "situation=default"),
                                         ("table3_seed1", "seed=1,situation=default,sweep_name=table3_seed1"),
                                         ("table3_seed2", "seed=2,situation=default,sweep_name=table3_seed2")])
def test_sweeps_still_reach_their_committed_checkpoints(folder, job, tmp_path, cpu):
    """A recipe change that alters a table's training key must come with a re-run: the committed
    results/ name the checkpoint a sweep job would train, and `spanexp-eval` replays it. Precision
    `auto` keys bf16 on a CPU with bfloat16 units and float32 elsewhere, so the test runs as if on
    the kind of CPU the committed training was made on (Table I's since session 52: AVX512-BF16, a
    bfloat16 CPU as AMX is; Table III's since session 29: AVX2 only)."""
    from types import SimpleNamespace

    from spanexp import io
    from spanexp.pipeline import specs, stages

    result = json.loads((ROOT / "results" / folder / "jobs" / job / "result.json").read_text())
    ckpt = (ROOT / "results" / folder / "jobs" / job / result["archived"]["checkpoint"]).resolve()
    committed = json.loads((ckpt.parent / "train.json").read_text())["key"]
    _as_on_the_cpu_it_was_made_on(cpu, committed)
    cfg = compose_sweep(folder.split("_seed")[0], tmp_path, tuple(job.split(",")))  # table3_seed1: table3 at seed=1
    assert io.config_hash(specs.collect_spec(cfg).key()) == committed["dataset"]  # the same demos
    assert stages.train_key(cfg, SimpleNamespace(manifest={"key": committed["dataset"]})) == committed


@pytest.mark.parametrize("name", ["table3_pool", "table2_pool"])
def test_pool_sweep_pools_the_committed_trainings(tmp_path, cpu, monkeypatch, name):
    """`spanexp-run -cd sweeps -cn table3_pool` (table2_pool) trains (or finds) table3's (table2's) trainings at
    seeds 0, 1, 2: on the CPU kind they were made on, exactly the three committed nets that results/<name> pools."""
    from types import SimpleNamespace

    from spanexp import io
    from spanexp.pipeline import specs, stages

    job = ROOT / "results" / name / "jobs" / "situation=default"
    archived = json.loads((job / "result.json").read_text())["archived"]
    committed = [json.loads(((job / link).resolve().parent / "train.json").read_text())["key"]
                 for link in [archived["checkpoint"], *archived["ensemble"]]]
    _as_on_the_cpu_it_was_made_on(cpu, committed[0])
    made = []

    def fake_train(cfg, progress=True):
        dataset = SimpleNamespace(manifest={"key": io.config_hash(specs.collect_spec(cfg).key())})
        made.append(stages.train_key(cfg, dataset))
        return tmp_path / f"seed{cfg.seed}.ckpt"

    monkeypatch.setattr(stages, "train_stage", fake_train)
    cfg = compose_sweep(name, tmp_path, ("situation=default",))
    fake_train(cfg)  # the job's own training, as checkpoint_for makes it
    pooled = stages.pool_stage(cfg, progress=False)
    assert made == committed
    assert list(cfg.eval.ensemble) == [str(p) for p in pooled] == [str(tmp_path / f"seed{s}.ckpt") for s in (1, 2)]


def _paper_sh(tmp_path: Path, env: dict, *args: str) -> subprocess.CompletedProcess:
    """sweeps/paper.sh with a stand-in for spanexp-run that logs its arguments (the queue's
    logic, not the trainings, is what is under test here)."""
    fake = tmp_path / "fake_run.sh"
    fake.write_text('#!/usr/bin/env bash\necho "$*" >> "$SPANEXP_ROOT/calls.txt"\n'
                    '[[ "$*" == *"-cn genmap"* && -n "${FAIL_GENMAP:-}" ]] && exit 3\nexit 0\n')
    fake.chmod(0o755)
    full = dict(os.environ, SPANEXP_ROOT=str(tmp_path), SPANEXP_RUN=str(fake), SPANEXP_AGGREGATE="true", **env)
    return subprocess.run(["bash", str(ROOT / "sweeps" / "paper.sh"), *args], env=full, capture_output=True,
                          text=True, timeout=60)


def test_paper_sh_runs_every_unit_two_at_a_time_and_reports_a_failed_one(tmp_path):
    done = _paper_sh(tmp_path, {}, "seed=3")
    assert done.returncode == 0, done.stderr
    calls = (tmp_path / "calls.txt").read_text().splitlines()
    units = sorted(re.sub(r" threads=one seed=3$", "", c) for c in calls)
    assert units == sorted(["-cd sweeps -cn table3", "-cd sweeps -cn table1", "-cd sweeps -cn table2"]
                           + [f"-cd sweeps -cn genmap model={m}" for m in ("softmax_lstm", "dsae_lstm", "mrae", "span")]
                           + [f"-cd sweeps -cn alpha alpha={a}" for a in ("zero", "low", "high", "paper")])
    assert all(c.endswith("threads=one seed=3") for c in calls)
    assert (tmp_path / "multirun" / "logs" / "alpha_alpha=zero.log").is_file()

    (tmp_path / "calls.txt").unlink()
    failed = _paper_sh(tmp_path, {"FAIL_GENMAP": "1"})
    assert failed.returncode == 1 and "FAILED genmap" in failed.stderr and "run the same command again" in failed.stderr
    assert len((tmp_path / "calls.txt").read_text().splitlines()) == 11  # the other units still ran

    (tmp_path / "calls.txt").unlink()
    one = _paper_sh(tmp_path, {"SPANEXP_PAPER_JOBS": "1"})
    assert one.returncode == 0 and "threads=one" not in (tmp_path / "calls.txt").read_text()
    bad = _paper_sh(tmp_path, {"SPANEXP_PAPER_JOBS": "two"})
    assert bad.returncode == 2 and "SPANEXP_PAPER_JOBS=two" in bad.stderr
