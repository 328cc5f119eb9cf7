"""labels.json, label PNGs, splits and hflip on real datasets."""

import glob
import json
import os

import numpy as np
import pytest
from PIL import Image

import sphear_data
from sphear_data import exr
from conftest import N


def _side(name):
    return "left" if name.endswith("_left") else "right" if name.endswith("_right") else None


def test_label_table(files_dir):
    L = sphear_data.open(files_dir).labels
    assert L.names[0] == "background" and "iris_left" in L.names
    assert L.colors is not None and L.colors.shape == (len(L.names), 3)
    assert len({tuple(c) for c in L.colors}) == len(L.names), "two labels share a colour"
    assert L.ignore_id is not None and L.ignore_id >= len(L.names)
    for i, j in enumerate(L.flip_segmentation):  # left/right swapped by name, the rest kept
        a, b = L.names[i], L.names[j]
        if _side(a):
            assert _side(b) != _side(a) and b.rsplit("_", 1)[0] == a.rsplit("_", 1)[0], (a, b)
        else:
            assert i == j, (a, b)
    for p in (L.flip_478, L.flip_68, L.flip_segmentation):
        assert np.array_equal(p[p], np.arange(len(p))), "a flip permutation is not an involution"
    assert L.flip_478[33] == 263 and L.flip_478[133] == 362 and L.flip_478[468] == 473
    assert L.flip_478[1] == 1 and L.flip_478[4] == 4  # nose tip on the midline
    assert np.array_equal(L.ibug68[L.flip_68], L.flip_478[L.ibug68]), "flip_68 disagrees with flip_478"
    for g in ("eye", "brow", "iris"):
        assert np.array_equal(np.sort(L.flip_478[L.groups[g + "_left"]]), np.sort(L.groups[g + "_right"]))


def test_landmarks_68_blend(any_dir):
    # every 68-point is its labels.json blend of two of the 478, in 3D, projected with K
    ds = sphear_data.open(any_dir)
    L = ds.labels
    assert L.jaw_68 == "300w" and L.ibug68_blend.shape == (68, 3)
    a, b, w = L.ibug68_blend[:, 0].astype(int), L.ibug68_blend[:, 1].astype(int), L.ibug68_blend[:, 2:]
    assert np.array_equal(a[17:], L.ibug68[17:]) and np.all(w[17:] == 0)
    for s in ds:
        assert s["jaw_68"] == "300w"
        X = (1 - w) * s["landmarks_3d"][a] + w * s["landmarks_3d"][b]
        x = X @ s["camera"]["K"].T
        uv = x[:, :2] / x[:, 2:]
        assert np.abs(uv - s["landmarks_68"]).max() < 0.05


def test_face_mask(any_dir):
    ds = sphear_data.open(any_dir)
    names = ds.labels.names
    not_face = [names.index(n) for n in ("background", "neck", "scalp", "hair")]
    for s in ds:
        m = s["face_mask"]
        assert m.dtype == bool and m.shape == (64, 64) and m.sum() == s["face_mask_area"]
        assert np.array_equal(m, ~np.isin(s["label"], not_face))
        f = sphear_data.hflip(s, ds.labels)
        assert np.array_equal(f["face_mask"], m[:, ::-1])


def test_label_png_equals_exr(any_dir):
    ds = sphear_data.open(any_dir)
    for s in ds:
        # the sample's label comes from the PNG when there is one; the EXR channel must agree
        assert "label" in s
        m = sphear_data.open(any_dir, fields=("tmpl",))
        rec = m.records[s["index"]]
        data = m._members(rec)["masks"][0]()  # the EXR bytes, as stored
        assert np.array_equal(exr.read_exr(data, channels=["label"])["label"], s["label"])
    if not os.path.isdir(os.path.join(any_dir, "shards")):
        for p in sorted(glob.glob(os.path.join(any_dir, "labels", "*.png"))):
            with Image.open(p) as im:
                assert im.mode == "L"


def test_engine_splits(any_dir):
    ds = sphear_data.open(any_dir)
    parts = {k: sphear_data.open(any_dir, split=k).ids for k in ("train", "val", "test")}
    allids = sum(parts.values(), [])
    assert sorted(allids) == ds.ids, "splits do not partition the dataset"
    assert parts["train"] and parts["val"], "the fixture recipe must give non-empty train and val"
    meta = os.path.join(any_dir, "metadata.jsonl")
    if os.path.exists(meta):
        with open(meta) as f:
            for line in f:
                m = json.loads(line)
                assert m["id"] in parts[m["split"]]
    s = sphear_data.open(any_dir, split="val", fields=("landmarks_2d",))[0]
    assert s["id"] == parts["val"][0]


def _same(a, b):
    if isinstance(a, dict):
        return isinstance(b, dict) and set(a) == set(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, (np.ndarray, list)) and not isinstance(a, str):
        a, b = np.asarray(a), np.asarray(b)
        if a.dtype.kind == "f":  # w - (w - x) is x up to float32 rounding
            return a.shape == b.shape and a.dtype == b.dtype and np.allclose(a, b, rtol=0, atol=1e-5)
        return a.dtype == b.dtype and np.array_equal(a, b)
    return a == b


def test_hflip_twice_is_identity(any_dir):
    ds = sphear_data.open(any_dir)
    for s in ds:
        f = sphear_data.hflip(s, ds.labels)
        assert f["flipped"] is True
        assert not np.array_equal(f["image"], s["image"])
        g = sphear_data.hflip(f, ds.labels)
        for k in s:
            assert _same(s[k], g[k]), (s["id"], k)
        assert np.allclose(s["camera"]["K"], g["camera"]["K"])


def test_hflip_geometry(files_dir):
    ds = sphear_data.open(files_dir)
    L = ds.labels
    W = 64
    for s in ds:
        f = sphear_data.hflip(s, L)
        # the flipped set is the original mirrored about the image centre, renumbered:
        # the flipped eye corner 33 is where the original 263 was, mirrored
        assert np.allclose(f["landmarks_2d"][33], [W - s["landmarks_2d"][263][0], s["landmarks_2d"][263][1]])
        assert np.allclose(f["landmarks_2d"][263], [W - s["landmarks_2d"][33][0], s["landmarks_2d"][33][1]])
        assert f["visibility"][263] == s["visibility"][33]
        # ... which only holds if the flipped camera still projects the flipped 3D points
        X = f["landmarks_3d"].astype(np.float64) @ f["camera"]["K"].T
        front = X[:, 2] > 0
        assert np.abs(X[front, :2] / X[front, 2:] - f["landmarks_2d"][front]).max() < 0.05
        # and if flip_478 is the face's mirror symmetry: in the head's frame, point flip[i] is
        # point i mirrored in x (within the identity's and expression's asymmetry)
        for t in (s, f):
            R, o = t["head_pose"]["R"], t["head_pose"]["t"]
            Xh = (t["landmarks_3d"].astype(np.float64) - o) @ R
            e = np.linalg.norm(Xh[L.flip_478] * [-1, 1, 1] - Xh, axis=1)
            assert np.median(e) < 0.003 and np.percentile(e, 95) < 0.008, "flip_478 is no mirror symmetry"
        assert f["head_pose"]["yaw_deg"] == -s["head_pose"]["yaw_deg"]
        # masks: the left/right labels swapped, so a visible right-eye landmark still lies on a
        # right-side label (or a sideless one like eyelashes) in the flipped label map
        for t in (s, f):
            for side in ("left", "right"):
                idx = L.groups["eye_" + side].tolist() + L.groups["iris_" + side].tolist()
                idx = [i for i in idx if t["visibility"][i] == 0]
                px = np.clip(np.floor(t["landmarks_2d"][idx]).astype(int), 0, W - 1)
                names = [L.names[t["label"][y, x]] for x, y in px]
                wrong = [n for n in names if _side(n) not in (None, side)]
                assert not wrong, (t["id"], t.get("flipped"), side, wrong)
        assert np.array_equal(f["label"], L.flip_segmentation[s["label"][:, ::-1]])
        assert np.allclose(f["tmpl"][..., 0], -s["tmpl"][:, ::-1, 0])
        assert f["gaze"]["left"]["origin"][0] == -s["gaze"]["right"]["origin"][0]


def test_hflip_needs_flip_table(files_dir, tmp_path):
    t = json.load(open(os.path.join(files_dir, "labels.json")))
    del t["flip_478"]
    L = sphear_data.Labels(t, "old/labels.json")
    s = sphear_data.open(files_dir)[0]
    with pytest.raises(ValueError, match="old/labels.json has no flip_478"):
        sphear_data.hflip(s, L)
    m = sphear_data.hflip({k: s[k] for k in ("image", "label", "tmpl")}, L)  # masks only: fine
    assert m["label"].shape == (64, 64)
