#!/usr/bin/env bash
# bench_lighting: the per-sample cost and memory of the light sources, backgrounds and camera /
# sensor effects (issue 12), each against the plain HDRI setting on the same samples.
#
#   bash bench/bench_lighting.sh [BIN] [N]      (BIN default build/sphear-gen, N samples, default 6;
#                                               the model as for a run: assets/ or $SPHEAR_MODEL)
#
# Each configuration renders the same N samples of recipes/landmarks.toml at 128x128, 16 spp
# (denoised), once bald (the light's own cost shows) and once with the recipe's hair, as one
# process with 2 threads; it prints CPU seconds per sample (user + sys of the whole process over
# N, start-up included), the ratio to the HDRI row, and the peak RSS. "memory flat": the last
# line runs the HDRI-folder configuration at N and at 3N samples; equal peaks mean no growth.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/sphear-gen}
N=${2:-6}
[ -x "$BIN" ] || { echo "bench_lighting: no binary $BIN (build first)" >&2; exit 1; }
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
COMMON=(--set image.width=128 --set image.height=128 --set image.spp=16 --set dataset.layout=files
        --set lighting.source=hdri --set background.mode=hdri --set camera.aperture_fstop=0
        --set camera.motion_blur_px=0 --set sensor.jpeg_quality=0 --set sensor.noise_shot=0
        --set sensor.noise_read=0 --set sensor.white_balance_kelvin=0 --set sensor.response=linear
        --set sensor.exposure_ev=0)
run() { # name hair n extra... -> "cpu_per_sample rss_mb"
    local name=$1 hair=$2 n=$3; shift 3
    local h=(); [ "$hair" = bald ] && h=(--set hair.style=bald --set hair.facial_hair=none)
    /usr/bin/time -f "%U %S %M" -o "$W/t" "$BIN" recipes/landmarks.toml -n "$n" -o "$W/$name-$hair-$n" \
        --threads 2 "${COMMON[@]}" "${h[@]}" "$@" >/dev/null 2>"$W/err" || { cat "$W/err" >&2; exit 1; }
    awk -v n="$n" '{printf "%.3f %.0f\n", ($1 + $2) / n, $3 / 1024}' "$W/t"
}
# 8 generated HDRIs in a folder (a user library): one file drawn per sample
mkdir -p "$W/hdris"
/usr/bin/python3 - "$W/hdris" <<'PY'
import sys, numpy as np, OpenImageIO as oiio
for k in range(8):
    h, w = 256, 512
    y = np.linspace(0, 1, h)[:, None, None]
    img = (0.3 + 2.0 * (1 - y) * np.array([1.0, 0.9 - 0.05 * k, 0.7 + 0.05 * k])).astype(np.float32) * np.ones((h, w, 3), np.float32)
    out = oiio.ImageOutput.create(f"{sys.argv[1]}/map{k}.exr")
    out.open(f"{sys.argv[1]}/map{k}.exr", oiio.ImageSpec(w, h, 3, "half"))
    out.write_image(img); out.close()
PY
configs=(
  "hdri|"
  "hdri_folder|--set lighting.hdri=$W/hdris/*.exr"
  "sky|--set lighting.source=sky"
  "studio|--set lighting.source=studio"
  "bg_blur|--set background.mode=hdri_blur"
  "bg_texture|--set background.mode=texture"
  "bg_color|--set background.mode=color --set background.color_random=true"
  "lens_f2|--set camera.aperture_fstop=2"
  "shake_2px|--set camera.motion_blur_px=2"
  "sensor_all|--set sensor.noise_shot=0.003 --set sensor.noise_read=0.002 --set sensor.white_balance_kelvin=5000 --set sensor.response=filmic --set sensor.jpeg_quality=60"
)
printf "%-12s %12s %8s %12s %8s %9s\n" config "bald cpu/s" ratio "hair cpu/s" ratio "rss MB"
base_b=; base_h=
for c in "${configs[@]}"; do
  name=${c%%|*}; extra=${c#*|}
  read -r -a ex <<<"$extra"
  read -r b rss < <(run "$name" bald "$N" "${ex[@]}")
  read -r h rss2 < <(run "$name" hair "$N" "${ex[@]}")
  [ -z "$base_b" ] && { base_b=$b; base_h=$h; }
  printf "%-12s %12s %8.2f %12s %8.2f %9s\n" "$name" "$b" "$(echo "$b / $base_b" | bc -l)" "$h" \
    "$(echo "$h / $base_h" | bc -l)" "$((rss > rss2 ? rss : rss2))"
done
read -r _ r1 < <(run flat1 bald "$N" --set "lighting.hdri=$W/hdris/*.exr")
read -r _ r3 < <(run flat3 bald "$((3 * N))" --set "lighting.hdri=$W/hdris/*.exr")
echo "peak RSS over $N samples: $r1 MB, over $((3 * N)): $r3 MB (flat when equal within a few MB)"
