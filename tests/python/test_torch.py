"""PyTorch: forked DataLoader workers (guarded by a timeout: a hang fails), collate, the example."""

import os
import shutil
import signal
import subprocess
import sys

import numpy as np
import pytest
import torch

from conftest import N, ROOT
from sphear_data.torch import SphearDataset, collate

PY = os.path.join(ROOT, "python")

LOADER = r"""
import sys, numpy as np, torch
sys.path.insert(0, %(py)r)
import sphear_data
from sphear_data import exr
from sphear_data.torch import SphearDataset, collate
if %(oiio_first)r:
    # the parent reads an EXR through OpenImageIO first, so its pools exist before the fork
    import OpenImageIO as oiio, glob
    p = sorted(glob.glob(%(root)r + "/masks/*.exr"))[0]
    i = oiio.ImageInput.open(p); i.read_image(0, 0, 0, i.spec().nchannels, "float"); i.close()
ds = SphearDataset(%(root)r)
ds[0]  # the parent reads too
n = 0
for b in torch.utils.data.DataLoader(ds, batch_size=2, num_workers=2, collate_fn=collate):
    assert b["image"].shape == (2, 64, 64, 3) and b["image"].dtype == torch.uint8
    assert b["label"].shape == (2, 64, 64) and b["label"].dtype == torch.int64
    assert b["tmpl"].shape == (2, 64, 64, 3) and b["landmarks_2d"].shape == (2, 478, 2)
    assert isinstance(b["camera"], list) and isinstance(b["id"], list)
    n += b["image"].shape[0]
print("samples", n)
"""


def run_loader(root, backend, oiio_first=False, timeout=180):
    env = dict(os.environ, SPHEAR_DATA_EXR=backend)
    code = LOADER % {"py": PY, "root": root, "oiio_first": oiio_first}
    p = subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)  # the loader and its workers
        p.communicate()
        pytest.fail("DataLoader with num_workers=2 hung (backend %s): no batch in %d s" % (backend, timeout))
    assert p.returncode == 0, err
    assert "samples %d" % N in out


@pytest.mark.parametrize("backend", ["auto", "oiio"])
def test_dataloader_workers(any_dir, backend):
    # oiio: OpenImageIO with its pools off (webdataset members through a temporary file)
    run_loader(any_dir, backend)


def test_dataloader_after_parent_used_oiio(files_dir):
    run_loader(files_dir, "oiio", oiio_first=True)


def test_collate_variable_fields():
    a = {"x": np.zeros((2, 3), np.float32), "v": np.zeros(4, np.uint32), "s": "a", "d": {"k": 1},
         "n": 1, "f": 0.5, "r": np.zeros(3)}
    b = {"x": np.ones((2, 3), np.float32), "v": np.ones(4, np.uint32), "s": "b", "d": {"k": 2},
         "n": 2, "f": 1.5, "r": np.zeros(5), "only_b": [1]}
    c = collate([a, b])
    assert c["x"].shape == (2, 2, 3) and c["x"].dtype == torch.float32
    assert c["v"].dtype == torch.int64 and c["v"][1, 0] == 1
    assert c["s"] == ["a", "b"] and c["d"] == [{"k": 1}, {"k": 2}]
    assert c["n"].tolist() == [1, 2] and c["f"].tolist() == [0.5, 1.5]
    assert isinstance(c["r"], list) and [t.shape for t in c["r"]] == [(3,), (5,)]
    assert c["only_b"] == [None, [1]]


def test_torch_dataset_fields_and_transform(any_dir):
    ds = SphearDataset(any_dir, fields=("image", "landmarks_2d"),
                       transform=lambda s: dict(s, seen=True))
    assert len(ds) == N
    s = ds[3]
    assert s["seen"] and s["index"] == 3 and set(s) == {"id", "index", "image", "landmarks_2d", "seen"}


def test_example_one_step(any_dir):
    r = subprocess.run([sys.executable, os.path.join(PY, "examples", "train_landmarks.py"), any_dir,
                        "--steps", "1", "--workers", "2", "--batch", "2"],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "val NME" in r.stdout


def test_pip_install(tmp_path):
    # the package installs offline from the checkout and imports from where it was installed
    target, src = tmp_path / "site", tmp_path / "src"
    shutil.copytree(PY, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    r = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-index", "--no-deps",
                        "--no-build-isolation", "--target", str(target), str(src)],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-c", "import sphear_data, sys; print(sphear_data.__file__); "
                        "assert 'torch' not in sys.modules"],
                       capture_output=True, text=True, cwd=tmp_path, env=dict(os.environ, PYTHONPATH=str(target)))
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(str(target))
