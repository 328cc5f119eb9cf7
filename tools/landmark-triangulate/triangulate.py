#!/usr/bin/python3
"""landmark triangulation (SPHEAR supplementary, "Landmark triangulation"), numpy only.

Inputs: a model file (the current registration: landmark_vertices/weights on the template), a
dataset of the template head (tools/landmark-triangulate/views.toml: identity 0, known cameras,
neutral and a few expressions) and FaceMesh's detections on it (bench/facemesh/bench.js --json).
Each view's head is rebuilt from the model file (template + expression deltas of the annotation's
params) and posed rigidly onto the annotation's landmarks_3d (Kabsch over the 468 face points;
the residual is printed: it checks the rebuild). For every landmark, the point ON the ICT face
surface that best explains FaceMesh's detections in the fitting views is found by search over
barycentric grids on the face triangles within 1.2 cm of the registered point, minimising
    sum_views cauchy(|proj(p) - fm| / IOD, c = 3 %) + lambda * |p - p_registered|^2 (cm^2),
views where our point is hidden by the head itself skipped; left/right pairs are then averaged
through the mirror plane and projected back onto the surface. The iris points 468-477 and the
lid-margin and inner-lip contact points (their convention is the registration's snap) keep the
registration. Held-out views (indices >= --fit) report NME before/after.

usage: triangulate.py MODEL VIEWS_DIR DETECTIONS_JSON OUT_JSON [--fit N] [--lambda L]
"""
import json
import struct
import sys

import numpy as np

KEEP_CONTACT = [33, 133, 173, 157, 158, 159, 160, 161, 246, 7, 163, 144, 145, 153, 154, 155,
                263, 362, 398, 384, 385, 386, 387, 388, 466, 249, 390, 373, 374, 380, 381, 382,
                78, 308, 191, 80, 81, 82, 13, 312, 311, 310, 415, 95, 88, 178, 87, 14, 317, 402, 318, 324]
GROUPS_NOSE = [1, 2, 4, 5, 6, 19, 45, 48, 64, 94, 97, 98, 115, 168, 195, 197, 220, 275, 278, 294, 326, 327, 344, 440]


def load_st(path):
    raw = open(path, "rb").read()
    n = struct.unpack("<Q", raw[:8])[0]
    head = json.loads(raw[8:8 + n])
    meta = head.pop("__metadata__")
    dt = {"F32": np.float32, "I32": np.int32, "U8": np.uint8, "F16": np.float16}
    out = {}
    for k, v in head.items():
        a, b = v["data_offsets"]
        out[k] = np.frombuffer(raw[8 + n + a:8 + n + b], dtype=dt[v["dtype"]]).reshape(v["shape"])
    return out, meta


def cauchy(r, c):
    return c * c * np.log1p((r / c) ** 2)


def closest_on_tris(p, A, B, C):
    """closest points on triangles (A,B,C: [T,3]) to p [3]; returns (dist2 [T], bary [T,3])"""
    ab, ac, ap = B - A, C - A, p - A
    # unconstrained barycentrics, then clamp by sampling the edges when outside (adequate here)
    d00 = (ab * ab).sum(1); d01 = (ab * ac).sum(1); d11 = (ac * ac).sum(1)
    d20 = (ap * ab).sum(1); d21 = (ap * ac).sum(1)
    den = d00 * d11 - d01 * d01
    v = (d11 * d20 - d01 * d21) / den
    w = (d00 * d21 - d01 * d20) / den
    v = np.clip(v, 0, 1); w = np.clip(w, 0, 1)
    s = v + w
    over = s > 1
    v[over] /= s[over]; w[over] /= s[over]
    u = 1 - v - w
    q = A * u[:, None] + B * v[:, None] + C * w[:, None]
    return ((q - p) ** 2).sum(1), np.stack([u, v, w], 1)


def main():
    args = sys.argv[1:]
    def opt(name, default):
        if name in args:
            i = args.index(name); v = args[i + 1]; del args[i:i + 2]; return v
        return default
    n_fit = int(opt("--fit", "24"))
    lam = float(opt("--lambda", "0.02"))
    if len(args) != 4:
        sys.exit(__doc__)
    model_path, views_dir, det_path, out_path = args
    st, meta = load_st(model_path)
    T = st["template"].astype(np.float64)                     # [nv0,3] m
    E = st["expression_deltas"].astype(np.float64)
    names = json.loads(meta["expression_names"])
    tris = st["vertex_source"][st["triangles"]]              # welded corners
    face = tris[st["triangle_part"] == 0]
    lv, lw = st["landmark_vertices"], st["landmark_weights"].astype(np.float64)
    labels = json.load(open(views_dir + "/labels.json"))
    flip = labels["flip_478"]
    dets = {r["id"]: r for r in json.load(open(det_path))}

    def lm_pos(V, vid, w):
        P = np.zeros((478, 3))
        ok = vid[:, 0] >= 0
        P[ok] = (V[vid[ok]] * w[ok][:, :, None]).sum(1)
        return P

    views = []
    for vid_ in sorted(dets):
        d = dets[vid_]
        ann = json.load(open("%s/annotations/%s.json" % (views_dir, vid_)))
        if not d.get("fm"):
            continue
        V = T.copy()
        for nm, w in ann["params"]["head.expression_weights"].items():
            V += w * E[names.index(nm)]
        if float(ann["params"]["head.identity_scale"]) != 0:
            sys.exit("triangulate: view %s is not the template head (identity_scale != 0)" % vid_)
        P = lm_pos(V, lv, lw)[:468]
        Q = np.array(ann["landmarks_3d"])[:468]
        pc, qc = P.mean(0), Q.mean(0)
        U, S, Wt = np.linalg.svd((Q - qc).T @ (P - pc))
        D = np.diag([1, 1, np.sign(np.linalg.det(U @ Wt))])
        R = U @ D @ Wt
        t = qc - R @ pc
        resid = np.sqrt(((P @ R.T + t - Q) ** 2).sum(1)).max()
        K = np.array(ann["camera"]["K"])
        ours2 = np.array(ann["landmarks_2d"])
        views.append(dict(id=vid_, V=V, R=R, t=t, K=K, fm=np.array(d["fm"]), iod=np.linalg.norm(ours2[33] - ours2[263]),
                          vis=np.array(ann["visibility"]), resid=resid, yaw=ann["head_pose"]["yaw_deg"],
                          fit=int(vid_) < n_fit))
    fitv = [v for v in views if v["fit"]]
    held = [v for v in views if not v["fit"]]
    print("views: %d fit, %d held out; rebuild residual max %.2e m" % (len(fitv), len(held), max(v["resid"] for v in views)))

    def project(v, X):
        C = X @ v["R"].T + v["t"]
        uv = C @ v["K"].T
        return uv[..., :2] / uv[..., 2:3]

    # search grid: barycentrics with 8 steps per edge
    g = [(i / 8, j / 8) for i in range(9) for j in range(9 - i)]
    G = np.array([[1 - a - b, a, b] for a, b in g])            # [45,3]
    cent = T[face].mean(1)
    P0 = lm_pos(T, lv, lw)
    new_vid, new_w = lv.copy(), lw.copy()
    keep = set(range(468, 478)) | set(KEEP_CONTACT)
    cost_rows = []
    for k in range(468):
        if k in keep:
            continue
        near = np.where(((cent - P0[k]) ** 2).sum(1) < 0.012 ** 2)[0]
        if len(near) == 0:
            continue
        cv = face[near]                                          # [n,3]
        cand_v = np.repeat(cv, len(G), 0)                        # [n*45,3]
        cand_w = np.tile(G, (len(near), 1))
        Xt = (T[cand_v] * cand_w[:, :, None]).sum(1)
        cost = lam * (((Xt - P0[k]) * 100) ** 2).sum(1)
        for v in fitv:
            if v["vis"][k] == 1:
                continue
            X = (v["V"][cand_v] * cand_w[:, :, None]).sum(1)
            r = np.linalg.norm(project(v, X) - v["fm"][k], axis=1) / v["iod"]
            cost += cauchy(r, 0.03)
        b = int(np.argmin(cost))
        new_vid[k], new_w[k] = cand_v[b], cand_w[b]
        cost_rows.append(cost[b])
    # symmetry: average each pair through x = 0, back onto the surface
    Pn = lm_pos(T, new_vid, new_w)
    A, B, C = T[face[:, 0]], T[face[:, 1]], T[face[:, 2]]
    sym_vid, sym_w = new_vid.copy(), new_w.copy()
    mirror = np.array([-1.0, 1.0, 1.0])
    for k in range(468):
        if k in keep:
            continue
        m = flip[k]
        q = 0.5 * (Pn[k] + Pn[m] * mirror) if m in range(468) and m not in keep else Pn[k]
        if m == k:
            q = q * np.array([0.0, 1.0, 1.0])
        near = np.where(((cent - q) ** 2).sum(1) < 0.01 ** 2)[0]
        if len(near) == 0:
            continue
        d2, bc = closest_on_tris(q, A[near], B[near], C[near])
        i = int(np.argmin(d2))
        sym_vid[k], sym_w[k] = face[near[i]], bc[i]
    new_vid, new_w = sym_vid, sym_w

    # report: NME (% of OUR 33-263 distance in 2D) vs FaceMesh on the held-out views
    regions = {"all": list(range(478)), "face468": list(range(468)), "iris": list(range(468, 478)),
               "nose": GROUPS_NOSE}
    for nm, grp in labels["landmark_groups"].items():
        regions[nm] = grp

    def nme(vs, vid, w):
        out = {}
        for nm, grp in regions.items():
            e = []
            for v in vs:
                P = lm_pos(v["V"], vid, w)
                P[468] = P[469:473].mean(0); P[473] = P[474:478].mean(0)
                uv = project(v, P)
                e.append(100 * np.linalg.norm(uv[grp] - v["fm"][grp], axis=1).mean() / v["iod"])
            out[nm] = round(float(np.mean(e)), 3) if e else None
        return out
    before_fit, after_fit = nme(fitv, lv, lw), nme(fitv, new_vid, new_w)
    before_held, after_held = nme(held, lv, lw), nme(held, new_vid, new_w)
    print("%-20s %8s %8s %8s %8s" % ("NME %", "fit bef", "fit aft", "held bef", "held aft"))
    for nm in regions:
        print("%-20s %8.2f %8.2f %8.2f %8.2f" % (nm, before_fit[nm], after_fit[nm], before_held[nm], after_held[nm]))
    moved = np.linalg.norm(lm_pos(T, new_vid, new_w) - P0, axis=1)[:468] * 100
    print("moved (cm on the template): median %.3f, max %.3f" % (np.median(moved), moved.max()))

    rows = []
    for k in range(478):
        vid_k = [int(x) for x in new_vid[k]]
        rows.append({"k": k, "vertices": vid_k, "weights": [round(float(x), 6) for x in new_w[k]],
                     "template_m": [[round(float(c), 6) for c in T[i]] for i in vid_k] if vid_k[0] >= 0 else None,
                     "source": "registration" if k in keep else "triangulated"})
    doc = {
        "format": "sphear-gen landmark triangulation 1",
        "about": "Per landmark (MediaPipe FaceMesh order) a point on the ICT-FaceKit template surface: "
                 "welded template rows (the model file's landmark_vertices convention) and barycentric weights; "
                 "template_m repeats the rows' neutral positions so a reader can check the file matches its template. "
                 "Rows with vertices -1 (iris centres 468, 473) are the mean of their 4 rim points. Made by "
                 "tools/landmark-triangulate.sh (docs/model.md).",
        "notices": [
            "ICT-FaceKit: MIT License, Copyright (c) 2020 USC Institute for Creative Technologies (the template surface)",
            "MediaPipe FaceMesh (@mediapipe/face_mesh): Apache-2.0, Copyright Google LLC (the landmark definition and the detections fitted to)"],
        "provenance": {
            "views_recipe": "tools/landmark-triangulate/views.toml",
            "views_fit": [v["id"] for v in fitv], "views_held_out": [v["id"] for v in held],
            "loss": "cauchy(c = 3 %% IOD) reprojection over fit views + %g * |p - p_registered|^2 (cm^2); "
                    "search radius 1.2 cm, barycentric grid 1/8; symmetrised through x = 0" % lam,
            "kept_from_registration": sorted(keep),
            "nme_fit_before": before_fit, "nme_fit_after": after_fit,
            "nme_held_out_before": before_held, "nme_held_out_after": after_held,
            "median_cost": float(np.median(cost_rows)) if cost_rows else None,
        },
        "landmarks": rows,
    }
    with open(out_path, "w") as f:
        json.dump(doc, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    main()
