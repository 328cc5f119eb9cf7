#!/usr/bin/python3
"""Equal-error comparison of our path tracer with Blender Cycles on exported scenes.

    /usr/bin/python3 bench/cycles/compare.py [--recipe recipes/quickstart.toml] [--samples 0,2,4]
        [--size 256] [--spp 4,8,16,32] [--ref-spp 256] [--cache out/cycles-cache]
        [--bin build-dev/sphear-gen] [--blender blender] [--threads 2] [--model FILE]

For each sample: `sphear-gen scene export` at --size x --size, then each renderer renders it at
every --spp level and once at --ref-spp (its own converged reference). Every render is cached
under --cache (keyed by sample, size, renderer and spp; delete the folder after changing a
renderer), so a converged Cycles reference is paid once.

Ours: `sphear-gen render --params P.json -o X.exr --threads T`, P.json = the export's params
with image.spp set. Cycles: `blender -b --factory-startup -P render_cycles.py -- DIR --spp N
--out X.exr --threads T`.

Figures, all CPU seconds (user+sys of the child process, from getrusage; wall time is inflated
by the loaded machine):
  proc  the whole process (start-up, model/scene import, maps, BVH, path tracing, writing);
  pt    path tracing alone, estimated as proc(N spp) - proc(1 spp) scaled by N / (N - 1)
        (the same fixed costs are paid at 1 spp);
  err   RMSE of linear RGB against the renderer's own reference, with the reference's own
        noise removed (err^2 - sigma^2 / ref_spp, sigma^2 fitted from the lowest level), and
        relative to the reference's mean;
  ratio Cycles' time over ours at equal error: Cycles' time interpolated (log-log) at our error
        of each level (extrapolated along err ~ t^-1/2 outside its levels).
--clamp C clamps every channel at C before the error (rare fireflies dominate an RMSE; the
renders themselves are not changed, so the cache serves both). The cross-renderer RMSE of the two references (bias of the different material setups) is
printed too; it is no part of the ratio.
"""
import argparse
import hashlib
import json
import math
import os
import resource
import subprocess
import sys

import numpy as np
import OpenImageIO as oiio

HERE = os.path.dirname(os.path.abspath(__file__))


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(cmd, log):
    c0 = child_cpu()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    c1 = child_cpu()
    with open(log, "w") as f:
        f.write(" ".join(cmd) + "\n" + p.stdout)
    if p.returncode:
        sys.exit("failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stdout[-2000:]))
    return c1 - c0, p.stdout


CLAMP = [0.0]


def read_rgb(path):
    buf = oiio.ImageBuf(path)
    px = buf.get_pixels(oiio.FLOAT)
    if px is None or px.size == 0:
        sys.exit("cannot read %s" % path)
    px = px[..., :3].astype(np.float64)
    return np.minimum(px, CLAMP[0]) if CLAMP[0] > 0 else px


def render(a, who, sdir, cdir, spp):
    """Renders (or takes from the cache) one image; returns (rgb, proc_cpu_s, extra)."""
    out = os.path.join(cdir, "%s_%04d.exr" % (who, spp))
    meta = out[:-4] + ".json"
    if os.path.exists(out) and os.path.exists(meta):
        with open(meta) as f:
            m = json.load(f)
        return read_rgb(out), m["proc_cpu_s"], m
    if who == "ours":
        with open(os.path.join(sdir, "scene.json")) as f:
            params = json.load(f)["params"]
        params["image"]["spp"] = spp
        pp = out[:-4] + "_params.json"
        with open(pp, "w") as f:
            json.dump({"params": params}, f)
        cmd = [a.bin, "render", "--params", pp, "-o", out, "--threads", str(a.threads)]
        if a.model:
            cmd += ["--model", a.model]
        cpu, _ = run(cmd, out[:-4] + ".log")
        m = {"proc_cpu_s": cpu}
    else:
        cmd = [a.blender, "-b", "--factory-startup", "-P", os.path.join(HERE, "render_cycles.py"), "--", sdir,
               "--spp", str(spp), "--out", out, "--threads", str(a.threads)]
        cpu, text = run(cmd, out[:-4] + ".log")
        m = {"proc_cpu_s": cpu}
        for line in text.splitlines():
            if line.startswith("cycles_timing"):
                for kv in line.split()[1:]:
                    k, v = kv.split("=")
                    m[k] = float(v)
        spec = oiio.ImageInput.open(out).spec()
        for at in spec.extra_attribs:
            if at.name.endswith(".render_time") or at.name.endswith(".synchronization_time"):
                mm, ss = str(at.value).split(":")[-2:]
                m[at.name.split(".")[-1] + "_wall_s"] = 60 * float(mm) + float(ss)
    with open(meta, "w") as f:
        json.dump(m, f)
    return read_rgb(out), m["proc_cpu_s"], m


def rmse(x, y):
    return float(np.sqrt(np.mean((x - y) ** 2)))


def interp_time(errs, times, e):
    """Time at error e from (err, time) points, log-log linear; outside, slope -1/2."""
    le, lt = np.log(np.asarray(errs)), np.log(np.asarray(times))
    order = np.argsort(le)
    le, lt = le[order], lt[order]
    x = math.log(e)
    if x < le[0]:
        return math.exp(lt[0] - 2 * (x - le[0]))
    if x > le[-1]:
        return math.exp(lt[-1] - 2 * (x - le[-1]))
    return math.exp(float(np.interp(x, le, lt)))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(HERE))
    ap.add_argument("--recipe", default=os.path.join(root, "recipes/quickstart.toml"))
    ap.add_argument("--samples", default="0,2,4")
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--spp", default="4,8,16,32")
    ap.add_argument("--ref-spp", type=int, default=256)
    ap.add_argument("--cache", default=os.path.join(root, "out/cycles-cache"))
    ap.add_argument("--bin", default=os.path.join(root, "build-dev/sphear-gen"))
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--model", default=None)
    ap.add_argument("--clamp", type=float, default=0.0,
                    help="clamp pixel values at this before the error; 0: off")
    a = ap.parse_args()
    CLAMP[0] = a.clamp
    samples = [int(x) for x in a.samples.split(",")]
    levels = sorted(int(x) for x in a.spp.split(","))
    if len(samples) < 1 or min(levels) < 2:
        sys.exit("compare.py: --spp levels must be >= 2 (1 spp is the fixed-cost run)")
    rtag = hashlib.sha1(open(a.recipe, "rb").read()).hexdigest()[:8]
    rows, ratios_proc, ratios_pt = [], [], []
    for i in samples:
        sdir = os.path.join(a.cache, "%s_s%03d_%d" % (rtag, i, a.size))
        cdir = os.path.join(sdir, "renders")
        os.makedirs(cdir, exist_ok=True)
        if not os.path.exists(os.path.join(sdir, "scene.json")):
            cmd = [a.bin, "scene", "export", a.recipe, "--only", str(i), "-o", sdir,
                   "--set", "image.width=%d" % a.size, "--set", "image.height=%d" % a.size]
            if a.model:
                cmd += ["--model", a.model]
            run(cmd, os.path.join(sdir, "export.log"))
        res = {}
        for who in ("ours", "cycles"):
            ref, ref_t, _ = render(a, who, sdir, cdir, a.ref_spp)
            _, t1, _ = render(a, who, sdir, cdir, 1)
            pts = []
            for n in levels:
                img, t, m = render(a, who, sdir, cdir, n)
                pts.append((n, t, max(1e-9, (t - t1) * n / (n - 1)), rmse(img, ref), m))
            # remove the reference's noise: err^2 = s2 (1/n + 1/ref)
            s2 = pts[0][3] ** 2 / (1.0 / pts[0][0] + 1.0 / a.ref_spp)
            pts = [(n, t, pt, math.sqrt(max(e * e - s2 / a.ref_spp, 1e-30)), m) for n, t, pt, e, m in pts]
            res[who] = {"ref": ref, "ref_t": ref_t, "t1": t1, "pts": pts, "mean": float(ref.mean())}
        cross = rmse(res["ours"]["ref"], res["cycles"]["ref"])
        print("\nsample %d (%dx%d; references at %d spp: ours %.1f s, cycles %.1f s CPU; fixed cost (1 spp run): "
              "ours %.1f s, cycles %.1f s; reference means %.4f / %.4f, cross RMSE %.4f)" %
              (i, a.size, a.size, a.ref_spp, res["ours"]["ref_t"], res["cycles"]["ref_t"], res["ours"]["t1"],
               res["cycles"]["t1"], res["ours"]["mean"], res["cycles"]["mean"], cross))
        print("  %-7s %5s %9s %9s %9s %8s  %s" % ("who", "spp", "proc_s", "pt_s", "rmse", "rel", "cycles own render_time (wall)"))
        for who in ("ours", "cycles"):
            for n, t, pt, e, m in res[who]["pts"]:
                print("  %-7s %5d %9.2f %9.2f %9.5f %7.2f%%  %s" % (who, n, t, pt, e, 100 * e / res[who]["mean"],
                      "%.2f s" % m["render_time_wall_s"] if "render_time_wall_s" in m else ""))
        co = res["cycles"]["pts"]
        for n, t, pt, e, _ in res["ours"]["pts"]:
            tc = interp_time([p[3] for p in co], [p[1] for p in co], e)
            tcp = interp_time([p[3] for p in co], [p[2] for p in co], e)
            ratios_proc.append(tc / t)
            ratios_pt.append(tcp / pt)
            rows.append((i, n, e, t, tc, pt, tcp))
    print("\nequal-error time ratio (Cycles time / ours at our error of each level; CPU seconds):")
    print("  %6s %5s %9s %9s %9s %7s %9s %9s %7s" % ("sample", "spp", "rmse", "ours_proc", "cyc_proc", "ratio",
                                                      "ours_pt", "cyc_pt", "ratio"))
    for i, n, e, t, tc, pt, tcp in rows:
        print("  %6d %5d %9.5f %9.2f %9.2f %7.2f %9.2f %9.2f %7.2f" % (i, n, e, t, tc, tc / t, pt, tcp, tcp / pt))
    g = lambda v: math.exp(sum(math.log(x) for x in v) / len(v))
    print("  geometric mean ratio: whole process %.2f, path tracing alone %.2f" % (g(ratios_proc), g(ratios_pt)))


if __name__ == "__main__":
    main()
