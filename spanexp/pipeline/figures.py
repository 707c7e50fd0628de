"""Pictures after training: the trained net, teacher-forced on one training demo."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from ..analysis import draw
from ..data import dataset as ds
from ..data.normalization import denormalize, normalize, to_model_images


@torch.no_grad()
def training_figures(module, dataset: ds.Dataset, out_dir: Path, episode: int = 0) -> dict[str, str]:
    """predicted vs true joints (PNG), predicted vs true images (PNG), attention video (MP4)."""
    e = dataset.episode(episode)
    bounds = module.joint_bounds.numpy()
    images = to_model_images(torch.from_numpy(e.images)[None])
    joints = torch.from_numpy(normalize(e.joints, bounds).astype(np.float32))[None]
    module.eval()
    out = module.net(images, joints, chunk=module.chunk)
    figs = {}
    pred_j = denormalize(out["joints"][0].float().numpy(), bounds)
    label = e.meta.get("block_position", "?")
    figs["joints"] = draw.write_joint_plot(out_dir / "pred_joints.png", e.joints, pred_j,
                                           f"{module.name}: demo {episode} (block {label}), teacher-forced").name
    if "image" in out:
        pred_img = (out["image"][0].float().clamp(0, 1).movedim(-3, -1).numpy() * 255).round().astype(np.uint8)
        figs["images"] = draw.write_image_pairs(out_dir / "pred_images.png", e.images[1:], pred_img).name
    if "enc_points" in out:
        to_px = module.net.points_to_pixels
        enc = to_px(out["enc_points"][0].float().numpy())
        pred = to_px(out["points"][0].float().numpy()) if "points" in out else None
        figs["attention"] = draw.write_attention_video(out_dir / "train_attention.mp4", e.images, enc, pred).name
    return figs
