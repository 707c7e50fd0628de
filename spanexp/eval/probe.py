"""Does a picking model interpolate? Roll it out at a dense line of block offsets and print
the base joint's angle at a few steps beside the expert's, one trial per offset.

The base joint (joint 0) turns the arm towards the block, and the expert's angle is linear
in the block's lateral offset. A model that interpolates follows that line; one that has
learnt three motions shows plateaus at the taught positions' angles. This is the quick form
of the `genmap` sweep, for development (it uses its own seed, never the evaluation seeds).

Beside the closed loop it prints the teacher-forced prediction (`tf@s`: the net fed the
expert's own frames and joints up to step s-1): when `tf` follows the expert and the closed
loop does not, the net knows the motion one step at a time and the error is the drift of its
own rollout, not a wrong reading of the block.

    python -m spanexp.eval.probe runs/train/<run>/model.ckpt [--step 10 30 60] [--seed 1]

For a pick-and-place model it prints, per block/place combination (taught ones by default,
`--pairs DA EE` for others), which stage a closed-loop trial reached: the block's highest lift,
where it came to rest against the sheet, split into where the hand let go against the sheet and
where the block sat in the hand, and when the gripper opened, beside the still expert's trial of
the same layout.

`--handover 0 30 45 60` asks where a rollout goes wrong: the still expert drives the arm up to
step h while the net watches every frame (so its LSTM state is the one it would have on the
expert's path), then the net drives to the end. If the net succeeds after a late handover and
fails after an early one, the harm is done by its own drift before that step, not by a wrong
reading of the scene.

    python -m spanexp.eval.probe <ckpt> --handover 0 30 45 60 [--pairs CC AC EC]

With `--grip-shift 0.02` (m along the A..E line, + towards E) the expert grips the block that far
from its centre, as the demos' `grasp_offset` does, and each cell also gives where the block came
to rest along the line from the sheet's centre (cm): handed over after the lift, a net that makes
up for the grip sets the block down near 0, one that centres the hand at about -2.

    python -m spanexp.eval.probe <ckpt> --handover 45 --grip-shift -0.02 0 0.02 [--pairs CC AE]

`--teacher-forced` rolls nothing out: per block position it prints the base joint the net predicts
for step 10 (or one other `--step`), fed the still expert's demo, and the spread between the first
and last position given. At step 10 the expert has hardly turned; a net's lean towards the block
then differs from draw to draw: every net with a wide spread (E minus A of 0.13 rad or more) has
reached the untaught D, but narrow ones reach it too (results/README.md, sessions 42-43).

    python -m spanexp.eval.probe <ckpt> --teacher-forced [--step 10] [--pairs A B C D E]

Every form takes `--situation dark|background|obstacles` (conf/situation/), to ask the same
questions in a changed scene.

`--point-shift 45 --situation background` asks whether a changed scene moves what the net
reads: the still expert's demo of each pair is rendered in the default scene and in the
situation (the arm moves the same in both), the net's encoder reads both, and it prints each
attention point's mean shift in x and y (pixels of the 64 x 64 frame) over steps 0..44. A
point on the block that moves in x reads the block at another place along the A..E line.

    python -m spanexp.eval.probe <ckpt> --point-shift 45 --situation background [--pairs AA CC]

With `--each-distractor` it prints one such table per object of the situation, each alone in
the scene (same table and light), so that a point's jump is pinned on one object: a mean shift
only says where the point went on average, and a point that switches between two objects
averages to a place between them.

    python -m spanexp.eval.probe <ckpt> --point-shift 10 --situation obstacles --each-distractor --pairs BC CC

`--scan` sets a yellow sphere or cylinder alone at each of 14 places off the block row (session
34's scan) and prints, per place, the largest shift of a point that reads the block
(`spanexp/eval/scan.py`).

    python -m spanexp.eval.probe <ckpt> --scan [--point-shift 45] [--scan-threshold 10]

`--sheet-swap 0 35 50` asks whether a pick-and-place net aims by its sheet point: from each
given step on, the points that read the sheet are moved to where the net sees a sheet at
another place (`--to`, default A C E), and it prints where the hand let go
(`spanexp/eval/sheet_swap.py`).

    python -m spanexp.eval.probe <ckpt> --sheet-swap 0 35 50 [--pairs CA EC] [--to A C E]
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from ..io import CorruptArtefact

OFFSETS = tuple(np.round(np.arange(-0.18, 0.1801, 0.03), 3))


def _probe_task(meta: dict, name: str):
    """The checkpoint's task as the probes run it: 100 steps, no placement noise."""
    from ..sim.tasks import TaskSpec

    return TaskSpec(name, 100, 0.0, int(meta["model"]["net"].get("image_size", 64)))


def _still_config():
    """The scripted expert's settings without timing, offset or height jitter."""
    from ..sim.expert import ExpertConfig

    return ExpertConfig(timing_jitter=0.0, offset_jitter=0.0, height_jitter=0.0)


def _still_expert(env, task):
    """The still expert as a policy."""
    from .expert_policy import ExpertPolicy

    expert = ExpertPolicy(env.physics.model.ptr, task.episode_steps)
    expert.expert.cfg = _still_config()
    return expert


def _trial(pair: str, task):
    """"C" (picking) or "CE" (block C, place E) as a Trial."""
    from ..sim import layout
    from ..sim.tasks import Trial

    return Trial(layout.resolve(pair[0]), layout.resolve(pair[1]) if task.with_sheet else None)


def _task_name(ckpt: Path) -> str:
    from ..models.registry import load_trained

    return load_trained(str(ckpt))[1].get("task", {}).get("name", "picking")


def load_situation(name: str):
    """`--situation dark`: the scene of `conf/situation/<name>.yaml` (the demos' expert is unchanged)."""
    from omegaconf import OmegaConf

    from ..cli.common import CONFIG_PATH
    from ..pipeline import specs

    folder = Path(CONFIG_PATH) / "situation"
    path = folder / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in folder.glob("*.yaml"))
        raise ValueError(f"--situation {name}: no conf/situation/{name}.yaml; choose from {known}")
    return specs.situation(OmegaConf.load(path))


def base_joint_table(ckpt: Path, offsets=OFFSETS, steps=(10, 30, 60), seed: int = 1, situation=None) -> list[dict]:
    """One closed-loop trial of the checkpoint and one expert demo per offset (no placement
    noise, no expert jitter): success, and joint 0 at `steps` in closed loop (`model@s`),
    teacher-forced on the demo (`tf@s`) and in the demo (`expert@s`)."""
    import torch

    from ..data.collect import CollectSpec, record_episode
    from ..models.registry import load_trained
    from ..policy.model_policy import ModelPolicy
    from ..sim import layout
    from ..sim.env import make_env
    from ..sim.situation import Situation
    from ..sim.tasks import Trial
    from .rollout import run_trial

    torch.set_num_threads(1)
    module, meta = load_trained(str(ckpt))
    if meta.get("task", {}).get("name", "picking") != "picking":
        raise ValueError(f"{ckpt} was trained for {meta['task']['name']}; use place_stage_table for it")
    task = _probe_task(meta, "picking")
    situation = situation or Situation()
    env = make_env(task, situation)
    policy = ModelPolicy(module, input_mix=1.0, precision="fp32")
    demo_spec = CollectSpec(task, situation, expert=_still_config())
    rows = []
    for off in offsets:
        trial = Trial(layout.resolve(float(off)))
        r = run_trial(env, policy, trial, seed=seed)
        demo = record_episode(demo_spec, 0, trial)
        tf = teacher_forced_base_joint(module, demo.images, demo.joints)
        rows.append({"offset": float(off), "success": bool(r.success),
                     **{f"model@{s}": float(r.joints[s, 0]) for s in steps},
                     **{f"tf@{s}": float(tf[s]) for s in steps},
                     **{f"expert@{s}": float(demo.joints[s, 0]) for s in steps}})
    env.close()
    return rows


def teacher_forced_table(ckpt: Path, labels=("A", "B", "C", "D", "E"), step: int = 10, situation=None) -> list[dict]:
    """Joint 0 (rad) that a picking checkpoint predicts for `step`, teacher-forced on the still
    expert's demo at each labelled block position, beside the expert's own (no rollout).

    Why: at step 10 the expert has hardly turned (within 0.01 rad at every position) but the
    nets already lean towards the block, by an amount that differs from draw to draw; the nets
    whose lean at E minus at A is wide (0.13 rad or more) have all reached the untaught D, though
    narrow ones do too (sessions 42-43). It costs one demo per position, not a rollout."""
    import torch

    from ..data.collect import CollectSpec, record_episode
    from ..models.registry import load_trained
    from ..sim import layout
    from ..sim.situation import Situation
    from ..sim.tasks import Trial

    torch.set_num_threads(1)
    module, meta = load_trained(str(ckpt))
    if meta.get("task", {}).get("name", "picking") != "picking":
        raise ValueError(f"{ckpt} was trained for {meta['task']['name']}; the teacher-forced readout is for picking")
    spec = CollectSpec(_probe_task(meta, "picking"), situation or Situation(), expert=_still_config())
    rows = []
    for label in labels:
        demo = record_episode(spec, 0, Trial(layout.resolve(label)))
        tf = teacher_forced_base_joint(module, demo.images, demo.joints)
        rows.append({"position": label, f"tf@{step}": float(tf[step]), f"expert@{step}": float(demo.joints[step, 0])})
    return rows


def _print_teacher_forced(args, scene) -> int:
    """`--teacher-forced`: one row per position and the lean's spread between the outermost two."""
    if len(args.step) != 1 or not 1 <= args.step[0] < 100:
        print(f"error: --teacher-forced takes one --step in [1, 99] (default 10), not {args.step}", file=sys.stderr)
        return 2
    from ..sim.layout import LABELS

    labels = [p.upper() for p in (args.pairs or LABELS)]
    if any(p not in LABELS for p in labels) or len(labels) < 2:
        print(f"error: --pairs {args.pairs}: give two or more block labels of A..E", file=sys.stderr)
        return 2
    step = args.step[0]
    try:
        rows = teacher_forced_table(args.ckpt, tuple(labels), step, situation=scene)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print(f"{'position':>10}  {f'tf@{step}':>10}  {f'expert@{step}':>10}")
    for r in rows:
        print(f"{r['position']:>10}  {r[f'tf@{step}']:+10.3f}  {r[f'expert@{step}']:+10.3f}")
    print(f"spread {rows[-1]['position']}-{rows[0]['position']} @{step}: "
          f"{rows[-1][f'tf@{step}'] - rows[0][f'tf@{step}']:+.3f} rad")
    return 0


def place_stage_table(ckpt: Path, blocks=("A", "C", "E"), places=("A", "C", "E"), seed: int = 1,
                      situation=None, pairs=None) -> list[dict]:
    """One closed-loop trial of a pick-and-place checkpoint per block/place pair (no placement
    noise), and the still expert's trial of the same layout: how high the block rose (cm), how
    far it rests from the sheet's centre along the A..E line (cm), and the step the gripper
    command first fell below 0.5 after closing (None: never released). The rest splits in two
    along the line: where the hand let go against the sheet (`hand_vs_sheet_cm`, the arm's
    aim) and where the block sat in the hand when it was highest (`held_vs_hand_cm`, the grasp
    along the block's 9.5 cm side)."""
    import torch

    from ..models.registry import load_trained
    from ..policy.model_policy import ModelPolicy
    from ..sim import layout
    from ..sim.env import make_env
    from ..sim.situation import Situation
    from ..sim.tasks import Trial
    from .rollout import run_trial

    torch.set_num_threads(1)
    module, meta = load_trained(str(ckpt))
    if meta.get("task", {}).get("name") != "pick_place":
        raise ValueError(f"{ckpt} was not trained for pick_place; use base_joint_table for picking models")
    task = _probe_task(meta, "pick_place")
    env = make_env(task, situation or Situation())
    policies = {"model": ModelPolicy(module, input_mix=1.0, precision="fp32"), "expert": _still_expert(env, task)}
    rows = []
    for b, p in pairs or [(b, p) for b in blocks for p in places]:
        trial = Trial(layout.resolve(b), layout.resolve(p))
        row = {"block": b, "place": p}
        for who, policy in policies.items():
            stages = _stages(run_trial(env, policy, trial, seed=seed), env.task.sheet_xy)
            row.update({f"{who}_{k}": v for k, v in stages.items()})
        rows.append(row)
    env.close()
    return rows


def handover_table(ckpt: Path, pairs=("C", "A", "E"), handovers=(0, 30, 45, 60), seed: int = 1,
                   situation=None, grip_shift: float = 0.0) -> list[dict]:
    """Per pair ("C" for picking, "CE" = block C to place E) and handover step h: whether the
    trial succeeds when the still expert drives steps 0..h-1 and the net the rest (`h<h>`), and
    for pick-and-place where the block ended along the line from the sheet's centre (`along<h>`,
    cm). `grip_shift` (m along the line) moves the expert's grasp on the block."""
    import torch

    from ..models.registry import load_trained
    from ..policy.model_policy import ModelPolicy
    from ..sim.env import make_env
    from ..sim.situation import Situation

    torch.set_num_threads(1)
    module, meta = load_trained(str(ckpt))
    name = meta.get("task", {}).get("name", "picking")
    task = _probe_task(meta, name)
    _check_pairs(pairs, task, name)
    env = make_env(task, situation or Situation())
    net = ModelPolicy(module, input_mix=1.0, precision="fp32")
    expert = _still_expert(env, task)
    rows = []
    for pair in pairs:
        trial = _trial(pair, task)
        row = {"pair": pair}
        for h in handovers:
            ts = env.reset(trial, seed)
            ctx = {"block_xy": env.task.block_xy.copy(), "seed": seed,
                   "sheet_xy": env.task.sheet_xy.copy() if task.with_sheet else None}
            net.reset(ctx)
            expert.reset({**ctx, "grasp_shift": np.array([0.0, grip_shift, 0.0])})
            for step in range(task.episode_steps - 1):
                obs = ts.observation
                mine = net.act(obs["image"], obs["joints"])
                theirs = expert.act(obs["image"], obs["joints"])
                ts = env.step(theirs if step < h else mine)
            row[f"h{h}"] = bool(env.success())
            if task.with_sheet:
                row[f"along{h}"] = round(100 * float(ts.observation["block_pos"][1] - env.task.sheet_xy[1]), 1)
        rows.append(row)
    env.close()
    return rows


def point_shift_table(ckpt: Path, situation, pairs=("A", "C", "E"), until: int = 45, seed: int = 0) -> list[dict]:
    """Per pair: the encoder's attention points on the still expert's demo in the default scene
    (`default_xy`, mean over steps 0..until-1, px) and their mean shift in `situation`
    (`shift_xy`, px; same arm motion in both scenes)."""
    import torch

    from ..data.collect import CollectSpec, record_episode
    from ..models.registry import load_trained
    from ..sim.situation import Situation

    torch.set_num_threads(1)
    module, meta = load_trained(str(ckpt))
    name = meta.get("task", {}).get("name", "picking")
    task = _probe_task(meta, name)
    _check_pairs(pairs, task, name)
    rows = []
    for pair in pairs:
        trial = _trial(pair, task)
        points, motions = [], []
        for scene in (Situation(), situation):
            demo = record_episode(CollectSpec(task, scene, expert=_still_config(), seed=seed), 0, trial)
            out = _net_on_demo(module, demo.images[:until], demo.joints[:until])
            if "enc_points" not in out:
                raise ValueError(f"{ckpt}: a {meta['model']['name']} model has no attention points to compare")
            points.append(out["enc_points"][0].numpy() * task.image_size)
            motions.append(demo.joints[:until])
        rows.append({"pair": pair, "default_xy": points[0].mean(0), "shift_xy": (points[1] - points[0]).mean(0),
                     "same_motion": bool(np.allclose(motions[0], motions[1]))})
    return rows


def _check_pairs(pairs, task, name: str) -> None:
    want = 2 if task.with_sheet else 1
    if any(len(p) != want for p in pairs):
        raise ValueError(f"pairs {list(pairs)}: a {name} model takes {'block+place labels like CE' if want == 2 else 'block labels like C'}")


def _stages(result, sheet_xy: np.ndarray) -> dict:
    """What a pick-and-place trial reached: lift, rest against the sheet, release step."""
    from ..sim import layout

    grip = result.joints[:, 7]
    closed = np.flatnonzero(grip >= 0.5)
    opened = np.flatnonzero(grip[closed[0]:] < 0.5) if closed.size else np.array([])
    released = int(closed[0] + opened[0]) if opened.size else None
    top = int(np.argmax(result.block_pos[:, 2]))
    let_go = released if released is not None else len(result.hand_pos) - 1
    return {"success": bool(result.success),
            "lift_cm": round(100 * (float(result.block_pos[:, 2].max()) - layout.BLOCK_HALF[2]), 1),
            "rest_vs_sheet_cm": round(100 * (float(result.block_pos[-1, 1]) - float(sheet_xy[1])), 1),
            "hand_vs_sheet_cm": round(100 * (float(result.hand_pos[let_go, 1]) - float(sheet_xy[1])), 1),
            "held_vs_hand_cm": round(100 * (float(result.block_pos[top, 1]) - float(result.hand_pos[top, 1])), 1),
            "released_at": released}


def _net_on_demo(module, images: np.ndarray, joints: np.ndarray) -> dict:
    """The net's teacher-forced outputs on one recorded demo (batch of one)."""
    import torch

    from ..data.normalization import normalize, to_model_images

    x = to_model_images(torch.from_numpy(np.ascontiguousarray(images))[None])
    j = torch.from_numpy(normalize(joints, module.joint_bounds.numpy()).astype(np.float32))[None]
    with torch.no_grad():
        return module.net(x, j)


def teacher_forced_base_joint(module, images: np.ndarray, joints: np.ndarray) -> np.ndarray:
    """Joint 0 (rad) that the net predicts for each step 1..T-1 from the recorded steps before
    it; index 0 holds the recorded start."""
    from ..data.normalization import denormalize

    bounds = module.joint_bounds.numpy()
    pred = _net_on_demo(module, images, joints)["joints"][0].numpy()
    return np.concatenate([joints[:1, 0], denormalize(pred.astype(np.float64), bounds)[:, 0]])


def _print_handover(rows: list[dict], handovers, shift) -> None:
    """Success (1/0) per pair and handover step, with the block's end along the line (cm) under a grip shift."""
    if shift is not None:
        print(f"grip shift {100 * shift:+.1f} cm (the expert's grasp on the block, + towards E)")
    print("  ".join(f"{h:>10}" for h in ["pair", *[f"h{h}" for h in handovers]]))
    for r in rows:
        cells = [f"{int(r[f'h{h}'])}" + (f" ({r[f'along{h}']:+.1f})" if shift is not None else "") for h in handovers]
        print("  ".join(f"{v:>10}" for v in [r["pair"], *cells]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m spanexp.eval.probe", description=__doc__.split("\n\n")[0].replace("\n", " "),
                                     epilog="More in the module's docstring and README.md (Commands).")
    parser.add_argument("ckpt", type=Path, help="a model.ckpt written by spanexp-train")
    parser.add_argument("--step", type=int, nargs="+",
                        help="picking: the steps at which the base joint's angle is printed (default: 10 30 60; "
                             "10 with --teacher-forced)")
    parser.add_argument("--seed", type=int, default=1,
                        help="the probe's own rollout seed (default 1; never an evaluation seed)")
    parser.add_argument("--handover", type=int, nargs="+", help="steps at which the net takes over from the expert")
    parser.add_argument("--pairs", nargs="+", help="block labels (picking, with --handover) or block+place (CE)")
    parser.add_argument("--grip-shift", type=float, nargs="+", metavar="M",
                        help="with --handover, pick_place: the expert grips the block this far (m) along the line "
                             "from its centre; one table per value, with where the block ended (cm)")
    parser.add_argument("--point-shift", type=int, metavar="STEPS",
                        help="mean shift of each attention point over steps 0..STEPS-1, default scene vs --situation")
    parser.add_argument("--each-distractor", action="store_true",
                        help="with --point-shift: one table per distractor of --situation, that object alone in the "
                             "scene (same table and light), to tell which object pulls a point")
    parser.add_argument("--scan", action="store_true",
                        help="picking: a yellow sphere or cylinder alone at each of 14 places off the block row; the "
                             "largest shift of a block point per place over --point-shift steps (45) "
                             "(spanexp/eval/scan.py)")
    parser.add_argument("--scan-threshold", type=float, default=10.0, metavar="PX",
                        help="with --scan: a place counts as pulling when it moves a block point more than this")
    parser.add_argument("--sheet-swap", type=int, nargs="+", metavar="STEP",
                        help="pick_place: from these steps on, move the sheet's attention points to another place")
    parser.add_argument("--to", nargs="+", default=["A", "C", "E"], help="with --sheet-swap: the places the points are moved to")
    parser.add_argument("--teacher-forced", action="store_true",
                        help="picking: no rollout; the base joint the net predicts at one --step (default 10), "
                             "teacher-forced on the still expert's demo at each of --pairs (A..E), and its spread")
    parser.add_argument("--situation", default="default", help="a conf/situation name: dark, background, obstacles")
    args = parser.parse_args(argv)
    if args.step is None:
        args.step = [10] if args.teacher_forced else [10, 30, 60]
    try:
        scene = load_situation(args.situation)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    if not args.ckpt.is_file():
        print(f"error: {args.ckpt} is not a file; pass a model.ckpt written by spanexp-train", file=sys.stderr)
        return 2
    if not all(0 <= s < 100 for s in args.step):
        print(f"error: --step {args.step}: steps must lie in [0, 99]", file=sys.stderr)
        return 2
    try:
        place = _task_name(args.ckpt) == "pick_place"
    except CorruptArtefact as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    default_pairs = ["AA", "AC", "AE", "CA", "CC", "CE", "EA", "EC", "EE"] if place else ["A", "B", "C", "D", "E"]
    if args.teacher_forced:
        return _print_teacher_forced(args, scene)
    if args.scan:
        return _print_scan(args)
    if args.each_distractor and args.point_shift is None:
        print("error: --each-distractor goes with --point-shift STEPS (e.g. --point-shift 45 --situation obstacles)", file=sys.stderr)
        return 2
    if args.point_shift is not None:
        return _print_shift(args, scene, args.pairs or default_pairs)
    if args.sheet_swap:
        return _print_swap(args, scene, args.pairs or ["AC", "CA", "CE", "EC"])
    if args.handover:
        if not all(0 <= h < 100 for h in args.handover):
            print(f"error: --handover {args.handover}: steps must lie in [0, 99]", file=sys.stderr)
            return 2
        pairs = args.pairs or default_pairs
        shifts = args.grip_shift or [0.0]
        if args.grip_shift and not (place and all(abs(g) <= 0.04 for g in shifts)):
            print(f"error: --grip-shift {args.grip_shift}: a pick_place model's handover only, within +-0.04 m "
                  "(the block is 0.095 m long)", file=sys.stderr)
            return 2
        for shift in shifts:
            try:
                rows = handover_table(args.ckpt, tuple(p.upper() for p in pairs), tuple(args.handover),
                                      seed=args.seed, situation=scene, grip_shift=shift)
            except ValueError as err:
                print(f"error: {err}", file=sys.stderr)
                return 2
            _print_handover(rows, args.handover, shift if args.grip_shift else None)
        return 0
    if place:
        bad = [q for q in args.pairs or [] if len(q) != 2 or any(c not in "ABCDE" for c in q.upper())]
        if bad:
            print(f"error: --pairs {bad}: a pick_place model takes block+place labels like CE", file=sys.stderr)
            return 2
        pairs = [(q[0].upper(), q[1].upper()) for q in args.pairs] if args.pairs else None
        return _print_place(place_stage_table(args.ckpt, seed=args.seed, situation=scene, pairs=pairs))
    rows = base_joint_table(args.ckpt, steps=tuple(args.step), seed=args.seed, situation=scene)
    cols = [f"{kind}@{s}" for kind in ("model", "tf", "expert") for s in args.step]
    head = ["offset_m", "success"] + cols
    print("  ".join(f"{h:>10}" for h in head))
    for r in rows:
        vals = [f"{r['offset']:+.3f}", str(int(r["success"]))] + [f"{r[c]:+.3f}" for c in cols]
        print("  ".join(f"{v:>10}" for v in vals))
    print(f"success: {sum(r['success'] for r in rows)}/{len(rows)}")
    return 0


def _print_scan(args) -> int:
    from .scan import print_scan, scan_table

    steps = 45 if args.point_shift is None else args.point_shift
    if not 1 <= steps <= 100 or args.situation != "default" or args.each_distractor:
        print("error: --scan takes --point-shift STEPS in [1, 100] (45 when left out) and builds its own scenes: "
              "leave out --situation and --each-distractor", file=sys.stderr)
        return 2
    try:
        rows = scan_table(args.ckpt, tuple(p.upper() for p in args.pairs or "ABCDE"), until=steps)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    print_scan(rows, args.scan_threshold)
    return 0


def _print_shift(args, scene, pairs) -> int:
    if not 1 <= args.point_shift <= 100:
        print(f"error: --point-shift {args.point_shift}: the steps must lie in [1, 100]", file=sys.stderr)
        return 2
    scenes = [(f"--situation {args.situation}", scene)]
    if args.each_distractor:
        if not scene.distractors:
            print(f"error: --each-distractor: --situation {args.situation} has no distractors (try obstacles)", file=sys.stderr)
            return 2
        scenes = [(f"only {d.shape} rgba {list(d.rgba)} at {list(d.pos)} of --situation {args.situation}",
                   dataclasses.replace(scene, distractors=(d,))) for d in scene.distractors]
    for label, one in scenes:
        try:
            rows = point_shift_table(args.ckpt, one, tuple(p.upper() for p in pairs), until=args.point_shift)
        except ValueError as err:
            print(f"error: {err}", file=sys.stderr)
            return 2
        _print_shift_rows(rows, args.point_shift, label)
    return 0


def _print_shift_rows(rows: list[dict], steps: int, label: str) -> None:
    print(f"attention points over steps 0..{steps - 1}: where each sits in the default scene and how "
          f"far it moves with {label} (x, y in px)")
    for r in rows:
        cells = [f"p{i}({d[0]:.0f},{d[1]:.0f}) {s[0]:+.1f},{s[1]:+.1f}" for i, (d, s) in
                 enumerate(zip(r["default_xy"], r["shift_xy"]))]
        print(f"{r['pair']:>4}  " + "  ".join(cells) + ("" if r["same_motion"] else
                                                           "  (the expert's motion differed between the scenes)"))


def _print_swap(args, scene, pairs) -> int:
    from .sheet_swap import sheet_swap_table

    labels = [p.upper() for p in pairs] + [t.upper() for t in args.to]
    bad = [p for p in pairs if len(p) != 2] + [q for q in labels if any(c not in "ABCDE" for c in q)]
    if bad or not all(0 <= s < 100 for s in args.sheet_swap):
        print(f"error: --sheet-swap {args.sheet_swap} --pairs {pairs} --to {args.to}: steps must lie in [0, 99], "
              "pairs are block+place labels like CE, --to takes place labels A..E", file=sys.stderr)
        return 2
    try:
        rows, read = sheet_swap_table(args.ckpt, [(p[0].upper(), p[1].upper()) for p in pairs],
                                      [t.upper() for t in args.to], args.sheet_swap, seed=args.seed, situation=scene)
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    for block, r in read.items():
        cells = ", ".join(f"p{i} x {xs}" for i, xs in r["x_px"].items()) or "none: no point moves with the sheet"
        print(f"block {block}: points that read the sheet (their x in px for sheets at A..E): {cells}")
    head = ["block", "place", "to", "from_step", "placed", "hand_at", "hand_vs_place_cm", "target_vs_place_cm", "rest_at"]
    print("  ".join(f"{h:>10}" for h in head))
    for r in rows:
        cells = ["-" if r[h] is None else int(r[h]) if isinstance(r[h], bool) else r[h] for h in head]
        print("  ".join(f"{c!s:>10}" for c in cells))
    swapped = [r for r in rows if r["to"] != r["place"]]
    followed = sum(r["hand_at"] == r["to"] for r in swapped)
    print(f"the hand let go at the swapped-to place in {followed}/{len(swapped)} swapped trials "
          f"(at the real place in {sum(r['hand_at'] == r['place'] for r in swapped)})")
    return 0


def _print_place(rows: list[dict]) -> int:
    keys = ["success", "lift_cm", "rest_vs_sheet_cm", "hand_vs_sheet_cm", "held_vs_hand_cm", "released_at"]
    head = ["block", "place"] + [f"{who}_{k}" for who in ("model", "expert") for k in keys]
    print("  ".join(f"{h:>10}" for h in head))
    for r in rows:
        print("  ".join(f"{int(r[h]) if isinstance(r[h], bool) else r[h]!s:>10}" for h in head))
    print(f"success: {sum(r['model_success'] for r in rows)}/{len(rows)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
