#!/usr/bin/env bash
# gen.install: `cmake --install BUILD --prefix P` gives a sphear-gen that works with no checkout:
# P/bin/sphear-gen finds its data root P/share/sphear-gen (base/sp_paths.h) from its own
# location, run from a folder outside the checkout with $SPHEAR_ROOT unset. Checks the installed
# layout (recipes, licences and notices, docs, the ICT checksum list and download script, the
# FaceMesh file `model build` reads, the Python reader), `check` of the installed default recipe,
# that the default model path is the installed root's (not the checkout's), and a 1-sample render
# with --model (the fixture's model file) whose image decodes.
#   bash tests/gen/test_install.sh BUILD_DIR     (ctest sets SPHEAR_MODEL; without it: skip 77)
set -uo pipefail
build="${1:?usage: test_install.sh BUILD_DIR}"
model="${SPHEAR_MODEL:-}"
if [ -z "$model" ] || [ ! -f "$model" ]; then
  echo "SKIP: \$SPHEAR_MODEL (the fixture's model file) is not set or missing: run through ctest"
  exit 77
fi
fail=0
check() { if ! eval "$1"; then echo "FAIL: $2" >&2; fail=1; fi; }

work="$(mktemp -d /tmp/sphear-install-XXXXXX)"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
if ! cmake --install "$build" --prefix "$prefix" > "$work/install.log" 2>&1; then
  cat "$work/install.log" >&2
  echo "FAIL: cmake --install" >&2
  exit 1
fi
share="$prefix/share/sphear-gen"
for f in bin/sphear-gen share/sphear-gen/recipes/default.toml share/sphear-gen/recipes/quickstart.toml \
         share/sphear-gen/LICENSE share/sphear-gen/NOTICE share/sphear-gen/docs/recipes.md \
         share/sphear-gen/model/head/ict-facekit.sha256 share/sphear-gen/tools/fetch-ict.sh \
         share/sphear-gen/python/sphear_data/__init__.py share/sphear-gen/python/pyproject.toml; do
  check "[ -f '$prefix/$f' ]" "not installed: $f"
done
check "[ -x '$prefix/bin/sphear-gen' ] && [ -x '$share/tools/fetch-ict.sh' ]" "installed programs are not executable"
check "grep -q 'USC Institute for Creative Technologies' '$share/NOTICE'" "NOTICE lacks the ICT-FaceKit notice"
fm="node_modules/@mediapipe/face_mesh/face_mesh_solution_packed_assets.data"
if [ -f "${SPHEAR_SOURCE_DIR:-/nonexistent}/$fm" ]; then
  check "cmp -s '$SPHEAR_SOURCE_DIR/$fm' '$share/$fm'" "the FaceMesh file model build reads is not installed"
fi

# run from outside any checkout, with nothing pointing back at it
run="$work/run"
mkdir -p "$run"
cd "$run" || exit 1
gen() { env -u SPHEAR_ROOT -u SPHEAR_MODEL -u SPHEAR_SOURCE_DIR -u SPHEAR_BIN "$prefix/bin/sphear-gen" "$@"; }
gen check "$share/recipes/default.toml" > check.out 2> check.err
rc=$?
check "[ $rc -eq 0 ]" "check of the installed default recipe exit $rc: $(cat check.err)"
check "grep -q '^\[dataset\]' check.out" "check printed no resolved recipe"
# no --model: the default model file is looked for in the installed root, and its absence is bad input
gen "$share/recipes/quickstart.toml" -n 1 -o nomodel > nomodel.out 2> nomodel.err
rc=$?
check "[ $rc -eq 3 ]" "a run without a model file exit $rc (want 3): $(cat nomodel.err)"
check "grep -qF '$share/assets/sphear-head.safetensors' nomodel.err" \
  "the default model path is not the installed root's: $(cat nomodel.err)"
check "[ ! -e nomodel ]" "a run without a model file made its output folder"
# a 1-sample render with the fixture's model
gen "$share/recipes/quickstart.toml" -n 1 -o ds --model "$model" --set image.width=48 --set image.height=48 \
  --set image.spp=2 --set hair.style=bald > run.out 2> run.err
rc=$?
check "[ $rc -eq 0 ]" "render from the install exit $rc: $(cat run.err)"
check "[ -f ds/images/000000.png ] && [ -f ds/annotations/000000.json ]" "the render wrote no sample"
# the image decodes (the installed binary's own reader: view makes a contact sheet from it)
gen view ds -o sheet.png > view.out 2> view.err
rc=$?
check "[ $rc -eq 0 ] && [ -s sheet.png ]" "view of the installed render's dataset exit $rc: $(cat view.err)"
if command -v python3 >/dev/null && python3 -c "import PIL" 2>/dev/null; then
  check "python3 -c \"from PIL import Image; im = Image.open('ds/images/000000.png'); im.load(); assert im.size == (48, 48), im.size\"" \
    "ds/images/000000.png does not decode as a 48x48 image"
fi
[ $fail -eq 0 ] && echo "install: layout complete; check, default model path, render and decode from $prefix outside the checkout"
exit $fail
