/* hm_register: the 478 MediaPipe FaceMesh landmarks on the ICT template.
 *
 * Method (all in cm on the ICT neutral, target surface = ICT's face part):
 *  1. Similarity (Umeyama, with scale) from anchor pairs whose definitions agree in both
 *     conventions: eye corners 33/133/362/263 <-> ICT 68-pt 36/39/42/45, nose tip 4 <-> 30,
 *     mouth corners 61/291 <-> 48/54, chin 152 <-> 8. ICT's brows, inner lips and jaw follow
 *     another convention and are not used.
 *  2. Non-rigid ICP: the displacement field of the canonical mesh is pulled to closest points on
 *     the ICT face, regularised by a membrane term over the canonical mesh's edges
 *     (sum |d_i - d_j|^2), stiff first, then looser; solved by Gauss-Seidel.
 *  3. Snap: the 32 lid-margin points and 20 inner-lip points go to the visible lid margin and
 *     lip crease, found as the silhouette (normal . view axis = 0) of the ICT face near the eye
 *     opening / mouth, split into upper and lower by the normal's y there; each point moves
 *     straight up/down onto its silhouette (so contours keep their order), lateral corners go
 *     to the silhouette's extremes, the medial eye corners to ICT's (the canthus lies past the
 *     caruncle, beyond the eyeball's silhouette); the rest of the mesh follows in a last
 *     constrained ICP round.
 *  4. Every point is projected onto the ICT face and stored as (triangle, barycentric).
 *  The 10 iris points come from ICT's eyeball (inner) shell: rims 0.6 cm from the eye axis on
 *  the plane of the iris disc, in MediaPipe's order (+x, up, -x, down); centres are the mean of
 *  their rims, so they lie on the disc plane and turn with the gaze. */
#include <float.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fm_canon.h"
#include "hm_internal.h"

typedef struct v3d { double x, y, z; } v3d;
static v3d V(double x, double y, double z) { v3d r = {x, y, z}; return r; }
static v3d vsub(v3d a, v3d b) { return V(a.x - b.x, a.y - b.y, a.z - b.z); }
static v3d vadd(v3d a, v3d b) { return V(a.x + b.x, a.y + b.y, a.z + b.z); }
static v3d vmul(v3d a, double s) { return V(a.x * s, a.y * s, a.z * s); }
static double vdot(v3d a, v3d b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static v3d vcross(v3d a, v3d b) { return V(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
static double vlen(v3d a) { return sqrt(vdot(a, a)); }
static v3d vnorm(v3d a) { double l = vlen(a); return l > 0 ? vmul(a, 1 / l) : a; }
static v3d vget(const float *p, int i) { return V(p[3 * i], p[3 * i + 1], p[3 * i + 2]); }

/* Closest point on triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5). */
static v3d closest_tri(v3d p, v3d a, v3d b, v3d c, double bary[3])
{
    v3d ab = vsub(b, a), ac = vsub(c, a), ap = vsub(p, a);
    double d1 = vdot(ab, ap), d2 = vdot(ac, ap);
    if (d1 <= 0 && d2 <= 0) { bary[0] = 1; bary[1] = bary[2] = 0; return a; }
    v3d bp = vsub(p, b);
    double d3 = vdot(ab, bp), d4 = vdot(ac, bp);
    if (d3 >= 0 && d4 <= d3) { bary[1] = 1; bary[0] = bary[2] = 0; return b; }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double v = d1 / (d1 - d3);
        bary[0] = 1 - v; bary[1] = v; bary[2] = 0;
        return vadd(a, vmul(ab, v));
    }
    v3d cp = vsub(p, c);
    double d5 = vdot(ab, cp), d6 = vdot(ac, cp);
    if (d6 >= 0 && d5 <= d6) { bary[2] = 1; bary[0] = bary[1] = 0; return c; }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double w = d2 / (d2 - d6);
        bary[0] = 1 - w; bary[1] = 0; bary[2] = w;
        return vadd(a, vmul(ac, w));
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        bary[0] = 0; bary[1] = 1 - w; bary[2] = w;
        return vadd(b, vmul(vsub(c, b), w));
    }
    double den = 1 / (va + vb + vc), v = vb * den, w = vc * den;
    bary[0] = 1 - v - w; bary[1] = v; bary[2] = w;
    return vadd(a, vadd(vmul(ab, v), vmul(ac, w)));
}

/* A uniform grid over a triangle subset, for closest-point queries. */
typedef struct grid {
    const float *pos;
    const uint32_t *tris;     /* welded triangles (all) */
    int *sel, nsel;           /* triangle ids in the subset */
    v3d lo;
    double h;
    int n[3];
    int *cell_start, *cell_items;
} grid;

static int grid_build(grid *g, const float *pos, const uint32_t *tris, int *sel, int nsel, double h)
{
    memset(g, 0, sizeof *g);
    g->pos = pos; g->tris = tris; g->sel = sel; g->nsel = nsel; g->h = h;
    v3d lo = V(1e30, 1e30, 1e30), hi = V(-1e30, -1e30, -1e30);
    for (int s = 0; s < nsel; s++)
        for (int k = 0; k < 3; k++) {
            v3d p = vget(pos, (int)tris[3 * sel[s] + k]);
            lo = V(fmin(lo.x, p.x), fmin(lo.y, p.y), fmin(lo.z, p.z));
            hi = V(fmax(hi.x, p.x), fmax(hi.y, p.y), fmax(hi.z, p.z));
        }
    g->lo = lo;
    g->n[0] = (int)((hi.x - lo.x) / h) + 1; g->n[1] = (int)((hi.y - lo.y) / h) + 1; g->n[2] = (int)((hi.z - lo.z) / h) + 1;
    size_t nc = (size_t)g->n[0] * (size_t)g->n[1] * (size_t)g->n[2];
    g->cell_start = calloc(nc + 1, sizeof(int));
    if (!g->cell_start) return -1;
    for (int pass = 0; pass < 2; pass++) {
        for (int s = 0; s < nsel; s++) {
            v3d a = vget(pos, (int)tris[3 * sel[s]]), b = vget(pos, (int)tris[3 * sel[s] + 1]), c = vget(pos, (int)tris[3 * sel[s] + 2]);
            int i0 = (int)((fmin(a.x, fmin(b.x, c.x)) - lo.x) / h), i1 = (int)((fmax(a.x, fmax(b.x, c.x)) - lo.x) / h);
            int j0 = (int)((fmin(a.y, fmin(b.y, c.y)) - lo.y) / h), j1 = (int)((fmax(a.y, fmax(b.y, c.y)) - lo.y) / h);
            int k0 = (int)((fmin(a.z, fmin(b.z, c.z)) - lo.z) / h), k1 = (int)((fmax(a.z, fmax(b.z, c.z)) - lo.z) / h);
            for (int i = i0; i <= i1; i++)
                for (int j = j0; j <= j1; j++)
                    for (int k = k0; k <= k1; k++) {
                        size_t ci = ((size_t)k * (size_t)g->n[1] + (size_t)j) * (size_t)g->n[0] + (size_t)i;
                        if (pass == 0) g->cell_start[ci + 1]++;
                        else g->cell_items[g->cell_start[ci]++] = sel[s];
                    }
        }
        if (pass == 0) {
            for (size_t c = 0; c < nc; c++) g->cell_start[c + 1] += g->cell_start[c];
            g->cell_items = malloc(sizeof(int) * (size_t)(g->cell_start[nc] + 1));
            if (!g->cell_items) return -1;
        } else {
            for (size_t c = nc; c > 0; c--) g->cell_start[c] = g->cell_start[c - 1];
            g->cell_start[0] = 0;
        }
    }
    return 0;
}

static void grid_free(grid *g) { free(g->cell_start); free(g->cell_items); }

static double grid_closest(const grid *g, v3d p, int *tri, double bary[3], v3d *q)
{
    int ci[3] = {(int)floor((p.x - g->lo.x) / g->h), (int)floor((p.y - g->lo.y) / g->h), (int)floor((p.z - g->lo.z) / g->h)};
    double best = DBL_MAX;
    int maxr = g->n[0] + g->n[1] + g->n[2];
    for (int r = 0; r <= maxr; r++) {
        if (best < (r - 1) * g->h) break; /* all cells beyond ring r-1 are farther */
        for (int k = ci[2] - r; k <= ci[2] + r; k++) {
            if (k < 0 || k >= g->n[2]) continue;
            for (int j = ci[1] - r; j <= ci[1] + r; j++) {
                if (j < 0 || j >= g->n[1]) continue;
                for (int i = ci[0] - r; i <= ci[0] + r; i++) {
                    if (i < 0 || i >= g->n[0]) continue;
                    if (abs(i - ci[0]) != r && abs(j - ci[1]) != r && abs(k - ci[2]) != r) continue;
                    size_t c = ((size_t)k * (size_t)g->n[1] + (size_t)j) * (size_t)g->n[0] + (size_t)i;
                    for (int t = g->cell_start[c]; t < g->cell_start[c + 1]; t++) {
                        int tt = g->cell_items[t];
                        const uint32_t *tv = g->tris + 3 * tt;
                        double b[3];
                        v3d qq = closest_tri(p, vget(g->pos, (int)tv[0]), vget(g->pos, (int)tv[1]), vget(g->pos, (int)tv[2]), b);
                        double d = vlen(vsub(qq, p));
                        if (d < best) { best = d; *tri = tt; bary[0] = b[0]; bary[1] = b[1]; bary[2] = b[2]; *q = qq; }
                    }
                }
            }
        }
    }
    return best;
}

/* Umeyama similarity dst ~ s R src + t, for n point pairs. */
static void umeyama(const v3d *src, const v3d *dst, int n, double *s, double R[3][3], v3d *t)
{
    v3d ms = V(0, 0, 0), md = V(0, 0, 0);
    for (int i = 0; i < n; i++) { ms = vadd(ms, src[i]); md = vadd(md, dst[i]); }
    ms = vmul(ms, 1.0 / n); md = vmul(md, 1.0 / n);
    double S[3][3] = {{0}}, var = 0;
    for (int i = 0; i < n; i++) {
        v3d a = vsub(src[i], ms), b = vsub(dst[i], md);
        double av[3] = {a.x, a.y, a.z}, bv[3] = {b.x, b.y, b.z};
        for (int r = 0; r < 3; r++) for (int c = 0; c < 3; c++) S[r][c] += bv[r] * av[c] / n;
        var += vdot(a, a) / n;
    }
    /* rotation from S by Horn's quaternion method (largest eigenvector of the 4x4 N) */
    double N[4][4] = {
        {S[0][0] + S[1][1] + S[2][2], S[2][1] - S[1][2], S[0][2] - S[2][0], S[1][0] - S[0][1]},
        {S[2][1] - S[1][2], S[0][0] - S[1][1] - S[2][2], S[1][0] + S[0][1], S[0][2] + S[2][0]},
        {S[0][2] - S[2][0], S[1][0] + S[0][1], -S[0][0] + S[1][1] - S[2][2], S[2][1] + S[1][2]},
        {S[1][0] - S[0][1], S[0][2] + S[2][0], S[2][1] + S[1][2], -S[0][0] - S[1][1] + S[2][2]}};
    double q[4] = {1, 0, 0, 0};
    double shift = 0;
    for (int r = 0; r < 4; r++) { double rs = 0; for (int c = 0; c < 4; c++) rs += fabs(N[r][c]); if (rs > shift) shift = rs; }
    for (int it = 0; it < 500; it++) { /* power iteration on N + shift I (positive definite) */
        double nq[4] = {0};
        for (int r = 0; r < 4; r++) { for (int c = 0; c < 4; c++) nq[r] += N[r][c] * q[c]; nq[r] += shift * q[r]; }
        double l = sqrt(nq[0] * nq[0] + nq[1] * nq[1] + nq[2] * nq[2] + nq[3] * nq[3]);
        for (int r = 0; r < 4; r++) q[r] = nq[r] / l;
    }
    double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0][0] = w * w + x * x - y * y - z * z; R[0][1] = 2 * (x * y - w * z); R[0][2] = 2 * (x * z + w * y);
    R[1][0] = 2 * (x * y + w * z); R[1][1] = w * w - x * x + y * y - z * z; R[1][2] = 2 * (y * z - w * x);
    R[2][0] = 2 * (x * z - w * y); R[2][1] = 2 * (y * z + w * x); R[2][2] = w * w - x * x - y * y + z * z;
    /* scale: sum (dst . R src) / sum |src|^2 */
    double num = 0;
    for (int i = 0; i < n; i++) {
        v3d a = vsub(src[i], ms), b = vsub(dst[i], md);
        v3d ra = V(R[0][0] * a.x + R[0][1] * a.y + R[0][2] * a.z, R[1][0] * a.x + R[1][1] * a.y + R[1][2] * a.z,
                   R[2][0] * a.x + R[2][1] * a.y + R[2][2] * a.z);
        num += vdot(b, ra) / n;
    }
    *s = num / var;
    v3d rms = V(R[0][0] * ms.x + R[0][1] * ms.y + R[0][2] * ms.z, R[1][0] * ms.x + R[1][1] * ms.y + R[1][2] * ms.z,
                R[2][0] * ms.x + R[2][1] * ms.y + R[2][2] * ms.z);
    *t = vsub(md, vmul(rms, *s));
}

/* MediaPipe contours (subject's right eye, left eye, inner lips): corners, upper, lower. */
static const int eye_r[3][9] = {{33, 133}, {173, 157, 158, 159, 160, 161, 246}, {7, 163, 144, 145, 153, 154, 155}};
static const int eye_l[3][9] = {{263, 362}, {398, 384, 385, 386, 387, 388, 466}, {249, 390, 373, 374, 380, 381, 382}};
static const int lips_in[3][9] = {{78, 308}, {191, 80, 81, 82, 13, 312, 311, 310, 415}, {95, 88, 178, 87, 14, 317, 402, 318, 324}};
static const int contour_n[3] = {2, 7, 7}, lips_n[3] = {2, 9, 9};

/* Silhouette segments of the face (vertex normal . axis changes sign along an edge) inside a
 * region, as point pairs. */
typedef struct segs { v3d *a, *b; int n, cap; } segs;

static void seg_push(segs *s, v3d a, v3d b)
{
    if (s->n == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 256;
        s->a = realloc(s->a, sizeof(v3d) * (size_t)s->cap);
        s->b = realloc(s->b, sizeof(v3d) * (size_t)s->cap);
    }
    s->a[s->n] = a; s->b[s->n] = b; s->n++;
}

typedef int (*region_fn)(v3d p, const void *ctx);

/* out[0]: silhouettes of an upper lid/lip (normal pointing down there), out[1]: of a lower
 * lid/lip (normal pointing up). */
static void silhouette(const float *pos, const v3d *nrm, const uint32_t *tris, const int *sel, int nsel,
                       v3d axis, region_fn in_region, const void *ctx, segs out[2])
{
    for (int s = 0; s < nsel; s++) {
        const uint32_t *tv = tris + 3 * sel[s];
        v3d pts[3];
        int np = 0, upper = 0;
        for (int e = 0; e < 3; e++) {
            int a = (int)tv[e], b = (int)tv[(e + 1) % 3];
            double fa = vdot(nrm[a], axis), fb = vdot(nrm[b], axis);
            if ((fa < 0) != (fb < 0)) {
                double t = fa / (fa - fb);
                v3d pa = vget(pos, a), pb = vget(pos, b);
                /* at the silhouette the normal is across the view; it points down under an
                 * upper lid/lip and up over a lower one */
                if (np == 0) upper = nrm[a].y + t * (nrm[b].y - nrm[a].y) < 0;
                if (np < 3) pts[np++] = vadd(pa, vmul(vsub(pb, pa), t));
            }
        }
        if (np == 2 && in_region(pts[0], ctx) && in_region(pts[1], ctx)) seg_push(&out[upper ? 0 : 1], pts[0], pts[1]);
    }
}

static v3d closest_seg(v3d p, const segs *sets, int nsets, double *dist)
{
    double best = DBL_MAX;
    v3d bq = p;
    for (int k = 0; k < nsets; k++)
    for (int i = 0; i < sets[k].n; i++) {
        const segs *s = &sets[k];
        v3d ab = vsub(s->b[i], s->a[i]);
        double l2 = vdot(ab, ab), t = l2 > 0 ? vdot(vsub(p, s->a[i]), ab) / l2 : 0;
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        v3d q = vadd(s->a[i], vmul(ab, t));
        double d = vlen(vsub(q, p));
        if (d < best) { best = d; bq = q; }
    }
    *dist = best;
    return bq;
}

/* The silhouette point straight above/below p (same x): keeps the order of the contour
 * points along x, so snapped contours cannot fold. Falls back to the nearest point. */
static v3d vertical_seg(v3d p, const segs *s, double *dist)
{
    double best = DBL_MAX;
    v3d bq = p;
    for (int i = 0; i < s->n; i++) {
        v3d a = s->a[i], b = s->b[i];
        if ((a.x - p.x) * (b.x - p.x) > 0 || a.x == b.x) continue;
        double t = (p.x - a.x) / (b.x - a.x);
        v3d q = vadd(a, vmul(vsub(b, a), t));
        double d = vlen(vsub(q, p));
        if (d < best) { best = d; bq = q; }
    }
    if (best > 0.3) return closest_seg(p, s, 1, dist);
    *dist = best;
    return bq;
}

typedef struct eye_ctx { v3d c, a; } eye_ctx;
static int in_eye(v3d p, const void *ctx)
{
    const eye_ctx *e = ctx;
    v3d d = vsub(p, e->c);
    double h = vdot(d, e->a), r = vlen(d);
    return h > 0.2 && r < 2.3;
}
typedef struct mouth_ctx { double xmax, ylo, yhi, zmin; } mouth_ctx;
static int in_mouth(v3d p, const void *ctx)
{
    const mouth_ctx *m = ctx;
    return fabs(p.x) < m->xmax && p.y > m->ylo && p.y < m->yhi && p.z > m->zmin;
}

/* Gauss-Seidel on the membrane-regularised fit: minimise
 *   sum_i w_i |x0_i + d_i - c_i|^2 + lambda sum_edges |d_i - d_j|^2. */
static void solve_disp(int n, const v3d *x0, const v3d *c, const double *w, const int *adj_start,
                       const int *adj, double lambda, v3d *d, int sweeps)
{
    for (int s = 0; s < sweeps; s++)
        for (int i = 0; i < n; i++) {
            v3d acc = vmul(vsub(c[i], x0[i]), w[i]);
            int deg = adj_start[i + 1] - adj_start[i];
            for (int k = adj_start[i]; k < adj_start[i + 1]; k++) acc = vadd(acc, vmul(d[adj[k]], lambda));
            d[i] = vmul(acc, 1.0 / (w[i] + lambda * deg));
        }
}

/* The registration's working state, shared by its phases. */
typedef struct reg {
    const hm_reg_input *in;
    hm_build_report *rep;
    int n;          /* canonical vertices (FM_NV) */
    int *sel, nsel; /* the face part's triangles */
    grid g;         /* over the selected triangles */
    v3d *x0, *x, *c, *d; /* similarity-placed, current, closest, displacement */
    double *w;           /* ICP weights */
    v3d *nrm;            /* vertex normals of the face part (ICT welded vertices) */
    int *adj_start, *adj; /* canonical mesh adjacency (CSR) */
    int *ctri;
    double (*cb)[3];
    segs sil[3][2]; /* silhouettes: right lid, left lid, lips x upper, lower */
} reg;

/* Closest points of x[] on the face: sum and max of the distances (cm). */
static void reg_distances(reg *R, double *sum_out, double *max)
{
    double sum = 0, mx = 0;
    for (int i = 0; i < R->n; i++) {
        v3d q;
        double dd = grid_closest(&R->g, R->x[i], &R->ctri[i], R->cb[i], &q);
        sum += dd; mx = fmax(mx, dd);
    }
    *sum_out = sum;
    *max = mx;
}

/* 1. similarity from anchor pairs: x0 */
static void reg_similarity(reg *R)
{
    const hm_reg_input *in = R->in;
    static const int fm_a[8] = {33, 133, 362, 263, 4, 61, 291, 152}, ict_a[8] = {36, 39, 42, 45, 30, 48, 54, 8};
    v3d src[8], dst[8];
    for (int i = 0; i < 8; i++) {
        src[i] = vget(in->fm_v, fm_a[i]);
        dst[i] = vget(in->pos, hm_ict_to_welded(in->ict68[ict_a[i]]));
    }
    double s, Rm[3][3];
    v3d t;
    umeyama(src, dst, 8, &s, Rm, &t);
    R->rep->similarity_scale = s;
    for (int i = 0; i < R->n; i++) {
        v3d p = vget(in->fm_v, i);
        R->x0[i] = vadd(vmul(V(Rm[0][0] * p.x + Rm[0][1] * p.y + Rm[0][2] * p.z, Rm[1][0] * p.x + Rm[1][1] * p.y + Rm[1][2] * p.z,
                               Rm[2][0] * p.x + Rm[2][1] * p.y + Rm[2][2] * p.z), s), t);
    }
}

/* canonical mesh edges (adjacency, both directions, deduplicated) */
static int reg_edges(reg *R, sp_err *err)
{
    const hm_reg_input *in = R->in;
    const int n = R->n;
    int *adj_start = R->adj_start, *adj = R->adj;
    int ne = 0;
    int (*e)[2] = malloc(sizeof(int[2]) * 6 * FM_NT);
    if (!e) return sp_err_set(err, "out of memory");
    for (int t = 0; t < in->fm_nt; t++)
        for (int k = 0; k < 3; k++) {
            int a = (int)in->fm_tris[3 * t + k], b = (int)in->fm_tris[3 * t + (k + 1) % 3];
            e[ne][0] = a; e[ne][1] = b; ne++;
            e[ne][0] = b; e[ne][1] = a; ne++;
        }
    for (int i = 0; i < ne; i++) adj_start[e[i][0] + 1]++;
    for (int i = 0; i < n; i++) adj_start[i + 1] += adj_start[i];
    int *fill = calloc((size_t)n, sizeof(int));
    if (!fill) { free(e); return sp_err_set(err, "out of memory"); }
    for (int i = 0; i < ne; i++) {
        int a = e[i][0], b = e[i][1], dup = 0;
        for (int k = adj_start[a]; k < adj_start[a] + fill[a]; k++) dup |= adj[k] == b;
        if (!dup) adj[adj_start[a] + fill[a]++] = b;
    }
    /* compact */
    int o = 0;
    int *ns = malloc(sizeof(int) * (size_t)(n + 1));
    if (!ns) { free(e); free(fill); return sp_err_set(err, "out of memory"); }
    for (int i = 0; i < n; i++) {
        ns[i] = o;
        for (int k = 0; k < fill[i]; k++) adj[o++] = adj[adj_start[i] + k];
    }
    ns[n] = o;
    memcpy(adj_start, ns, sizeof(int) * (size_t)(n + 1));
    free(ns); free(fill); free(e);
    return 0;
}

/* 2. non-rigid ICP, stiff to loose: d, then x = x0 + d */
static void reg_icp(reg *R)
{
    static const double lambdas[] = {30, 10, 3, 1, 0.5};
    for (int li = 0; li < 5; li++)
        for (int it = 0; it < 6; it++) {
            for (int i = 0; i < R->n; i++) {
                R->x[i] = vadd(R->x0[i], R->d[i]);
                double dd = grid_closest(&R->g, R->x[i], &R->ctri[i], R->cb[i], &R->c[i]);
                R->w[i] = dd < 1.0 ? 1.0 : 0.05; /* far points: probably no ICT counterpart */
            }
            solve_disp(R->n, R->x0, R->c, R->w, R->adj_start, R->adj, lambdas[li], R->d, 30);
        }
    for (int i = 0; i < R->n; i++) R->x[i] = vadd(R->x0[i], R->d[i]);
}

/* 3a. the lid margins' and the inner lips' silhouettes on the face */
static int reg_silhouettes(reg *R, sp_err *err)
{
    const hm_reg_input *in = R->in;
    v3d *nrm = R->nrm;
    segs (*sil)[2] = R->sil;
    /* vertex normals of the face part */
    for (int s = 0; s < R->nsel; s++) {
        const uint32_t *tv = in->wtris + 3 * R->sel[s];
        v3d a = vget(in->pos, (int)tv[0]), b = vget(in->pos, (int)tv[1]), cc = vget(in->pos, (int)tv[2]);
        v3d fnm = vcross(vsub(b, a), vsub(cc, a));
        for (int k = 0; k < 3; k++) nrm[tv[k]] = vadd(nrm[tv[k]], fnm);
    }
    for (int i = 0; i < in->nv0; i++) nrm[i] = vnorm(nrm[i]);
    eye_ctx ec[2];
    for (int e = 0; e < 2; e++) {
        const hm_eye *E = &in->eyes[e];
        v3d s3 = V(0, 0, 0);
        for (int i = E->rot_lo; i < E->rot_hi; i++) s3 = vadd(s3, vget(in->pos, i));
        ec[e].c = vadd(vmul(s3, 1.0 / (E->rot_hi - E->rot_lo)), vmul(V(E->centre_off[0], E->centre_off[1], E->centre_off[2]), 100.0));
        ec[e].a = V(E->axis[0], E->axis[1], E->axis[2]);
        silhouette(in->pos, nrm, in->wtris, R->sel, R->nsel, ec[e].a, in_eye, &ec[e], sil[e]);
    }
    v3d mc0 = vget(in->pos, hm_ict_to_welded(in->ict68[48])), mc1 = vget(in->pos, hm_ict_to_welded(in->ict68[54]));
    v3d lu = vget(in->pos, hm_ict_to_welded(in->ict68[51])), ll = vget(in->pos, hm_ict_to_welded(in->ict68[57]));
    mouth_ctx mctx = {fmax(fabs(mc0.x), fabs(mc1.x)) + 0.2, ll.y, lu.y, fmin(mc0.z, mc1.z) - 0.3};
    silhouette(in->pos, nrm, in->wtris, R->sel, R->nsel, V(0, 0, 1), in_mouth, &mctx, sil[2]);
    if (getenv("HM_DEBUG_SIL")) {
        FILE *df = fopen(getenv("HM_DEBUG_SIL"), "w");
        for (int l = 0; df && l < 3; l++)
            for (int u2 = 0; u2 < 2; u2++)
                for (int i = 0; i < sil[l][u2].n; i++)
                    fprintf(df, "%d %d %f %f %f %f %f %f\n", l, u2, sil[l][u2].a[i].x, sil[l][u2].a[i].y, sil[l][u2].a[i].z, sil[l][u2].b[i].x, sil[l][u2].b[i].y, sil[l][u2].b[i].z);
        for (int i = 0; df && i < R->n; i++) fprintf(df, "p %d %f %f %f\n", i, R->x[i].x, R->x[i].y, R->x[i].z);
        if (df) fclose(df);
    }
    for (int l = 0; l < 3; l++)
        if (sil[l][0].n < 5 || sil[l][1].n < 5)
            return sp_err_set(err, "landmark registration: %s silhouettes not found (%d upper, %d lower segments)",
                              l == 2 ? "lip" : "lid", sil[l][0].n, sil[l][1].n);
    return 0;
}

/* 3b. where each lid-margin and inner-lip point goes (fixed[i] = 1 for those) */
static void reg_snap_targets(const reg *R, char fixed[FM_NV], v3d target[FM_NV])
{
    const hm_reg_input *in = R->in;
    const segs (*sil)[2] = (const segs(*)[2])R->sil;
    const v3d *x = R->x;
    const int (*lists[3])[9] = {eye_r, eye_l, lips_in};
    /* corners (33/133, 263/362, 78/308): the silhouette's lateral and medial extremes,
     * where the upper and lower margins meet */
    v3d ext[3][2];
    for (int l = 0; l < 3; l++) {
        ext[l][0] = V(1e9, 0, 0);
        ext[l][1] = V(-1e9, 0, 0);
        for (int u2 = 0; u2 < 2; u2++)
            for (int i = 0; i < sil[l][u2].n; i++) {
                v3d q[2] = {sil[l][u2].a[i], sil[l][u2].b[i]};
                for (int j = 0; j < 2; j++) {
                    if (q[j].x < ext[l][0].x) ext[l][0] = q[j];
                    if (q[j].x > ext[l][1].x) ext[l][1] = q[j];
                }
            }
    }
    for (int l = 0; l < 3; l++)
        for (int g2 = 0; g2 < 3; g2++)
            for (int k = 0; k < (l == 2 ? lips_n : contour_n)[g2]; k++) {
                int i = lists[l][g2][k];
                double dd;
                /* corners: the nearer extreme; upper points: the upper silhouette; lower: lower */
                if (g2 == 0) {
                    double d0 = vlen(vsub(x[i], ext[l][0])), d1 = vlen(vsub(x[i], ext[l][1]));
                    target[i] = d0 < d1 ? ext[l][0] : ext[l][1];
                    /* the medial canthus lies beyond the eyeball's silhouette, past the
                     * caruncle (ICT's eye-socket part): there ICT's own corner is the
                     * canthus (its lateral corners agree with the silhouette to 0.3 mm) */
                    if (i == 133) target[i] = vget(in->pos, hm_ict_to_welded(in->ict68[39]));
                    if (i == 362) target[i] = vget(in->pos, hm_ict_to_welded(in->ict68[42]));
                } else
                    target[i] = vertical_seg(x[i], &sil[l][g2 - 1], &dd);
                fixed[i] = 1;
            }
    /* Near the mouth corners the two lips' silhouettes cross in the frontal view (the
     * contact line runs back into the commissure): there the lips touch, and MediaPipe's
     * upper and lower inner-lip points meet, so an upper point never ends below its lower
     * partner. */
    for (int k = 0; k < 9; k++) {
        int u = lips_in[1][k], lo = lips_in[2][k];
        if (target[u].y < target[lo].y + 0.01) {
            v3d mid = vmul(vadd(target[u], target[lo]), 0.5);
            target[u] = vadd(mid, V(0, 0.005, 0));
            target[lo] = vsub(mid, V(0, 0.005, 0));
        }
    }
}

/* 3. snap lid margins and inner lips onto silhouettes: a constrained ICP round, snapped points
 * held, the rest follow smoothly */
static int reg_snap(reg *R, sp_err *err)
{
    if (reg_silhouettes(R, err)) return -1;
    char fixed[FM_NV] = {0};
    v3d target[FM_NV];
    reg_snap_targets(R, fixed, target);
    for (int it = 0; it < 6; it++) {
        for (int i = 0; i < R->n; i++) {
            R->x[i] = vadd(R->x0[i], R->d[i]);
            if (fixed[i]) { R->c[i] = target[i]; R->w[i] = 50.0; continue; }
            double dd = grid_closest(&R->g, R->x[i], &R->ctri[i], R->cb[i], &R->c[i]);
            R->w[i] = dd < 1.0 ? 1.0 : 0.05;
        }
        solve_disp(R->n, R->x0, R->c, R->w, R->adj_start, R->adj, 0.5, R->d, 30);
    }
    for (int i = 0; i < R->n; i++) {
        R->x[i] = vadd(R->x0[i], R->d[i]);
        if (fixed[i]) R->x[i] = target[i];
    }
    return 0;
}

/* 4. project onto the face and store barycentrics; then the eye corners vs ICT */
static void reg_project(reg *R, int32_t *lm_vid, float *lm_w, float *lm_out)
{
    const hm_reg_input *in = R->in;
    double sum = 0, mx = 0;
    for (int i = 0; i < R->n; i++) {
        v3d q;
        double dd = grid_closest(&R->g, R->x[i], &R->ctri[i], R->cb[i], &q);
        sum += dd; mx = fmax(mx, dd);
        const uint32_t *tv = in->wtris + 3 * R->ctri[i];
        for (int k = 0; k < 3; k++) { lm_vid[3 * i + k] = (int32_t)tv[k]; lm_w[3 * i + k] = (float)R->cb[i][k]; }
        lm_out[3 * i] = (float)q.x; lm_out[3 * i + 1] = (float)q.y; lm_out[3 * i + 2] = (float)q.z;
    }
    R->rep->snap_mean_mm = 10 * sum / R->n;
    R->rep->snap_max_mm = 10 * mx;

    static const int fm_c[4] = {33, 133, 362, 263}, ict_c[4] = {36, 39, 42, 45};
    double s2 = 0, m2 = 0;
    for (int k = 0; k < 4; k++) {
        v3d p = vget(lm_out, fm_c[k]), q = vget(in->pos, hm_ict_to_welded(in->ict68[ict_c[k]]));
        double dd = vlen(vsub(p, q));
        s2 += dd; m2 = fmax(m2, dd);
    }
    R->rep->eye_corner_mean_mm = 10 * s2 / 4;
    R->rep->eye_corner_max_mm = 10 * m2;
}

/* iris points of eye e on the opaque eyeball shell */
static int reg_iris(const hm_reg_input *in, int e, int32_t *lm_vid, float *lm_w, float *lm_out, sp_err *err)
{
    const hm_eye *E = &in->eyes[e];
    int base = e == HM_EYE_RIGHT ? 468 : 473;
    v3d s3 = V(0, 0, 0);
    for (int i = E->rot_lo; i < E->rot_hi; i++) s3 = vadd(s3, vget(in->pos, i));
    v3d cc = vadd(vmul(s3, 1.0 / (E->rot_hi - E->rot_lo)), vmul(V(E->centre_off[0], E->centre_off[1], E->centre_off[2]), 100.0));
    v3d a = V(E->axis[0], E->axis[1], E->axis[2]);
    int part = e == HM_EYE_RIGHT ? HM_PART_EYEBALL_RIGHT : HM_PART_EYEBALL_LEFT;
    /* plane of the iris disc: mean axial height of the shell's front between 0.45 and 0.6 cm */
    double hs = 0;
    int hn = 0;
    for (int t = 0; t < in->nt; t++) {
        if (in->tri_part[t] != part) continue;
        for (int k = 0; k < 3; k++) {
            v3d dv = vsub(vget(in->pos, (int)in->wtris[3 * t + k]), cc);
            double h = vdot(dv, a), rho = vlen(vsub(dv, vmul(a, h)));
            if (h > 0 && rho > 0.45 && rho < 0.6) { hs += h; hn++; }
        }
    }
    if (!hn) return sp_err_set(err, "landmark registration: no iris disc found on eye %d", e);
    v3d pc = vadd(cc, vmul(a, hs / hn));
    v3d ux = vnorm(vsub(V(1, 0, 0), vmul(a, a.x))), uy = vnorm(vcross(a, ux));
    v3d dirs[4] = {ux, uy, vmul(ux, -1), vmul(uy, -1)};
    for (int r = 0; r < 4; r++) {
        v3d target = vadd(pc, vmul(dirs[r], 0.6));
        double best = DBL_MAX, bb[3] = {0};
        int bt = -1;
        v3d bq = target;
        for (int t = 0; t < in->nt; t++) {
            if (in->tri_part[t] != part) continue;
            const uint32_t *tv = in->wtris + 3 * t;
            double b3[3];
            v3d q = closest_tri(target, vget(in->pos, (int)tv[0]), vget(in->pos, (int)tv[1]), vget(in->pos, (int)tv[2]), b3);
            double dd = vlen(vsub(q, target));
            if (dd < best) { best = dd; bt = t; memcpy(bb, b3, sizeof bb); bq = q; }
        }
        int li = base + 1 + r;
        for (int k = 0; k < 3; k++) { lm_vid[3 * li + k] = (int32_t)in->wtris[3 * bt + k]; lm_w[3 * li + k] = (float)bb[k]; }
        lm_out[3 * li] = (float)bq.x; lm_out[3 * li + 1] = (float)bq.y; lm_out[3 * li + 2] = (float)bq.z;
    }
    for (int k = 0; k < 3; k++) { lm_vid[3 * base + k] = -1; lm_w[3 * base + k] = 0; }
    for (int k = 0; k < 3; k++) {
        float s = 0;
        for (int r = 1; r <= 4; r++) s += lm_out[3 * (base + r) + k];
        lm_out[3 * base + k] = 0.25f * s;
    }
    return 0;
}

static void reg_free(reg *R)
{
    grid_free(&R->g);
    for (int k = 0; k < 3; k++)
        for (int j = 0; j < 2; j++) { free(R->sil[k][j].a); free(R->sil[k][j].b); }
    free(R->sel); free(R->x0); free(R->x); free(R->c); free(R->d); free(R->w); free(R->nrm);
    free(R->adj_start); free(R->adj); free(R->ctri); free(R->cb);
}

int hm_register_landmarks(const hm_reg_input *in, int32_t *lm_vid, float *lm_w,
                          float *lm_out, hm_build_report *rep, sp_err *err)
{
    int rc = -1;
    reg R;
    memset(&R, 0, sizeof R);
    R.in = in;
    R.rep = rep;
    R.n = FM_NV;
    const size_t n = FM_NV;
    R.sel = malloc(sizeof(int) * (size_t)in->nt);
    R.x0 = malloc(sizeof(v3d) * n);
    R.x = malloc(sizeof(v3d) * n);
    R.c = malloc(sizeof(v3d) * n);
    R.d = calloc(n, sizeof(v3d));
    R.w = malloc(sizeof(double) * n);
    R.nrm = calloc((size_t)in->nv0, sizeof(v3d));
    R.adj_start = calloc(n + 1, sizeof(int));
    R.adj = malloc(sizeof(int) * 6 * FM_NT);
    R.ctri = malloc(sizeof(int) * n);
    R.cb = malloc(sizeof(double[3]) * n);
    if (!R.sel || !R.x0 || !R.x || !R.c || !R.d || !R.w || !R.nrm || !R.adj_start || !R.adj || !R.ctri || !R.cb) { sp_err_set(err, "out of memory"); goto done; }
    for (int t = 0; t < in->nt; t++) if (in->tri_part[t] == HM_PART_FACE) R.sel[R.nsel++] = t;
    if (grid_build(&R.g, in->pos, in->wtris, R.sel, R.nsel, 0.5)) { sp_err_set(err, "out of memory"); goto done; }

    double sum, max;
    reg_similarity(&R);
    memcpy(R.x, R.x0, sizeof(v3d) * n);
    reg_distances(&R, &sum, &max);
    rep->rigid_mean_mm = 10 * sum / R.n;
    rep->rigid_max_mm = 10 * max;
    if (reg_edges(&R, err)) goto done;
    reg_icp(&R);
    reg_distances(&R, &sum, &max);
    rep->icp_mean_mm = 10 * sum / R.n;
    rep->icp_max_mm = 10 * max;
    if (reg_snap(&R, err)) goto done;
    reg_project(&R, lm_vid, lm_w, lm_out);
    for (int e = 0; e < 2; e++)
        if (reg_iris(in, e, lm_vid, lm_w, lm_out, err)) goto done;
    rc = 0;
done:
    reg_free(&R);
    return rc;
}
