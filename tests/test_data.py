"""Recorded episodes: disk round trip, EIPL layout, determinism, resume after a kill, bad input."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from spanexp.data import dataset as ds
from spanexp.data import eipl
from spanexp.data import episode as ep
from spanexp.pipeline import stages
from tests.conftest import ROOT


def test_tiny_dataset_is_complete(tiny_picking):
    d = tiny_picking
    assert len(d) == 3 and d.manifest["counts"]["expert_success"] == 3
    assert [e["block_position"] for e in d.entries] == ["A", "C", "E"]
    images, joints = d.arrays()
    assert images.shape == (3, 100, 64, 64, 3) and images.dtype == np.uint8
    assert joints.shape == (3, 100, 8) and joints.dtype == np.float32
    assert joints[:, -1, 7].min() > 0.99 and joints[:, 0, 7].max() == 0.0  # gripper ramps closed


def test_episode_round_trip(tiny_picking, tmp_path):
    e = tiny_picking.episode(1)
    sha = ep.save(tmp_path / "x.npz", e)
    back = ep.load(tmp_path / "x.npz", expect_sha256=sha)
    np.testing.assert_array_equal(back.images, e.images)
    np.testing.assert_array_equal(back.joints, e.joints)
    np.testing.assert_array_equal(back.extras["block_pos"], e.extras["block_pos"])
    assert back.meta == e.meta


def test_eipl_round_trip(tiny_picking, tmp_path):
    out = eipl.export_eipl(tiny_picking, tmp_path / "eipl")
    images, joints = np.load(out / "images.npy"), np.load(out / "joints.npy")
    bounds = np.load(out / "joint_bounds.npy")
    assert images.shape == (3, 100, 64, 64, 3) and joints.shape == (3, 100, 8) and bounds.shape == (2, 8)
    assert (bounds[0] <= joints.min(axis=(0, 1)) + 1e-7).all()
    back = eipl.import_eipl(out, tmp_path / "imported")
    i2, j2 = ds.open_dataset(back.root).arrays()
    np.testing.assert_array_equal(i2, images)
    np.testing.assert_array_equal(j2, joints)


@pytest.mark.parametrize("shape,joints_nan,needle", [
    ((2, 5, 48, 64, 3), False, "48x64 frames of 3 channels"),
    ((2, 5, 32, 32, 4), False, "32x32 frames of 4 channels"),
    ((2, 5, 32, 32, 3), True, "NaN or infinite values in episodes [1]"),
])
def test_eipl_import_refuses_what_no_model_reads(tmp_path, shape, joints_nan, needle):
    src = tmp_path / "eipl"
    src.mkdir()
    joints = np.zeros(shape[:2] + (6,), np.float32)
    if joints_nan:
        joints[1, 3, 2] = np.nan
    np.save(src / "images.npy", np.zeros(shape, np.uint8))
    np.save(src / "joints.npy", joints)
    with pytest.raises(ValueError, match=re.escape(needle)):
        eipl.import_eipl(src, tmp_path / "imported")
    assert not (tmp_path / "imported").exists()  # nothing half-written


def test_eipl_cli_imports_once_and_never_writes_over_another_dataset(tmp_path, capsys):
    def eipl_folder(name, value):
        src = tmp_path / name
        src.mkdir()
        np.save(src / "images.npy", np.full((2, 5, 32, 32, 3), value, np.uint8))
        np.save(src / "joints.npy", np.full((2, 5, 6), value, np.float32))
        return src

    a, b, out = eipl_folder("a", 1), eipl_folder("b", 2), tmp_path / "my_robot"
    assert eipl.main(["import", str(a), str(out)]) == 0
    assert "task.image_size=32 task.joint_dim=6 selection=off" in capsys.readouterr().out
    manifest = (out / ds.MANIFEST).read_bytes()
    assert eipl.main(["import", str(a), str(out)]) == 0  # the same source again: already there
    assert eipl.main(["import", str(b), str(out)]) == 2  # another source: refused
    assert "already holds a dataset" in capsys.readouterr().err
    assert (out / ds.MANIFEST).read_bytes() == manifest
    np.testing.assert_array_equal(ds.open_dataset(out).arrays()[1], np.full((2, 5, 6), 1, np.float32))
    (tmp_path / "notes").mkdir()
    (tmp_path / "notes" / "todo.txt").write_text("mine")
    assert eipl.main(["import", str(b), str(tmp_path / "notes")]) == 2
    assert "not an empty folder (todo.txt)" in capsys.readouterr().err
    assert sorted(p.name for p in (tmp_path / "notes").iterdir()) == ["todo.txt"]
    assert eipl.main(["export", str(out), str(tmp_path / "back")]) == 0
    np.testing.assert_array_equal(np.load(tmp_path / "back" / "images.npy"), np.full((2, 5, 32, 32, 3), 1, np.uint8))


def test_corruption_is_detected_with_path_and_fix(tiny_picking, tmp_path):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(tiny_picking.root, copy)
    target = copy / ds.episode_name(0)
    target.write_bytes(target.read_bytes()[:5000])
    d = ds.open_dataset(copy)
    with pytest.raises(ep.CorruptArtefact, match="episode_0000.npz.*checksum.*spanexp-collect"):
        d.episode(0)
    (copy / ds.MANIFEST).unlink()
    with pytest.raises(FileNotFoundError, match="no manifest.json"):
        ds.open_dataset(copy)


def test_same_seed_same_bytes(compose_cfg, tiny_picking):
    cfg = compose_cfg("collect", ["task.demos.per_position=1", "preview=false"])
    again = stages.collect_stage(cfg, progress=False)
    assert again.root != tiny_picking.root
    assert [e["sha256"] for e in again.entries] == [e["sha256"] for e in tiny_picking.entries]
    other = stages.collect_stage(compose_cfg("collect", ["task.demos.per_position=1", "preview=false", "seed=5"]),
                                 progress=False)
    assert [e["sha256"] for e in other.entries] != [e["sha256"] for e in tiny_picking.entries]


def _cli(args, **kw):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "spanexp.collect", *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


def test_killed_collection_resumes_to_a_valid_manifest(tmp_path):
    args = [f"paths.root={tmp_path}", f"dataset_dir={tmp_path}/ds", "task.demos.per_position=4", "preview=false"]
    proc = _cli(args)
    ds_dir = tmp_path / "ds"
    deadline = time.time() + 60
    while time.time() < deadline and len(list(ds_dir.glob("episode_*.npz"))) < 3:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done_before = len(list(ds_dir.glob("episode_*.npz")))
    assert 0 < done_before < 12 and not ds.is_complete(ds_dir)
    with pytest.raises(FileNotFoundError):
        ds.open_dataset(ds_dir)
    out = _cli(args).communicate(timeout=120)[0]
    assert "resuming" in out
    d = ds.open_dataset(ds_dir)
    assert len(d) == 12 and all(d.episode(i).steps == 100 for i in range(12))
    assert not list(ds_dir.glob(".*.tmp"))


@pytest.mark.parametrize("override,needle", [
    ("situation=sunny", "situation/sunny"),
    ("task.demos.positions=[A,F]", "unknown position 'F'"),
    ("situation.light_scale=-0.5", "light_scale=-0.5"),
    ("task=stacking", "task/stacking"),
    ("seed=abc", "seed"),
])
def test_bad_override_names_value_and_options(tmp_path, override, needle):
    out = _cli([f"paths.root={tmp_path}", override]).communicate(timeout=60)[0]
    assert needle in out, out
    if "situation=" in override:
        assert "default" in out and "obstacles" in out  # the valid options are listed
    if "positions" in override:
        assert "A, B, C, D, E" in out
    assert not (tmp_path / "data").exists() or not any((tmp_path / "data").iterdir())


def test_augmentation_noises_inputs_only_and_offsets_are_per_sequence():
    import torch

    from spanexp.data.augmentation import Augmentation

    torch.manual_seed(0)
    images, joints = torch.rand(3, 5, 3, 8, 8), torch.rand(3, 5, 4)
    _, offset = Augmentation(joint_offset=0.1).apply(images, joints)
    shift = offset - joints
    assert torch.allclose(shift, shift[:, :1].expand_as(shift))  # one offset per sequence and joint...
    assert not torch.allclose(shift[0], shift[1])                 # ...drawn per sequence
    _, noisy = Augmentation(joint_noise=0.1).apply(images, joints)
    assert not torch.allclose((noisy - joints)[:, 0], (noisy - joints)[:, 1])
    with pytest.raises(ValueError, match="joint_offset=-1"):
        Augmentation(joint_offset=-1)


def test_shift_moves_all_frames_of_a_sequence_and_its_targets_alike():
    """augmentation.shift: one offset per sequence, the same for every frame and for every tensor
    given (the frames read and the frames the image loss compares with); edges fill what moves in."""
    import torch

    from spanexp.data.augmentation import Augmentation, shift_frames

    torch.manual_seed(0)
    frame = torch.arange(64.0).view(1, 1, 1, 8, 8)
    images = frame.expand(6, 4, 3, 8, 8).contiguous()
    moved, moved_too = shift_frames([images, images + 1000], 2)
    assert torch.equal(moved_too - 1000, moved)                         # both tensors moved alike
    assert torch.equal(moved, moved[:, :1].expand_as(moved))            # every frame of a sequence alike
    offsets = set()
    for b in range(6):
        m = moved[b, 0, 0]
        dy, dx = (int(i) for i in (m == frame[0, 0, 0, 3, 3]).nonzero()[0] - 3)  # where pixel (3, 3) went
        assert max(abs(dy), abs(dx)) <= 2
        rows, cols = (torch.arange(8) - dy).clamp(0, 7), (torch.arange(8) - dx).clamp(0, 7)
        assert torch.equal(m, frame[0, 0, 0][rows][:, cols])            # the edge rows / columns repeat
        offsets.add((dy, dx))
    assert len(offsets) > 1                                             # drawn per sequence
    assert shift_frames([images], 0)[0] is images                       # 0 = off: untouched
    with pytest.raises(ValueError, match=r"augmentation.shift=1.5.*whole number of pixels"):
        Augmentation(shift=1.5)
    with pytest.raises(ValueError, match="augmentation.shift=-1"):
        Augmentation(shift=-1)


def test_shift_per_axis_moves_along_the_rows_only_when_asked():
    """augmentation.shift=[nx, ny]: [4, 0] moves the frames sideways (along the A..E line) and never
    up or down; n draws as [n, n] does, so a training keyed `shift: 4` trains the same either way."""
    import torch

    from spanexp.data.augmentation import Augmentation, shift_frames

    frame = torch.arange(64.0).view(1, 1, 1, 8, 8)
    images = frame.expand(16, 2, 1, 8, 8).contiguous()
    torch.manual_seed(3)
    (moved,) = shift_frames([images], (4, 0))
    for b in range(16):
        m = moved[b, 0, 0]
        assert torch.equal(m[:, :1].flatten() - m[0, 0], torch.arange(8.0) * 8)  # rows where they were
    assert len({int(moved[b, 0, 0, 0, 4]) for b in range(16)}) > 1             # columns moved, per sequence
    torch.manual_seed(5)
    (both,) = shift_frames([images], 4)
    torch.manual_seed(5)
    (pair,) = shift_frames([images], (4, 4))
    assert torch.equal(both, pair)
    assert Augmentation(shift=[4, 0]).shift == (4, 0) and Augmentation(shift=3).shift == (3, 3)
    with pytest.raises(ValueError, match=r"augmentation.shift=\[4, 0, 1\].*\[x, y\]"):
        Augmentation(shift=[4, 0, 1])


def test_shift_in_training_moves_the_image_targets_with_the_inputs():
    """The loss compares a moved input's prediction with the moved next frame: with the targets
    left in place, a net would have to learn the absolute position the shift is meant to hide."""
    import torch

    from spanexp.data.augmentation import Augmentation
    from spanexp.models.module import SequenceModule
    from spanexp.models.span import SPAN

    module = SequenceModule(SPAN(joint_dim=2, k=2, hidden=4, image_size=16, channels=(2, 2)))
    module.augmentation = Augmentation(shift=3)
    seen = {}

    def probe(images, joints, noisy=None):
        seen["targets"], seen["inputs"] = images, noisy[0]
        return SequenceModule.compute_loss(module, images, joints, noisy)

    module.compute_loss = probe
    torch.manual_seed(1)
    images_u8 = torch.randint(0, 256, (4, 5, 16, 16, 3), dtype=torch.uint8)
    loss = module.training_loss((images_u8, torch.rand(4, 5, 2)))[0]
    assert torch.isfinite(loss)
    plain = images_u8.movedim(-1, -3).float() / 255
    assert torch.equal(seen["targets"], seen["inputs"])                 # no other noise: read = compared
    assert not torch.equal(seen["targets"], plain)                      # and both moved


def test_patches_stand_still_over_a_sequence_in_one_colour_each():
    """augmentation.patches: rectangles of one colour, at one place in every frame of a sequence,
    up to n of them, each sequence its own; the joints are untouched."""
    import torch

    from spanexp.data.augmentation import Augmentation

    torch.manual_seed(0)
    images, joints = torch.full((64, 4, 3, 32, 32), 0.5), torch.rand(64, 4, 2)
    out, same_joints = Augmentation(patches=2).apply(images, joints)
    assert torch.equal(same_joints, joints)
    changed = (out != images).any(dim=2)                          # [B, T, H, W]
    assert torch.equal(changed, changed[:, :1].expand_as(changed))  # the same pixels in every frame
    assert torch.equal(out, out[:, :1].expand_as(out))            # and the same colours
    area = changed[:, 0].sum(dim=(1, 2))
    assert (area == 0).any() and (area > 0).float().mean() > 0.5  # 0..2 per sequence: some clean, most not
    assert area.max() <= 2 * 4 * 4                                # two patches of at most 4 x 4 px (12.5% of 32)
    one = Augmentation(patches=1).apply(images, joints)[0][:, 0]
    for frame in one[(one != 0.5).any(dim=1).flatten(1).any(dim=1)]:
        colours = frame.flatten(1).T[(frame != 0.5).any(dim=0).flatten()]
        assert torch.equal(colours, colours[:1].expand_as(colours))  # one patch, one colour
    with pytest.raises(ValueError, match=r"patches=0.5: give a whole number of patches in \[0, 8\]"):
        Augmentation(patches=0.5)


def test_wobbled_demos_leave_the_path_come_back_and_still_succeed(compose_cfg):
    """task.demos.perturbation: the demo's arm wanders off the clean demo's path (same seeds)
    but grasps and places; without it the dataset key (and so every cached name) is unchanged."""
    from spanexp.data.collect import record_episode
    from spanexp.pipeline import specs

    base = ["task=pick_place", "task.demos.positions=[C]", "task.demos.places=[E]", "task.demos.per_position=1"]
    clean = specs.collect_spec(compose_cfg("collect", [*base, "task.demos.perturbation=null"]))
    wobbly = specs.collect_spec(compose_cfg("collect", [*base, "task.demos.perturbation=null", "+task.demos.perturbation.std=0.03"]))
    assert "perturbation" not in clean.key() and wobbly.key()["perturbation"]["std"] == 0.03
    trial = clean.trials()[0]
    a, b = record_episode(clean, 0, trial), record_episode(wobbly, 0, trial)
    assert a.meta["success"] and b.meta["success"] and b.meta["attempt"] == 0
    lateral = np.abs(a.extras["hand_pos"][:, 1] - b.extras["hand_pos"][:, 1])
    assert lateral.max() > 0.01                       # it wandered by more than a centimetre...
    assert np.abs(b.joints[:, 7] - a.joints[:, 7]).max() < 0.05  # ...the gripper did not
    # a shifted grasp point: the block hangs in the hand where the clean demo's does not, and is still placed
    shifted = specs.collect_spec(compose_cfg("collect", [*base, "task.demos.perturbation=null", "+task.demos.perturbation.grasp_offset=[0,0.02,0.012]"]))
    c = record_episode(shifted, 0, trial)
    in_hand = lambda e: e.extras["block_pos"][50] - e.extras["hand_pos"][50]  # noqa: E731
    assert c.meta["success"] and np.abs(in_hand(c) - in_hand(a))[1:].max() > 0.002
    with pytest.raises(specs.ConfigError, match="grasp_offset=.*at most 0.01 / 0.03 / 0.02"):
        specs.collect_spec(compose_cfg("collect", [*base, "task.demos.perturbation=null", "+task.demos.perturbation.grasp_offset=[0,0.1,0]"]))
    with pytest.raises(specs.ConfigError, match="std=-0.1 must be >= 0"):
        specs.collect_spec(compose_cfg("collect", [*base, "task.demos.perturbation=null", "+task.demos.perturbation.std=-0.1"]))
    with pytest.raises(specs.ConfigError, match="fields are std, tau, calm_steps"):
        specs.collect_spec(compose_cfg("collect", [*base, "task.demos.perturbation=null", "+task.demos.perturbation.sigma=1"]))


def test_table_colours_give_each_demo_its_table_and_leave_the_old_key_alone(compose_cfg):
    """task.demos.table_colours: demo i is recorded on colour i mod n (the arm, block and camera
    are the same scene), the colour is in the episode's meta, and without the option the key is unchanged."""
    from spanexp.data.collect import record_episode
    from spanexp.pipeline import specs

    base = ["task=picking", "task.demos.positions=[C]", "task.demos.per_position=2", "task.demos.perturbation=null"]
    plain_spec = specs.collect_spec(compose_cfg("collect", base))
    spec = specs.collect_spec(compose_cfg("collect", [*base, "+task.demos.table_colours=[[0.62,0.52,0.40,1],[0.35,0.33,0.30]]"]))
    assert "table_colours" not in plain_spec.key() and spec.key()["table_colours"][1] == (0.35, 0.33, 0.30, 1.0)
    assert plain_spec.key() == specs.collect_spec(compose_cfg("collect", [*base, "+task.demos.table_colours=null"])).key()
    trial = spec.trials()[0]
    first, second = record_episode(spec, 0, trial), record_episode(spec, 1, trial)
    assert first.meta["table_rgba"] == [0.62, 0.52, 0.40, 1.0] and second.meta["table_rgba"] == [0.35, 0.33, 0.30, 1.0]
    corner = lambda e: e.images[0, -3:, :3].astype(int).mean(axis=(0, 1))  # noqa: E731  (table, bottom left)
    assert corner(first)[0] - corner(second)[0] > 50                    # the dark table is darker in red
    assert "table_rgba" not in record_episode(plain_spec, 0, trial).meta
    np.testing.assert_array_equal(record_episode(plain_spec, 0, trial).images, first.images)  # colour 0 = the default table
    with pytest.raises(specs.ConfigError, match=r"table_colours\[0\]=.*is not a colour"):
        specs.collect_spec(compose_cfg("collect", [*base, "+task.demos.table_colours=[[2,0,0,1]]"]))


def test_block_spread_moves_only_the_block_along_the_line_and_leaves_the_old_key_alone(compose_cfg):
    """task.demos.block_spread: each demo's block starts up to s m along the A..E line from its taught
    position (the same for every attempt); the scatter, expert and images of the rest are the demo they
    were, the key is unchanged without it, and a spread that would reach an untaught position fails."""
    from spanexp.data.collect import record_episode
    from spanexp.pipeline import specs

    base = ["task=picking", "task.demos.positions=[C]", "task.demos.per_position=2", "task.demos.perturbation=null"]
    plain_spec = specs.collect_spec(compose_cfg("collect", base))
    spec = specs.collect_spec(compose_cfg("collect", [*base, "+task.demos.block_spread=0.025"]))
    assert "block_spread" not in plain_spec.key() and spec.key()["block_spread"] == 0.025
    assert plain_spec.key() == specs.collect_spec(compose_cfg("collect", [*base, "+task.demos.block_spread=null"])).key()
    trial = spec.trials()[0]
    plain, spread = record_episode(plain_spec, 0, trial), record_episode(spec, 0, trial)
    shift = spread.meta["block_offset"] - plain.meta["block_offset"]
    assert 0.0 < abs(shift) <= 0.025 and spread.meta["block_position"] == "C"
    moved = spread.extras["block_pos"][0] - plain.extras["block_pos"][0]
    np.testing.assert_allclose(moved[:2], [0.0, shift], atol=1e-6)      # along the line only, same placement noise
    assert record_episode(spec, 1, trial).meta["block_offset"] != spread.meta["block_offset"]
    with pytest.raises(specs.ConfigError, match=r"block_spread=0.03 must lie in \[0, 0.025\] m"):
        specs.collect_spec(compose_cfg("collect", [*base, "+task.demos.block_spread=0.03"]))
    # laid out evenly instead of drawn: a position's four demos at -s, -s/3, +s/3, +s (C is offset 0)
    four = [*base[:2], "task.demos.per_position=4", base[3], "+task.demos.block_spread=0.025"]
    even = specs.collect_spec(compose_cfg("collect", [*four, "+task.demos.block_spread_even=true"]))
    np.testing.assert_allclose([even.trial_of(i, t).block.offset for i, t in enumerate(even.trials())],
                               [-0.025, -0.025 / 3, 0.025 / 3, 0.025], atol=1e-12)
    assert even.key()["block_spread_even"] is True and "block_spread_even" not in spec.key()
    with pytest.raises(specs.ConfigError, match="block_spread_even=true goes with task.demos.block_spread"):
        specs.collect_spec(compose_cfg("collect", [*base, "+task.demos.block_spread_even=true"]))


def test_sheet_spread_moves_only_the_sheet_along_the_line_and_leaves_the_old_key_alone(compose_cfg):
    """task.demos.sheet_spread (pick_place, 0.025 by default since session 29): each demo's sheet stands up
    to s m along the line from its taught place, by a draw of its own; the block, the key without it and the
    limit are as for the block."""
    from spanexp.data.collect import record_episode
    from spanexp.pipeline import specs

    base = ["task=pick_place", "task.demos.positions=[C]", "task.demos.places=[A]", "task.demos.per_position=2",
            "task.demos.perturbation=null"]
    plain_spec = specs.collect_spec(compose_cfg("collect", [*base, "task.demos.sheet_spread=0"]))
    spec = specs.collect_spec(compose_cfg("collect", base))    # conf/task/pick_place.yaml: demos.sheet_spread
    assert "sheet_spread" not in plain_spec.key() and spec.key()["sheet_spread"] == 0.025
    assert plain_spec.key() == specs.collect_spec(compose_cfg("collect", [*base, "task.demos.sheet_spread=null"])).key()
    trial = spec.trials()[0]
    plain, spread = record_episode(plain_spec, 0, trial), record_episode(spec, 0, trial)
    shift = spread.meta["place_offset"] - trial.place.offset
    assert 0.0 < abs(shift) <= 0.025 and spread.meta["place_position"] == "A" and "place_offset" not in plain.meta
    np.testing.assert_allclose(spread.extras["sheet_pos"][:2] - plain.extras["sheet_pos"][:2], [0.0, shift], atol=1e-6)
    np.testing.assert_allclose(spread.extras["block_pos"][0], plain.extras["block_pos"][0])  # the block as it was
    assert record_episode(spec, 1, trial).meta["place_offset"] != spread.meta["place_offset"]
    with pytest.raises(specs.ConfigError, match=r"sheet_spread=0.03 must lie in \[0, 0.025\] m"):
        specs.collect_spec(compose_cfg("collect", [*base, "task.demos.sheet_spread=0.03"]))
    with pytest.raises(specs.ConfigError, match="task picking has no sheet"):
        specs.collect_spec(compose_cfg("collect", ["task=picking", "+task.demos.sheet_spread=0.01"]))


def test_joint_noise_comes_from_the_task_unless_overridden(compose_cfg):
    def noise(*overrides):
        return compose_cfg("train", list(overrides)).augmentation.joint_noise

    assert noise("task=picking") == 0.2          # picking's recipe (and the default with no task field)
    assert noise("task=pick_place") == 0.3       # conf/task/pick_place.yaml: joint_noise
    assert noise("task=pick_place", "augmentation.joint_noise=0.2") == 0.2
    assert noise("task=pick_place", "augmentation=none") == 0.0


def test_decoys_are_still_squares_near_the_objects_colour():
    """augmentation.decoys: up to n squares of 3-5 px (of 64), each of decoy_rgb within the jitter,
    standing still over a sequence; bad values are refused by name."""
    import torch

    from spanexp.data.augmentation import DECOY_JITTER, Augmentation

    torch.manual_seed(0)
    images, joints = torch.zeros(128, 3, 3, 64, 64), torch.rand(128, 3, 2)
    aug = Augmentation(decoys=1, decoy_rgb=[0.85, 0.77, 0.05])
    out, same = aug.apply(images, joints)
    assert torch.equal(same, joints) and torch.equal(out, out[:, :1].expand_as(out))
    changed = (out[:, 0] != 0).any(dim=1)                         # [B, H, W]
    hit = changed.flatten(1).any(dim=1)
    assert 0.3 < hit.float().mean() < 0.7                         # U{0, 1} decoys per sequence
    for mask, frame in zip(changed[hit], out[hit, 0]):
        rows, cols = mask.any(dim=1).nonzero(), mask.any(dim=0).nonzero()
        side = len(rows)
        assert 3 <= side <= 5 and len(cols) == side and int(mask.sum()) == side * side   # one square
        colour = frame[:, mask].T
        assert torch.equal(colour, colour[:1].expand_as(colour))
        assert (colour[0] - torch.tensor([0.85, 0.77, 0.05])).abs().max() <= DECOY_JITTER + 1e-6
    with pytest.raises(ValueError, match=r"decoys=-1: give a whole number of decoys"):
        Augmentation(decoys=-1)
    with pytest.raises(ValueError, match=r"decoy_rgb=\[1.5, 0.0, 0.0\]: give \[r, g, b\] in 0..1"):
        Augmentation(decoys=1, decoy_rgb=[1.5, 0.0, 0.0])


def test_patches_come_from_the_task_and_stay_out_of_the_key_when_off(compose_cfg):
    """pick_place trains with patches; picking (and patches=0) keep the keys of earlier trainings."""
    from types import SimpleNamespace

    from spanexp.pipeline import stages

    def key(*overrides):
        cfg = compose_cfg("train", list(overrides))
        return cfg.augmentation.get("patches"), stages.train_key(cfg, SimpleNamespace(manifest={"key": "d"}))["augmentation"]

    assert key("task=picking") == (0, {"image_noise": 0.02, "brightness": 0.05, "contrast": 0.1, "joint_noise": 0.2,
                                       "point_noise": 0.0, "shift": [4, 0]})
    patches, augmentation = key("task=pick_place")
    assert patches == 3 and augmentation["patches"] == 3      # conf/task/pick_place.yaml: patches
    assert "patches" not in key("task=pick_place", "augmentation.patches=0")[1]
    assert not {"decoys", "decoy_rgb"} & set(augmentation)   # decoys off (the default): the keys stay as they were
    decoys = key("task=pick_place", "augmentation.decoys=2")[1]
    assert decoys["decoys"] == 2 and decoys["decoy_rgb"] == [0.85, 0.77, 0.05]
    assert key("task=pick_place", "augmentation=none")[0] is None


def test_frame_shift_comes_from_the_task_and_stays_out_of_the_key_when_off(compose_cfg):
    """picking trains with frames moved sideways (conf/task/picking.yaml: shift); pick_place, and a
    shift set to 0 or [0, 0], keep the keys of the trainings made before the option existed."""
    from types import SimpleNamespace

    from spanexp.pipeline import stages

    def key(*overrides):
        cfg = compose_cfg("train", list(overrides))
        return stages.train_key(cfg, SimpleNamespace(manifest={"key": "d"}))["augmentation"]

    assert key("task=picking")["shift"] == [4, 0]
    assert key("task=picking", "task.shift=2")["shift"] == 2
    assert key("task=pick_place", "augmentation.shift=[4,0]")["shift"] == [4, 0]
    for off in (("task=pick_place",), ("task=picking", "task.shift=0"), ("task=picking", "augmentation.shift=[0,0]"),
                ("task=picking", "augmentation=light"), ("task=picking", "augmentation=none")):
        assert "shift" not in key(*off), off
    assert key("task=picking", "task.shift=0") == key("task=picking", "augmentation.shift=[0,0]")


def test_epochs_come_from_the_task_unless_overridden(compose_cfg):
    def epochs(cfg_name, *overrides):
        return compose_cfg(cfg_name, list(overrides)).trainer.max_epochs

    assert epochs("train", "task=picking") == 150      # trainer=default's own value
    assert epochs("train", "task=pick_place") == 300   # conf/task/pick_place.yaml: max_epochs
    assert epochs("run", "task=pick_place") == 300     # trainer=quick inherits it
    assert epochs("train", "task=pick_place", "trainer.max_epochs=20") == 20
    assert epochs("train", "task=pick_place", "trainer=smoke") == 2


def test_picking_demos_wander_by_default_and_std_0_gives_the_clean_key(compose_cfg):
    """conf/task/picking.yaml wobbles its demos (session 9); pick_place's grip the block at shifted
    points without wandering (session 21), and `task.demos.perturbation.std=0` is the clean
    dataset with its old cache key."""
    from spanexp.pipeline import specs

    def key(*overrides):
        return specs.collect_spec(compose_cfg("collect", list(overrides))).key()

    assert key("task=picking")["perturbation"]["std"] == 0.03
    assert key("task=pick_place")["perturbation"]["grasp_offset"] == (0.0, 0.03, 0.012)
    assert "perturbation" not in key("task=pick_place", "task.demos.perturbation=null")
    clean = key("task=picking", "task.demos.perturbation.std=0")
    assert "perturbation" not in clean and clean != key("task=picking")
    assert clean == key("task=picking", "task.demos.perturbation=null")
    same = key("task=pick_place", "task.demos.perturbation=null", "+task.demos.perturbation.std=0.03")  # tau, calm_steps: the defaults
    assert same == key("task=pick_place", "task.demos.perturbation=null", "+task.demos.perturbation={std:0.03,tau:8.0,calm_steps:6}")
    assert same == key("task=pick_place", "task.demos.perturbation=null",
                       "+task.demos.perturbation={std:0.03,tau:8,calm_steps:6}")


def test_colour_jitter_turns_hue_about_grey_and_keeps_grey():
    import torch

    from spanexp.data.augmentation import Augmentation, colour_matrix

    red, green, grey = torch.tensor([1.0, 0, 0]), torch.tensor([0, 1.0, 0]), torch.tensor([0.4, 0.4, 0.4])
    third = colour_matrix(torch.tensor([1 / 3]), torch.tensor([1.0]))[0]
    assert torch.allclose(third @ red, green, atol=1e-6)          # a third of a turn: red -> green
    assert torch.allclose(third @ grey, grey, atol=1e-6)          # grey has no hue
    flat = colour_matrix(torch.tensor([0.1]), torch.tensor([0.0]))[0]
    assert torch.allclose(flat @ red, torch.full((3,), 1 / 3), atol=1e-6)  # saturation 0: grey of the same mean
    torch.manual_seed(0)
    images = 0.4 + 0.2 * torch.rand(2, 3, 3, 4, 4)  # no pixel reaches the clamp at 0 or 1
    out, _ = Augmentation(hue=0.1, saturation=0.3).apply(images, torch.zeros(2, 3, 1))
    assert torch.allclose(out.mean(dim=2), images.mean(dim=2), atol=1e-5)  # a pixel's grey level is kept
    assert not torch.allclose(out[0] - images[0], out[1] - images[1])  # one colour map per sequence
    with pytest.raises(ValueError, match="hue=2"):
        Augmentation(hue=2)


def test_data_seed_picks_the_demos_and_leaves_the_training_seed_and_old_keys_alone(compose_cfg):
    """data_seed: several training seeds on one demo set; null (the default) keys as before."""
    from spanexp.pipeline import specs, stages

    base = ["task=pick_place", "seed=2"]
    own = specs.collect_spec(compose_cfg("train", base))
    assert own.seed == 2 and own.key() == specs.collect_spec(compose_cfg("train", [*base, "data_seed=null"])).key()
    shared = compose_cfg("train", [*base, "data_seed=3"])
    assert specs.collect_spec(shared).key() == specs.collect_spec(compose_cfg("train", ["task=pick_place", "seed=3"])).key()
    assert shared.seed == 2 and "seed=3" in stages.collect_command(shared, Path("d"))
    with pytest.raises(specs.ConfigError, match="data_seed='x' must be an integer"):
        specs.collect_spec(compose_cfg("train", [*base, "data_seed=x"]))


def test_the_collect_command_a_training_writes_records_the_same_demos(compose_cfg, tmp_path, monkeypatch):
    """The manifest's command, run as written, must record the dataset the training used: it carries the
    run's task and expert overrides (ghosts, say), not the training's own (model, selection)."""
    from spanexp.pipeline import provenance, specs, stages

    given = ["task=picking", "seed=5", "data_seed=2", "model=span", "task.demos.ghosts=3",
             "task.demos.ghost_like_block=false", "expert.close_steps=8", "selection.redraw.until_epoch=150",
             "train_situation.light_scale=0.7", "situation.light_scale=0.4"]
    monkeypatch.setattr(provenance, "overrides", lambda: list(given))
    cfg = compose_cfg("train", given)
    command = stages.collect_command(cfg, tmp_path / "d")
    assert command == (f"spanexp-collect task=picking situation=default seed=2 task.demos.ghosts=3 "
                       f"task.demos.ghost_like_block=false expert.close_steps=8 situation.light_scale=0.7 "
                       f"dataset_dir={tmp_path / 'd'}")  # the demos' situation's field, not the evaluation's
    again = compose_cfg("collect", command.split()[1:-1])
    assert specs.collect_spec(again).key() == specs.collect_spec(cfg).key() != specs.collect_spec(
        compose_cfg("collect", command.split()[1:4])).key()


def test_ghosts_show_in_the_input_views_only_and_leave_physics_frames_and_old_key_alone(compose_cfg):
    """task.demos.ghosts: each of a demo's views shows ghosts of its own draw (yellow-ish or any
    colour), the clean frames, joints and positions are the ghost-free demo's byte for byte, the
    draws repeat for a seed, and without the option the key is unchanged."""
    from spanexp.data.collect import record_episode
    from spanexp.pipeline import specs

    base = ["task=picking", "task.demos.positions=[C]", "task.demos.per_position=1", "task.episode_steps=12",
            "task.demos.ghosts=0"]
    plain_spec = specs.collect_spec(compose_cfg("collect", base))
    spec = specs.collect_spec(compose_cfg("collect", [*base, "task.demos.ghosts=6", "task.demos.ghost_views=3"]))
    assert not {"ghosts", "ghost_views"} & set(plain_spec.key())
    assert spec.key()["ghosts"] == 6 and spec.key()["ghost_views"] == 3
    assert plain_spec.key() == specs.collect_spec(compose_cfg("collect", [*base, "task.demos.ghosts=null",
                                                                          "task.demos.ghost_views=4"])).key()
    trial = spec.trials()[0]
    plain, ghosted = record_episode(plain_spec, 0, trial), record_episode(spec, 0, trial)
    for name in ("targets", "block_pos", "hand_pos"):
        np.testing.assert_array_equal(plain.extras[name], ghosted.extras[name])
    np.testing.assert_array_equal(plain.images, ghosted.images)
    np.testing.assert_array_equal(plain.joints, ghosted.joints)
    views = ghosted.extras["ghost_images"]
    assert views.shape == (3, *plain.images.shape) and "ghost_images" not in plain.extras
    drawn = ghosted.meta["ghosts"]
    assert len(drawn) == 3 and "ghosts" not in plain.meta
    changed = (views != plain.images[None]).any(axis=-1)           # [views, T, H, W]
    for view, ghosts in zip(changed, drawn):
        assert view.any() == bool(ghosts)                          # a view shows something exactly when it drew ghosts
        for g in ghosts:                                           # away from the block, on the visible table
            assert 0.28 <= g["pos"][0] <= 0.74 and abs(g["pos"][1]) <= 0.30
            assert abs(g["pos"][1] - trial.block.offset) > 0.0475 or abs(g["pos"][0] - 0.5) > 0.016 + 0.03
    assert sum(map(len, drawn)) > 0
    np.testing.assert_array_equal(record_episode(spec, 0, trial).extras["ghost_images"], views)  # same seed, same views
    assert spec.key() == specs.collect_spec(compose_cfg("collect", [*base, "task.demos.ghosts=6", "task.demos.ghost_views=3",
                                                                    "task.demos.ghost_block_share=0.5"])).key()
    for bad, needle in (("task.demos.ghosts=9", r"ghosts=9: give a whole number in \[0, 8\]"),
                        ("task.demos.ghosts=2.5", "ghosts=2.5"), ("task.demos.ghost_views=0", r"ghost_views=0"),
                        ("task.demos.ghost_block_share=1.5", r"ghost_block_share=1.5: give a probability in \[0, 1\]"),
                        ("task.demos.ghost_block_share=true", r"ghost_block_share=True")):
        with pytest.raises(specs.ConfigError, match=needle):
            specs.collect_spec(compose_cfg("collect", [*base, bad]))


def test_ghost_block_share_one_draws_only_block_coloured_ghosts_and_names_its_own_dataset(compose_cfg):
    """task.demos.ghost_block_share=1: every ghost is within the jitter of the block's yellow, so
    none can pass for the blue sheet; at 0 some are far from it; a share other than 0.5 enters the key."""
    from spanexp.pipeline import specs
    from spanexp.sim import ghosts

    base = ["task=pick_place", "task.demos.positions=[C]", "task.demos.places=[C]", "task.demos.per_position=1",
            "task.demos.ghosts=6", "task.demos.ghost_views=8"]
    spec = specs.collect_spec(compose_cfg("collect", [*base, "task.demos.ghost_block_share=1"]))
    mixed = specs.collect_spec(compose_cfg("collect", base))
    assert spec.key()["ghost_block_share"] == 1 and "ghost_block_share" not in mixed.key()
    assert spec.key() == specs.collect_spec(compose_cfg("collect", [*base, "task.demos.ghost_block_share=1.0"])).key()
    drawn = [g for view in spec.ghosts_of(0, spec.trials()[0]) for g in view]
    assert len(drawn) > 5
    yellow = np.asarray(ghosts.BLOCK_RGB)
    assert all(np.abs(np.asarray(g.rgba[:3]) - yellow).max() <= ghosts.COLOUR_JITTER + 1e-9 for g in drawn)
    spec0 = specs.collect_spec(compose_cfg("collect", [*base, "task.demos.ghost_block_share=0"]))
    far = [np.abs(np.asarray(g.rgba[:3]) - yellow).max() > ghosts.COLOUR_JITTER
           for view in spec0.ghosts_of(0, spec0.trials()[0]) for g in view]
    assert all(far) and far


def test_ghost_like_block_false_draws_no_block_coloured_box_and_names_its_own_dataset(compose_cfg):
    """task.demos.ghost_like_block=false: over many draws no ghost is a box near the block's yellow
    (yellow ghosts are cylinders or spheres, boxes keep away from the colour), yellow ghosts still
    come; the default (true) keeps the key of earlier datasets."""
    from spanexp.pipeline import specs
    from spanexp.sim import ghosts

    base = ["task=picking", "task.demos.positions=[A,C,E]", "task.demos.per_position=4", "task.demos.ghosts=8"]
    unlike = specs.collect_spec(compose_cfg("collect", [*base, "task.demos.ghost_like_block=false"]))
    like = specs.collect_spec(compose_cfg("collect", base))
    assert unlike.key()["ghost_like_block"] is False and "ghost_like_block" not in like.key()
    assert "ghost_like_block" not in specs.collect_spec(compose_cfg("collect", ["task=picking", "task.demos.ghosts=0",
                                                                                 "task.demos.ghost_like_block=false"])).key()
    yellow = np.asarray(ghosts.BLOCK_RGB)

    def drawn(spec):
        return [g for i, t in enumerate(spec.trials()) for view in spec.ghosts_of(i, t) for g in view]

    def is_yellow(g):
        return np.linalg.norm(np.asarray(g.rgba[:3]) - yellow) < ghosts.UNLIKE_BLOCK_RGB

    new, old = drawn(unlike), drawn(like)
    assert len(new) > 100 and not [g for g in new if g.shape == "box" and is_yellow(g)]
    assert {g.shape for g in new if is_yellow(g)} == {"cylinder", "sphere"} and any(g.shape == "box" for g in new)
    assert [g for g in old if g.shape == "box" and is_yellow(g)]  # what the option takes away
    with pytest.raises(specs.ConfigError, match="ghost_like_block='no': give true or false"):
        specs.collect_spec(compose_cfg("collect", [*base, "task.demos.ghost_like_block=no"]))


def test_a_training_batch_with_ghosts_reads_a_view_and_predicts_the_clean_frames(compose_cfg, tmp_path):
    """With ghosts the datamodule hands training batches (clean frames, joints, views) and validation
    the clean frames only; the module reads one view per sequence and the loss differs from the clean
    inputs' loss by the views alone."""
    import torch

    from spanexp.data.datamodule import EpisodeDataModule
    from spanexp.models.registry import build_module
    from spanexp.pipeline import stages

    cfg = compose_cfg("collect", ["task=picking", "task.demos.positions=[A,C]", "task.demos.per_position=1",
                                  "task.episode_steps=12", "task.demos.ghosts=4", "task.demos.ghost_views=2",
                                  "preview=false"])
    data = stages.collect_stage(cfg, progress=False)
    assert data.ghost_images().shape == (2, 2, 12, 64, 64, 3)
    dm = EpisodeDataModule(str(data.root), batch_size=2, val_episodes=1, seed=0, augmentation={})
    dm.setup()
    train_batch = next(iter(dm.train_dataloader()))
    assert len(train_batch) == 3 and train_batch[2].shape == (1, 2, 12, 64, 64, 3)
    shown = (train_batch[2] != train_batch[0][:, None]).sum((0, 2, 3, 4, 5))   # pixels each view changes
    assert shown.max() > 100
    busiest = int(shown.argmax())
    assert len(next(iter(dm.val_dataloader()))) == 2
    from omegaconf import OmegaConf

    module = build_module(OmegaConf.to_container(compose_cfg("train", ["task=picking"]).model, resolve=True))
    module.set_bounds(dm.bounds)
    torch.manual_seed(0)
    with_views = module.training_loss((*train_batch[:2], train_batch[2][:, busiest:busiest + 1]))[0]
    torch.manual_seed(0)
    clean = module.training_loss(train_batch[:2])[0]
    torch.manual_seed(0)
    as_input = module.training_loss((train_batch[0], train_batch[1], train_batch[0][:, None]))[0]
    assert torch.isclose(clean, as_input) and not torch.isclose(clean, with_views)
