#!/usr/bin/env python3
"""Train a tiny landmark regressor on a sphear-gen dataset and report NME on the val split.

    sphear-gen recipes/landmarks.toml -n 512 -o out/lmk
    python3 python/examples/train_landmarks.py out/lmk --steps 2000 --workers 2

The whole image, resized to 64x64, goes through a small CNN that regresses the 478 FaceMesh
points in normalised image coordinates. NME: mean point error divided by the inter-ocular
distance (outer eye corners 33 and 263), over the points inside the image (visibility != 3).
Training uses splits/train.txt and evaluation splits/val.txt; a dataset without splits/ is
split here (the last fifth of the samples for val). Horizontal flips (sphear_data.hflip) are
used when labels.json has the flip permutations.
"""

import argparse
import os
import random
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
import sphear_data  # noqa: E402
from sphear_data.torch import SphearDataset, collate  # noqa: E402

FIELDS = ("image", "landmarks_2d", "visibility")
SIZE = 64


class Subset(torch.utils.data.Dataset):
    def __init__(self, ds, idx, transform=None):
        self.ds, self.idx, self.transform = ds, list(idx), transform

    def __len__(self):
        return len(self.idx)

    def __getitem__(self, i):
        s = self.ds[self.idx[i]]
        return self.transform(s) if self.transform else s


def datasets(root, flip):
    labels = sphear_data.load_labels(root)
    aug = None
    if flip and labels.flip_478 is not None:
        def aug(s):
            return sphear_data.hflip(s, labels) if random.random() < 0.5 else s
    if os.path.isdir(os.path.join(root, "splits")):
        return (SphearDataset(root, fields=FIELDS, split="train", transform=aug),
                SphearDataset(root, fields=FIELDS, split="val"))
    full = SphearDataset(root, fields=FIELDS)
    n_val = max(1, len(full) // 5)
    if len(full) < 2:
        raise SystemExit("%s: need at least 2 samples (one to train on, one to evaluate)" % root)
    print("no splits/ in %s: training on the first %d samples, evaluating on the last %d"
          % (root, len(full) - n_val, n_val))
    return (Subset(full, range(len(full) - n_val), aug),
            Subset(full, range(len(full) - n_val, len(full))))


class Net(nn.Module):
    def __init__(self, points=478):
        super().__init__()
        chans = [3, 24, 48, 96, 128]
        self.convs = nn.ModuleList(nn.Conv2d(a, b, 3, padding=1) for a, b in zip(chans, chans[1:]))
        self.norms = nn.ModuleList(nn.BatchNorm2d(b) for b in chans[1:])
        self.head = nn.Linear(128 * 4 * 4, points * 2)
        self.points = points

    def forward(self, x):
        for conv, norm in zip(self.convs, self.norms):
            x = F.max_pool2d(F.relu(norm(conv(x))), 2)
        return self.head(x.flatten(1)).view(-1, self.points, 2) + 0.5


def batch_tensors(b):
    img = b["image"].permute(0, 3, 1, 2).float() / 255.0
    h, w = img.shape[2], img.shape[3]
    if (h, w) != (SIZE, SIZE):
        img = F.interpolate(img, size=(SIZE, SIZE), mode="bilinear", align_corners=False)
    scale = torch.tensor([w, h], dtype=torch.float32)
    return img, b["landmarks_2d"] / scale, b["visibility"] != 3, scale


def nme(pred, gt, inside):
    """Per-sample NME (pixels / inter-ocular distance 33-263) over the points inside the image."""
    iod = (gt[:, 33] - gt[:, 263]).norm(dim=-1).clamp_min(1e-6)
    err = (pred - gt).norm(dim=-1) * inside
    return err.sum(1) / inside.sum(1).clamp_min(1) / iod


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("data", help="a sphear-gen dataset folder (either layout)")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--batch", type=int, default=32)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--no-flip", action="store_true", help="no horizontal-flip augmentation")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args(argv)
    torch.manual_seed(a.seed)
    random.seed(a.seed)
    train, val = datasets(a.data, not a.no_flip)
    print("train %d samples, val %d samples" % (len(train), len(val)))
    if len(train) == 0 or len(val) == 0:
        raise SystemExit("%s: the train or val split is empty (dataset.split_val in the recipe)" % a.data)
    loader = torch.utils.data.DataLoader(
        train, batch_size=min(a.batch, len(train)), shuffle=True, drop_last=True,
        num_workers=a.workers, collate_fn=collate, persistent_workers=a.workers > 0)
    net = Net()
    opt = torch.optim.AdamW(net.parameters(), lr=a.lr, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=a.lr, total_steps=max(a.steps, 1))
    step, t0, seen = 0, time.time(), 0
    net.train()
    while step < a.steps:
        for b in loader:
            img, gt, inside, _ = batch_tensors(b)
            pred = net(img)
            loss = (F.smooth_l1_loss(pred, gt, reduction="none", beta=0.01).sum(-1) * inside).sum() \
                / inside.sum().clamp_min(1)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            step += 1
            seen += img.shape[0]
            if step % 100 == 0 or step == a.steps:
                print("step %d  loss %.4f  %.0f samples/s" % (step, loss.item(), seen / (time.time() - t0)),
                      flush=True)
            if step >= a.steps:
                break
    net.eval()
    errs = []
    with torch.no_grad():
        for b in torch.utils.data.DataLoader(val, batch_size=64, num_workers=a.workers, collate_fn=collate):
            img, gt, inside, scale = batch_tensors(b)
            errs.append(nme(net(img) * scale, gt * scale, inside))
    e = torch.cat(errs)
    print("val NME (inter-ocular 33-263): %.4f over %d samples, after %d steps"
          % (e.mean().item(), len(e), step))
    return e.mean().item()


if __name__ == "__main__":
    main()
