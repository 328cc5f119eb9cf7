#!/usr/bin/env bash
# tools/landmark-triangulate.sh [WORKDIR] [-- triangulate.py options]: remakes
# model/head/landmarks_triangulated.json (SPHEAR supplementary, "Landmark triangulation").
#  1. builds a model file from the registration alone (SPHEAR_LANDMARKS=registration) and renders
#     tools/landmark-triangulate/views.toml with it (the template head, 40 known cameras);
#  2. runs FaceMesh on every view (bench/facemesh/run.sh: headless Chromium, 1.5 px pre-blur);
#  3. fits every landmark to the surface point that best explains the detections of views
#     0..23 (tools/landmark-triangulate/triangulate.py), reports NME on views 24..39 (held out),
#     and writes the table. Needs: build-dev/sphear-gen, node, chromium, /usr/bin/python3 + numpy.
# The prior is the registration: a model built with SPHEAR_LANDMARKS=registration (made here
# into WORKDIR), so a remade table never drifts from table to table. See docs/model.md.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="${1:-$root/out/landmark-views}"
shift || true
[ "${1:-}" = "--" ] && shift
bin="${SPHEAR_BIN:-$root/build-dev/sphear-gen}"
model="$work/registration.safetensors"
mkdir -p "$work"
[ -f "$model" ] || SPHEAR_LANDMARKS=registration "$bin" model build -o "$model"
"$bin" "$root/tools/landmark-triangulate/views.toml" -o "$work" --model "$model"
bash "$root/bench/facemesh/run.sh" "$work" --out "$work/facemesh" --json "$work/facemesh.json"
/usr/bin/python3 "$root/tools/landmark-triangulate/triangulate.py" "$model" "$work" "$work/facemesh.json" \
    "$root/model/head/landmarks_triangulated.json" "$@"
