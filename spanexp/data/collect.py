"""Record scripted-expert demonstrations into a dataset directory.

Deterministic for a seed (episode i draws its noise from SeedSequence([seed, i, attempt])),
resumable (finished episodes are atomic files and are kept), and parallel over processes.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Optional

import numpy as np
from filelock import FileLock
from tqdm import tqdm

from .. import io
from ..sim import ghosts, layout
from ..sim.ghosts import BLOCK_SHARE  # by name: the field `ghosts` hides the module in the class body
from ..sim.expert import Expert, ExpertConfig
from ..sim.perturbation import JointWobble, PerturbationConfig, calm_profile
from ..sim.situation import Situation
from ..sim.tasks import TaskSpec, Trial
from . import dataset as ds
from . import episode as ep

MAX_ATTEMPTS = 3
MAX_GHOST_VIEWS = 32
OPTIONAL_FIELDS = ("perturbation", "table_colours", "block_spread", "sheet_spread", "ghosts", "block_spread_even")  # CollectSpec fields that are off when falsy


@dataclass(frozen=True)
class CollectSpec:
    task: TaskSpec
    situation: Situation
    positions: tuple[str, ...] = layout.TAUGHT
    places: tuple[str, ...] = ()
    per_position: int = 4
    seed: int = 0
    expert: ExpertConfig = field(default_factory=ExpertConfig)
    perturbation: Optional[PerturbationConfig] = None  # wobble on the demos' commands (None = clean)
    table_colours: tuple[tuple[float, float, float, float], ...] = ()  # demo i on colour i mod n (() = the situation's)
    block_spread: float = 0.0  # demo i's block start moves along the A..E line by U(-s, s) m (0 = off)
    sheet_spread: float = 0.0  # pick_place: demo i's sheet moves along the line by its own U(-s, s) m (0 = off)
    ghosts: int = 0  # demo i's input frames also show U{0..n} ghosts (sim/ghosts.py), its targets not (0 = off)
    ghost_views: int = 8  # with ghosts: this many renders of each demo, each with ghosts of its own draw
    ghost_block_share: float = BLOCK_SHARE  # with ghosts: the chance that a ghost is block-coloured (else any colour)
    block_spread_even: bool = False  # with block_spread: a position's n demos start at -s .. +s evenly, not by draws
    ghost_like_block: bool = True  # with ghosts: false = no ghost is a block-coloured box (sim/ghosts.py)

    def __post_init__(self) -> None:
        if not isinstance(self.block_spread_even, bool):
            raise ValueError(f"task.demos.block_spread_even={self.block_spread_even!r}: give true or false")
        if self.block_spread_even and not self.block_spread:
            raise ValueError("task.demos.block_spread_even=true goes with task.demos.block_spread=<m> > 0 (the spread "
                             "it lays out evenly)")
        if not isinstance(self.ghost_like_block, bool):
            raise ValueError(f"task.demos.ghost_like_block={self.ghost_like_block!r}: give true or false")
        for name, lo, hi in (("ghosts", 0, sum(ghosts.MAX_GHOSTS.values())), ("ghost_views", 1, MAX_GHOST_VIEWS)):
            n = getattr(self, name)
            if not (isinstance(n, int) and not isinstance(n, bool) and lo <= n <= hi):
                raise ValueError(f"task.demos.{name}={n!r}: give a whole number in [{lo}, {hi}]")
        share = self.ghost_block_share
        if isinstance(share, bool) or not isinstance(share, (int, float)) or not 0.0 <= share <= 1.0:
            raise ValueError(f"task.demos.ghost_block_share={share!r}: give a probability in [0, 1] "
                             "(1 = every ghost in the block's colour)")
        # 1.0 must name the dataset that 1 does (the key is hashed as JSON)
        object.__setattr__(self, "ghost_block_share", int(share) if float(share).is_integer() else float(share))

    def trials(self) -> list[Trial]:
        blocks = layout.resolve_all(self.positions)
        if not self.task.with_sheet:
            return [Trial(b) for b in blocks for _ in range(self.per_position)]
        places = layout.resolve_all(self.places or self.positions)
        return [Trial(b, p) for b in blocks for p in places for _ in range(self.per_position)]

    def key(self) -> dict[str, Any]:
        """Everything that determines the bytes of the dataset. An option that is off is left out,
        so datasets recorded before the option existed keep their names."""
        key = {"format": ds.FORMAT, **asdict(self)}
        for name in OPTIONAL_FIELDS:
            if not getattr(self, name):
                key.pop(name)
        if not self.ghosts or self.ghost_block_share == BLOCK_SHARE:  # the share before it was an option
            key.pop("ghost_block_share")
        if not self.ghosts:
            key.pop("ghost_views")
        if not self.ghosts or self.ghost_like_block:  # the ghosts before it was an option
            key.pop("ghost_like_block")
        return key

    def trial_of(self, index: int, trial: Trial) -> Trial:
        """Demo `index`'s trial with its block start (and its sheet) moved along the line by draws of
        its own, the same for every attempt (a human places the block once and redoes the demo), from
        streams of their own so that the task's placement noise and the expert's draws stay as they were."""
        if self.block_spread:
            shift = np.random.default_rng([self.seed, index, 2]).uniform(-self.block_spread, self.block_spread)
            if self.block_spread_even and self.per_position > 1:  # four draws may all land on one side
                shift = self.block_spread * (2 * (index % self.per_position) / (self.per_position - 1) - 1)
            trial = replace(trial, block=layout.Slot(trial.block.label, trial.block.offset + float(shift)))
        if self.sheet_spread and trial.place is not None:
            shift = np.random.default_rng([self.seed, index, 3]).uniform(-self.sheet_spread, self.sheet_spread)
            trial = replace(trial, place=layout.Slot(trial.place.label, trial.place.offset + float(shift)))
        return trial

    def ghosts_of(self, index: int, trial: Trial) -> list[tuple]:
        """Demo `index`'s ghosts, one draw per view, from streams of their own (the same for every
        attempt), kept clear of where its block (and sheet) start. Several views, because one
        draw per demo would show a training only as many ghost scenes as it has demos."""
        if not self.ghosts:
            return []
        margin = self.task.placement_noise
        clear = [(layout.BLOCK_ROW_X, trial.block.offset, layout.BLOCK_HALF[0] + margin, layout.BLOCK_HALF[1] + margin)]
        if trial.place is not None:
            clear.append((layout.SHEET_ROW_X, trial.place.offset, layout.SHEET_HALF[0] + margin,
                          layout.SHEET_HALF[1] + margin))
        return [ghosts.draw_ghosts(np.random.default_rng([self.seed, index, 4, view]), self.ghosts, clear,
                                   self.ghost_block_share, self.ghost_like_block) for view in range(self.ghost_views)]

    def situation_of(self, index: int) -> Situation:
        """The scene demo `index` is recorded in: the situation, on table colour index mod n. A pair's
        demos are consecutive, so with per_position >= n each block/place pair sees every colour."""
        if not self.table_colours:
            return self.situation
        return replace(self.situation, table_rgba=self.table_colours[index % len(self.table_colours)])


_WORKER: dict[str, Any] = {}


def _env_for(task: TaskSpec, situation: Situation):
    from ..sim.env import make_env

    key = (task, situation)
    if _WORKER.get("key") != key:
        if "env" in _WORKER:
            _WORKER["env"].close()
        env = make_env(task, situation)
        _WORKER.update(key=key, env=env, expert=Expert(env.physics.model.ptr, task.episode_steps))
    return _WORKER["env"], _WORKER["expert"]


def record_episode(spec: CollectSpec, index: int, trial: Trial) -> ep.Episode:
    """Run the expert once; retry with fresh noise if it fails (a human would redo the demo)."""
    env, expert = _env_for(spec.task, spec.situation)
    expert.cfg = spec.expert
    scene = spec.situation_of(index)
    env.task.situation = scene  # read at reset only; the compiled model does not depend on it
    trial = spec.trial_of(index, trial)
    drawn = spec.ghosts_of(index, trial)
    for attempt in range(MAX_ATTEMPTS):
        ss = np.random.SeedSequence([spec.seed, index, attempt])
        env_seed, expert_seed = ss.generate_state(2)
        ts = env.reset(trial, int(env_seed))
        pert = spec.perturbation
        pert_rng = np.random.default_rng([spec.seed, index, attempt, 1])
        # drawn only when asked for, so a wobble-only demo's stream is the one it had before grasp_offset
        shift = pert.draw_grasp_shift(pert_rng) if pert is not None and any(pert.grasp_offset) else None
        expert.reset(env.task.block_xy, env.task.sheet_xy if spec.task.with_sheet else None,
                     np.random.default_rng(int(expert_seed)), grasp_shift=shift)
        wobble, calm = None, None
        if pert is not None and pert.std > 0:
            wobble = JointWobble(pert, pert_rng)
            calm = calm_profile(expert.near_objects(), pert.calm_steps)
        frames, joints, targets, block, hand, ghost_frames = [], [], [], [], [], []
        for step in range(spec.task.episode_steps):
            obs = ts.observation
            frames.append(obs["image"])
            if drawn:
                ghost_frames.append(_ghost_views(env, drawn))
            joints.append(obs["joints"])
            block.append(obs["block_pos"])
            hand.append(obs["hand_pos"])
            if step == spec.task.episode_steps - 1:
                break
            action = expert.act(step)
            if wobble is not None:
                action = wobble.apply(action, calm[step])
            targets.append(action.astype(np.float32))
            ts = env.step(action)
        success = env.success()
        if success:
            break
    targets.append(targets[-1])
    meta = {
        "name": ds.episode_name(index),
        "task": spec.task.name,
        "situation": spec.situation.name,
        "block_position": trial.block.label,
        "block_offset": trial.block.offset,
        "place_position": trial.place.label if trial.place else None,
        "seed": spec.seed,
        "attempt": attempt,
        "success": bool(success),
    }
    if spec.table_colours:
        meta["table_rgba"] = list(scene.table_rgba)
    if spec.sheet_spread and trial.place is not None:  # only then, so earlier datasets keep their bytes
        meta["place_offset"] = trial.place.offset
    extras = {"targets": np.stack(targets), "block_pos": np.stack(block), "hand_pos": np.stack(hand)}
    if spec.ghosts:  # only then, so earlier datasets keep their bytes
        meta["ghosts"] = _ghost_meta(drawn)
        extras["ghost_images"] = np.stack(ghost_frames, axis=1)  # [views, T, H, W, 3]
    if spec.task.with_sheet:
        extras["sheet_pos"] = np.array([*env.task.sheet_xy, 0.0], dtype=np.float32)
    return ep.Episode(np.stack(frames), np.stack(joints), meta, extras)


def _ghost_views(env, drawn: list[tuple]) -> np.ndarray:
    """The current state rendered once per view with that view's ghosts: [views, H, W, 3]. The
    ghosts have no contact, so moving them between renders leaves the physics as it was."""
    frames = []
    for view in drawn:
        env.task.ghosts = view
        env.task.place_ghosts(env.physics)
        frames.append(env.task.render(env.physics, ghosts=True))
    env.task.ghosts = ()
    env.task.place_ghosts(env.physics)
    return np.stack(frames)


def _ghost_meta(drawn: list[tuple]) -> list[list[dict[str, Any]]]:
    return [[{"shape": g.shape, "rgba": list(g.rgba), "pos": list(g.pos), "size": list(g.size)} for g in view]
            for view in drawn]


def _record_and_save(args: tuple[CollectSpec, int, Trial, str]) -> dict[str, Any]:
    spec, index, trial, root = args
    episode = record_episode(spec, index, trial)
    sha = ep.save(Path(root) / ds.episode_name(index), episode)
    return _entry(index, episode, sha)


def _entry(index: int, episode: ep.Episode, sha: str) -> dict[str, Any]:
    m = episode.meta
    return {
        "file": ds.episode_name(index),
        "sha256": sha,
        "steps": episode.steps,
        "block_position": m["block_position"],
        "place_position": m.get("place_position"),
        "success": m["success"],
    }


def _existing(root: Path, index: int) -> Optional[dict[str, Any]]:
    """A finished episode from an interrupted run, if it is intact (else it is redone)."""
    path = root / ds.episode_name(index)
    if not path.is_file():
        return None
    try:
        episode = ep.load(path)
    except ep.CorruptArtefact:
        path.unlink()
        return None
    return _entry(index, episode, io.sha256_file(path))


def collect(spec: CollectSpec, root: str | os.PathLike, n_workers: int = 1, command: str = "",
            progress: bool = True) -> ds.Dataset:
    """Collect (or finish collecting) the dataset for `spec` into `root`; returns it."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    with FileLock(str(root) + ".lock"):
        if ds.is_complete(root):
            return ds.open_dataset(root)
        trials = spec.trials()
        entries: dict[int, dict[str, Any]] = {}
        todo = []
        for i, trial in enumerate(trials):
            found = _existing(root, i)
            if found is not None:
                entries[i] = found
            else:
                todo.append((spec, i, trial, str(root)))
        start = time.perf_counter()
        bar = tqdm(total=len(trials), initial=len(entries), desc=f"collect {spec.task.name}/{spec.situation.name}",
                   unit="ep", disable=not progress)
        for entry in _run(todo, n_workers):
            entries[int(entry["file"][8:12])] = entry
            bar.update(1)
        bar.close()
        info = {
            "task": spec.task.name,
            "situation": spec.situation.name,
            "seed": spec.seed,
            "image_size": spec.task.image_size,
            "joint_dim": 8,
            "episode_steps": spec.task.episode_steps,
            "spec": spec.key(),
            "key": io.config_hash(spec.key()),
            "command": command,
            "collect_seconds": round(time.perf_counter() - start, 2),
        }
        return ds.write_manifest(root, [entries[i] for i in range(len(trials))], info)


def _run(todo: list, n_workers: int) -> Iterable[dict[str, Any]]:
    if n_workers <= 1 or len(todo) <= 1:
        for item in todo:
            yield _record_and_save(item)
        return
    ctx = mp.get_context("spawn")  # fresh processes: no inherited GL contexts
    with ctx.Pool(min(n_workers, len(todo))) as pool:
        yield from pool.imap_unordered(_record_and_save, todo)
