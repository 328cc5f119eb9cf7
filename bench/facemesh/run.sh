#!/usr/bin/env bash
# bench/facemesh/run.sh DATASET_DIR [bench.js options]: FaceMesh vs our landmarks_2d (NME table).
# Installs the FaceMesh web solution this bench runs into bench/facemesh/node_modules once
# (npm, pinned in bench/facemesh/package.json), then runs bench.js in headless Chromium.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ $# -lt 1 ]; then echo "usage: bash bench/facemesh/run.sh DATASET_DIR [--out DIR] [--worst K] [--json FILE] [--images DIR]" >&2; exit 2; fi
if [ ! -f "$here/node_modules/@mediapipe/face_mesh/face_mesh.js" ]; then
  (cd "$here" && npm install --no-audit --no-fund --no-package-lock >&2)
fi
FM_PACKAGE_DIR="$here/node_modules/@mediapipe/face_mesh" exec node "$here/bench.js" "$@"
