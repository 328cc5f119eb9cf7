/* hr_hm: hr_mesh and face marks from an hm_head (see hr_hm.h). */
#include "hr_hm.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "sp_labels.h"

/* 5-point brow polyline from the region's template triangle centroids, inner to outer. */
static int brow_polyline(const hm_head *h, unsigned bit, float *out)
{
    double acc[5][4] = {{0}};
    float xmin = 1e9f, xmax = -1e9f;
    for (int pass = 0; pass < 2; pass++)
        for (int t = 0; t < h->ntris; t++) {
            if (!h->tri_region || !(h->tri_region[t] & bit)) continue;
            float c[3] = {0, 0, 0};
            for (int k = 0; k < 3; k++)
                for (int q = 0; q < 3; q++) c[q] += h->tmpl[h->tris[t * 3 + k] * 3 + (uint32_t)q] / 3.f;
            float ax = fabsf(c[0]);
            if (pass == 0) {
                xmin = fminf(xmin, ax);
                xmax = fmaxf(xmax, ax);
            } else {
                int b = xmax > xmin ? (int)((ax - xmin) / (xmax - xmin) * 5.f) : 0;
                if (b > 4) b = 4;
                for (int q = 0; q < 3; q++) acc[b][q] += c[q];
                acc[b][3] += 1;
            }
        }
    int n = 0;
    for (int b = 0; b < 5; b++)
        if (acc[b][3] > 0) {
            for (int q = 0; q < 3; q++) out[n * 3 + q] = (float)(acc[b][q] / acc[b][3]);
            n++;
        }
    return n;
}

/* Template positions of ICT 68-point landmarks idx[0..n) into out; returns n or 0. */
static int ict68_polyline(const hm_model *model, const hm_head *h, const int *idx, int n, float *out)
{
    const int32_t *l68 = model ? hm_model_ict68(model) : NULL;
    if (!l68) return 0;
    for (int i = 0; i < n; i++) {
        int v = hm_model_ict_vertex(model, l68[idx[i]]);
        if (v < 0 || v >= h->nverts) return 0;
        memcpy(out + i * 3, h->tmpl + v * 3, sizeof(float) * 3);
    }
    return n;
}

int hr_head_view_make(const hm_model *model, const hm_head *h, hr_head_view *v, sp_err *err)
{
    memset(v, 0, sizeof *v);
    v->tri_outer = malloc((size_t)h->ntris);
    int nl = 0;
    for (int e = 0; e < 2; e++)
        for (int q = 0; q < 2; q++) nl += h->lid_margin_n[e][q];
    v->mark_storage = malloc(sizeof(float) * 3 * (size_t)(10 + 16 + nl));
    if (!v->tri_outer || !v->mark_storage) {
        hr_head_view_free(v);
        return sp_err_set(err, "hair: out of memory");
    }
    int labelled_ears = 0;
    for (int t = 0; t < h->ntris && h->tri_label; t++)
        labelled_ears |= h->tri_label[t] == SP_LABEL_EAR_LEFT || h->tri_label[t] == SP_LABEL_EAR_RIGHT;
    for (int t = 0; t < h->ntris; t++) {
        int part = h->tri_part[t];
        unsigned char o = part == HM_PART_FACE || part == HM_PART_HEAD_NECK;
        if (o) {
            if (labelled_ears) {
                if (h->tri_label[t] == SP_LABEL_EAR_LEFT || h->tri_label[t] == SP_LABEL_EAR_RIGHT) o = 2;
            } else {
                float c[3] = {0, 0, 0};
                for (int k = 0; k < 3; k++)
                    for (int q = 0; q < 3; q++) c[q] += h->tmpl[h->tris[t * 3 + k] * 3 + (uint32_t)q] / 3.f;
                if (fabsf(c[0]) > 0.066f && c[1] > -0.025f && c[1] < 0.075f && c[2] > -0.035f && c[2] < 0.03f) o = 2;
            }
        }
        v->tri_outer[t] = o;
    }
    hr_mesh *m = &v->mesh;
    m->nverts = h->nverts;
    m->ntris = h->ntris;
    m->pos = h->pos;
    m->tmpl = h->tmpl;
    m->tris = (const int *)(const void *)h->tris; /* uint32 indices < 2^31 */
    m->tri_label = h->tri_label;
    m->tri_outer = v->tri_outer;
    m->unit_m = 1.f;
    m->pose_R = h->head_R;
    m->pose_t = h->head_t;
    /* marks: [0] right, [1] left, as MediaPipe's eye order (HM_EYE_RIGHT = 0) */
    float *o = v->mark_storage;
    static const int brow68[2][5] = {{21, 20, 19, 18, 17}, {22, 23, 24, 25, 26}};
    static const int lid68[2][2][4] = {{{39, 38, 37, 36}, {39, 40, 41, 36}}, {{42, 43, 44, 45}, {42, 47, 46, 45}}};
    for (int s = 0; s < 2; s++) {
        v->marks.brow[s] = o;
        v->marks.nbrow[s] = brow_polyline(h, s == 0 ? HM_REGION_BROW_RIGHT : HM_REGION_BROW_LEFT, o);
        if (v->marks.nbrow[s] < 2) v->marks.nbrow[s] = ict68_polyline(model, h, brow68[s], 5, o);
        o += 3 * v->marks.nbrow[s];
    }
    for (int e = 0; e < 2; e++)
        for (int q = 0; q < 2; q++) {
            int n = h->lid_margin_n[e][q];
            float *start = o;
            for (int i = 0; i < n && h->lid_margin[e][q]; i++, o += 3)
                memcpy(o, h->tmpl + h->lid_margin[e][q][i] * 3, sizeof(float) * 3);
            if (!h->lid_margin[e][q] || n < 2) { /* fall back to ICT's eye contour */
                o = start;
                n = ict68_polyline(model, h, lid68[e][q], 4, o);
                o += 3 * n;
            }
            if (q == 0) { v->marks.upper[e] = start; v->marks.nupper[e] = n; }
            else { v->marks.lower[e] = start; v->marks.nlower[e] = n; }
        }
    return 0;
}

void hr_head_view_free(hr_head_view *v)
{
    if (!v) return;
    free(v->tri_outer);
    free(v->mark_storage);
    memset(v, 0, sizeof *v);
}
