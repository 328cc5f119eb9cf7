#!/usr/bin/env bash
# Downloads the ICT-FaceKit Light files sphear-gen builds its model from (MIT, USC ICT), from
# the public repository at the pinned commit, and verifies every file against the SHA-256
# list in model/head/ict-facekit.sha256 (checksums of the original, uncompressed files). A file
# that fails its checksum is not kept; files appear only under their real name once verified.
#
#   bash tools/fetch-ict.sh [DEST]            DEST defaults to assets/ict-facekit
#   ICT_BASE_URL=... bash tools/fetch-ict.sh  another mirror of the same tree (file:// works)
#   ICT_FILES="LICENSE FaceXModel/x.obj" ...  only these entries of the list (for tests)
#
# Afterwards: sphear-gen model build --ict DEST   (or ICT_FACEKIT_DIR=DEST).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
dest="${1:-$here/assets/ict-facekit}"
commit=da5f95a607f5e6b37755b38d3385d7f2853732e5
base="${ICT_BASE_URL:-https://raw.githubusercontent.com/ICT-VGL/ICT-FaceKit/$commit}"
list="$here/model/head/ict-facekit.sha256"
command -v curl >/dev/null || { echo "fetch-ict: curl is needed (apt-get install curl)" >&2; exit 1; }

mkdir -p "$dest/FaceXModel"
fail=0
n=0
while read -r sum path; do
  [ -n "$path" ] || continue
  if [ -n "${ICT_FILES:-}" ] && ! [[ " $ICT_FILES " == *" $path "* ]]; then continue; fi
  out="$dest/$path"
  if [ -f "$out" ] && [ "$(sha256sum "$out" | cut -d' ' -f1)" = "$sum" ]; then n=$((n+1)); continue; fi
  tmp="$out.tmp.$$"
  if ! curl -fsSL --retry 2 -o "$tmp" "$base/$path"; then
    echo "fetch-ict: $base/$path: download failed" >&2
    rm -f "$tmp"; fail=1; continue
  fi
  got="$(sha256sum "$tmp" | cut -d' ' -f1)"
  if [ "$got" != "$sum" ]; then
    echo "fetch-ict: $path: checksum mismatch (expected $sum, got $got); not kept" >&2
    rm -f "$tmp"; fail=1; continue
  fi
  mv "$tmp" "$out"
  n=$((n+1))
done < "$list"
if [ "$fail" -ne 0 ]; then
  echo "fetch-ict: some files could not be fetched or verified; nothing unverified was kept" >&2
  exit 1
fi
echo "fetch-ict: $n files verified in $dest"
