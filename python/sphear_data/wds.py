"""Decoders for the `webdataset` library (this module does not import it).

    ds = wds.WebDataset("DIR/shards/shard-{000000..000003}.tar").decode(sphear_data.wds.decode)
    ds = wds.WebDataset(urls).map(sphear_data.wds.to_sample)   # the same dict as sphear_data.open

decode(key, data) handles the members sphear-gen writes (.exr masks, .json annotation, .png/.jpg
image) and returns None for any other, as webdataset's handler protocol asks.
"""

from .dataset import decode_annotation, decode_image, decode_label_png, decode_masks


def _ext(key):
    return key.rsplit(".", 1)[-1].lower()


def decode_exr(key, data):
    """`.exr` member -> dict of mask fields (label, tmpl, depth, ...); None for other keys."""
    if _ext(key) != "exr":
        return None
    return decode_masks(data)


def decode(key, data):
    """Handler for WebDataset(...).decode(): .exr -> mask dict, .json -> annotation fields with
    arrays, .png/.jpg -> HxWx3 uint8 (.label.png -> HxW ids); None for other members."""
    ext = _ext(key)
    if ext == "exr":
        return decode_masks(data)
    if ext == "json":
        return decode_annotation(data)
    if ext in ("png", "jpg", "jpeg"):
        if key.lower().endswith(("label.png", "labels.png")):
            return decode_label_png(data)
        return decode_image(data)
    return None


def to_sample(raw):
    """A raw webdataset sample ({"__key__", "png", "exr", "json", ...} as bytes) -> the dict
    sphear_data.open gives for it."""
    s = {}
    for key, data in raw.items():
        if key.startswith("__"):
            continue
        if isinstance(data, (bytes, bytearray, memoryview)):
            v = decode(key, bytes(data))
        else:
            v = data
        if _ext(key) == "json" and isinstance(v, dict):
            s.update(v)
        elif _ext(key) == "exr" and isinstance(v, dict):
            s.update(v)
        elif key.lower().endswith(("label.png", "labels.png")):
            s["label"] = v
        elif _ext(key) in ("png", "jpg", "jpeg"):
            s["image"] = v
    return s
