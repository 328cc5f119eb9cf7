#!/usr/bin/env bash
# The README's first command: installs what is missing, builds sphear-gen, builds the head
# model file from ICT-FaceKit + FaceMesh, and renders the quickstart dataset into
# out/quickstart/. Run from anywhere; everything lands inside the checkout.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
ninja -C build sphear-gen
mkdir -p assets
if [ ! -f assets/sphear-head.safetensors ]; then
  # ICT-FaceKit sources: ../shared/ict-facekit or $ICT_FACEKIT_DIR if present, else a verified download
  if [ -z "${ICT_FACEKIT_DIR:-}" ] && [ ! -d ../shared/ict-facekit ]; then
    bash tools/fetch-ict.sh assets/ict-facekit
  fi
  ./build/sphear-gen model build -o assets/sphear-head.safetensors
fi
./build/sphear-gen recipes/quickstart.toml -o out/quickstart
echo "setup: dataset written to out/quickstart/ (images/, annotations/, masks/, README.md: its card, view/index.html: open it in a browser)"
