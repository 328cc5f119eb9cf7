/* hr_scalp: scalp parameterisation, root frames and the head obstacle (see hr_scalp.h).
 *
 * The uv lookup is a uniform 2D grid over the scalp disc holding, per cell, the candidate
 * triangles whose projected bounding box overlaps it (CSR arrays); a query tests the few
 * candidates with 2D barycentrics and keeps the one nearest C, so the scalp is the surface a
 * ray from C sees first (the skull, not the back of an ear).
 * The obstacle map is built by rasterising every outer triangle of the posed mesh into the
 * spherical grid (its vertices' angle bounding box) and intersecting the cell-centre rays
 * with it: linear in triangles, no acceleration structure needed. */
#include "hr_scalp.h"

#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "sp_labels.h"

#define PI_F 3.14159265358979323846f
#define TILT_RAD (15.0f * PI_F / 180.f)
#define THETA_MAX (130.0f * PI_F / 180.f)
#define GRID 96
#define OBS_NT 128
#define OBS_NP 256
/* cylindrical map: rows of height from CYL_Y0 to CYL_Y0 + CYL_NY * CYL_DY (relative to the
 * posed centre), used below CYL_YMAX where the head's horizontal slices are star-shaped */
#define CYL_NY 200
#define CYL_DY 0.0025f
#define CYL_Y0 (-0.35f)
#define CYL_NP 256
#define CYL_YMAX 0.045f
#define SPH_DYMIN (-0.25f)
#define SPH_DZMIN 0.35f

static const float C_M[3] = {0.f, 0.05f, 0.f};

int hr_label_is_outer(int label)
{
    switch (label) {
    case SP_LABEL_SKIN: case SP_LABEL_NOSE: case SP_LABEL_LIP_UPPER: case SP_LABEL_LIP_LOWER:
    case SP_LABEL_EYELID_LEFT: case SP_LABEL_EYELID_RIGHT: case SP_LABEL_EYEBROW_LEFT:
    case SP_LABEL_EYEBROW_RIGHT: case SP_LABEL_EAR_LEFT: case SP_LABEL_EAR_RIGHT: case SP_LABEL_NECK:
    case SP_LABEL_SCALP:
        return 1;
    default:
        return 0;
    }
}

void hr_scalp_centre(float c[3])
{
    c[0] = C_M[0];
    c[1] = C_M[1];
    c[2] = C_M[2];
}

static void pole_frame(float P[3], float Ex[3], float Ef[3])
{
    P[0] = 0.f; P[1] = cosf(TILT_RAD); P[2] = -sinf(TILT_RAD);
    Ex[0] = 1.f; Ex[1] = 0.f; Ex[2] = 0.f;
    Ef[0] = 0.f; Ef[1] = sinf(TILT_RAD); Ef[2] = cosf(TILT_RAD);
}

static float uv_of_dir(const float d[3], float *u, float *v)
{
    float P[3], Ex[3], Ef[3];
    pole_frame(P, Ex, Ef);
    float cp = d[0] * P[0] + d[1] * P[1] + d[2] * P[2];
    float th = acosf(cp < -1.f ? -1.f : (cp > 1.f ? 1.f : cp));
    float rho = sinf(0.5f * th) / sinf(0.5f * THETA_MAX);
    float a = d[0] * Ex[0] + d[1] * Ex[1] + d[2] * Ex[2], b = d[0] * Ef[0] + d[1] * Ef[1] + d[2] * Ef[2];
    float nrm = sqrtf(a * a + b * b);
    if (nrm < 1e-9f) { a = 1.f; b = 0.f; nrm = 1.f; }
    *u = 0.5f + 0.5f * rho * a / nrm;
    *v = 0.5f - 0.5f * rho * b / nrm;
    return rho;
}

float hr_scalp_uv_of(const float p_m[3], float *u, float *v)
{
    float d[3] = {p_m[0] - C_M[0], p_m[1] - C_M[1], p_m[2] - C_M[2]};
    float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (l < 1e-9f) { *u = *v = 0.5f; return 0.f; }
    for (int k = 0; k < 3; k++) d[k] /= l;
    return uv_of_dir(d, u, v);
}

void hr_scalp_dir_of(float u, float v, float d[3])
{
    float P[3], Ex[3], Ef[3];
    pole_frame(P, Ex, Ef);
    float x = 2.f * (u - 0.5f), y = -2.f * (v - 0.5f);
    float rho = sqrtf(x * x + y * y);
    float s = rho * sinf(0.5f * THETA_MAX);
    if (s > 1.f) s = 1.f;
    float th = 2.f * asinf(s);
    float ca = rho > 1e-9f ? x / rho : 1.f, sa = rho > 1e-9f ? y / rho : 0.f;
    float st = sinf(th), ct = cosf(th);
    for (int k = 0; k < 3; k++) d[k] = ct * P[k] + st * (ca * Ex[k] + sa * Ef[k]);
}

struct hr_scalp {
    int nverts, ntris;
    float *vuv;       /* nverts*2 scalp uv of every vertex (meaningful on the cap) */
    float *vrad;      /* nverts distance from C (template, metres) */
    int *cell_start;  /* GRID*GRID+1 */
    int *cell_tris;
    const int *tris;  /* = tris_copy */
    int *tris_copy;
    unsigned char *outer; /* ntris: 1 outer skin, 2 outer skin of an ear */
    int flip;         /* 1 if the mesh winds clockwise seen from outside */
};

static void tri_normal(const float *p0, const float *p1, const float *p2, float n[3])
{
    float e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    float e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

/* Positions (in metres) must be finite and within 1 km: a NaN or an overflowed value would
 * reach float-to-int conversions of the obstacle maps (undefined behaviour) and, through the
 * strands, Embree. Returns the first bad vertex or -1. */
#define HR_MAX_COORD_M 1000.f
static long bad_vertex(const float *x, long nv, float unit_m, const float *R, const float *t)
{
    for (long i = 0; i < 3 * nv; i++)
        if (!(fabsf(x[i] * unit_m) <= HR_MAX_COORD_M)) return i / 3;
    for (int k = 0; R && k < 9; k++)
        if (!(fabsf(R[k]) <= 1.01f)) return nv; /* pose: reported as vertex nv */
    for (int k = 0; t && k < 3; k++)
        if (!(fabsf(t[k] * unit_m) <= HR_MAX_COORD_M)) return nv;
    return -1;
}

static int bad_vertex_err(const char *what, const float *x, long nv, long i, sp_err *err)
{
    if (i >= nv) return sp_err_input(err, "hair: the %s's pose is non-finite or not a rotation: the head mesh is corrupt", what);
    return sp_err_input(err, "hair: %s vertex %ld is non-finite or farther than %g m (%g, %g, %g): the head mesh is corrupt",
                        what, i, (double)HR_MAX_COORD_M, (double)x[3 * i], (double)x[3 * i + 1], (double)x[3 * i + 2]);
}

/* scalp UV, radius from C and polar angle of every template vertex */
static void scalp_vertices(const hr_mesh *m, hr_scalp *s, float *vth)
{
    for (int i = 0; i < m->nverts; i++) {
        float p[3] = {m->tmpl[i * 3] * m->unit_m, m->tmpl[i * 3 + 1] * m->unit_m, m->tmpl[i * 3 + 2] * m->unit_m};
        float rho = hr_scalp_uv_of(p, &s->vuv[i * 2], &s->vuv[i * 2 + 1]);
        float dx = p[0] - C_M[0], dy = p[1] - C_M[1], dz = p[2] - C_M[2];
        s->vrad[i] = sqrtf(dx * dx + dy * dy + dz * dz);
        float sn = rho * sinf(0.5f * THETA_MAX);
        vth[i] = sn >= 1.f ? PI_F : 2.f * asinf(sn);
    }
}

/* outer-skin class of triangle t: 0 not outer skin, 1 outer skin, 2 ear */
static unsigned char scalp_tri_outer(const hr_mesh *m, int t)
{
    const int *v = m->tris + t * 3;
    unsigned char o = m->tri_label ? (unsigned char)hr_label_is_outer(m->tri_label[t]) : 1;
    if (m->tri_outer) o = m->tri_outer[t] > 2 ? 1 : m->tri_outer[t];
    if (o && !m->tri_outer) { /* ears: by label, or by the ICT template's ear box */
        int ear;
        if (m->tri_label) {
            ear = m->tri_label[t] == SP_LABEL_EAR_LEFT || m->tri_label[t] == SP_LABEL_EAR_RIGHT;
        } else {
            float cx = 0, cy = 0, cz = 0;
            for (int k = 0; k < 3; k++) {
                cx += m->tmpl[v[k] * 3] * m->unit_m / 3.f;
                cy += m->tmpl[v[k] * 3 + 1] * m->unit_m / 3.f;
                cz += m->tmpl[v[k] * 3 + 2] * m->unit_m / 3.f;
            }
            ear = fabsf(cx) > 0.066f && cy > -0.025f && cy < 0.075f && cz > -0.035f && cz < 0.03f;
        }
        if (ear) o = 2;
    }
    return o;
}

/* outer flags of every triangle, and the winding: majority vote of outward-facing over the cap */
static int scalp_outer_winding(const hr_mesh *m, hr_scalp *s, const float *vth, sp_err *err)
{
    long pos = 0, neg = 0;
    for (int t = 0; t < m->ntris; t++) {
        const int *v = m->tris + t * 3;
        if (v[0] < 0 || v[1] < 0 || v[2] < 0 || v[0] >= m->nverts || v[1] >= m->nverts || v[2] >= m->nverts)
            return sp_err_set(err, "hair scalp: triangle %d has a vertex index out of range", t);
        s->outer[t] = scalp_tri_outer(m, t);
        if (!s->outer[t]) continue;
        const float *p0 = m->tmpl + v[0] * 3, *p1 = m->tmpl + v[1] * 3, *p2 = m->tmpl + v[2] * 3;
        float n[3], c[3];
        tri_normal(p0, p1, p2, n);
        for (int k = 0; k < 3; k++) c[k] = (p0[k] + p1[k] + p2[k]) / 3.f * m->unit_m - C_M[k];
        float d = n[0] * c[0] + n[1] * c[1] + n[2] * c[2];
        float lim = 115.f * PI_F / 180.f;
        if (vth[v[0]] < lim && vth[v[1]] < lim && vth[v[2]] < lim) { if (d > 0) pos++; else neg++; }
    }
    s->flip = neg > pos;
    return 0;
}

/* template vertex normals (unnormalised sums) over the outer triangles, outwards */
static void scalp_vertex_normals(const hr_mesh *m, const hr_scalp *s, float *vn)
{
    for (int t = 0; t < m->ntris; t++) {
        if (!s->outer[t]) continue;
        const int *v = m->tris + t * 3;
        float n[3];
        tri_normal(m->tmpl + v[0] * 3, m->tmpl + v[1] * 3, m->tmpl + v[2] * 3, n);
        if (s->flip) for (int k = 0; k < 3; k++) n[k] = -n[k];
        for (int c = 0; c < 3; c++)
            for (int k = 0; k < 3; k++) vn[v[c] * 3 + k] += n[k];
    }
}

/* Is outer triangle v a scalp triangle: facing away from C, and no vertex normal facing
 * inwards (ear folds), so the interpolated root normal always points away from C? */
static int scalp_is_candidate(const hr_mesh *m, const hr_scalp *s, const float *vn, const int *v)
{
    const float *p0 = m->tmpl + v[0] * 3, *p1 = m->tmpl + v[1] * 3, *p2 = m->tmpl + v[2] * 3;
    float n[3], c[3];
    tri_normal(p0, p1, p2, n);
    if (s->flip) for (int k = 0; k < 3; k++) n[k] = -n[k];
    for (int k = 0; k < 3; k++) c[k] = (p0[k] + p1[k] + p2[k]) / 3.f * m->unit_m - C_M[k];
    float ln = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), lc = sqrtf(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    if (!(ln > 0.f) || (n[0] * c[0] + n[1] * c[1] + n[2] * c[2]) < 0.1f * ln * lc) return 0;
    for (int k = 0; k < 3; k++) {
        const float *q = m->tmpl + v[k] * 3, *qn = vn + v[k] * 3;
        float d = (q[0] * m->unit_m - C_M[0]) * qn[0] + (q[1] * m->unit_m - C_M[1]) * qn[1] +
                  (q[2] * m->unit_m - C_M[2]) * qn[2];
        if (!(d > 0.f)) return 0;
    }
    return 1;
}

/* The scalp triangles binned into the GRID x GRID cells of scalp UV their bounding boxes
 * touch: pass 0 picks the candidates and counts, pass 1 fills (cell_start, cell_tris). */
static int scalp_cells(const hr_mesh *m, hr_scalp *s, const float *vth, const float *vn, unsigned char *cand,
                       sp_err *err)
{
    float lim = THETA_MAX + 5.f * PI_F / 180.f;
    long total = 0;
    for (int pass = 0; pass < 2; pass++) {
        int *fill = NULL;
        if (pass == 1) {
            for (int c = 0; c < GRID * GRID; c++) s->cell_start[c + 1] += s->cell_start[c];
            total = s->cell_start[GRID * GRID];
            s->cell_tris = malloc(sizeof(int) * (size_t)(total > 0 ? total : 1));
            fill = malloc(sizeof(int) * GRID * GRID);
            if (!s->cell_tris || !fill) {
                free(fill);
                return sp_err_set(err, "hair scalp: out of memory");
            }
            memcpy(fill, s->cell_start, sizeof(int) * GRID * GRID);
        }
        for (int t = 0; t < m->ntris; t++) {
            const int *v = m->tris + t * 3;
            if (!s->outer[t]) continue;
            if (!(vth[v[0]] <= lim && vth[v[1]] <= lim && vth[v[2]] <= lim)) continue;
            if (pass == 0) {
                if (!scalp_is_candidate(m, s, vn, v)) continue;
                cand[t] = 1;
            } else if (!cand[t]) {
                continue;
            }
            float umin = FLT_MAX, umax = -FLT_MAX, wmin = FLT_MAX, wmax = -FLT_MAX;
            for (int k = 0; k < 3; k++) {
                float uu = s->vuv[v[k] * 2], vv = s->vuv[v[k] * 2 + 1];
                umin = fminf(umin, uu); umax = fmaxf(umax, uu);
                wmin = fminf(wmin, vv); wmax = fmaxf(wmax, vv);
            }
            int i0 = (int)floorf(umin * GRID), i1 = (int)floorf(umax * GRID);
            int j0 = (int)floorf(wmin * GRID), j1 = (int)floorf(wmax * GRID);
            i0 = i0 < 0 ? 0 : i0; j0 = j0 < 0 ? 0 : j0;
            i1 = i1 >= GRID ? GRID - 1 : i1; j1 = j1 >= GRID ? GRID - 1 : j1;
            for (int j = j0; j <= j1; j++)
                for (int i = i0; i <= i1; i++) {
                    if (pass == 0) s->cell_start[j * GRID + i + 1]++;
                    else s->cell_tris[fill[j * GRID + i]++] = t;
                }
        }
        free(fill);
    }
    return 0;
}

int hr_scalp_build(const hr_mesh *m, hr_scalp **out, sp_err *err)
{
    *out = NULL;
    if (!m || !m->tmpl || !m->tris || m->nverts <= 0 || m->ntris <= 0 || !(m->unit_m > 0.f))
        return sp_err_set(err, "hair scalp: empty or invalid head mesh view");
    long bad = bad_vertex(m->tmpl, m->nverts, m->unit_m, NULL, NULL);
    if (bad >= 0) return bad_vertex_err("template head", m->tmpl, m->nverts, bad, err);
    hr_scalp *s = calloc(1, sizeof *s);
    if (!s) return sp_err_set(err, "hair scalp: out of memory");
    s->nverts = m->nverts;
    s->ntris = m->ntris;
    s->vuv = malloc(sizeof(float) * 2 * (size_t)m->nverts);
    s->vrad = malloc(sizeof(float) * (size_t)m->nverts);
    s->tris_copy = malloc(sizeof(int) * 3 * (size_t)m->ntris);
    s->outer = calloc((size_t)m->ntris, 1);
    s->cell_start = calloc(GRID * GRID + 1, sizeof(int));
    unsigned char *cand = calloc((size_t)m->ntris, 1);
    float *vth = malloc(sizeof(float) * (size_t)m->nverts);
    float *vn = calloc(3 * (size_t)m->nverts, sizeof(float));
    int rc = -1;
    if (!s->vuv || !s->vrad || !s->tris_copy || !s->outer || !s->cell_start || !cand || !vth || !vn) {
        sp_err_set(err, "hair scalp: out of memory");
        goto done;
    }
    memcpy(s->tris_copy, m->tris, sizeof(int) * 3 * (size_t)m->ntris);
    s->tris = s->tris_copy;
    scalp_vertices(m, s, vth);
    if (scalp_outer_winding(m, s, vth, err)) goto done;
    scalp_vertex_normals(m, s, vn);
    if (scalp_cells(m, s, vth, vn, cand, err)) goto done;
    rc = 0;
done:
    free(vn);
    free(cand);
    free(vth);
    if (rc) hr_scalp_free(s);
    else *out = s;
    return rc;
}

void hr_scalp_free(hr_scalp *s)
{
    if (!s) return;
    free(s->vuv);
    free(s->vrad);
    free(s->cell_start);
    free(s->cell_tris);
    free(s->tris_copy);
    free(s->outer);
    free(s);
}

int hr_scalp_locate(const hr_scalp *s, float u, float v, int *tri, float bary[3])
{
    float x = 2.f * (u - 0.5f), y = 2.f * (v - 0.5f);
    if (x * x + y * y > 1.f) return -1;
    int i = (int)floorf(u * GRID), j = (int)floorf(v * GRID);
    if (i < 0 || j < 0 || i >= GRID || j >= GRID) return -1;
    float best = FLT_MAX;
    int found = -1;
    for (int c = s->cell_start[j * GRID + i]; c < s->cell_start[j * GRID + i + 1]; c++) {
        int t = s->cell_tris[c];
        const int *vi = s->tris + t * 3;
        const float *a = s->vuv + vi[0] * 2, *b = s->vuv + vi[1] * 2, *cc = s->vuv + vi[2] * 2;
        float d = (b[1] - cc[1]) * (a[0] - cc[0]) + (cc[0] - b[0]) * (a[1] - cc[1]);
        if (fabsf(d) < 1e-14f) continue;
        float l0 = ((b[1] - cc[1]) * (u - cc[0]) + (cc[0] - b[0]) * (v - cc[1])) / d;
        float l1 = ((cc[1] - a[1]) * (u - cc[0]) + (a[0] - cc[0]) * (v - cc[1])) / d;
        float l2 = 1.f - l0 - l1;
        const float eps = -1e-5f;
        if (l0 < eps || l1 < eps || l2 < eps) continue;
        float r = l0 * s->vrad[vi[0]] + l1 * s->vrad[vi[1]] + l2 * s->vrad[vi[2]];
        if (r < best) {
            best = r;
            found = t;
            bary[0] = l0; bary[1] = l1; bary[2] = l2;
        }
    }
    if (found < 0) return -1;
    for (int k = 0; k < 3; k++) bary[k] = bary[k] < 0.f ? 0.f : bary[k];
    float sum = bary[0] + bary[1] + bary[2];
    for (int k = 0; k < 3; k++) bary[k] /= sum;
    *tri = found;
    return 0;
}

struct hr_posed {
    int nverts;
    const int *tris;
    float *pos;   /* metres */
    float *nrm;   /* per vertex, unit */
    float *tan;   /* per vertex, d pos / d v direction (unnormalised sum) */
    float c[3];   /* centre, in the head's unposed frame (the frame of the obstacle maps) */
    float R[9], t[3]; /* pose: world = R local + t (identity when none) */
    float *loc;   /* nverts*3 positions in the unposed frame (for the maps) */
    float *rad;   /* OBS_NT*OBS_NP first-hit radius, 0 = none */
    float *cyl;   /* CYL_NY*CYL_NP: horizontal first-hit distance from the vertical axis (ears: last hit) */
    float *cyl_ear; /* same, farthest hit on ear triangles (merged into cyl after the build) */
    float sph_max;  /* max of rad */
    float cyl_rowmax[CYL_NY]; /* max of each cyl row */
};

/* atan2 to ~1e-4 rad (a cell of the maps is 0.012-0.025 rad): the obstacle lookups run for
 * every control point, and libm's atan2/acos were most of their cost. */
static float fast_atan2(float y, float x)
{
    float ax = fabsf(x), ay = fabsf(y), mx = fmaxf(ax, ay), mn = fminf(ax, ay);
    if (mx <= 0.f) return 0.f;
    float a = mn / mx, s = a * a;
    float r = ((-0.0464964749f * s + 0.15931422f) * s - 0.327622764f) * s * a + a;
    if (ay > ax) r = 1.57079637f - r;
    if (x < 0.f) r = 3.14159274f - r;
    return y < 0.f ? -r : r;
}

static void dir_angles(const float d[3], float *al, float *be)
{
    float y = d[1] < -1.f ? -1.f : (d[1] > 1.f ? 1.f : d[1]);
    *al = fast_atan2(sqrtf(fmaxf(0.f, 1.f - y * y)), y);
    *be = fast_atan2(d[0], d[2]);
}

static float g_sph_dir[OBS_NT * OBS_NP][3], g_cyl_sc[CYL_NP][2];
static pthread_once_t g_dir_once = PTHREAD_ONCE_INIT;
static void cell_dir(int it, int ip, float d[3]);
static void build_dirs(void)
{
    for (int it = 0; it < OBS_NT; it++)
        for (int ip = 0; ip < OBS_NP; ip++) cell_dir(it, ip, g_sph_dir[it * OBS_NP + ip]);
    for (int c = 0; c < CYL_NP; c++) {
        float a = -PI_F + ((float)c + 0.5f) * 2.f * PI_F / CYL_NP;
        g_cyl_sc[c][0] = sinf(a);
        g_cyl_sc[c][1] = cosf(a);
    }
}

static void cell_dir(int it, int ip, float d[3])
{
    float al = ((float)it + 0.5f) * PI_F / OBS_NT, be = -PI_F + ((float)ip + 0.5f) * 2.f * PI_F / OBS_NP;
    d[0] = sinf(al) * sinf(be);
    d[1] = cosf(al);
    d[2] = sinf(al) * cosf(be);
}

/* Ray from o along unit d against triangle (Moeller-Trumbore); t or -1. */
static float ray_tri(const float o[3], const float d[3], const float *a, const float *b, const float *c)
{
    float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    float p[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
    float det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (fabsf(det) < 1e-20f) return -1.f;
    float inv = 1.f / det;
    float tv[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
    float uu = (tv[0] * p[0] + tv[1] * p[1] + tv[2] * p[2]) * inv;
    if (uu < -1e-4f || uu > 1.0001f) return -1.f;
    float q[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2], tv[0] * e1[1] - tv[1] * e1[0]};
    float vv = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) * inv;
    if (vv < -1e-4f || uu + vv > 1.0001f) return -1.f;
    float t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv;
    return t > 0.f ? t : -1.f;
}

static void cyl_angles(const hr_posed *p, const float *q, float *rho, float *phi)
{
    float dx = q[0] - p->c[0], dz = q[2] - p->c[2];
    *rho = sqrtf(dx * dx + dz * dz);
    *phi = fast_atan2(dx, dz);
}

/* Horizontal rays from the vertical axis through the posed centre, one per (row, angle) cell
 * the triangle's bounding box touches; keeps the nearest hit, or for ears the farthest, so
 * hair rests on the outside of an ear instead of slipping between ear and skull. */
static void rasterise_cyl(hr_posed *p, const float *p0, const float *p1, const float *p2, int ear)
{
    float ymin = fminf(p0[1], fminf(p1[1], p2[1])) - p->c[1], ymax = fmaxf(p0[1], fmaxf(p1[1], p2[1])) - p->c[1];
    if (ymin > CYL_YMAX + 2.f * CYL_DY) return;
    int r0 = (int)floorf((ymin - CYL_Y0) / CYL_DY) - 1, r1 = (int)floorf((ymax - CYL_Y0) / CYL_DY) + 1;
    if (r1 < 0 || r0 >= CYL_NY) return;
    if (r0 < 0) r0 = 0;
    if (r1 >= CYL_NY) r1 = CYL_NY - 1;
    float rho[3], ph[3];
    cyl_angles(p, p0, &rho[0], &ph[0]);
    cyl_angles(p, p1, &rho[1], &ph[1]);
    cyl_angles(p, p2, &rho[2], &ph[2]);
    float pmin = fminf(ph[0], fminf(ph[1], ph[2])), pmax = fmaxf(ph[0], fmaxf(ph[1], ph[2]));
    if (pmax - pmin > PI_F) {
        pmin = FLT_MAX; pmax = -FLT_MAX;
        for (int c = 0; c < 3; c++) {
            float b = ph[c] < 0.f ? ph[c] + 2.f * PI_F : ph[c];
            pmin = fminf(pmin, b); pmax = fmaxf(pmax, b);
        }
    }
    int c0 = (int)floorf((pmin + PI_F) / (2.f * PI_F) * CYL_NP) - 1, c1 = (int)floorf((pmax + PI_F) / (2.f * PI_F) * CYL_NP) + 1;
    if (fminf(rho[0], fminf(rho[1], rho[2])) < 0.01f) { c0 = 0; c1 = CYL_NP - 1; }
    for (int row = r0; row <= r1; row++)
        for (int cw = c0; cw <= c1; cw++) {
            int cc = cw & (CYL_NP - 1); /* CYL_NP is a power of two */
            float o[3] = {p->c[0], p->c[1] + CYL_Y0 + ((float)row + 0.5f) * CYL_DY, p->c[2]};
            float d[3] = {g_cyl_sc[cc][0], 0.f, g_cyl_sc[cc][1]};
            float t = ray_tri(o, d, p0, p1, p2);
            if (t <= 0.f) continue;
            if (ear) {
                float *r = &p->cyl_ear[row * CYL_NP + cc];
                if (t > *r) *r = t;
            } else {
                float *r = &p->cyl[row * CYL_NP + cc];
                if (*r == 0.f || t < *r) *r = t;
            }
        }
}

/* Closes small openings of the skin (eyes, mouth: their geometry is not outer skin) in a map:
 * a cell that sees no surface but has hits within HOLE_K cells on both sides of its row gets
 * the linear interpolation of the nearest ones. Rows that see nothing stay empty. */
#define HOLE_K 28
static void fill_holes(float *map, int rows, int cols)
{
    float *row = malloc(sizeof(float) * (size_t)cols);
    if (!row) return;
    for (int r = 0; r < rows; r++) {
        float *m = map + (size_t)r * (size_t)cols;
        memcpy(row, m, sizeof(float) * (size_t)cols);
        for (int c = 0; c < cols; c++) {
            if (row[c] > 0.f) continue;
            int l = -1, rr = -1;
            for (int k = 1; k <= HOLE_K; k++)
                if (row[((c - k) % cols + cols) % cols] > 0.f) { l = k; break; }
            for (int k = 1; k <= HOLE_K; k++)
                if (row[(c + k) % cols] > 0.f) { rr = k; break; }
            if (l < 0 || rr < 0) continue;
            float a = row[((c - l) % cols + cols) % cols], b = row[(c + rr) % cols];
            m[c] = a + (b - a) * (float)l / (float)(l + rr);
        }
    }
    free(row);
}

/* pose R, t (metres), head-frame positions loc = R^T (pos - t), and the centre, which follows
 * the mean displacement of the cap vertices */
static void posed_frame(const hr_scalp *s, const hr_mesh *m, hr_posed *p)
{
    size_t nv = (size_t)m->nverts;
    for (int k = 0; k < 9; k++) p->R[k] = m->pose_R ? m->pose_R[k] : (k % 4 == 0 ? 1.f : 0.f);
    for (int k = 0; k < 3; k++) p->t[k] = m->pose_R && m->pose_t ? m->pose_t[k] * m->unit_m : 0.f;
    for (size_t i = 0; i < nv; i++) { /* loc = R^T (pos - t) */
        float d[3] = {p->pos[i * 3] - p->t[0], p->pos[i * 3 + 1] - p->t[1], p->pos[i * 3 + 2] - p->t[2]};
        for (int k = 0; k < 3; k++) p->loc[i * 3 + (size_t)k] = p->R[k] * d[0] + p->R[3 + k] * d[1] + p->R[6 + k] * d[2];
    }
    double disp[3] = {0, 0, 0};
    long ncap = 0;
    for (size_t i = 0; i < nv; i++) {
        float x = 2.f * (s->vuv[i * 2] - 0.5f), y = 2.f * (s->vuv[i * 2 + 1] - 0.5f);
        if (x * x + y * y > 0.6f) continue;
        if (s->vrad[i] > 0.15f) continue;
        for (int k = 0; k < 3; k++) disp[k] += p->loc[i * 3 + (size_t)k] - m->tmpl[i * 3 + (size_t)k] * m->unit_m;
        ncap++;
    }
    for (int k = 0; k < 3; k++) p->c[k] = C_M[k] + (ncap ? (float)(disp[k] / (double)ncap) : 0.f);
}

/* the triangle's normal and scalp-v gradient added to its vertices' sums */
static void posed_tri_frame(const hr_scalp *s, hr_posed *p, const int *v)
{
    const float *p0 = p->pos + v[0] * 3, *p1 = p->pos + v[1] * 3, *p2 = p->pos + v[2] * 3;
    float n[3];
    tri_normal(p0, p1, p2, n);
    if (s->flip) for (int k = 0; k < 3; k++) n[k] = -n[k];
    /* gradient of v on the triangle: T_v = (e2 du1 - e1 du2) / (du1 dv2 - du2 dv1) */
    float du1 = s->vuv[v[1] * 2] - s->vuv[v[0] * 2], dv1 = s->vuv[v[1] * 2 + 1] - s->vuv[v[0] * 2 + 1];
    float du2 = s->vuv[v[2] * 2] - s->vuv[v[0] * 2], dv2 = s->vuv[v[2] * 2 + 1] - s->vuv[v[0] * 2 + 1];
    float det = du1 * dv2 - du2 * dv1;
    float tv[3] = {0, 0, 0};
    if (fabsf(det) > 1e-12f) {
        for (int k = 0; k < 3; k++) tv[k] = ((p2[k] - p0[k]) * du1 - (p1[k] - p0[k]) * du2) / det;
        float l = sqrtf(tv[0] * tv[0] + tv[1] * tv[1] + tv[2] * tv[2]);
        if (l > 0.f) for (int k = 0; k < 3; k++) tv[k] /= l;
    }
    for (int c = 0; c < 3; c++)
        for (int k = 0; k < 3; k++) {
            p->nrm[v[c] * 3 + k] += n[k];
            p->tan[v[c] * 3 + k] += tv[k];
        }
}

/* rasterise a triangle (head frame) into the spherical obstacle map: the nearest hit along each
 * direction from the centre whose cell its angular bounds touch */
static void posed_tri_sphere(hr_posed *p, const float *l0, const float *l1, const float *l2)
{
    const float *q3[3] = {l0, l1, l2};
    float al[3], be[3];
    for (int c = 0; c < 3; c++) {
        const float *q = q3[c];
        float d[3] = {q[0] - p->c[0], q[1] - p->c[1], q[2] - p->c[2]};
        float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (l <= 0.f) l = 1.f;
        for (int k = 0; k < 3; k++) d[k] /= l;
        dir_angles(d, &al[c], &be[c]);
    }
    float amin = fminf(al[0], fminf(al[1], al[2])), amax = fmaxf(al[0], fmaxf(al[1], al[2]));
    float bmin = fminf(be[0], fminf(be[1], be[2])), bmax = fmaxf(be[0], fmaxf(be[1], be[2]));
    int wrap = bmax - bmin > PI_F;
    if (wrap) {
        bmin = FLT_MAX; bmax = -FLT_MAX;
        for (int c = 0; c < 3; c++) {
            float b = be[c] < 0.f ? be[c] + 2.f * PI_F : be[c];
            bmin = fminf(bmin, b); bmax = fmaxf(bmax, b);
        }
    }
    int it0 = (int)floorf(amin / PI_F * OBS_NT) - 1, it1 = (int)floorf(amax / PI_F * OBS_NT) + 1;
    int ip0 = (int)floorf((bmin + PI_F) / (2.f * PI_F) * OBS_NP) - 1, ip1 = (int)floorf((bmax + PI_F) / (2.f * PI_F) * OBS_NP) + 1;
    if (it0 < 0) it0 = 0;
    if (it1 >= OBS_NT) it1 = OBS_NT - 1;
    if (it0 <= 1 || it1 >= OBS_NT - 2) { ip0 = 0; ip1 = OBS_NP - 1; } /* near a pole */
    for (int it = it0; it <= it1; it++)
        for (int ipw = ip0; ipw <= ip1; ipw++) {
            int ip = ipw & (OBS_NP - 1);
            const float *d = g_sph_dir[it * OBS_NP + ip];
            float tt = ray_tri(p->c, d, l0, l1, l2);
            if (tt > 0.f) {
                float *r = &p->rad[it * OBS_NP + ip];
                if (*r == 0.f || tt < *r) *r = tt;
            }
        }
}

/* after rasterising: ears into the cylinder map, holes filled, maxima, unit normals */
static void posed_finish(hr_posed *p, size_t nv)
{
    for (int c = 0; c < CYL_NY * CYL_NP; c++) p->cyl[c] = fmaxf(p->cyl[c], p->cyl_ear[c]);
    fill_holes(p->rad, OBS_NT, OBS_NP);
    fill_holes(p->cyl, CYL_NY, CYL_NP);
    p->sph_max = 0.f;
    for (int c = 0; c < OBS_NT * OBS_NP; c++) p->sph_max = fmaxf(p->sph_max, p->rad[c]);
    for (int r = 0; r < CYL_NY; r++) {
        p->cyl_rowmax[r] = 0.f;
        for (int c = 0; c < CYL_NP; c++) p->cyl_rowmax[r] = fmaxf(p->cyl_rowmax[r], p->cyl[r * CYL_NP + c]);
    }
    for (size_t i = 0; i < nv; i++) {
        float *n = p->nrm + i * 3;
        float l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (l > 0.f) for (int k = 0; k < 3; k++) n[k] /= l;
    }
}

int hr_posed_build(const hr_scalp *s, const hr_mesh *m, hr_posed **out, sp_err *err)
{
    *out = NULL;
    if (!m || !m->pos || m->nverts != s->nverts || m->ntris != s->ntris)
        return sp_err_set(err, "hair: posed head has %d vertices / %d triangles, the scalp was built for %d / %d",
                          m ? m->nverts : 0, m ? m->ntris : 0, s->nverts, s->ntris);
    long bad = bad_vertex(m->pos, m->nverts, m->unit_m, m->pose_R, m->pose_R ? m->pose_t : NULL);
    if (bad >= 0) return bad_vertex_err("posed head", m->pos, m->nverts, bad, err);
    pthread_once(&g_dir_once, build_dirs);
    hr_posed *p = calloc(1, sizeof *p);
    if (!p) return sp_err_set(err, "hair: out of memory");
    size_t nv = (size_t)m->nverts;
    p->nverts = m->nverts;
    p->tris = s->tris;
    p->pos = malloc(sizeof(float) * 3 * nv);
    p->nrm = calloc(3 * nv, sizeof(float));
    p->tan = calloc(3 * nv, sizeof(float));
    p->rad = calloc(OBS_NT * OBS_NP, sizeof(float));
    p->cyl = calloc(CYL_NY * CYL_NP, sizeof(float));
    p->cyl_ear = calloc(CYL_NY * CYL_NP, sizeof(float));
    p->loc = malloc(sizeof(float) * 3 * nv);
    if (!p->pos || !p->nrm || !p->tan || !p->rad || !p->cyl || !p->cyl_ear || !p->loc) {
        hr_posed_free(p);
        return sp_err_set(err, "hair: out of memory");
    }
    for (size_t i = 0; i < 3 * nv; i++) p->pos[i] = m->pos[i] * m->unit_m;
    posed_frame(s, m, p);
    for (int t = 0; t < m->ntris; t++) {
        if (!s->outer[t]) continue;
        const int *v = s->tris + t * 3;
        posed_tri_frame(s, p, v);
        /* rasterise into the obstacle maps (unposed frame) */
        const float *l0 = p->loc + v[0] * 3, *l1 = p->loc + v[1] * 3, *l2 = p->loc + v[2] * 3;
        posed_tri_sphere(p, l0, l1, l2);
        rasterise_cyl(p, l0, l1, l2, s->outer[t] == 2);
    }
    posed_finish(p, nv);
    *out = p;
    return 0;
}

void hr_posed_free(hr_posed *p)
{
    if (!p) return;
    free(p->pos);
    free(p->nrm);
    free(p->tan);
    free(p->rad);
    free(p->loc);
    free(p->cyl);
    free(p->cyl_ear);
    free(p);
}

void hr_posed_frame(const hr_posed *p, int tri, const float bary[3], float root[3], float t[3], float b[3], float n[3])
{
    const int *v = p->tris + tri * 3;
    float tt[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        root[k] = n[k] = 0.f;
        for (int c = 0; c < 3; c++) {
            root[k] += bary[c] * p->pos[v[c] * 3 + k];
            n[k] += bary[c] * p->nrm[v[c] * 3 + k];
            tt[k] += bary[c] * p->tan[v[c] * 3 + k];
        }
    }
    float l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (l > 0.f) for (int k = 0; k < 3; k++) n[k] /= l;
    else { n[0] = 0.f; n[1] = 1.f; n[2] = 0.f; }
    float dn = tt[0] * n[0] + tt[1] * n[1] + tt[2] * n[2];
    for (int k = 0; k < 3; k++) tt[k] -= dn * n[k];
    l = sqrtf(tt[0] * tt[0] + tt[1] * tt[1] + tt[2] * tt[2]);
    if (l < 1e-6f) { /* no scalp gradient here: any tangent */
        float a[3] = {fabsf(n[0]) < 0.9f ? 1.f : 0.f, fabsf(n[0]) < 0.9f ? 0.f : 1.f, 0.f};
        float d = a[0] * n[0] + a[1] * n[1];
        for (int k = 0; k < 3; k++) tt[k] = a[k] - d * n[k];
        l = sqrtf(tt[0] * tt[0] + tt[1] * tt[1] + tt[2] * tt[2]);
    }
    for (int k = 0; k < 3; k++) t[k] = tt[k] / l;
    b[0] = n[1] * t[2] - n[2] * t[1];
    b[1] = n[2] * t[0] - n[0] * t[2];
    b[2] = n[0] * t[1] - n[1] * t[0];
}

static void to_local(const hr_posed *p, const float w[3], float l[3])
{
    float d[3] = {w[0] - p->t[0], w[1] - p->t[1], w[2] - p->t[2]};
    for (int k = 0; k < 3; k++) l[k] = p->R[k] * d[0] + p->R[3 + k] * d[1] + p->R[6 + k] * d[2];
}

static void to_world(const hr_posed *p, const float l[3], float w[3])
{
    for (int k = 0; k < 3; k++) w[k] = p->R[k * 3] * l[0] + p->R[k * 3 + 1] * l[1] + p->R[k * 3 + 2] * l[2] + p->t[k];
}

static float surface_radius_local(const hr_posed *p, const float pt[3])
{
    float d[3] = {pt[0] - p->c[0], pt[1] - p->c[1], pt[2] - p->c[2]};
    float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (l < 1e-9f) return 0.f;
    for (int k = 0; k < 3; k++) d[k] /= l;
    float al, be;
    dir_angles(d, &al, &be);
    float x = al / PI_F * OBS_NT - 0.5f, y = (be + PI_F) / (2.f * PI_F) * OBS_NP - 0.5f;
    int i0 = (int)floorf(x), j0 = (int)floorf(y);
    float r = 0.f;
    for (int di = 0; di <= 1; di++)
        for (int dj = 0; dj <= 1; dj++) {
            int i = i0 + di, j = (j0 + dj) & (OBS_NP - 1);
            if (i < 0) i = 0;
            if (i >= OBS_NT) i = OBS_NT - 1;
            r = fmaxf(r, p->rad[i * OBS_NP + j]);
        }
    return r;
}

static int push_sph(const hr_posed *p, float pt[3], float margin_m)
{
    float d[3] = {pt[0] - p->c[0], pt[1] - p->c[1], pt[2] - p->c[2]};
    float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    /* the spherical map holds where C sees the skin from inside: the upper head, and the face
     * down to the chin (whose underside the horizontal slices cannot see past the neck) */
    if (l < 1e-9f || l >= p->sph_max + margin_m || (d[1] < SPH_DYMIN * l && d[2] < SPH_DZMIN * l)) return 0;
    float r = surface_radius_local(p, pt);
    if (r <= 0.f || l >= r + margin_m) return 0;
    float s = (r + margin_m) / l;
    for (int k = 0; k < 3; k++) pt[k] = p->c[k] + d[k] * s;
    return 1;
}

static int push_cyl(const hr_posed *p, float pt[3], float margin_m)
{
    float y = pt[1] - p->c[1];
    if (y > CYL_YMAX) return 0;
    float fr = (y - CYL_Y0) / CYL_DY - 0.5f;
    int r0 = (int)floorf(fr);
    if (r0 + 1 < 0 || r0 >= CYL_NY) return 0;
    float rho, ph;
    {
        float dx = pt[0] - p->c[0], dz = pt[2] - p->c[2], rm = 0.f;
        for (int dr = -1; dr <= 2; dr++)
            if (r0 + dr >= 0 && r0 + dr < CYL_NY) rm = fmaxf(rm, p->cyl_rowmax[r0 + dr]);
        if (dx * dx + dz * dz >= (rm + margin_m) * (rm + margin_m)) return 0; /* beyond every cell of these rows */
    }
    cyl_angles(p, pt, &rho, &ph);
    int c0 = (int)floorf((ph + PI_F) / (2.f * PI_F) * CYL_NP - 0.5f);
    float r = 0.f;
    for (int dr = -1; dr <= 2; dr++)
        for (int dc = -1; dc <= 2; dc++) {
            int row = r0 + dr, col = (c0 + dc) & (CYL_NP - 1);
            if (row < 0 || row >= CYL_NY) continue;
            r = fmaxf(r, p->cyl[row * CYL_NP + col]);
        }
    if (r <= 0.f || rho >= r + margin_m) return 0;
    if (rho < 1e-6f) { pt[2] = p->c[2] - (r + margin_m); return 1; }
    float s = (r + margin_m) / rho;
    pt[0] = p->c[0] + (pt[0] - p->c[0]) * s;
    pt[2] = p->c[2] + (pt[2] - p->c[2]) * s;
    return 1;
}

int hr_posed_push_out(const hr_posed *p, float pt[3], float margin_m)
{
    float l[3];
    to_local(p, pt, l);
    int moved = push_cyl(p, l, margin_m);
    moved |= push_sph(p, l, margin_m);
    moved |= push_cyl(p, l, margin_m);
    if (moved) to_world(p, l, pt);
    return moved;
}

float hr_posed_surface_radius(const hr_posed *p, const float pt[3])
{
    float l[3];
    to_local(p, pt, l);
    return surface_radius_local(p, l);
}

void hr_posed_centre(const hr_posed *p, float c[3])
{
    to_world(p, p->c, c);
}

void hr_posed_tri(const hr_posed *p, int tri, float p0[3], float p1[3], float p2[3])
{
    const int *v = p->tris + tri * 3;
    for (int k = 0; k < 3; k++) {
        p0[k] = p->pos[v[0] * 3 + k];
        p1[k] = p->pos[v[1] * 3 + k];
        p2[k] = p->pos[v[2] * 3 + k];
    }
}

void hr_posed_to_local(const hr_posed *p, const float w[3], float l[3]) { to_local(p, w, l); }
void hr_posed_to_world(const hr_posed *p, const float l[3], float w[3]) { to_world(p, l, w); }
