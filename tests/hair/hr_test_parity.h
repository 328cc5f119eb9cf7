/* hr_test_parity: is a point inside a closed triangle surface? Ray parity from a point known
 * to be inside, with triangles binned by direction (conservatively) so it stays fast. */
#ifndef HR_TEST_PARITY_H
#define HR_TEST_PARITY_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Exact inside test: the segment from c to p crosses the mesh an even number of times.
 * Triangles are binned by the direction of their corners from c (like a cube map) so the test
 * stays fast; the binning is conservative (a triangle goes into every cell its angular
 * bounding box touches, plus a cell of margin). */
#define NA 90
#define NB 180
typedef struct parity {
    const float *pos; /* metres */
    const int *tris;
    float c[3];
    int *start, *list;
} parity;

static inline void angles(const float *c, const float *p, float *a, float *b)
{
    float d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    *a = acosf(fmaxf(-1.f, fminf(1.f, d[1] / l)));
    *b = atan2f(d[0], d[2]);
}

static inline void parity_build(parity *P, const float *pos, const int *tris, int ntris, const float *c)
{
    P->pos = pos;
    P->tris = tris;
    memcpy(P->c, c, sizeof P->c);
    P->start = calloc(NA * NB + 1, sizeof(int));
    P->list = NULL;
    int *fill = NULL;
    for (int pass = 0; pass < 2; pass++) {
        if (pass) {
            for (int i = 0; i < NA * NB; i++) P->start[i + 1] += P->start[i];
            P->list = malloc(sizeof(int) * (size_t)P->start[NA * NB]);
            fill = malloc(sizeof(int) * NA * NB);
            memcpy(fill, P->start, sizeof(int) * NA * NB);
        }
        for (int t = 0; t < ntris; t++) {
            float a[3], b[3];
            for (int k = 0; k < 3; k++) angles(c, pos + tris[t * 3 + k] * 3, &a[k], &b[k]);
            float amin = fminf(a[0], fminf(a[1], a[2])), amax = fmaxf(a[0], fmaxf(a[1], a[2]));
            float bmin = fminf(b[0], fminf(b[1], b[2])), bmax = fmaxf(b[0], fmaxf(b[1], b[2]));
            if (bmax - bmin > 3.14159f) {
                bmin = 1e9f; bmax = -1e9f;
                for (int k = 0; k < 3; k++) { float x = b[k] < 0 ? b[k] + 6.2831853f : b[k]; bmin = fminf(bmin, x); bmax = fmaxf(bmax, x); }
            }
            int i0 = (int)(amin / 3.14159265f * NA) - 1, i1 = (int)(amax / 3.14159265f * NA) + 1;
            int j0 = (int)floorf((bmin + 3.14159265f) / 6.2831853f * NB) - 1, j1 = (int)floorf((bmax + 3.14159265f) / 6.2831853f * NB) + 1;
            if (i0 < 0) i0 = 0;
            if (i1 >= NA) i1 = NA - 1;
            if (i0 <= 1 || i1 >= NA - 2) { j0 = 0; j1 = NB - 1; }
            for (int i = i0; i <= i1; i++)
                for (int jj = j0; jj <= j1; jj++) {
                    int j = ((jj % NB) + NB) % NB;
                    if (!pass) P->start[i * NB + j + 1]++;
                    else P->list[fill[i * NB + j]++] = t;
                }
        }
    }
    free(fill);
}

static inline int parity_inside(const parity *P, const float *p)
{
    float a, b;
    angles(P->c, p, &a, &b);
    int i = (int)(a / 3.14159265f * NA), j = (int)floorf((b + 3.14159265f) / 6.2831853f * NB);
    if (i >= NA) i = NA - 1;
    if (j >= NB) j = NB - 1;
    if (j < 0) j = 0;
    double o[3] = {P->c[0], P->c[1], P->c[2]}, d[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
    int hits = 0;
    for (int q = P->start[i * NB + j]; q < P->start[i * NB + j + 1]; q++) {
        const int *v = P->tris + P->list[q] * 3;
        const float *A = P->pos + v[0] * 3, *B = P->pos + v[1] * 3, *C = P->pos + v[2] * 3;
        double e1[3] = {B[0] - A[0], B[1] - A[1], B[2] - A[2]}, e2[3] = {C[0] - A[0], C[1] - A[1], C[2] - A[2]};
        double pv[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
        double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
        if (fabs(det) < 1e-30) continue;
        double tv[3] = {o[0] - A[0], o[1] - A[1], o[2] - A[2]};
        double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) / det;
        if (u < 0 || u > 1) continue;
        double qv[3] = {tv[1] * e1[2] - tv[2] * e1[1], tv[2] * e1[0] - tv[0] * e1[2], tv[0] * e1[1] - tv[1] * e1[0]};
        double w = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) / det;
        if (w < 0 || u + w > 1) continue;
        double t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) / det;
        if (t > 0 && t < 1) hits++;
    }
    return (hits % 2) == 0;
}

static inline void parity_free(parity *P)
{
    free(P->start);
    free(P->list);
}

#endif
