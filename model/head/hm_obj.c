/* hm_obj: a fast reader for the Wavefront OBJ subset ICT-FaceKit writes (v, vt, f v/vt,
 * usemtl). 153 shape files are read per model build, so numbers are parsed by hand (one pass,
 * no sscanf, no locale) and shape files stop after their vertex block. */
#include "hm_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct cur {
    const char *p, *end, *line_start;
    int line;
    const char *path;
} cur;

static void skip_ws(cur *c)
{
    while (c->p < c->end && (*c->p == ' ' || *c->p == '\t' || *c->p == '\r')) c->p++;
}

static void next_line(cur *c)
{
    while (c->p < c->end && *c->p != '\n') c->p++;
    if (c->p < c->end) c->p++;
    c->line++;
    c->line_start = c->p;
}

static const double pow10_tab[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10,
                                   1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18};

/* Decimal float: [+-]digits[.digits][(e|E)[+-]digits]. Returns -1 if no digits. */
static int parse_float(cur *c, float *out)
{
    skip_ws(c);
    const char *p = c->p;
    int neg = 0;
    if (p < c->end && (*p == '-' || *p == '+')) neg = (*p++ == '-');
    uint64_t mant = 0;
    int nd = 0, exp10 = 0, any = 0;
    while (p < c->end && *p >= '0' && *p <= '9') {
        if (nd < 18) { mant = mant * 10 + (uint64_t)(*p - '0'); nd += mant != 0; }
        else exp10++;
        p++;
        any = 1;
    }
    if (p < c->end && *p == '.') {
        p++;
        while (p < c->end && *p >= '0' && *p <= '9') {
            if (nd < 18) { mant = mant * 10 + (uint64_t)(*p - '0'); nd += mant != 0; exp10--; }
            p++;
            any = 1;
        }
    }
    if (!any) return -1;
    if (p < c->end && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        int eneg = 0, e = 0, edig = 0;
        if (q < c->end && (*q == '-' || *q == '+')) eneg = (*q++ == '-');
        while (q < c->end && *q >= '0' && *q <= '9') { if (e < 10000) e = e * 10 + (*q - '0'); q++; edig = 1; }
        if (edig) { exp10 += eneg ? -e : e; p = q; }
    }
    double v = (double)mant;
    int ae = exp10 < 0 ? -exp10 : exp10;
    double s = ae <= 18 ? pow10_tab[ae] : pow(10.0, ae);
    v = exp10 < 0 ? v / s : v * s;
    *out = (float)(neg ? -v : v);
    c->p = p;
    return 0;
}

static int parse_int(cur *c, long *out)
{
    const char *p = c->p;
    int neg = 0;
    if (p < c->end && *p == '-') { neg = 1; p++; }
    long v = 0;
    int any = 0;
    while (p < c->end && *p >= '0' && *p <= '9') { v = v * 10 + (*p - '0'); p++; any = 1; if (v > 100000000) return -1; }
    if (!any) return -1;
    *out = neg ? -v : v;
    c->p = p;
    return 0;
}

static int col(const cur *c) { return (int)(c->p - c->line_start) + 1; }

static int grow(void **p, int *cap, int need, size_t elem)
{
    if (need <= *cap) return 0;
    int nc = *cap ? *cap : 1024;
    while (nc < need) nc *= 2;
    void *q = realloc(*p, (size_t)nc * elem);
    if (!q) return -1;
    *p = q;
    *cap = nc;
    return 0;
}

void hm_obj_free(hm_obj *o)
{
    free(o->v);
    free(o->vt);
    free(o->f_start);
    free(o->f_v);
    free(o->f_vt);
    free(o->f_mtl);
    memset(o, 0, sizeof *o);
}

int hm_obj_parse(const char *path, const char *text, size_t len, int vertices_only, hm_obj *o,
                 sp_err *err)
{
    memset(o, 0, sizeof *o);
    cur c = {text, text + len, text, 1, path};
    int cap_v = 0, cap_vt = 0, cap_f = 0, cap_f2 = 0, cap_c = 0, cap_c2 = 0;
    int ncorner = 0, cur_mtl = -1, seen_v = 0;
    while (c.p < c.end) {
        skip_ws(&c);
        if (c.p >= c.end) break;
        char ch = *c.p;
        if (ch == 'v' && c.p + 1 < c.end && (c.p[1] == ' ' || c.p[1] == '\t')) {
            c.p += 1;
            if (grow((void **)&o->v, &cap_v, 3 * (o->nv + 1), sizeof(float))) goto oom;
            for (int k = 0; k < 3; k++)
                if (parse_float(&c, &o->v[3 * o->nv + k])) {
                    sp_err_set(err, "%s:%d:%d: expected a number (vertex coordinate %d)", path, c.line, col(&c), k + 1);
                    goto fail;
                }
            o->nv++;
            seen_v = 1;
        } else if (vertices_only && seen_v) {
            break; /* shape files: the vertex block is all we need */
        } else if (ch == 'v' && c.p + 2 < c.end && c.p[1] == 't') {
            c.p += 2;
            if (grow((void **)&o->vt, &cap_vt, 2 * (o->nvt + 1), sizeof(float))) goto oom;
            for (int k = 0; k < 2; k++)
                if (parse_float(&c, &o->vt[2 * o->nvt + k])) {
                    sp_err_set(err, "%s:%d:%d: expected a number (texture coordinate)", path, c.line, col(&c));
                    goto fail;
                }
            o->nvt++;
        } else if (ch == 'f' && !vertices_only) {
            c.p += 1;
            if (grow((void **)&o->f_start, &cap_f, o->nf + 2, sizeof(int)) ||
                grow((void **)&o->f_mtl, &cap_f2, o->nf + 2, sizeof(int)))
                goto oom;
            o->f_start[o->nf] = ncorner;
            int n = 0;
            for (;;) {
                skip_ws(&c);
                if (c.p >= c.end || *c.p == '\n' || *c.p == '#') break;
                long vi, ti = 0;
                if (parse_int(&c, &vi)) {
                    sp_err_set(err, "%s:%d:%d: expected a vertex index in face", path, c.line, col(&c));
                    goto fail;
                }
                if (c.p < c.end && *c.p == '/') {
                    c.p++;
                    if (c.p < c.end && *c.p != '/' && parse_int(&c, &ti)) {
                        sp_err_set(err, "%s:%d:%d: expected a texture index in face", path, c.line, col(&c));
                        goto fail;
                    }
                    if (c.p < c.end && *c.p == '/') { long ni; c.p++; (void)parse_int(&c, &ni); }
                }
                if (vi < 1 || vi > o->nv || ti < 0 || ti > o->nvt) {
                    sp_err_set(err, "%s:%d: face index %ld/%ld out of range (%d vertices, %d uvs so far)",
                               path, c.line, vi, ti, o->nv, o->nvt);
                    goto fail;
                }
                if (grow((void **)&o->f_v, &cap_c, ncorner + 1, sizeof(int)) ||
                    grow((void **)&o->f_vt, &cap_c2, ncorner + 1, sizeof(int)))
                    goto oom;
                o->f_v[ncorner] = (int)vi - 1;
                o->f_vt[ncorner] = (int)ti - 1;
                ncorner++;
                n++;
            }
            if (n < 3) {
                sp_err_set(err, "%s:%d: face with %d corners (expected at least 3)", path, c.line, n);
                goto fail;
            }
            o->f_mtl[o->nf] = cur_mtl;
            o->nf++;
            o->f_start[o->nf] = ncorner;
        } else if (ch == 'u' && (size_t)(c.end - c.p) > 7 && strncmp(c.p, "usemtl", 6) == 0) {
            c.p += 6;
            skip_ws(&c);
            const char *s = c.p;
            while (c.p < c.end && *c.p != '\n' && *c.p != '\r' && *c.p != ' ') c.p++;
            size_t l = (size_t)(c.p - s);
            if (l >= 32) l = 31;
            cur_mtl = -1;
            for (int i = 0; i < o->nmtl; i++)
                if (strlen(o->mtl[i]) == l && strncmp(o->mtl[i], s, l) == 0) cur_mtl = i;
            if (cur_mtl < 0) {
                if (o->nmtl == 32) { sp_err_set(err, "%s:%d: too many materials", path, c.line); goto fail; }
                memcpy(o->mtl[o->nmtl], s, l);
                o->mtl[o->nmtl][l] = 0;
                cur_mtl = o->nmtl++;
            }
        }
        next_line(&c);
    }
    if (o->nv == 0) {
        sp_err_set(err, "%s: no vertices (not an OBJ file?)", path);
        goto fail;
    }
    return 0;
oom:
    sp_err_set(err, "%s: out of memory", path);
fail:
    hm_obj_free(o);
    return -1;
}
