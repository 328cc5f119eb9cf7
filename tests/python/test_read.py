"""sphear_data.open on real datasets of both layouts: what it returns is what the files say."""

import glob
import io
import json
import os
import shutil
import tarfile

import numpy as np
import pytest
from PIL import Image

import sphear_data
from sphear_data import exr
from conftest import N


def project(K, X):
    x = X @ np.asarray(K, np.float64).T
    return x[:, :2] / x[:, 2:3]


def test_modules_present():
    # the environment the ctest test promises: a missing module fails here, never skips
    import OpenImageIO  # noqa: F401  (python3-openimageio: the reference EXR reader below)
    import torch  # noqa: F401
    import PIL  # noqa: F401
    assert np.__version__


def test_sequence(any_dir):
    ds = sphear_data.open(any_dir)
    assert len(ds) == N
    assert ds.ids == ["%06d" % i for i in range(N)]
    assert [s["index"] for s in ds] == list(range(N))
    assert ds[-1]["id"] == ds[N - 1]["id"]
    assert [s["id"] for s in ds[1:3]] == ["000001", "000002"]
    with pytest.raises(IndexError):
        ds[N]
    assert ds.layout == ("webdataset" if os.path.isdir(os.path.join(any_dir, "shards")) else "files")


def test_image_is_the_png(files_dir):
    ds = sphear_data.open(files_dir)
    for s in ds:
        with Image.open(os.path.join(files_dir, "images", s["id"] + ".png")) as im:
            ref = np.asarray(im.convert("RGB"))
        assert s["image"].dtype == np.uint8 and s["image"].shape == (64, 64, 3)
        assert np.array_equal(s["image"], ref)


def test_annotation_fields(any_dir):
    for s in sphear_data.open(any_dir):
        assert s["landmarks_2d"].shape == (478, 2) and s["landmarks_2d"].dtype == np.float32
        assert s["landmarks_3d"].shape == (478, 3)
        assert s["visibility"].shape == (478,) and s["visibility"].dtype == np.uint8
        assert s["landmarks_68"].shape == (68, 2) and s["visibility_68"].shape == (68,)
        cam = s["camera"]
        assert cam["K"].shape == (3, 3) and cam["R"].shape == (3, 3) and cam["t"].shape == (3,)
        assert np.allclose(cam["R"] @ cam["R"].T, np.eye(3), atol=1e-5)
        assert s["head_pose"]["R"].shape == (3, 3)
        assert set(s["gaze"]) == {"left", "right"}
        assert isinstance(s["params"], dict) and "head.identity" in s["params"]


def test_landmarks_project(any_dir):
    for s in sphear_data.open(any_dir):
        X = s["landmarks_3d"].astype(np.float64)
        front = X[:, 2] > 0
        uv = project(s["camera"]["K"], X[front])
        err = np.abs(uv - s["landmarks_2d"][front]).max()
        assert err < 0.05, "sample %s: landmarks_2d differ from K @ landmarks_3d by %.3f px" % (s["id"], err)


def test_visibility_codes(any_dir):
    for s in sphear_data.open(any_dir):
        v, uv = s["visibility"], s["landmarks_2d"]
        assert set(np.unique(v)) <= {0, 1, 2, 3}
        inside = (uv[:, 0] >= 0) & (uv[:, 0] <= 64) & (uv[:, 1] >= 0) & (uv[:, 1] <= 64)
        assert inside[v != 3].all(), "a point coded visible or occluded lies outside the image"
        assert (v == 0).sum() > 100, "a face with almost no visible landmark"
        assert set(np.unique(s["visibility_68"])) <= {0, 1, 2, 3}


def test_masks(any_dir):
    ds = sphear_data.open(any_dir)
    names = ds.labels.names
    for s in ds:
        lab = s["label"]
        assert lab.shape == (64, 64) and lab.dtype == np.int64
        assert lab.min() >= 0 and lab.max() < len(names)
        assert names[0] == "background" and (lab == 0).any() and (lab != 0).any()
        bg = lab == 0
        assert s["tmpl"].shape == (64, 64, 3) and s["tmpl"].dtype == np.float32
        assert np.all(s["tmpl"][bg] == 0), "tmpl is not 0 on background"
        assert np.abs(s["tmpl"][~bg]).max() < 0.5, "template coordinates beyond a head's size (m)"
        assert np.all(s["depth"][bg] == 0) and np.all(s["depth"][~bg] > 0)
        assert s["normals"].shape == (64, 64, 3)
        n = np.linalg.norm(s["normals"][s["alpha"] > 0.99], axis=-1)
        assert np.median(n) == pytest.approx(1, abs=0.05)
        assert 0 <= s["alpha"].min() and s["alpha"].max() <= 1
        # coverage comes from the samples, the label from the pixel centre: they agree mostly
        # background pixels at 64x64 include the partly covered fringe of frizzy hair
        assert s["alpha"][~bg].mean() > 0.8 and s["alpha"][bg].mean() < 0.3
        bh = s["behind_hair_label"]
        assert bh.shape == (64, 64) and bh.max() < len(names)
        strands = {names.index(n) for n in names if n == "hair" or n.startswith("eyebrow_hair")}
        assert not strands & set(np.unique(bh).tolist()), "behind_hair_label shows strands"
        assert np.all(s["behind_hair_tmpl"][bh == 0] == 0)


def test_depth_matches_landmarks(files_dir):
    # a visible landmark's z equals the depth mask at its pixel (within the surface's slope)
    for s in sphear_data.open(files_dir):
        vis = np.flatnonzero(s["visibility"][:468] == 0)
        px = np.floor(s["landmarks_2d"][vis]).astype(int)
        d = s["depth"][px[:, 1], px[:, 0]]
        z = s["landmarks_3d"][vis, 2]
        ok = d > 0
        assert ok.mean() > 0.9
        assert np.median(np.abs(d[ok] - z[ok])) < 0.005, "depth and landmarks_3d disagree (m)"


def test_exr_reader_equals_openimageio(files_dir):
    paths = sorted(glob.glob(os.path.join(files_dir, "masks", "*.exr")))
    assert len(paths) == N
    for p in paths:
        a = exr.read_exr(p, backend="native")
        b = exr.read_exr(p, backend="oiio")
        assert set(a) == set(b) and {"label", "tmpl.X", "A"} <= set(a)
        for k in a:
            assert np.array_equal(a[k].astype(np.float64), b[k].astype(np.float64)), (p, k)
        with open(p, "rb") as f:
            c = exr.read_exr(f.read(), channels=["label"])
        assert list(c) == ["label"] and np.array_equal(c["label"], a["label"])


def test_exr_errors_name_the_file(files_dir, tmp_path):
    src = sorted(glob.glob(os.path.join(files_dir, "masks", "*.exr")))[0]
    data = open(src, "rb").read()
    for name, bad in (("truncated", data[: len(data) // 2]), ("header", data[:40]),
                      ("notexr", b"PNG" + data[3:])):
        p = tmp_path / (name + ".exr")
        p.write_bytes(bad)
        with pytest.raises(exr.ExrError, match=name):
            exr.read_exr(str(p), backend="native")
    # a flipped byte inside a compressed block is found (zlib), not returned as garbage
    flipped = bytearray(data)
    flipped[-200] ^= 0xFF
    with pytest.raises(exr.ExrError):
        exr.read_exr(bytes(flipped), backend="native")


def test_fields_select(any_dir, monkeypatch):
    calls = []
    real = exr.read_exr
    monkeypatch.setattr(sphear_data.dataset, "read_exr", lambda *a, **k: calls.append(1) or real(*a, **k))
    s = sphear_data.open(any_dir, fields=("image", "landmarks_2d"))[0]
    assert set(s) == {"id", "index", "image", "landmarks_2d"}
    assert calls == [], "an EXR was decoded although no mask field was asked for"
    s = sphear_data.open(any_dir, fields=("label",))[0]
    assert set(s) == {"id", "index", "label"} and calls == [], "label comes from the label PNG"
    s = sphear_data.open(any_dir, fields=("label", "tmpl"))[0]
    assert set(s) == {"id", "index", "label", "tmpl"} and calls == [1]
    with pytest.raises(ValueError, match="landmark_2d"):
        sphear_data.open(any_dir, fields=("landmark_2d",))


def _comparable(v):
    if isinstance(v, dict):
        return {k: _comparable(x) for k, x in v.items()}
    if isinstance(v, np.ndarray):
        return ("array", v.dtype.str, v.shape, v.tobytes())
    return v


def test_webdataset_equals_files(files_dir, wds_dir):
    a, b = sphear_data.open(files_dir), sphear_data.open(wds_dir)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert set(x) == set(y)
        for k in x:
            assert _comparable(x[k]) == _comparable(y[k]), (x["id"], k)


def test_webdataset_decoder(wds_dir, files_dir):
    # what a `webdataset` pipeline sees: members grouped by key, decoded by our handler
    from sphear_data import wds
    ref = sphear_data.open(files_dir)
    got = {}
    for shard in sorted(glob.glob(os.path.join(wds_dir, "shards", "*.tar"))):
        with tarfile.open(shard) as t:
            for m in t:
                key, ext = m.name.split(".", 1)
                got.setdefault(key, {"__key__": key})[ext] = t.extractfile(m).read()
    assert sorted(got) == ref.ids
    for k, raw in got.items():
        r = ref[int(k)]
        assert wds.decode("x.txt", b"") is None
        # the masks member is NNNNNN.masks.exr (so an EXR image, NNNNNN.exr, never clashes)
        masks = wds.decode_exr("masks.exr", raw["masks.exr"])
        assert np.array_equal(masks["label"], r["label"])
        s = wds.to_sample(raw)
        for f in ("image", "landmarks_2d", "visibility", "label", "tmpl", "depth"):
            assert np.array_equal(s[f], r[f]), (k, f)


def test_records_manifest_fallback(files_dir, tmp_path):
    d = tmp_path / "ds"
    shutil.copytree(files_dir, d)
    shutil.rmtree(d / "records")
    ds = sphear_data.open(str(d))
    assert ds.ids == ["%06d" % i for i in range(N)]
    os.unlink(d / "manifest.jsonl")
    with pytest.raises(FileNotFoundError, match="records"):
        sphear_data.open(str(d))


def test_verify(files_dir, wds_dir, tmp_path):
    assert sphear_data.open(files_dir, verify=True)[0]["id"] == "000000"
    assert sphear_data.open(files_dir).verify_all() == []
    assert sphear_data.open(wds_dir).verify_all() == []
    d = tmp_path / "files"
    shutil.copytree(files_dir, d)
    p = d / "images" / "000002.png"
    b = bytearray(p.read_bytes())
    b[len(b) // 2] ^= 0x01  # still decodes as some PNG: only the CRC shows it
    p.write_bytes(bytes(b))
    ds = sphear_data.open(str(d), verify=True)
    ds[1]
    with pytest.raises(sphear_data.CorruptSample, match="000002.png"):
        ds[2]
    bad = sphear_data.open(str(d)).verify_all()
    assert len(bad) == 1 and "000002.png" in bad[0]
    w = tmp_path / "wds"
    shutil.copytree(wds_dir, w)
    shard = w / "shards" / "shard-000001.tar"
    with tarfile.open(shard) as t:
        off = t.getmember("000005.json").offset_data
    b = bytearray(shard.read_bytes())
    b[off + 100] = ord(" ") if b[off + 100] != ord(" ") else ord("\t")
    shard.write_bytes(bytes(b))
    with pytest.raises(sphear_data.CorruptSample, match="shard-000001.tar"):
        sphear_data.open(str(w), verify=True)[5]
    bad = sphear_data.open(str(w)).verify_all()
    assert bad and all("000005.json" in x or "shard-000001" in x for x in bad)


def test_split_files(files_dir, tmp_path):
    d = tmp_path / "ds"
    shutil.copytree(files_dir, d)
    os.makedirs(d / "splits", exist_ok=True)
    (d / "splits" / "mine.txt").write_text("000004\n000001\n")
    ds = sphear_data.open(str(d), split="mine")
    assert ds.ids == ["000004", "000001"] and ds[0]["index"] == 4
    with pytest.raises(FileNotFoundError, match="nosuch"):
        sphear_data.open(str(d), split="nosuch")
    (d / "splits" / "bad.txt").write_text("000099\n")
    with pytest.raises(sphear_data.CorruptSample, match="000099"):
        sphear_data.open(str(d), split="bad")


@pytest.mark.parametrize("compression", ["zip", "zips", "none", "piz"])
def test_exr_other_writers_and_old_names(tmp_path, compression):
    # an EXR written by another tool (OpenImageIO), with the older depth channel name
    # "depth.Z"; PIZ is not built in and goes to OpenImageIO
    import OpenImageIO as oiio
    h, w = 37, 29  # not a multiple of ZIP's 16-line blocks
    rng = np.random.default_rng(1)
    a = rng.random((h, w, 5)).astype(np.float32)
    spec = oiio.ImageSpec(w, h, 5, "float")
    spec.channelnames = ("A", "depth.Z", "tmpl.X", "tmpl.Y", "tmpl.Z")
    spec.attribute("compression", compression)
    p = str(tmp_path / "old.exr")
    out = oiio.ImageOutput.create(p)
    assert out.open(p, spec) and out.write_image(a) and out.close()
    m = sphear_data.decode_masks(p)
    assert set(m) == {"alpha", "depth", "tmpl"}
    assert np.array_equal(m["depth"], a[..., 1]) and np.array_equal(m["tmpl"], a[..., 2:])
    if compression == "piz":
        with pytest.raises(exr.ExrError, match="compression"):
            exr.read_exr(p, backend="native")
    else:
        assert np.array_equal(exr.read_exr(p, backend="native")["A"], a[..., 0])


def test_exr_images_both_layouts(tmp_path):
    # image.format = "exr": a linear half RGB image beside the masks EXR (in a webdataset shard
    # sphear-gen currently names both members NNNNNN.exr; the image comes first)
    from conftest import generate
    one = ["-n", "1", "--set", "image.format=exr", "--set", "outputs.label_png=false"]
    f = generate(tmp_path / "f", *one)
    w = generate(tmp_path / "w", *one, "--set", "dataset.layout=webdataset")
    a, b = sphear_data.open(f, verify=True)[0], sphear_data.open(w, verify=True)[0]
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(os.path.join(f, "images", "000000.exr"))
    ref = inp.read_image(0, 0, 0, 3, "float")
    inp.close()
    assert a["image"].dtype == np.float32 and a["image"].shape == (64, 64, 3)
    assert np.array_equal(a["image"], ref)
    for k in ("image", "label", "tmpl", "depth", "landmarks_2d"):
        assert np.array_equal(a[k], b[k]), k
