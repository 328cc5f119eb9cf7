#!/usr/bin/python3
"""reproject.py OLD_MODEL NEW_MODEL DATASET OUT_DIR: a dataset's annotations with landmarks_2d
(and landmarks_3d) moved to NEW_MODEL's landmark table, on the same images and cameras.
OLD_MODEL must be the model the dataset was made with.

Each sample's head is rebuilt from OLD_MODEL (template + identity * identity_scale + expression
deltas from the annotation's params), posed onto the annotation's landmarks_3d by Kabsch over
the 468 face points (the residual is printed: it checks the rebuild; gaze-turned iris points
are not in the fit and are copied unchanged), and the difference of NEW_MODEL's and OLD_MODEL's
rows on it is added to the annotation's exact points. So
bench/facemesh/bench.js OUT_DIR --images DATASET/images compares both tables on identical
pixels (a re-render would also move the face_fill camera, which frames on the landmarks)."""
import json
import os
import shutil
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from triangulate import load_st  # noqa: E402


def lm_pos(V, vid, w):
    P = np.zeros((478, 3))
    ok = vid[:, 0] >= 0
    P[ok] = (V[vid[ok]] * w[ok][:, :, None]).sum(1)
    return P


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    old, _ = load_st(sys.argv[1])
    new, _ = load_st(sys.argv[2])
    meta = load_st(sys.argv[1])[1]
    names = json.loads(meta["expression_names"])
    src, out = sys.argv[3], sys.argv[4]
    T = old["template"].astype(np.float64)
    I, E = old["identity_deltas"].astype(np.float64), old["expression_deltas"].astype(np.float64)
    os.makedirs(out + "/annotations", exist_ok=True)
    shutil.copy(src + "/labels.json", out + "/labels.json")
    worst = 0.0
    for f in sorted(os.listdir(src + "/annotations")):
        a = json.load(open(src + "/annotations/" + f))
        p = a["params"]
        ident = p["head.identity"]
        ident = json.loads(ident) if isinstance(ident, str) else ident
        V = T + float(p["head.identity_scale"]) * np.tensordot(np.array(ident, dtype=np.float64), I, 1)
        ew = p["head.expression_weights"]
        ew = json.loads(ew.replace("'", '"')) if isinstance(ew, str) else ew
        ew = dict(ew)
        b = float(p.get("head.blink", 0) or 0)
        for side in ("eyeBlink_L", "eyeBlink_R"):     # blink drives the eyeBlink shapes
            if b > 0: ew[side] = max(ew.get(side, 0.0), b)
        for nm, w in ew.items():
            V += w * E[names.index(nm)]
        P = lm_pos(V, old["landmark_vertices"], old["landmark_weights"].astype(np.float64))[:468]
        Q = np.array(a["landmarks_3d"])[:468]
        pc, qc = P.mean(0), Q.mean(0)
        U, S, Wt = np.linalg.svd((Q - qc).T @ (P - pc))
        R = U @ np.diag([1, 1, np.sign(np.linalg.det(U @ Wt))]) @ Wt
        t = qc - R @ pc
        r = float(np.abs(P @ R.T + t - Q).max())
        if os.environ.get("RP_DEBUG"): print(f, "%.2e" % r, p["head.expression"], p["head.blink"])
        worst = max(worst, r)
        # the change of definition evaluated on the rebuilt head, added to the exact annotation
        # (the rebuild misses gaze-driven lid shapes; their error cancels in the difference)
        Pn = lm_pos(V, new["landmark_vertices"], new["landmark_weights"].astype(np.float64))[:468]
        N = np.array(a["landmarks_3d"])[:468] + (Pn - P) @ R.T
        K = np.array(a["camera"]["K"])
        uv = N @ K.T
        uv = uv[:, :2] / uv[:, 2:3]
        l2, l3 = a["landmarks_2d"], a["landmarks_3d"]
        for k in range(468):
            l2[k] = [round(float(uv[k, 0]), 3), round(float(uv[k, 1]), 3)]
            l3[k] = [round(float(c), 7) for c in N[k]]
        json.dump(a, open(out + "/annotations/" + f, "w"))
    print("reproject: %s -> %s, rebuild residual max %.2e m" % (src, out, worst))


if __name__ == "__main__":
    main()
