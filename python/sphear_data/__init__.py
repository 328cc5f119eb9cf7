"""sphear_data: read sphear-gen datasets into numpy (and PyTorch) with no glue code.

    import sphear_data
    ds = sphear_data.open("out/quickstart", split="train", fields=("image", "landmarks_2d"))
    s = ds[0]                       # dict: image HxWx3 uint8, landmarks_2d (478, 2), id, index
    f = sphear_data.hflip(s, ds.labels)

PyTorch: sphear_data.torch.SphearDataset and sphear_data.torch.collate.
WebDataset library: .decode(sphear_data.wds.decode) or .map(sphear_data.wds.to_sample).
"""

from .dataset import (ALL_FIELDS, ANNOTATION_FIELDS, MASK_FIELDS, CorruptSample, SphearDataset,
                      decode_annotation, decode_image, decode_masks)
from .exr import ExrError, read_exr
from .labels import Labels, hflip, load_labels

__version__ = "0.1.0"


def open(root, fields=None, split=None, verify=False):  # noqa: A001 (the package's verb)
    """A dataset folder (either layout) as a sequence of sample dicts.

    fields: names to read (default: all present); e.g. ("image", "landmarks_2d") reads no EXR.
    split: "train", "val" or "test" (reads splits/NAME.txt). verify: check every file read
    against its record's CRC-32 (CorruptSample if it differs).
    """
    return SphearDataset(root, fields=fields, split=split, verify=verify)
__all__ = ["open", "SphearDataset", "CorruptSample", "ExrError", "read_exr", "Labels",
           "load_labels", "hflip", "decode_annotation", "decode_image", "decode_masks",
           "ALL_FIELDS", "ANNOTATION_FIELDS", "MASK_FIELDS"]
