"""Does a pick-and-place net aim by where its attention points see the sheet?

The sheet stays where the trial put it (place P), but from step `start` on, the points that
read the sheet are moved to where the same net's encoder sees a sheet at place Q (measured on
the still expert's first frames of the layout block -> Q). Everything else the LSTM reads is
real: the block and hand points, the joints. A net that aims by its sheet point lets the block
go at Q; one that has already chosen a place motion from its own state (the joints of a
transport that has begun, results/README.md session 24) carries on to where it was going.

    python -m spanexp.eval.probe <pick_place model.ckpt> --sheet-swap 0 35 50 [--pairs CA EC] [--to A C E]
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

MOVING_PX = 4.0  # a point that moves this far in x as the sheet goes from the first place to the last reads it


class ShiftedPoints:
    """A net's `control_encode` with chosen attention points moved by `delta` from step `start` on.

    Installed as an instance attribute (`net.control_encode = ShiftedPoints(net, ...)`), so the
    policy's closed loop runs unchanged; `remove()` gives the net its own method back."""

    def __init__(self, net, index: Sequence[int], delta: np.ndarray, start: int):
        import torch

        self.net, self.index, self.start, self.step = net, list(index), int(start), 0
        self.delta = torch.as_tensor(np.asarray(delta, np.float32))
        self.encode = type(net).control_encode.__get__(net)

    def __call__(self, frames):
        enc = self.encode(frames)
        if self.step >= self.start and self.index:
            points = enc["points"].clone()
            points[:, self.index] += self.delta.to(points.dtype)
            enc = dict(enc, points=points, rnn_in=points.flatten(1))
        self.step += 1
        return enc

    def remove(self) -> None:
        self.net.__dict__.pop("control_encode", None)


def sheet_points(module, env, expert, block: str, places: Sequence[str], seed: int, steps: int = 10) -> np.ndarray:
    """The encoder's points [len(places), k, 2] (feature-map units, what the LSTM reads), averaged
    over the first `steps` frames of the still expert's trial block -> place, for each place."""
    import torch

    from ..data.normalization import to_model_images
    from ..sim import layout
    from ..sim.tasks import Trial

    out = []
    for place in places:
        ts = env.reset(Trial(layout.resolve(block), layout.resolve(place)), seed)
        expert.reset({"block_xy": env.task.block_xy.copy(), "sheet_xy": env.task.sheet_xy.copy(), "seed": seed})
        seen = []
        for _ in range(steps):
            image = ts.observation["image"]
            with torch.no_grad():
                enc = module.net.control_encode(to_model_images(torch.from_numpy(np.ascontiguousarray(image))[None]))
            seen.append(enc["points"][0].float().numpy())
            ts = env.step(expert.act(image, ts.observation["joints"]))
        out.append(np.mean(seen, axis=0))
    return np.stack(out)


def moving_points(points: np.ndarray, to_px) -> list[int]:
    """Indices of the points whose x moves at least MOVING_PX between the first and last place."""
    px = to_px(points)
    return [int(i) for i in np.flatnonzero(np.abs(px[-1, :, 0] - px[0, :, 0]) >= MOVING_PX)]


def nearest_label(y: float) -> str:
    """The position A..E nearest to a lateral offset (m)."""
    from ..sim import layout

    return min(layout.LABELS, key=lambda label: abs(layout.offset_of(label) - y))


def sheet_swap_table(ckpt, pairs: Sequence[tuple[str, str]], targets: Sequence[str], starts: Sequence[int],
                     seed: int = 1, situation=None) -> tuple[list[dict], dict]:
    """Per pair (block, place P), target place Q (P itself = no swap) and start step: where the
    hand let go and where the block came to rest (nearest position label, and cm along the line
    from P's sheet), and whether the trial placed the block on P's sheet. Also returns, per
    block, which points read the sheet and how far they move from A to E (px)."""
    import torch

    from ..models.registry import load_trained
    from ..policy.model_policy import ModelPolicy
    from ..sim import layout
    from ..sim.env import make_env
    from ..sim.situation import Situation
    from ..sim.tasks import Trial
    from .probe import _probe_task, _stages, _still_expert
    from .rollout import run_trial

    torch.set_num_threads(1)
    module, meta = load_trained(str(ckpt))
    if meta.get("task", {}).get("name") != "pick_place":
        raise ValueError(f"{ckpt} was not trained for pick_place: --sheet-swap asks where a net places a block")
    task = _probe_task(meta, "pick_place")
    with torch.no_grad():
        probe = module.net.control_encode(torch.zeros(1, 3, task.image_size, task.image_size))
    if "points" not in probe or not torch.equal(probe["rnn_in"], probe["points"].flatten(1)):
        raise ValueError(f"{ckpt}: a {meta['model']['name']} model does not feed attention points alone to its "
                         "LSTM; --sheet-swap needs one that does (span)")
    env = make_env(task, situation or Situation())
    expert = _still_expert(env, task)
    policy = ModelPolicy(module, input_mix=1.0, precision="fp32")
    to_px = module.net.points_to_pixels
    rows, read = [], {}
    for block in sorted({b for b, _ in pairs}):
        seen = sheet_points(module, env, expert, block, layout.LABELS, seed)
        index = moving_points(seen, to_px)
        px = to_px(seen)
        read[block] = {"points": index, "x_px": {i: [round(float(v), 1) for v in px[:, i, 0]] for i in index},
                       "seen": seen}
    for block, place in pairs:
        seen, index = read[block]["seen"], read[block]["points"]
        for target in targets:
            for start in ([0] if target == place else starts):
                delta = seen[layout.LABELS.index(target), index] - seen[layout.LABELS.index(place), index]
                shifter = ShiftedPoints(module.net, index, delta, start)
                module.net.control_encode = shifter
                try:
                    result = run_trial(env, policy, Trial(layout.resolve(block), layout.resolve(place)), seed=seed)
                finally:
                    shifter.remove()
                stages = _stages(result, env.task.sheet_xy)
                sheet_y = float(env.task.sheet_xy[1])
                hand_y = sheet_y + stages["hand_vs_sheet_cm"] / 100
                rows.append({"block": block, "place": place, "to": target, "from_step": start if target != place else None,
                             "placed": stages["success"], "hand_at": nearest_label(hand_y),
                             "hand_vs_place_cm": stages["hand_vs_sheet_cm"],
                             "rest_at": nearest_label(float(result.block_pos[-1, 1])),
                             "target_vs_place_cm": round(100 * (layout.offset_of(target) - layout.offset_of(place)), 1)})
    env.close()
    return rows, {b: {k: v for k, v in r.items() if k != "seen"} for b, r in read.items()}
