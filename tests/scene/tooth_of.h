/* tooth_of.h (tests/scene): which tooth a rendered pixel shows, from its template-coordinate
 * AOV. The AOV interpolates the template positions over the hit triangle, so it lies on that
 * triangle in template space: the tooth whose template triangles come nearest (distance ~0)
 * is the one hit. */
#ifndef TOOTH_OF_H
#define TOOTH_OF_H

#include "hm.h"

static float tooth_dot(const float *a, const float *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Squared distance from p to triangle abc (closest point, Ericson's Real-Time Collision
 * Detection 5.1.5). */
static float tooth_tri_dist2(const float *p, const float *a, const float *b, const float *c)
{
    float ab[3], ac[3], ap[3], q[3];
    for (int k = 0; k < 3; k++) { ab[k] = b[k] - a[k]; ac[k] = c[k] - a[k]; ap[k] = p[k] - a[k]; }
    float d1 = tooth_dot(ab, ap), d2 = tooth_dot(ac, ap);
    float bp[3], cp[3];
    for (int k = 0; k < 3; k++) { bp[k] = p[k] - b[k]; cp[k] = p[k] - c[k]; }
    float d3 = tooth_dot(ab, bp), d4 = tooth_dot(ac, bp), d5 = tooth_dot(ab, cp), d6 = tooth_dot(ac, cp);
    float va = d3 * d6 - d5 * d4, vb = d5 * d2 - d1 * d6, vc = d1 * d4 - d3 * d2;
    if (d1 <= 0 && d2 <= 0) { for (int k = 0; k < 3; k++) q[k] = a[k]; }
    else if (d3 >= 0 && d4 <= d3) { for (int k = 0; k < 3; k++) q[k] = b[k]; }
    else if (vc <= 0 && d1 >= 0 && d3 <= 0) { float v = d1 / (d1 - d3); for (int k = 0; k < 3; k++) q[k] = a[k] + v * ab[k]; }
    else if (d6 >= 0 && d5 <= d6) { for (int k = 0; k < 3; k++) q[k] = c[k]; }
    else if (vb <= 0 && d2 >= 0 && d6 <= 0) { float w = d2 / (d2 - d6); for (int k = 0; k < 3; k++) q[k] = a[k] + w * ac[k]; }
    else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int k = 0; k < 3; k++) q[k] = b[k] + w * (c[k] - b[k]);
    } else {
        float den = 1.0f / (va + vb + vc), v = vb * den, w = vc * den;
        for (int k = 0; k < 3; k++) q[k] = a[k] + ab[k] * v + ac[k] * w;
    }
    float d[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
    return tooth_dot(d, d);
}

/* The tooth (0..HM_N_TEETH-1) whose template surface is nearest to q. */
static int tooth_of(const hm_head *h, const float q[3])
{
    float best = 1e30f;
    int bk = -1;
    for (int k = 0; k < HM_N_TEETH; k++)
        for (int t = h->tooth_first[k]; t < h->tooth_first[k] + h->tooth_count[k]; t++) {
            const uint32_t *v = h->tris + 3 * t;
            float dd = tooth_tri_dist2(q, h->tmpl + 3 * v[0], h->tmpl + 3 * v[1], h->tmpl + 3 * v[2]);
            if (dd < best) { best = dd; bk = k; }
        }
    return bk;
}

#endif
