/* hr_test_ict: the real ICT-FaceKit head for the hair tests, read from the gzipped OBJ
 * sources (positions of the neutral mesh or an identity shape; the outer-skin faces of parts
 * #0 Face and #1 Head and Neck, polygons [0, 11143], quads split into triangles).
 * Until the model helper's head evaluation is used here, this keeps the tests on real data. */
#ifndef HR_TEST_ICT_H
#define HR_TEST_ICT_H

#include <stdlib.h>
#include <string.h>

#include "hm_paths.h"
#include "hr_scalp.h"
#include "sp_file.h"

#define HR_TEST_ICT_NPOLY_OUTER 11144
#define HR_TEST_ICT_NPOLY_CLOSED 14034 /* + mouth socket and eye sockets: closes the skin */

typedef struct hr_test_head {
    int nverts, ntris, ntris_closed;
    float *tmpl, *pos;
    int *tris;        /* outer skin (what the hair library sees) */
    int *tris_closed; /* outer skin + sockets, a closed surface for inside tests */
} hr_test_head;

/* Reads positions (and, if tris != NULL, the outer faces) of one OBJ. */
static inline int hr_test_read_obj(const char *path, float **pos, int *nv, int **tris, int *nt, int npoly_max, sp_err *err)
{
    char *buf;
    size_t len;
    if (sp_file_read_all(path, &buf, &len, err)) return -1;
    int cap = 32768, n = 0, tcap = 32768, ntri = 0, npoly = 0;
    float *p = malloc(sizeof(float) * 3 * (size_t)cap);
    int *t = tris ? malloc(sizeof(int) * 3 * (size_t)tcap) : NULL;
    char *line = buf;
    while (line && *line) {
        char *next = strchr(line, '\n');
        if (next) *next++ = 0;
        if (line[0] == 'v' && line[1] == ' ') {
            if (n == cap) { cap *= 2; p = realloc(p, sizeof(float) * 3 * (size_t)cap); }
            char *e = line + 2;
            for (int k = 0; k < 3; k++) p[n * 3 + k] = strtof(e, &e);
            n++;
        } else if (tris && line[0] == 'f' && line[1] == ' ') {
            int idx[8], c = 0;
            char *e = line + 2;
            while (c < 8) {
                while (*e == ' ') e++;
                if (!*e || *e == '\r') break;
                idx[c++] = (int)strtol(e, &e, 10) - 1;
                while (*e && *e != ' ') e++;
            }
            if (npoly < npoly_max)
                for (int k = 1; k + 1 < c; k++) {
                    if (ntri == tcap) { tcap *= 2; t = realloc(t, sizeof(int) * 3 * (size_t)tcap); }
                    t[ntri * 3] = idx[0]; t[ntri * 3 + 1] = idx[k]; t[ntri * 3 + 2] = idx[k + 1];
                    ntri++;
                }
            npoly++;
        }
        line = next;
    }
    free(buf);
    *pos = p;
    *nv = n;
    if (tris) { *tris = t; *nt = ntri; }
    return 0;
}

/* Neutral template; pos = template + sum_k w[k] * (identity{ids[k]} - template). */
static inline int hr_test_head_load(hr_test_head *h, int nid, const int *ids, const float *w, sp_err *err)
{
    memset(h, 0, sizeof *h);
    char dir[1024], path[1200];
    if (hm_find_ict_dir(NULL, dir, sizeof dir, err)) return -1;
    snprintf(path, sizeof path, "%s/FaceXModel/generic_neutral_mesh.obj.gz", dir);
    if (hr_test_read_obj(path, &h->tmpl, &h->nverts, &h->tris, &h->ntris, HR_TEST_ICT_NPOLY_OUTER, err)) return -1;
    float *dummy;
    int nd;
    if (hr_test_read_obj(path, &dummy, &nd, &h->tris_closed, &h->ntris_closed, HR_TEST_ICT_NPOLY_CLOSED, err)) return -1;
    free(dummy);
    h->pos = malloc(sizeof(float) * 3 * (size_t)h->nverts);
    memcpy(h->pos, h->tmpl, sizeof(float) * 3 * (size_t)h->nverts);
    for (int k = 0; k < nid; k++) {
        float *q;
        int nq;
        snprintf(path, sizeof path, "%s/FaceXModel/identity%03d.obj.gz", dir, ids[k]);
        if (hr_test_read_obj(path, &q, &nq, NULL, NULL, 0, err)) return -1;
        if (nq != h->nverts) { free(q); return sp_err_set(err, "%s: vertex count %d != %d", path, nq, h->nverts); }
        for (int i = 0; i < 3 * h->nverts; i++) h->pos[i] += w[k] * (q[i] - h->tmpl[i]);
        free(q);
    }
    return 0;
}

/* pos += w * (FaceXModel/NAME.obj - template), e.g. an expression such as "eyeBlink_L". */
static inline int hr_test_head_add_shape(hr_test_head *h, const char *name, float w, sp_err *err)
{
    char dir[1024], path[1200];
    if (hm_find_ict_dir(NULL, dir, sizeof dir, err)) return -1;
    snprintf(path, sizeof path, "%s/FaceXModel/%s.obj.gz", dir, name);
    float *q;
    int nq;
    if (hr_test_read_obj(path, &q, &nq, NULL, NULL, 0, err)) return -1;
    if (nq != h->nverts) { free(q); return sp_err_set(err, "%s: vertex count %d != %d", path, nq, h->nverts); }
    for (int i = 0; i < 3 * h->nverts; i++) h->pos[i] += w * (q[i] - h->tmpl[i]);
    free(q);
    return 0;
}

static inline hr_mesh hr_test_head_view(const hr_test_head *h, int posed)
{
    hr_mesh m;
    memset(&m, 0, sizeof m);
    m.nverts = h->nverts;
    m.ntris = h->ntris;
    m.pos = posed ? h->pos : h->tmpl;
    m.tmpl = h->tmpl;
    m.tris = h->tris;
    m.tri_label = NULL;
    m.unit_m = 0.01f;
    return m;
}

/* Brow and lid polylines from ICT's Multi-PIE landmark vertices (README of ICT-FaceKit),
 * on the template, inner to outer end; storage must hold 26*3 floats. */
#include "hr_gen.h"
static inline void hr_test_face_marks(const hr_test_head *h, hr_face_marks *mk, float *storage)
{
    static const int idx[6][5] = {{1401, 2044, 1914, 493, 268}, {3615, 4240, 4114, 2734, 2509},
                                  {1528, 1537, 1542, 1507, -1}, {3742, 3751, 3756, 3721, -1},
                                  {1528, 1518, 1511, 1507, -1}, {3742, 3732, 3725, 3721, -1}};
    float *o = storage;
    const float *starts[6];
    int counts[6];
    for (int q = 0; q < 6; q++) {
        starts[q] = o;
        counts[q] = 0;
        for (int i = 0; i < 5 && idx[q][i] >= 0; i++) {
            memcpy(o, h->tmpl + idx[q][i] * 3, sizeof(float) * 3);
            o += 3;
            counts[q]++;
        }
    }
    for (int s = 0; s < 2; s++) {
        mk->brow[s] = starts[s]; mk->nbrow[s] = counts[s];
        mk->upper[s] = starts[2 + s]; mk->nupper[s] = counts[2 + s];
        mk->lower[s] = starts[4 + s]; mk->nlower[s] = counts[4 + s];
    }
}

static inline void hr_test_head_free(hr_test_head *h)
{
    free(h->tmpl);
    free(h->pos);
    free(h->tris);
    free(h->tris_closed);
    memset(h, 0, sizeof *h);
}

#endif
