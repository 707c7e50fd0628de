"""The simulated world: situations, layout, visibility, contacts, the expert."""
from __future__ import annotations

import numpy as np
import pytest

from spanexp.pipeline import specs
from spanexp.sim import layout
from spanexp.sim.env import default_trial, make_env
from spanexp.sim.expert import Expert
from spanexp.sim.scene import distractor_names
from spanexp.sim.situation import Situation
from spanexp.sim.tasks import TaskSpec


@pytest.fixture(scope="module")
def envs():
    made = {}

    def get(task: str, situation: Situation):
        key = (task, situation)
        if key not in made:
            made[key] = make_env(TaskSpec(task, placement_noise=0.0), situation)
        return made[key]

    yield get
    for env in made.values():
        env.close()


def load_situation(name: str) -> Situation:
    from omegaconf import OmegaConf

    from tests.conftest import CONF

    return specs.situation(OmegaConf.load(CONF / "situation" / f"{name}.yaml"))


def frame(env, block="C", place="E"):
    ts = env.reset(default_trial(env.spec, block, place), seed=0)
    return ts.observation["image"].astype(np.int32), ts.observation


def yellow_mask(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 120) & (g > 90) & (b < 60) & (r - b > 80)


@pytest.mark.parametrize("label", layout.LABELS)
def test_block_visible_at_every_position(envs, label):
    env = envs("picking", Situation())
    img, obs = frame(env, label)
    col, row = env.project(obs["block_pos"][None])[0]
    mask = yellow_mask(img)
    assert mask.sum() >= 15, f"block at {label} covers only {mask.sum()} px"
    rows, cols = np.nonzero(mask)
    assert abs(cols.mean() - col) < 3 and abs(rows.mean() - row) < 3


def test_positions_spread_across_the_image(envs):
    env = envs("picking", Situation())
    cols = [env.project(frame(env, l)[1]["block_pos"][None])[0, 0] for l in layout.LABELS]
    assert np.all(np.diff(cols) > 5), cols  # A..E left to right, several px apart


def test_dark_only_darkens(envs):
    base, obs0 = frame(envs("picking", Situation()))
    dark, obs1 = frame(envs("picking", load_situation("dark")))
    assert dark.mean() < 0.7 * base.mean()
    assert (dark <= base + 2).all()
    np.testing.assert_allclose(obs0["block_pos"], obs1["block_pos"])
    np.testing.assert_allclose(obs0["joints"], obs1["joints"])


def test_background_changes_only_the_table(envs):
    env = envs("picking", Situation())
    base, _ = frame(env)
    table = env.segmentation() == env.geom_id("table")
    bg, _ = frame(envs("picking", load_situation("background")))
    changed = np.abs(bg - base).sum(-1) > 10
    assert changed[table].mean() > 0.95
    assert not (changed & ~table).any()  # arm, block, wall unchanged
    assert (yellow_mask(bg) == yellow_mask(base)).all()


def test_obstacles_add_distractor_pixels_where_they_stand(envs):
    sit = load_situation("obstacles")
    env = envs("picking", sit)
    base, _ = frame(envs("picking", Situation()))
    obs_img, _ = frame(env)
    seg = env.segmentation()
    ids = [env.geom_id(name) for name, _ in distractor_names()]
    on_distractor = np.isin(seg, ids)
    changed = np.abs(obs_img - base).sum(-1) > 10
    for d in sit.distractors:  # each one is seen where it stands
        c, r = env.project(np.array([[d.pos[0], d.pos[1], d.half_height()]]))[0]
        assert on_distractor[int(r) - 1: int(r) + 2, int(c) - 1: int(c) + 2].any(), d
    assert on_distractor.sum() > 20 and changed[on_distractor].mean() > 0.8
    assert not (changed & ~on_distractor).any()


@pytest.mark.parametrize("task", ["picking", "pick_place"])
@pytest.mark.parametrize("name", ["default", "dark", "background", "obstacles"])
def test_nothing_interpenetrates_at_reset(envs, task, name):
    env = envs(task, load_situation(name))
    m = env.physics.model
    table = m.name2id("table", "geom")
    for block in layout.LABELS:
        for place in (layout.LABELS if task == "pick_place" else ["C"]):
            env.reset(default_trial(env.spec, block, place), seed=1)
            for c in env.physics.data.contact:
                if table in (c.geom1, c.geom2):
                    assert c.dist > -2e-3  # resting contact on the table only
                else:
                    names = (m.id2name(c.geom1, "geom"), m.id2name(c.geom2, "geom"))
                    pytest.fail(f"{names} touch at reset ({task}/{name}, block {block}, place {place})")


@pytest.mark.parametrize("task,block,place", [("picking", "A", None), ("picking", "D", None),
                                                ("pick_place", "B", "E"), ("pick_place", "E", "A")])
def test_expert_succeeds_and_holding_still_fails(envs, task, block, place):
    env = envs(task, Situation())
    expert = Expert(env.physics.model.ptr, env.spec.episode_steps)
    ts = env.reset(default_trial(env.spec, block, place), seed=3)
    expert.reset(env.task.block_xy, env.task.sheet_xy if env.spec.with_sheet else None, np.random.default_rng(3))
    joints = []
    for step in range(env.spec.episode_steps - 1):
        ts = env.step(expert.act(step))
        joints.append(ts.observation["joints"])
    assert env.success()
    joints = np.array(joints)
    lim = np.radians([170, 120, 170, 120, 170, 120, 175])
    assert (np.abs(joints[:, :7]) < lim).all()
    assert np.abs(np.diff(joints[:, :7], axis=0)).max() < 0.15  # smooth: < 0.15 rad per 100 ms
    ts = env.reset(default_trial(env.spec, block, place), seed=3)
    hold = ts.observation["joints"].astype(np.float64)
    for _ in range(env.spec.episode_steps - 1):
        env.step(hold)
    assert not env.success()


def test_same_position_same_ik_branch(envs):
    env = envs("picking", Situation())
    expert = Expert(env.physics.model.ptr, env.spec.episode_steps)
    finals = []
    for seed in range(3):
        env.reset(default_trial(env.spec, "E"), seed=seed)
        expert.reset(env.task.block_xy, None, np.random.default_rng(seed))
        finals.append(np.array([expert.act(k) for k in range(60)]))
    spread = np.ptp(np.stack(finals), axis=0)[:, :7].max()
    assert spread < 0.3  # variation, but no branch flips (a flip is ~pi)


def test_ghosts_are_seen_only_when_asked_and_touch_nothing(envs):
    """A ghost (sim/ghosts.py) standing in the block shows only in render(ghosts=True); the plain frame
    is the ghost-free one and the block is not pushed out of it."""
    from spanexp.sim.situation import Distractor

    env = envs("picking", Situation())
    trial = default_trial(env.spec, "C")

    def run(ghosts):
        env.task.ghosts = ghosts
        ts = env.reset(trial, seed=0)
        for _ in range(5):
            ts = env.step(np.concatenate([env.task.joints(env.physics)[:7], [0.0]]))
        shown = env.task.render(env.physics, ghosts=True)
        env.task.ghosts = ()
        return ts.observation["image"], shown, env.ground_truth()["block"]

    plain, plain_shown, plain_block = run(())
    ghost = Distractor("box", (0.1, 0.2, 0.9, 1.0), (layout.BLOCK_ROW_X, 0.0), (0.03, 0.03, 0.03))
    image, shown, block = run((ghost,))
    np.testing.assert_array_equal(plain, image)
    np.testing.assert_array_equal(plain, plain_shown)            # no ghosts placed: nothing to show
    assert (shown != image).any(axis=-1).sum() > 20              # the blue box hides the block's middle
    np.testing.assert_array_equal(plain_block, block)            # no contact: the block is where it was
