"""PyTorch glue: a map-style Dataset over sphear_data.open and a collate function.

    from sphear_data.torch import SphearDataset, collate
    loader = torch.utils.data.DataLoader(SphearDataset(DIR, split="train"), batch_size=32,
                                         num_workers=4, collate_fn=collate)

torch is imported when this module is, never by `import sphear_data`.
"""

import numpy as np
import torch

from . import dataset as _ds


class SphearDataset(torch.utils.data.Dataset):
    """sphear_data.open(root, ...) as a torch Dataset. transform(sample) -> sample runs in the
    worker (augmentation, e.g. lambda s: sphear_data.hflip(s, labels) at random)."""

    def __init__(self, root, fields=None, split=None, verify=False, transform=None):
        self.data = _ds.SphearDataset(root, fields=fields, split=split, verify=verify)
        self.transform = transform

    @property
    def labels(self):
        return self.data.labels

    def __len__(self):
        return len(self.data)

    def __getitem__(self, i):
        s = self.data[i]
        return self.transform(s) if self.transform is not None else s


def collate(batch):
    """List of sample dicts -> one dict. Per key: arrays of one shape and dtype are stacked
    into a tensor (images stay BxHxWx3 uint8), numbers become a tensor, anything else (dicts,
    strings, lists, arrays of differing shapes) is kept as a list. Keys missing from some
    samples are kept as lists with None."""
    keys = []
    for s in batch:
        keys += [k for k in s if k not in keys]
    out = {}
    for k in keys:
        vals = [s.get(k) for s in batch]
        out[k] = _collate_values(vals)
    return out


def _collate_values(vals):
    first = vals[0]
    if isinstance(first, np.ndarray) and all(
            isinstance(v, np.ndarray) and v.shape == first.shape and v.dtype == first.dtype
            for v in vals):
        a = np.stack(vals)
        if a.dtype == np.uint32:  # torch 1.13 has no uint32
            a = a.astype(np.int64)
        elif a.dtype == np.float16:
            a = a.astype(np.float32)
        return torch.from_numpy(a)
    if isinstance(first, torch.Tensor) and all(
            isinstance(v, torch.Tensor) and v.shape == first.shape for v in vals):
        return torch.stack(vals)
    if all(isinstance(v, bool) for v in vals):
        return torch.tensor(vals)
    if all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
        return torch.tensor(vals, dtype=torch.int64)
    if all(isinstance(v, float) for v in vals):
        return torch.tensor(vals, dtype=torch.float64)
    return list(vals)
