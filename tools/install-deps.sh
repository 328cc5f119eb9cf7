#!/usr/bin/env bash
# Installs what sphear-gen needs on Debian 12, only what is missing: the Debian packages
# (compilers, Embree, OpenImageIO, OpenEXR, OpenColorIO, zlib, cJSON, clang for the fuzzer,
# Blender's CC0 studio HDRIs, chromium for the viewer's browser test, Python's numpy, Pillow,
# OpenImageIO binding, torch and pytest for the reader)
# and the npm packages of package.json (FaceMesh geometry, playwright-core).
# Safe to run again: it does nothing when everything is present.
set -euo pipefail
cd "$(dirname "$0")/.."

pkgs=(build-essential cmake ninja-build pkg-config git curl
      libembree-dev libopenimageio-dev libopenexr-dev libopencolorio-dev
      zlib1g-dev libcjson-dev clang libclang-rt-14-dev blender-data
      strace     # the durability test traces fsync and rename
      slurm-wlm munge  # tests/cluster: a single-node Slurm (slurmctld, slurmd, munged)
      chromium   # the HTML viewer's browser test (tests/viewer), driven by playwright-core
      # the Python reader (python/) and its tests
      python3-numpy python3-pil python3-openimageio python3-torch python3-pytest)
command -v npm >/dev/null 2>&1 || pkgs+=(nodejs npm)

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

if [ ! -f node_modules/@mediapipe/face_mesh/face_mesh_solution_packed_assets.data ] ||
   [ ! -f node_modules/playwright-core/package.json ]; then
  echo "install-deps: npm ci (FaceMesh geometry, playwright-core)"
  npm ci --no-audit --no-fund --loglevel=error
fi
