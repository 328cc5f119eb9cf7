"""The dataset's label table (labels.json) and horizontal flips that keep every label right.

Left and right are the subject's own, so a mirrored image shows a face whose left eye is where
the right one was: landmarks are renumbered by the flip permutations sphear-gen writes into
labels.json (index i of the flipped set is point flip[i] of the original) and left/right
segmentation ids are swapped.
"""

import json
import os

import numpy as np

_MIRROR = np.diag([-1.0, 1.0, 1.0])  # camera (and world) x -> -x


class Labels:
    """labels.json of one dataset.

    names        list of segmentation names, indexed by id ("background", "skin", ...)
    colors       (N, 3) uint8 display colours, or None when labels.json has none
    ignore_id    the id reserved for "ignore" in losses (never written by sphear-gen), or None
    visibility   dict code -> meaning
    groups       dict name -> int array of FaceMesh indices ("eye_left", ...)
    ibug68       (68,) FaceMesh index of each iBUG-68 point (the facemesh jaw)
    jaw_68       the dataset's 68-point jaw convention ("facemesh" or "300w")
    ibug68_blend (68, 3) [a, b, w]: point k is (1 - w) L[a] + w L[b] of the 478 (3D), or None
    flip_478, flip_68, flip_segmentation   permutations (int arrays) or None when absent
    """

    def __init__(self, table, path="labels.json"):
        self.path = path
        self.raw = table
        seg = table.get("segmentation")
        if not isinstance(seg, dict) or not seg:
            raise ValueError("%s: no segmentation table" % path)
        n = max(int(k) for k in seg) + 1
        self.names = [None] * n
        colors = None
        for k, v in seg.items():
            if isinstance(v, dict):  # {"name": ..., "color": [r, g, b]}
                self.names[int(k)] = v.get("name")
                if "color" in v:
                    if colors is None:
                        colors = np.zeros((n, 3), np.uint8)
                    colors[int(k)] = v["color"]
            else:
                self.names[int(k)] = v
        c = table.get("colours", table.get("colors"))
        if colors is None and isinstance(c, (list, dict)):
            items = c.items() if isinstance(c, dict) else enumerate(c)
            colors = np.zeros((n, 3), np.uint8)
            for k, v in items:
                if int(k) < n:
                    colors[int(k)] = v
        self.colors = colors
        self.ignore_id = table.get("ignore_id")
        self.visibility = {int(k): v for k, v in table.get("visibility", {}).items()}
        self.groups = {k: np.asarray(v, np.int64) for k, v in table.get("landmark_groups", {}).items()}
        self.jaw_68 = table.get("jaw_68", "facemesh")
        bl = table.get("ibug68_blend")  # point k = (1 - w) L[a] + w L[b], in camera space
        self.ibug68_blend = None if bl is None else np.asarray(bl, np.float64)
        ib = table.get("ibug68_from_facemesh")
        self.ibug68 = None if ib is None else np.asarray(ib, np.int64)
        self.flip_478 = self._perm(table, "flip_478", 478)
        self.flip_68 = self._perm(table, "flip_68", 68)
        if self.flip_68 is None and self.flip_478 is not None and self.ibug68 is not None:
            self.flip_68 = self._derive_flip68()
        self.flip_segmentation = self._perm(table, "flip_segmentation", n)
        if self.flip_segmentation is None:
            self.flip_segmentation = self._derive_flip_seg()

    def _perm(self, table, key, n):
        v = table.get(key)
        if v is None:
            return None
        p = np.asarray(v, np.int64)
        if p.shape != (n,) or not np.array_equal(np.sort(p), np.arange(n)):
            raise ValueError("%s: %s is not a permutation of %d indices" % (self.path, key, n))
        return p

    def _derive_flip68(self):
        where = {int(f): k for k, f in enumerate(self.ibug68)}
        out = [where.get(int(self.flip_478[f])) for f in self.ibug68]
        return None if None in out else np.asarray(out, np.int64)

    def _derive_flip_seg(self):
        # older sets: swap "x_left" and "x_right" by name
        idx = {n: i for i, n in enumerate(self.names)}
        out = np.arange(len(self.names))
        for i, n in enumerate(self.names):
            if n and n.endswith("_left") and n[:-5] + "_right" in idx:
                j = idx[n[:-5] + "_right"]
                out[i], out[j] = j, i
        return out

    def id(self, name):
        """The segmentation id of a name (ValueError if there is none)."""
        try:
            return self.names.index(name)
        except ValueError:
            raise ValueError("%s: no label named %r" % (self.path, name)) from None

    def __len__(self):
        return len(self.names)

    def __repr__(self):
        return "Labels(%d segmentation ids, flips: %s)" % (
            len(self.names), "yes" if self.flip_478 is not None else "no flip_478")


def load_labels(path):
    """Labels from a dataset folder or a labels.json path."""
    if os.path.isdir(path):
        path = os.path.join(path, "labels.json")
    with open(path, "r", encoding="utf-8") as f:
        try:
            table = json.load(f)
        except json.JSONDecodeError as e:
            raise ValueError("%s: %s" % (path, e)) from None
    return Labels(table, path)


def _flip_pose(R, t):
    R = np.asarray(R, np.float64)
    return _MIRROR @ R @ _MIRROR, _MIRROR @ np.asarray(t, np.float64)


def hflip(sample, labels):
    """The sample mirrored left-right: a new dict, the input is not changed.

    Images and masks are mirrored; landmarks_2d x -> width - x and landmarks_3d x -> -x, both
    renumbered by flip_478 (landmarks_68 by flip_68) with their visibility; segmentation ids
    swap left/right; tmpl X and normal X change sign (the template point of the mirrored face);
    camera (cx -> width - cx, R -> M R M, t -> M t with M = diag(-1, 1, 1)), head_pose (yaw and
    roll change sign), gaze (left and right swap), face_box follow. "params" still describe the
    original render; "flipped" says how many times the sample was flipped (mod 2).
    """
    s = dict(sample)
    w = _width(sample)
    for k in ("image", "label", "tmpl", "depth", "normals", "alpha", "albedo",
              "behind_hair_label", "behind_hair_tmpl", "face_mask"):
        if k in s and s[k] is not None:
            s[k] = np.ascontiguousarray(np.asarray(s[k])[:, ::-1])
    for k in ("label", "behind_hair_label"):
        if k in s and s[k] is not None:
            lab = s[k]
            lut = np.arange(max(len(labels.flip_segmentation), int(lab.max(initial=0)) + 1))
            lut[:len(labels.flip_segmentation)] = labels.flip_segmentation  # others (ignore) stay
            s[k] = lut[lab].astype(lab.dtype)
    for k in ("tmpl", "behind_hair_tmpl", "normals"):
        if k in s and s[k] is not None:
            a = s[k].copy()
            a[..., 0] = -a[..., 0]
            s[k] = a
    if any(k in s for k in ("landmarks_2d", "landmarks_3d", "visibility")):
        if labels.flip_478 is None:
            raise ValueError("%s has no flip_478: this dataset's landmarks cannot be flipped"
                             % labels.path)
        p = labels.flip_478
        if "landmarks_2d" in s:
            a = np.asarray(s["landmarks_2d"])[p].copy()
            a[:, 0] = w - a[:, 0]
            s["landmarks_2d"] = a
        if "landmarks_3d" in s:
            a = np.asarray(s["landmarks_3d"])[p].copy()
            a[:, 0] = -a[:, 0]
            s["landmarks_3d"] = a
        if "visibility" in s:
            s["visibility"] = np.asarray(s["visibility"])[p].copy()
    if "landmarks_68" in s or "visibility_68" in s:
        if labels.flip_68 is None:
            raise ValueError("%s has no flip_68" % labels.path)
        p = labels.flip_68
        if "landmarks_68" in s:
            a = np.asarray(s["landmarks_68"])[p].copy()
            a[:, 0] = w - a[:, 0]
            s["landmarks_68"] = a
        if "visibility_68" in s:
            s["visibility_68"] = np.asarray(s["visibility_68"])[p].copy()
    if "face_box" in s:
        x0, y0, x1, y1 = np.asarray(s["face_box"], np.float64)
        s["face_box"] = np.array([w - x1, y0, w - x0, y1], np.asarray(s["face_box"]).dtype)
    if isinstance(s.get("camera"), dict):
        c = dict(s["camera"])
        K = np.array(c["K"], np.float64)
        K[0, 2] = w - K[0, 2]
        c["K"] = K
        c["R"], c["t"] = _flip_pose(c["R"], c["t"])
        if "position_world" in c:
            c["position_world"] = _MIRROR @ np.asarray(c["position_world"], np.float64)
        s["camera"] = c
    if isinstance(s.get("head_pose"), dict):
        h = dict(s["head_pose"])
        h["R"], h["t"] = _flip_pose(h["R"], h["t"])
        for k in ("yaw_deg", "roll_deg"):
            if k in h:
                h[k] = -h[k]
        s["head_pose"] = h
    if isinstance(s.get("gaze"), dict):
        g = {}
        for side, other in (("left", "right"), ("right", "left")):
            if other in s["gaze"]:
                e = dict(s["gaze"][other])
                for k in ("origin", "direction"):
                    if k in e:
                        e[k] = _MIRROR @ np.asarray(e[k], np.float64)
                if "yaw_deg" in e:
                    e["yaw_deg"] = -e["yaw_deg"]
                g[side] = e
        s["gaze"] = g
    s["flipped"] = not sample.get("flipped", False)
    return s


def _width(sample):
    for k in ("image", "label", "tmpl", "depth", "alpha"):
        if sample.get(k) is not None:
            return np.asarray(sample[k]).shape[1]
    if "width" in sample:
        return sample["width"]
    if isinstance(sample.get("camera"), dict) and "width" in sample["camera"]:
        return sample["camera"]["width"]
    raise ValueError("hflip: the sample has no image, mask or width to flip about")
