/* hm_labels: segmentation label and region bits per triangle, and lid-margin polylines.
 *
 * Parts decide most labels (teeth, gums/tongue, mouth interior, eyes, tear line, lashes).
 * Skin of the face and head-and-neck parts is subdivided with the registered FaceMesh
 * landmarks, tested in the frontal projection (x, y) of the neutral template:
 *   lips     inside the outer lip contour; upper/lower split at the inner-lip (crease) line
 *   nose     convex hull of the nose landmarks (bridge 168 to the alae and columella)
 *   eyebrows polygon of the brow landmarks (upper 70..107, lower 46..55 and mirrors)
 *   eyelids  polygon of the third landmark ring around each eye (226..244 and mirrors)
 *   ears     ICT's face UV tile: the two ear fans at the tile's left/right edges
 *   neck     below the plane through the chin (ICT 68-pt 8) and the ear lobes in
 *            front, below the ears' bottom behind them (the nape)
 *   scalp    outside the face oval and above the ears' bottom, down the back to the nape
 * Only front-facing surface (template normal z > 0.2) is labelled by the frontal polygons,
 * so the back of the head never picks up a face label. Eyeball shells: pupil within 0.2 cm of
 * the optical axis, iris within 0.6 cm, sclera beyond, measured on the front hemisphere. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hm_internal.h"
#include "sp_labels.h"

int hm_labels_assign(hm_model *m, const float *lm_cm, sp_err *err);

typedef struct p2 { double x, y; } p2;

static int in_poly(const p2 *poly, int n, double x, double y)
{
    int in = 0;
    for (int i = 0, j = n - 1; i < n; j = i++)
        if ((poly[i].y > y) != (poly[j].y > y) &&
            x < (poly[j].x - poly[i].x) * (y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
            in = !in;
    return in;
}

static int cmp_p2(const void *a, const void *b)
{
    const p2 *p = a, *q = b;
    return p->x < q->x ? -1 : p->x > q->x ? 1 : (p->y < q->y ? -1 : p->y > q->y);
}
static double cross2(p2 o, p2 a, p2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

/* Convex hull (Andrew's monotone chain); returns the hull size, hull has room for 2n. */
static int hull(p2 *pts, int n, p2 *h)
{
    qsort(pts, (size_t)n, sizeof *pts, cmp_p2);
    int k = 0;
    for (int i = 0; i < n; i++) { while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) k--; h[k++] = pts[i]; }
    for (int i = n - 2, t = k + 1; i >= 0; i--) { while (k >= t && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) k--; h[k++] = pts[i]; }
    return k - 1;
}

/* The landmark mirrored across x = 0 (nearest registered landmark to (-x, y, z)). */
static int mirror_lm(const float *lm, int i)
{
    int best = i;
    double bd = 1e30;
    for (int j = 0; j < 468; j++) {
        double dx = lm[3 * j] + lm[3 * i], dy = lm[3 * j + 1] - lm[3 * i + 1], dz = lm[3 * j + 2] - lm[3 * i + 2];
        double d = dx * dx + dy * dy + dz * dz;
        if (d < bd) { bd = d; best = j; }
    }
    return best;
}

static void poly_of(const float *lm, const int *ids, int n, int mirrored, p2 *out)
{
    for (int k = 0; k < n; k++) {
        int i = mirrored ? mirror_lm(lm, ids[k]) : ids[k];
        out[k].x = lm[3 * i];
        out[k].y = lm[3 * i + 1];
    }
}

/* y of a polyline (sorted by x or not) at x, by the nearest segment spanning x. */
static double poly_y_at(const p2 *pl, int n, double x)
{
    for (int i = 0; i + 1 < n; i++) {
        double a = pl[i].x, b = pl[i + 1].x;
        if ((x >= a && x <= b) || (x >= b && x <= a)) {
            double t = b != a ? (x - a) / (b - a) : 0;
            return pl[i].y + t * (pl[i + 1].y - pl[i].y);
        }
    }
    return fabs(x - pl[0].x) < fabs(x - pl[n - 1].x) ? pl[0].y : pl[n - 1].y;
}

static const int lip_outer[] = {61, 185, 40, 39, 37, 0, 267, 269, 270, 409, 291, 375, 321, 405, 314, 17, 84, 181, 91, 146};
static const int lip_inner_upper[] = {78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308};
static const int lip_inner_lower[] = {78, 95, 88, 178, 87, 14, 317, 402, 318, 324, 308};
static const int nose_pts[] = {168, 6, 197, 195, 5, 4, 1, 19, 94, 2, 98, 327, 64, 294, 48, 278, 115, 344, 220, 440,
                               45, 275, 122, 351, 196, 419, 3, 248, 236, 456, 198, 420, 131, 360, 49, 279,
                               102, 331, 129, 358, 209, 429, 217, 437, 97, 326, 141, 370, 242, 462};
static const int brow_r[] = {70, 63, 105, 66, 107, 55, 65, 52, 53, 46};
static const int lid_ring_r[] = {226, 113, 225, 224, 223, 222, 221, 189, 244, 233, 232, 231, 230, 229, 228, 31};
static const int face_oval[] = {10, 338, 297, 332, 284, 251, 389, 356, 454, 323, 361, 288, 397, 365, 379, 378, 400,
                                377, 152, 148, 176, 149, 150, 136, 172, 58, 132, 93, 234, 127, 162, 21, 54, 103, 67, 109};
/* lid margins, inner (nasal) corner to outer corner: right eye upper / lower */
static const int margin_r_up[] = {133, 173, 157, 158, 159, 160, 161, 246, 33};
static const int margin_r_lo[] = {133, 155, 154, 153, 145, 144, 163, 7, 33};

#define NELEM(a) ((int)(sizeof(a) / sizeof((a)[0])))

/* Lid margin as output vertices: the face vertex nearest to dense samples of the landmark
 * polyline, consecutive duplicates removed. */
static int lid_polyline(const hm_model *m, const float *lm, const int *ids, int n, int mirrored,
                        const char *is_face_out, uint32_t **out, int *nout)
{
    int cap = 8 * n + 1, k = 0;
    uint32_t *v = malloc(sizeof(uint32_t) * (size_t)cap);
    if (!v) return -1;
    for (int s = 0; s + 1 < n; s++) {
        int a = mirrored ? mirror_lm(lm, ids[s]) : ids[s], b = mirrored ? mirror_lm(lm, ids[s + 1]) : ids[s + 1];
        for (int q = 0; q < 8 || (s + 2 == n && q == 8); q++) {
            double t = q / 8.0, p[3];
            for (int j = 0; j < 3; j++) p[j] = 0.01 * (lm[3 * a + j] + t * (lm[3 * b + j] - lm[3 * a + j]));
            double bd = 1e30;
            int bi = -1;
            for (int i = 0; i < m->nv; i++) {
                if (!is_face_out[i]) continue;
                const float *x = m->tmpl + 3 * i;
                double d = (x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) + (x[2] - p[2]) * (x[2] - p[2]);
                if (d < bd) { bd = d; bi = i; }
            }
            if (bi >= 0 && (k == 0 || v[k - 1] != (uint32_t)bi) && k < cap) v[k++] = (uint32_t)bi;
        }
    }
    *out = v;
    *nout = k;
    return 0;
}

/* template normals per welded vertex (cm-free: direction only), and which output vertices the
 * face part uses */
static void lab_normals(const hm_model *m, float *vn, char *is_face_out)
{
    for (int t = 0; t < m->nt; t++) {
        const uint32_t *tv = m->wtris + 3 * t;
        const float *a = m->tmpl0 + 3 * tv[0], *b = m->tmpl0 + 3 * tv[1], *c = m->tmpl0 + 3 * tv[2];
        float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; k++)
            for (int j = 0; j < 3; j++) vn[3 * tv[k] + (uint32_t)j] += n[j];
        if (m->tri_part[t] == HM_PART_FACE)
            for (int k = 0; k < 3; k++) is_face_out[m->tris[3 * t + k]] = 1;
    }
    for (int i = 0; i < m->nv0; i++) {
        float *n = vn + 3 * i, l = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (l > 0) { n[0] /= l; n[1] /= l; n[2] /= l; }
    }
}

/* The landmark polygons (cm) and planes the skin labels are cut by. */
typedef struct lab_ctx {
    p2 lipo[NELEM(lip_outer)], liu[NELEM(lip_inner_upper)], lil[NELEM(lip_inner_lower)];
    p2 nose_in[NELEM(nose_pts)], nose_h[2 * NELEM(nose_pts)];
    p2 brow[2][NELEM(brow_r)], lid[2][NELEM(lid_ring_r)], oval[NELEM(face_oval)];
    int nh;
    double y_ear_bottom, z_ear;
    double P[3][3], pn[3]; /* neck plane: a point (P[0]) and the upward normal */
    double y_nose_base, y_alar;
} lab_ctx;

static void lab_ctx_init(lab_ctx *L, const hm_model *m, const float *lm)
{
    poly_of(lm, lip_outer, NELEM(lip_outer), 0, L->lipo);
    poly_of(lm, lip_inner_upper, NELEM(lip_inner_upper), 0, L->liu);
    poly_of(lm, lip_inner_lower, NELEM(lip_inner_lower), 0, L->lil);
    poly_of(lm, nose_pts, NELEM(nose_pts), 0, L->nose_in);
    L->nh = hull(L->nose_in, NELEM(nose_pts), L->nose_h);
    poly_of(lm, face_oval, NELEM(face_oval), 0, L->oval);
    for (int e = 0; e < 2; e++) {
        poly_of(lm, brow_r, NELEM(brow_r), e == HM_EYE_LEFT, L->brow[e]);
        poly_of(lm, lid_ring_r, NELEM(lid_ring_r), e == HM_EYE_LEFT, L->lid[e]);
    }
    /* ear bottom: 1.5 cm below the face oval's points at the ears (234/454) */
    L->y_ear_bottom = 0.5 * (lm[3 * 234 + 1] + lm[3 * 454 + 1]) - 1.5;
    L->z_ear = 0.5 * (lm[3 * 234 + 2] + lm[3 * 454 + 2]);
    /* neck plane: through the chin (ICT 68-pt 8) and both ear lobes */
    double (*P)[3] = L->P, *pn = L->pn;
    for (int j = 0; j < 3; j++) P[0][j] = 100.0 * m->tmpl0[3 * hm_ict_to_welded(m->ict68[8]) + j];
    P[1][0] = -6; P[1][1] = L->y_ear_bottom; P[1][2] = L->z_ear - 0.5;
    P[2][0] = 6; P[2][1] = L->y_ear_bottom; P[2][2] = L->z_ear - 0.5;
    double u[3] = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]}, v[3] = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
    pn[0] = u[1] * v[2] - u[2] * v[1];
    pn[1] = u[2] * v[0] - u[0] * v[2];
    pn[2] = u[0] * v[1] - u[1] * v[0];
    if (pn[1] < 0) for (int j = 0; j < 3; j++) pn[j] = -pn[j]; /* normal points up */
    double pl = sqrt(pn[0] * pn[0] + pn[1] * pn[1] + pn[2] * pn[2]);
    for (int j = 0; j < 3; j++) pn[j] /= pl;
    L->y_nose_base = lm[3 * 2 + 1];
    L->y_alar = 0.5 * (lm[3 * 64 + 1] + lm[3 * 294 + 1]);
}

/* gums hold the teeth: within 3.5 mm of a tooth vertex; the rest is tongue */
static uint8_t label_gums(const hm_model *m, const double c[3])
{
    double bd = 1e30;
    for (int i = m->part_first[HM_PART_TOOTH0]; i < m->part_first[HM_PART_TOOTH0 + HM_N_TEETH - 1] + m->part_count[HM_PART_TOOTH0 + HM_N_TEETH - 1]; i += 3) {
        const float *q = m->tmpl0 + 3 * m->wtris[3 * i];
        double d = pow(100 * q[0] - c[0], 2) + pow(100 * q[1] - c[1], 2) + pow(100 * q[2] - c[2], 2);
        if (d < bd) bd = d;
    }
    return sqrt(bd) < 0.35 ? SP_LABEL_GUMS : SP_LABEL_TONGUE;
}

/* pupil, iris or sclera of a cornea or eyeball triangle with centroid c (cm) */
static uint8_t label_eye(const hm_model *m, int part, const double c[3])
{
    int left = part == HM_PART_CORNEA_LEFT || part == HM_PART_EYEBALL_LEFT;
    const hm_eye *E = &m->eye[left ? HM_EYE_LEFT : HM_EYE_RIGHT];
    double s[3] = {0, 0, 0};
    for (int i = E->rot_lo; i < E->rot_hi; i++)
        for (int j = 0; j < 3; j++) s[j] += m->tmpl0[3 * i + j];
    double d[3], h = 0, r2 = 0;
    for (int j = 0; j < 3; j++) {
        d[j] = c[j] - 100.0 * (s[j] / (E->rot_hi - E->rot_lo) + E->centre_off[j]);
        h += d[j] * E->axis[j];
    }
    for (int j = 0; j < 3; j++) r2 += pow(d[j] - h * E->axis[j], 2);
    double rho = sqrt(r2);
    /* ICT's pupil is a funnel into the open inner shell: the camera sees through it onto
     * the shell's far half, which nothing else ever shows, so that half is pupil too. */
    int inner = part == HM_PART_EYEBALL_LEFT || part == HM_PART_EYEBALL_RIGHT;
    if ((h > 0 && rho < 0.2) || (inner && h <= 0)) return left ? SP_LABEL_PUPIL_LEFT : SP_LABEL_PUPIL_RIGHT;
    if (h > 0 && rho < 0.6) return left ? SP_LABEL_IRIS_LEFT : SP_LABEL_IRIS_RIGHT;
    return left ? SP_LABEL_SCLERA_LEFT : SP_LABEL_SCLERA_RIGHT;
}

/* skin of the face / head and neck: label, and region bits into *reg */
static uint8_t label_skin(const lab_ctx *L, int part, const double c[3], const double n[3], const double uvc[2], uint8_t *reg)
{
    const double (*P)[3] = (const double(*)[3])L->P;
    const double *pn = L->pn;
    uint8_t lab = SP_LABEL_SKIN;
    double x = c[0], y = c[1];
    int front = n[2] > 0.2;
    double below = (c[0] - P[0][0]) * pn[0] + (c[1] - P[0][1]) * pn[1] + (c[2] - P[0][2]) * pn[2];
    int in_oval = in_poly(L->oval, NELEM(face_oval), x, y) && c[2] > L->z_ear;
    double ufr = uvc[0] - floor(uvc[0]);
    int ear_uv = part == HM_PART_FACE && uvc[0] < 1.0 &&
                 (pow(ufr - 0.055, 2) + pow(uvc[1] - 0.6, 2) < 0.1 * 0.1 ||
                  pow(ufr - 0.945, 2) + pow(uvc[1] - 0.6, 2) < 0.1 * 0.1);
    if (ear_uv && fabs(x) > 6.0) lab = x > 0 ? SP_LABEL_EAR_LEFT : SP_LABEL_EAR_RIGHT;
    else if (front && in_oval && in_poly(L->lipo, NELEM(lip_outer), x, y)) {
        double yu = poly_y_at(L->liu, NELEM(lip_inner_upper), x), yl = poly_y_at(L->lil, NELEM(lip_inner_lower), x);
        lab = y > 0.5 * (yu + yl) ? SP_LABEL_LIP_UPPER : SP_LABEL_LIP_LOWER;
        *reg |= HM_REGION_LIPS;
    } else if (front && in_oval && in_poly(L->nose_h, L->nh, x, y)) lab = SP_LABEL_NOSE;
    else if (front && in_oval && in_poly(L->brow[HM_EYE_RIGHT], NELEM(brow_r), x, y)) { lab = SP_LABEL_EYEBROW_RIGHT; *reg |= HM_REGION_BROW_RIGHT; }
    else if (front && in_oval && in_poly(L->brow[HM_EYE_LEFT], NELEM(brow_r), x, y)) { lab = SP_LABEL_EYEBROW_LEFT; *reg |= HM_REGION_BROW_LEFT; }
    else if (in_oval && in_poly(L->lid[HM_EYE_RIGHT], NELEM(lid_ring_r), x, y)) { lab = SP_LABEL_EYELID_RIGHT; *reg |= HM_REGION_EYELID_RIGHT; }
    else if (in_oval && in_poly(L->lid[HM_EYE_LEFT], NELEM(lid_ring_r), x, y)) { lab = SP_LABEL_EYELID_LEFT; *reg |= HM_REGION_EYELID_LEFT; }
    else if (below < 0 && c[2] > L->z_ear - 4.5) lab = SP_LABEL_NECK;
    else if (!in_oval && y > L->y_ear_bottom) { lab = SP_LABEL_SCALP; *reg |= HM_REGION_SCALP; }
    else if (c[2] < L->z_ear - 4.5) lab = SP_LABEL_NECK; /* nape, behind the ears */
    /* beard: lower face below the cheek line from the ear side to the alae, and the
     * upper neck under the jaw */
    if (lab == SP_LABEL_SKIN && y < L->y_alar + (fabs(x) / 6.5) * (L->y_ear_bottom + 1.5 - L->y_alar) && y < L->y_nose_base + 0.3 + fabs(x))
        *reg |= HM_REGION_BEARD;
    if (lab == SP_LABEL_NECK && below > -4.0 && c[2] > L->z_ear - 1.0) *reg |= HM_REGION_BEARD;
    return lab;
}

/* label and region bits of triangle t */
static void label_triangle(const hm_model *m, const lab_ctx *L, const float *vn, int t, uint8_t *lab_out, uint8_t *reg_out)
{
    int part = m->tri_part[t];
    const uint32_t *tv = m->wtris + 3 * t;
    double c[3] = {0, 0, 0}, n[3] = {0, 0, 0}, uvc[2] = {0, 0};
    for (int k = 0; k < 3; k++)
        for (int j = 0; j < 3; j++) { c[j] += 100.0 / 3 * m->tmpl0[3 * tv[k] + (uint32_t)j]; n[j] += vn[3 * tv[k] + (uint32_t)j] / 3; }
    for (int k = 0; k < 3; k++)
        for (int j = 0; j < 2; j++) uvc[j] += m->uv[2 * m->tris[3 * t + k] + (uint32_t)j] / 3;
    uint8_t lab = SP_LABEL_SKIN, reg = 0;
    if (part >= HM_PART_TOOTH0 && part < HM_PART_TOOTH0 + HM_N_TEETH) lab = SP_LABEL_TEETH;
    else if (part == HM_PART_MOUTH_SOCKET) lab = SP_LABEL_MOUTH_INTERIOR;
    else if (part == HM_PART_GUMS_TONGUE) lab = label_gums(m, c);
    else if (part == HM_PART_EYE_SOCKET_LEFT) lab = SP_LABEL_EYELID_LEFT;
    else if (part == HM_PART_EYE_SOCKET_RIGHT) lab = SP_LABEL_EYELID_RIGHT;
    else if (part == HM_PART_LACRIMAL_LEFT || part == HM_PART_LACRIMAL_RIGHT) lab = SP_LABEL_TEAR_LINE;
    else if (part == HM_PART_EYELASHES_LEFT || part == HM_PART_EYELASHES_RIGHT) lab = SP_LABEL_EYELASHES;
    else if (part >= HM_PART_CORNEA_LEFT && part <= HM_PART_EYEBALL_RIGHT) lab = label_eye(m, part, c);
    else lab = label_skin(L, part, c, n, uvc, &reg);
    /* brows for hair growth: the brow polygons also where the label is another */
    if ((part == HM_PART_FACE) && n[2] > 0.2) {
        if (in_poly(L->brow[HM_EYE_RIGHT], NELEM(brow_r), c[0], c[1])) reg |= HM_REGION_BROW_RIGHT;
        if (in_poly(L->brow[HM_EYE_LEFT], NELEM(brow_r), c[0], c[1])) reg |= HM_REGION_BROW_LEFT;
    }
    *lab_out = lab;
    *reg_out = reg;
}

int hm_labels_assign(hm_model *m, const float *lm, sp_err *err)
{
    float *vn = calloc(3 * (size_t)m->nv0, sizeof(float));
    char *is_face_out = calloc((size_t)m->nv, 1);
    lab_ctx *L = malloc(sizeof *L);
    if (!vn || !is_face_out || !L) { free(vn); free(is_face_out); free(L); return sp_err_set(err, "out of memory"); }
    lab_normals(m, vn, is_face_out);
    lab_ctx_init(L, m, lm);
    for (int t = 0; t < m->nt; t++) label_triangle(m, L, vn, t, &m->tri_label[t], &m->tri_region[t]);
    int rc = 0;
    for (int e = 0; e < 2 && !rc; e++) {
        rc |= lid_polyline(m, lm, margin_r_up, NELEM(margin_r_up), e == HM_EYE_LEFT, is_face_out, &m->lid[e][0], &m->lid_n[e][0]);
        rc |= lid_polyline(m, lm, margin_r_lo, NELEM(margin_r_lo), e == HM_EYE_LEFT, is_face_out, &m->lid[e][1], &m->lid_n[e][1]);
    }
    free(L);
    free(vn);
    free(is_face_out);
    return rc ? sp_err_set(err, "out of memory") : 0;
}
