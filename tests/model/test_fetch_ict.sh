#!/usr/bin/env bash
# tools/fetch-ict.sh against a local mirror (file://) made from the ICT sources: verified files
# arrive; a corrupted file is refused, not kept, and the script fails.
set -euo pipefail
src="$1"; work="$2"; ict="${ICT_FACEKIT_DIR:-}"
[ -n "$ict" ] || for d in "$src/../shared/ict-facekit" "$src/assets/ict-facekit"; do [ -d "$d" ] && ict="$d" && break; done
# no sources to make the mirror from: skipped (ctest's SKIP_RETURN_CODE, tests/model/extra.cmake)
[ -d "$ict/FaceXModel" ] || { echo "SKIP: ICT-FaceKit sources not found (\$ICT_FACEKIT_DIR, $src/../shared/ict-facekit, $src/assets/ict-facekit)"; exit 77; }
rm -rf "$work"; mkdir -p "$work/mirror/FaceXModel"
cp "$ict/LICENSE" "$work/mirror/"
zcat "$ict/FaceXModel/jawOpen.obj.gz" > "$work/mirror/FaceXModel/jawOpen.obj"
cp "$ict/FaceXModel/vertex_indices.json" "$work/mirror/FaceXModel/"
files="LICENSE FaceXModel/jawOpen.obj FaceXModel/vertex_indices.json"
ICT_BASE_URL="file://$work/mirror" ICT_FILES="$files" bash "$src/tools/fetch-ict.sh" "$work/good"
cmp "$work/good/FaceXModel/jawOpen.obj" "$work/mirror/FaceXModel/jawOpen.obj"
echo "# corrupted" >> "$work/mirror/FaceXModel/jawOpen.obj"
if ICT_BASE_URL="file://$work/mirror" ICT_FILES="$files" bash "$src/tools/fetch-ict.sh" "$work/bad" 2> "$work/err"; then
  echo "a corrupted file was accepted" >&2; exit 1
fi
grep -q "checksum mismatch" "$work/err" || { echo "no checksum message" >&2; cat "$work/err"; exit 1; }
[ ! -e "$work/bad/FaceXModel/jawOpen.obj" ] || { echo "corrupted file kept" >&2; exit 1; }
ls "$work/bad/FaceXModel" | grep -q tmp && { echo "temporary left behind" >&2; exit 1; }
echo "fetch-ict: verified download and refused corruption"
