/* model.test_landmarks: the 478 FaceMesh landmarks mean what MediaPipe means.
 * Nose tip, eye corners against ICT's own 68-point corners, contours as closed simple loops in
 * MediaPipe's order, left/right mirror symmetry on the neutral head (pairs taken from the
 * canonical FaceMesh itself), iris rims and centres from the eyeball, and every landmark on the
 * posed surface under random identities and expressions. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fm_canon.h"
#include "hm.h"
#include "sp_labels.h"
#include "sp_test.h"

/* An environment variable ctest sets; the test is skipped (exit 77) without it. */
static const char *need_env(const char *name)
{
    const char *v = getenv(name);
    if (!v || !*v) {
        printf("SKIP: $%s not set (ctest sets it; see tests/CMakeLists.txt)\n", name);
        exit(77);
    }
    return v;
}

#define SP_TEST_DEG2RAD 0.017453292519943295

static double dist3(const float *a, const float *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* distance from p to triangle abc (Ericson), double precision */
static double pt_tri(const float *pf, const float *af, const float *bf, const float *cf)
{
    double p[3], a[3], b[3], c[3], ab[3], ac[3], ap[3], bp[3], cp[3], q[3];
    for (int k = 0; k < 3; k++) { p[k] = pf[k]; a[k] = af[k]; b[k] = bf[k]; c[k] = cf[k]; ab[k] = b[k] - a[k]; ac[k] = c[k] - a[k]; ap[k] = p[k] - a[k]; bp[k] = p[k] - b[k]; cp[k] = p[k] - c[k]; }
#define D(u, v) (u[0] * v[0] + u[1] * v[1] + u[2] * v[2])
    double d1 = D(ab, ap), d2 = D(ac, ap), d3 = D(ab, bp), d4 = D(ac, bp), d5 = D(ab, cp), d6 = D(ac, cp);
    double va = d3 * d6 - d5 * d4, vb = d5 * d2 - d1 * d6, vc = d1 * d4 - d3 * d2;
    if (d1 <= 0 && d2 <= 0) memcpy(q, a, sizeof q);
    else if (d3 >= 0 && d4 <= d3) memcpy(q, b, sizeof q);
    else if (d6 >= 0 && d5 <= d6) memcpy(q, c, sizeof q);
    else if (vc <= 0 && d1 >= 0 && d3 <= 0) { double v = d1 / (d1 - d3); for (int k = 0; k < 3; k++) q[k] = a[k] + v * ab[k]; }
    else if (vb <= 0 && d2 >= 0 && d6 <= 0) { double w = d2 / (d2 - d6); for (int k = 0; k < 3; k++) q[k] = a[k] + w * ac[k]; }
    else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) { double w = (d4 - d3) / ((d4 - d3) + (d5 - d6)); for (int k = 0; k < 3; k++) q[k] = b[k] + w * (c[k] - b[k]); }
    else { double den = 1 / (va + vb + vc), v = vb * den, w = vc * den; for (int k = 0; k < 3; k++) q[k] = a[k] + ab[k] * v + ac[k] * w; }
#undef D
    return sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
}

static double surf_dist(const hm_head *h, const float *p, int part_lo, int part_hi)
{
    double best = DBL_MAX;
    for (int part = part_lo; part <= part_hi; part++)
        for (int t = h->part_first[part]; t < h->part_first[part] + h->part_count[part]; t++) {
            const uint32_t *v = h->tris + 3 * t;
            double d = pt_tri(p, h->pos + 3 * v[0], h->pos + 3 * v[1], h->pos + 3 * v[2]);
            if (d < best) best = d;
        }
    return best;
}

static int seg_cross(const double *a, const double *b, const double *c, const double *d)
{
    double d1 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    double d2 = (b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]);
    double d3 = (d[0] - c[0]) * (a[1] - c[1]) - (d[1] - c[1]) * (a[0] - c[0]);
    double d4 = (d[0] - c[0]) * (b[1] - c[1]) - (d[1] - c[1]) * (b[0] - c[0]);
    return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0));
}

/* A contour is a closed simple loop in the frontal projection, with even spacing. */
static void check_loop(const char *name, const float *lm, const int *ids, int n)
{
    double p[32][2], len[32], total = 0, mx = 0;
    for (int i = 0; i < n; i++) { p[i][0] = lm[3 * ids[i]]; p[i][1] = lm[3 * ids[i] + 1]; }
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        len[i] = hypot(p[j][0] - p[i][0], p[j][1] - p[i][1]);
        total += len[i];
        mx = fmax(mx, len[i]);
    }
    CHECK(mx < 3.5 * total / n, "%s: a step of %.1f mm against a mean of %.1f mm (out of order?)", name, 1e3 * mx, 1e3 * total / n);
    int crossings = 0;
    double area = 0;
    for (int i = 0; i < n; i++) {
        int i2 = (i + 1) % n;
        area += p[i][0] * p[i2][1] - p[i2][0] * p[i][1];
        for (int j = i + 2; j < n; j++) {
            int j2 = (j + 1) % n;
            if (j2 == i) continue;
            crossings += seg_cross(p[i], p[i2], p[j], p[j2]);
        }
    }
    CHECK(crossings == 0, "%s: contour crosses itself %d times", name, crossings);
    CHECK(fabs(area) > 1e-6, "%s: degenerate contour", name);
    printf("%s: closed simple loop, perimeter %.1f mm, area %.1f mm^2\n", name, 1e3 * total, 0.5e6 * fabs(area));
}

int main(void)
{
    const char *path = need_env("SPHEAR_MODEL");
    hm_model *m;
    sp_err err;
    REQUIRE(hm_model_load(path, &m, &err) == 0, "%s", err.msg);
    hm_head *h = hm_head_new(m);
    REQUIRE(h, "head");
    const float *lm = h->lm3d;
    const int32_t *ict68 = hm_model_ict68(m);

    /* nose tip: landmark 1 sits at the most forward part of the nose */
    float zmax = -1e9f;
    int vmax = -1;
    for (int t = 0; t < h->ntris; t++) {
        if (h->tri_label[t] != SP_LABEL_NOSE) continue;
        for (int k = 0; k < 3; k++) {
            uint32_t v = h->tris[3 * t + k];
            if (h->pos[3 * v + 2] > zmax) { zmax = h->pos[3 * v + 2]; vmax = (int)v; }
        }
    }
    REQUIRE(vmax >= 0, "no nose triangles");
    double tip_d = dist3(lm + 3, h->pos + 3 * vmax);
    printf("nose: landmark 1 is %.2f mm behind the most forward nose vertex, %.2f mm from it\n", 1e3 * (zmax - lm[5]), 1e3 * tip_d);
    CHECK(zmax - lm[5] < 0.002, "landmark 1 is %.1f mm behind the nose tip", 1e3 * (zmax - lm[5]));
    CHECK(tip_d < 0.006, "landmark 1 is %.1f mm from the nose tip", 1e3 * tip_d);
    for (int i = 0; i < 468; i++)
        if (i != 1 && i != 4 && i != 19 && i != 5 && i != 195) CHECK(lm[3 * i + 2] < lm[5] + 0.001f, "landmark %d is in front of the nose tip", i);

    /* eye corners against ICT's 68-point corners */
    const int fm_c[4] = {33, 133, 362, 263}, ict_c[4] = {36, 39, 42, 45};
    for (int k = 0; k < 4; k++) {
        int v = hm_model_ict_vertex(m, ict68[ict_c[k]]);
        REQUIRE(v >= 0, "ICT vertex");
        double d = dist3(lm + 3 * fm_c[k], h->pos + 3 * v);
        printf("eye corner %d vs ICT %d: %.2f mm\n", fm_c[k], ict_c[k], 1e3 * d);
        CHECK(d < 0.003, "eye corner %d is %.1f mm from ICT 68-pt %d", fm_c[k], 1e3 * d, ict_c[k]);
    }
    /* 33 is the subject's right (-x) outer corner, 263 the left outer */
    CHECK(lm[3 * 33] < lm[3 * 133] && lm[3 * 133] < 0 && lm[3 * 362] > 0 && lm[3 * 362] < lm[3 * 263], "eye corner order along x");

    /* contours */
    static const int eye_r[] = {33, 7, 163, 144, 145, 153, 154, 155, 133, 173, 157, 158, 159, 160, 161, 246};
    static const int eye_l[] = {263, 249, 390, 373, 374, 380, 381, 382, 362, 398, 384, 385, 386, 387, 388, 466};
    static const int lip_o[] = {61, 146, 91, 181, 84, 17, 314, 405, 321, 375, 291, 409, 270, 269, 267, 0, 37, 39, 40, 185};
    static const int lip_i[] = {78, 95, 88, 178, 87, 14, 317, 402, 318, 324, 308, 415, 310, 311, 312, 13, 82, 81, 80, 191};
    check_loop("right eye", lm, eye_r, 16);
    check_loop("left eye", lm, eye_l, 16);
    check_loop("outer lips", lm, lip_o, 20);
    check_loop("inner lips", lm, lip_i, 20);
    /* upper lid above lower lid, upper lip above lower lip at the middle */
    CHECK(lm[3 * 159 + 1] > lm[3 * 145 + 1] && lm[3 * 386 + 1] > lm[3 * 374 + 1], "upper lids above lower lids");
    CHECK(lm[3 * 13 + 1] >= lm[3 * 14 + 1] && lm[3 * 0 + 1] > lm[3 * 17 + 1], "upper lip above lower lip");

    /* mirror symmetry, pairs from the canonical mesh */
    char fmp[4096];
    snprintf(fmp, sizeof fmp, "%s/node_modules/@mediapipe/face_mesh/face_mesh_solution_packed_assets.data",
             need_env("SPHEAR_SOURCE_DIR"));
    static fm_canon canon;
    REQUIRE(fm_canon_load(fmp, &canon, &err) == 0, "%s", err.msg);
    double msum = 0, mmax = 0;
    int npairs = 0, worst = -1;
    for (int i = 0; i < 468; i++) {
        int best = -1;
        double bd = 1e30;
        for (int j = 0; j < 468; j++) {
            double dx = canon.v[3 * j] + canon.v[3 * i], dy = canon.v[3 * j + 1] - canon.v[3 * i + 1], dz = canon.v[3 * j + 2] - canon.v[3 * i + 2];
            double d = dx * dx + dy * dy + dz * dz;
            if (d < bd) { bd = d; best = j; }
        }
        if (sqrt(bd) > 0.05) continue; /* not a mirror pair in the canonical mesh (cm) */
        float mp[3] = {-lm[3 * best], lm[3 * best + 1], lm[3 * best + 2]};
        double d = dist3(lm + 3 * i, mp);
        msum += d;
        npairs++;
        if (d > mmax) { mmax = d; worst = i; }
    }
    printf("mirror: %d landmarks with a canonical mirror partner; asymmetry mean %.3f mm, max %.3f mm (landmark %d)\n",
           npairs, 1e3 * msum / npairs, 1e3 * mmax, worst);
    CHECK(npairs > 400, "only %d mirror pairs", npairs);
    CHECK(mmax < 0.0015, "asymmetry %.2f mm at landmark %d", 1e3 * mmax, worst);

    /* iris: rims ~6 mm from the centre, in MediaPipe's order (+x, up, -x, down) */
    for (int e = 0; e < 2; e++) {
        int c = e == HM_EYE_RIGHT ? 468 : 473;
        const float *cc = lm + 3 * c;
        for (int r = 1; r <= 4; r++) {
            double d = dist3(cc, lm + 3 * (c + r));
            CHECK(d > 0.0055 && d < 0.0065, "iris %d rim %d is %.2f mm from the centre", c, c + r, 1e3 * d);
        }
        CHECK(lm[3 * (c + 1)] > cc[0] && lm[3 * (c + 3)] < cc[0], "iris %d: rims 1/3 not +x/-x", c);
        CHECK(lm[3 * (c + 2) + 1] > cc[1] && lm[3 * (c + 4) + 1] < cc[1], "iris %d: rims 2/4 not up/down", c);
        CHECK((e == HM_EYE_RIGHT) == (cc[0] < 0), "iris %d on the wrong side", c);
        /* the iris centre lies in front of the eye centre, on its axis */
        double ax = 0;
        for (int k = 0; k < 3; k++) ax += (cc[k] - h->eye_centre[e][k]) * h->gaze_dir[e][k];
        double off = sqrt(pow(dist3(cc, h->eye_centre[e]), 2) - ax * ax);
        printf("iris centre %d: %.2f mm in front of the eye centre, %.2f mm off the gaze ray\n", c, 1e3 * ax, 1e3 * off);
        CHECK(ax > 0.008 && ax < 0.016 && off < 0.0015, "iris centre %d: %.2f mm along the axis, %.2f mm off it", c, 1e3 * ax, 1e3 * off);
        CHECK((e == HM_EYE_RIGHT) == (cc[0] < h->eye_centre[e][0]), "iris %d: optical axis not outward (angle kappa)", c);
    }

    /* gaze 20 degrees: the iris centres move on an arc about the eye centres */
    float c0[2][3], ec[2][3];
    for (int e = 0; e < 2; e++) {
        memcpy(c0[e], lm + 3 * (e == HM_EYE_RIGHT ? 468 : 473), sizeof c0[e]);
        memcpy(ec[e], h->eye_centre[e], sizeof ec[e]);
    }
    hm_params p;
    hm_params_neutral(&p);
    p.gaze_yaw_deg = 20;
    REQUIRE(hm_eval(m, &p, h, &err) == 0, "%s", err.msg);
    for (int e = 0; e < 2; e++) {
        const float *c1 = h->lm3d + 3 * (e == HM_EYE_RIGHT ? 468 : 473);
        double r = dist3(c0[e], ec[e]), expect = 2 * r * sin(10 * SP_TEST_DEG2RAD), got = dist3(c0[e], c1);
        printf("gaze 20 deg, eye %d: iris centre moved %.3f mm, expected arc chord %.3f mm (radius %.2f mm)\n", e, 1e3 * got, 1e3 * expect, 1e3 * r);
        CHECK(fabs(got - expect) < 0.02 * expect, "iris moved %.3f mm, expected %.3f", 1e3 * got, 1e3 * expect);
        CHECK(c1[0] > c0[e][0] + 0.002, "iris did not move towards +x");
        CHECK(fabs(dist3(c1, h->eye_centre[e]) - r) < 1e-5, "iris left its sphere");
        /* the gaze ray turned by 20 degrees too, and passes within angle kappa (< 6 deg) of
         * the iris centre */
        double gd = 0;
        for (int k = 0; k < 3; k++) gd += h->gaze_dir[e][k] * (c1[k] - h->eye_centre[e][k]);
        CHECK(gd / dist3(c1, h->eye_centre[e]) > cos(6.0 * SP_TEST_DEG2RAD), "gaze ray far from the iris centre");
        CHECK(fabs(h->gaze_dir[e][0] - sin(20 * SP_TEST_DEG2RAD)) < 1e-5 && fabs(h->gaze_dir[e][1]) < 1e-5, "gaze ray not turned by 20 deg");
    }

    /* landmarks on the posed surface under random identities, expressions, gaze and pose */
    for (int s = 0; s < 3; s++) {
        sp_rng r = sp_rng_make((uint64_t)s, 42);
        hm_params_neutral(&p);
        for (int i = 0; i < HM_N_IDENTITY; i++) p.identity[i] = (float)sp_rng_normal(&r);
        hm_expression_random(&r, 6, 1.0f, p.expression);
        p.gaze_yaw_deg = 25 * (sp_rng_f01(&r) - 0.5f);
        p.gaze_pitch_deg = 20 * (sp_rng_f01(&r) - 0.5f);
        p.head_yaw_deg = 30 * (sp_rng_f01(&r) - 0.5f);
        p.head_roll_deg = 10;
        REQUIRE(hm_eval(m, &p, h, &err) == 0, "%s", err.msg);
        double worst_d = 0;
        for (int i = 0; i < 468; i++) worst_d = fmax(worst_d, surf_dist(h, h->lm3d + 3 * i, HM_PART_FACE, HM_PART_FACE));
        double worst_iris = 0;
        for (int i = 469; i < 478; i++) {
            if (i == 473) continue;
            int part = i < 473 ? HM_PART_EYEBALL_RIGHT : HM_PART_EYEBALL_LEFT;
            worst_iris = fmax(worst_iris, surf_dist(h, h->lm3d + 3 * i, part, part));
        }
        printf("random head %d: landmarks' max distance to the face %.4f mm, iris rims to the eyeball %.4f mm\n", s, 1e3 * worst_d, 1e3 * worst_iris);
        CHECK(worst_d < 1e-5 && worst_iris < 1e-5, "landmarks left the surface (%.3f / %.3f mm)", 1e3 * worst_d, 1e3 * worst_iris);
    }
    for (int e = 0; e < 2; e++)
        for (int k = 0; k < 2; k++) CHECK(h->lid_margin_n[e][k] >= 8, "lid margin %d/%d has %d vertices", e, k, h->lid_margin_n[e][k]);
    hm_head_free(h);
    hm_model_free(m);
    return sp_test_result();
}
