"""Fixtures: tiny datasets made by the real sphear-gen binary, once per test session.

SPHEAR_BIN and SPHEAR_MODEL come from ctest (tests/CMakeLists.txt); run by hand, they default to
build/sphear-gen and build/assets/sphear-head.safetensors of the checkout. A missing binary or
model is a failure, not a skip.
"""

import os
import subprocess
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "python"))

N = 6
# one recipe for both layouts: sample i depends on (seed, i) alone, so they hold the same samples
TINY = ["recipes/quickstart.toml", "-n", str(N), "--set", "image.width=64", "--set",
        "image.height=64", "--set", "image.spp=2", "--set", "outputs.depth=true", "--set",
        "outputs.normals=true", "--set", "outputs.landmarks_68=true", "--set",
        "outputs.mask_behind_hair=true", "--set", "outputs.label_png=true", "--set",
        "dataset.split_val=0.34", "--set", "dataset.split_test=0.17", "--set",
        "outputs.jaw_68=300w"]


def _env():
    binary = os.environ.get("SPHEAR_BIN", os.path.join(ROOT, "build", "sphear-gen"))
    model = os.environ.get("SPHEAR_MODEL", os.path.join(ROOT, "build", "assets", "sphear-head.safetensors"))
    for what, p in (("sphear-gen binary (SPHEAR_BIN)", binary), ("head model (SPHEAR_MODEL)", model)):
        if not os.path.exists(p):
            pytest.fail("%s not found at %s: build it first (see README)" % (what, p), pytrace=False)
    env = dict(os.environ, SPHEAR_MODEL=model)
    return binary, env


def generate(out, *extra):
    binary, env = _env()
    r = subprocess.run([binary] + TINY + ["-o", str(out)] + list(extra), cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=1800)
    if r.returncode != 0:
        pytest.fail("sphear-gen failed (exit %d):\n%s" % (r.returncode, r.stderr), pytrace=False)
    return str(out)


@pytest.fixture(scope="session")
def files_dir(tmp_path_factory):
    return generate(tmp_path_factory.mktemp("files") / "ds", "--set", "outputs.coco=true")


@pytest.fixture(scope="session")
def wds_dir(tmp_path_factory):
    return generate(tmp_path_factory.mktemp("wds") / "ds", "--set", "dataset.layout=webdataset",
                    "--set", "dataset.shard_size=4")


@pytest.fixture(scope="session", params=["files", "webdataset"])
def any_dir(request, files_dir, wds_dir):
    return files_dir if request.param == "files" else wds_dir
