/* hr_io: style files (safetensors layout) and the Cem Yuksel .hair format (see hr_io.h).
 *
 * Readers treat every byte as hostile: sizes are checked against the file length before any
 * array is touched, counts are bounded, and errors name the file and what was expected.
 * Little-endian is written and read byte by byte, so the code does not depend on the host. */
#include "hr_io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "sp_file.h"

static void put_u32(unsigned char *b, uint32_t v) { for (int i = 0; i < 4; i++) b[i] = (unsigned char)(v >> (8 * i)); }
static uint32_t get_u32(const unsigned char *b) { return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24; }
static void put_f32(unsigned char *b, float f) { uint32_t u; memcpy(&u, &f, 4); put_u32(b, u); }
static float get_f32(const unsigned char *b) { uint32_t u = get_u32(b); float f; memcpy(&f, &u, 4); return f; }

/* ---------------------------------------------------------------- style files */

int hr_style_save(const char *path, const hr_style *s, const char *name, sp_err *err)
{
    size_t nt = (size_t)s->res * (size_t)s->res, bc = nt * HR_NCOEF * 4, bd = nt * 4;
    cJSON *root = cJSON_CreateObject(), *t;
    t = cJSON_AddObjectToObject(root, "coef");
    cJSON_AddStringToObject(t, "dtype", "F32");
    double shape_c[3] = {s->res, s->res, HR_NCOEF}, off_c[2] = {0, (double)bc};
    cJSON_AddItemToObject(t, "shape", cJSON_CreateDoubleArray(shape_c, 3));
    cJSON_AddItemToObject(t, "data_offsets", cJSON_CreateDoubleArray(off_c, 2));
    t = cJSON_AddObjectToObject(root, "density");
    cJSON_AddStringToObject(t, "dtype", "F32");
    double shape_d[2] = {s->res, s->res}, off_d[2] = {(double)bc, (double)(bc + bd)};
    cJSON_AddItemToObject(t, "shape", cJSON_CreateDoubleArray(shape_d, 2));
    cJSON_AddItemToObject(t, "data_offsets", cJSON_CreateDoubleArray(off_d, 2));
    t = cJSON_AddObjectToObject(root, "__metadata__");
    cJSON_AddStringToObject(t, "format", "sphear-hair-style");
    cJSON_AddStringToObject(t, "version", "1");
    cJSON_AddStringToObject(t, "basis", "legendre-orthonormal-deg5");
    cJSON_AddStringToObject(t, "samples", "99 offsets at midpoints");
    cJSON_AddStringToObject(t, "frame", "root tbn (t: scalp v gradient, n: surface normal)");
    cJSON_AddStringToObject(t, "units", "m");
    cJSON_AddStringToObject(t, "scalp", "sphear-scalp-v1 (docs/hair.md)");
    cJSON_AddStringToObject(t, "name", name ? name : "");
    char *js = cJSON_PrintUnformatted(root);
    cJSON_Delete(root);
    if (!js) return sp_err_set(err, "%s: out of memory writing the header", path);
    size_t hl = strlen(js), hp = (hl + 7) & ~(size_t)7;
    size_t total = 8 + hp + bc + bd;
    unsigned char *buf = malloc(total);
    if (!buf) {
        free(js);
        return sp_err_set(err, "%s: out of memory (%zu bytes)", path, total);
    }
    for (int i = 0; i < 8; i++) buf[i] = (unsigned char)((uint64_t)hp >> (8 * i));
    memcpy(buf + 8, js, hl);
    memset(buf + 8 + hl, ' ', hp - hl);
    free(js);
    unsigned char *d = buf + 8 + hp;
    for (size_t i = 0; i < nt * HR_NCOEF; i++) put_f32(d + 4 * i, s->coef[i]);
    d += bc;
    for (size_t i = 0; i < nt; i++) put_f32(d + 4 * i, s->density[i]);
    int rc = sp_file_write_atomic(path, buf, total, err);
    free(buf);
    return rc;
}

static int tensor(const cJSON *h, const char *key, int ndim, long *shape, size_t *off0, size_t *off1,
                  const char *path, sp_err *err)
{
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(h, key);
    if (!cJSON_IsObject(t)) return sp_err_set(err, "%s: header has no tensor \"%s\"", path, key);
    const cJSON *dt = cJSON_GetObjectItemCaseSensitive(t, "dtype");
    if (!cJSON_IsString(dt) || strcmp(dt->valuestring, "F32"))
        return sp_err_set(err, "%s: tensor \"%s\" must have dtype F32", path, key);
    const cJSON *sh = cJSON_GetObjectItemCaseSensitive(t, "shape"), *of = cJSON_GetObjectItemCaseSensitive(t, "data_offsets");
    if (!cJSON_IsArray(sh) || cJSON_GetArraySize(sh) != ndim)
        return sp_err_set(err, "%s: tensor \"%s\" must have %d dimensions", path, key, ndim);
    for (int i = 0; i < ndim; i++) {
        const cJSON *e = cJSON_GetArrayItem(sh, i);
        if (!cJSON_IsNumber(e) || e->valuedouble < 1 || e->valuedouble > 4096)
            return sp_err_set(err, "%s: tensor \"%s\" shape[%d] must be an integer in [1, 4096]", path, key, i);
        shape[i] = (long)e->valuedouble;
    }
    if (!cJSON_IsArray(of) || cJSON_GetArraySize(of) != 2 || !cJSON_IsNumber(cJSON_GetArrayItem(of, 0)) ||
        !cJSON_IsNumber(cJSON_GetArrayItem(of, 1)) || cJSON_GetArrayItem(of, 0)->valuedouble < 0)
        return sp_err_set(err, "%s: tensor \"%s\" needs data_offsets [begin, end]", path, key);
    *off0 = (size_t)cJSON_GetArrayItem(of, 0)->valuedouble;
    *off1 = (size_t)cJSON_GetArrayItem(of, 1)->valuedouble;
    return 0;
}

int hr_style_load(const char *path, hr_style *out, sp_err *err)
{
    memset(out, 0, sizeof *out);
    char *buf;
    size_t len;
    if (sp_file_read_all(path, &buf, &len, err)) return -1;
    const unsigned char *b = (const unsigned char *)buf;
    int rc = -1;
    cJSON *h = NULL;
    if (len < 8) {
        sp_err_set(err, "%s: %zu bytes, too short for a style file (8-byte header length expected)", path, len);
        goto done;
    }
    uint64_t hl = 0;
    for (int i = 0; i < 8; i++) hl |= (uint64_t)b[i] << (8 * i);
    if (hl > len - 8 || hl > 100000000) {
        sp_err_set(err, "%s: header length %llu exceeds the file (%zu bytes)", path, (unsigned long long)hl, len);
        goto done;
    }
    h = cJSON_ParseWithLength(buf + 8, (size_t)hl);
    if (!cJSON_IsObject(h)) {
        sp_err_set(err, "%s: header is not a JSON object", path);
        goto done;
    }
    const cJSON *meta = cJSON_GetObjectItemCaseSensitive(h, "__metadata__");
    const cJSON *fmt = meta ? cJSON_GetObjectItemCaseSensitive(meta, "format") : NULL;
    if (!cJSON_IsString(fmt) || strcmp(fmt->valuestring, "sphear-hair-style")) {
        sp_err_set(err, "%s: __metadata__.format must be \"sphear-hair-style\"", path);
        goto done;
    }
    long sc[3] = {0, 0, 0}, sd[2] = {0, 0};
    size_t c0 = 0, c1 = 0, d0 = 0, d1 = 0;
    if (tensor(h, "coef", 3, sc, &c0, &c1, path, err) || tensor(h, "density", 2, sd, &d0, &d1, path, err)) goto done;
    if (sc[0] != sc[1] || sc[2] != HR_NCOEF || sd[0] != sc[0] || sd[1] != sc[1]) {
        sp_err_set(err, "%s: expected coef [res, res, 18] and density [res, res], got [%ld, %ld, %ld] and [%ld, %ld]",
                   path, sc[0], sc[1], sc[2], sd[0], sd[1]);
        goto done;
    }
    size_t nt = (size_t)sc[0] * (size_t)sc[1], data = len - 8 - (size_t)hl;
    if (c1 - c0 != nt * HR_NCOEF * 4 || d1 - d0 != nt * 4 || c1 > data || d1 > data || c0 > c1 || d0 > d1) {
        sp_err_set(err, "%s: tensor byte ranges do not match their shapes or exceed the %zu data bytes", path, data);
        goto done;
    }
    if (hr_style_alloc(out, (int)sc[0], err)) goto done;
    const unsigned char *d = b + 8 + hl;
    for (size_t i = 0; i < nt * HR_NCOEF; i++) out->coef[i] = get_f32(d + c0 + 4 * i);
    for (size_t i = 0; i < nt; i++) {
        float v = get_f32(d + d0 + 4 * i);
        out->density[i] = v >= 0.f && v <= 1.f ? v : (v > 1.f ? 1.f : 0.f);
    }
    for (size_t i = 0; i < nt * HR_NCOEF; i++)
        if (!isfinite(out->coef[i])) {
            sp_err_set(err, "%s: coefficient %zu is not finite", path, i);
            hr_style_free(out);
            goto done;
        }
    rc = 0;
done:
    cJSON_Delete(h);
    free(buf);
    return rc;
}

/* ---------------------------------------------------------------- .hair */

void hr_polys_free(hr_polys *p)
{
    if (!p) return;
    free(p->count);
    free(p->first);
    free(p->xyz);
    free(p->thickness);
    memset(p, 0, sizeof *p);
}

int hr_hair_parse(const char *path, const void *data, size_t len, hr_polys *out, sp_err *err)
{
    memset(out, 0, sizeof *out);
    const unsigned char *b = data;
    int rc = -1;
    if (len < 128 || memcmp(b, "HAIR", 4)) {
        sp_err_input(err, "%s: not a .hair file (%zu bytes; expected the 4 bytes \"HAIR\" and a 128-byte header)", path, len);
        goto done;
    }
    uint32_t ns = get_u32(b + 4), np = get_u32(b + 8), flags = get_u32(b + 12), defseg = get_u32(b + 16);
    float defthick = get_f32(b + 20);
    if (ns == 0 || ns > 10000000u || np > 200000000u) {
        sp_err_input(err, "%s: implausible strand/point counts %u / %u (expected 1..10000000 strands, at most 200000000 points)",
                     path, ns, np);
        goto done;
    }
    if (!(flags & 2u)) {
        sp_err_input(err, "%s: the file has no points array (flags 0x%x)", path, flags);
        goto done;
    }
    /* without a segments array every strand has the default count: check before allocating */
    if (!(flags & 1u) && (defseg > 65535u || (uint64_t)ns * (defseg + 1u) != np)) {
        sp_err_input(err, "%s: %u strands of %u default segments, the header says %u points (at most 65535 segments, "
                     "strands x (segments + 1) = points expected)", path, ns, defseg, np);
        goto done;
    }
    size_t need = 128 + ((flags & 1u) ? 2ull * ns : 0) + 12ull * np + ((flags & 4u) ? 4ull * np : 0) +
                  ((flags & 8u) ? 4ull * np : 0) + ((flags & 16u) ? 12ull * np : 0);
    if (len < need) {
        sp_err_input(err, "%s: %zu bytes, the header promises %zu (%u strands, %u points, flags 0x%x)", path, len, need,
                     ns, np, flags);
        goto done;
    }
    out->nstrands = (int)ns;
    out->npoints = np;
    out->count = malloc(sizeof(int) * ns);
    out->first = malloc(sizeof(long) * ns);
    out->xyz = malloc(sizeof(float) * 3 * (size_t)(np ? np : 1));
    out->thickness = malloc(sizeof(float) * (size_t)(np ? np : 1));
    if (!out->count || !out->first || !out->xyz || !out->thickness) {
        sp_err_set(err, "%s: out of memory", path);
        goto done;
    }
    const unsigned char *q = b + 128;
    long tot = 0;
    for (uint32_t i = 0; i < ns; i++) {
        uint32_t seg = (flags & 1u) ? (uint32_t)(q[2 * i] | q[2 * i + 1] << 8) : defseg; /* <= 65535 */
        out->first[i] = tot;
        out->count[i] = (int)seg + 1;
        tot += (long)seg + 1;
    }
    if (tot != (long)np) {
        sp_err_input(err, "%s: segment counts imply %ld points, the header says %u", path, tot, np);
        goto done;
    }
    if (flags & 1u) q += 2ull * ns;
    for (size_t i = 0; i < 3ull * np; i++) {
        out->xyz[i] = get_f32(q + 4 * i);
        if (!isfinite(out->xyz[i])) {
            sp_err_input(err, "%s: point %zu is not finite", path, i / 3);
            goto done;
        }
    }
    q += 12ull * np;
    for (size_t i = 0; i < np; i++) {
        out->thickness[i] = (flags & 4u) ? get_f32(q + 4 * i) : defthick;
        if (!isfinite(out->thickness[i])) {
            sp_err_input(err, "%s: thickness of point %zu is not finite", path, i);
            goto done;
        }
    }
    rc = 0;
done:
    if (rc) hr_polys_free(out);
    return rc;
}

int hr_hair_read(const char *path, hr_polys *out, sp_err *err)
{
    memset(out, 0, sizeof *out);
    char *buf;
    size_t len;
    if (sp_file_read_all(path, &buf, &len, err)) return sp_err_mark_input(err);
    int rc = hr_hair_parse(path, buf, len, out, err);
    free(buf);
    return rc;
}

int hr_hair_write(const char *path, const hr_polys *p, const char *info, sp_err *err)
{
    for (int i = 0; i < p->nstrands; i++)
        if (p->count[i] < 1 || p->count[i] > 65536)
            return sp_err_set(err, "%s: strand %d has %d points (.hair allows 1..65536)", path, i, p->count[i]);
    uint32_t flags = 1u | 2u | (p->thickness ? 4u : 0u);
    size_t total = 128 + 2ull * (unsigned long long)p->nstrands + 12ull * (unsigned long long)p->npoints + (p->thickness ? 4ull * (unsigned long long)p->npoints : 0);
    unsigned char *b = calloc(total, 1);
    if (!b) return sp_err_set(err, "%s: out of memory", path);
    memcpy(b, "HAIR", 4);
    put_u32(b + 4, (uint32_t)p->nstrands);
    put_u32(b + 8, (uint32_t)p->npoints);
    put_u32(b + 12, flags);
    put_u32(b + 16, 0);
    put_f32(b + 20, 0.01f);
    put_f32(b + 24, 0.f);
    for (int k = 0; k < 3; k++) put_f32(b + 28 + 4 * k, 0.2f);
    if (info) strncpy((char *)b + 40, info, 87);
    unsigned char *q = b + 128;
    for (int i = 0; i < p->nstrands; i++) {
        q[2 * i] = (unsigned char)((p->count[i] - 1) & 0xff);
        q[2 * i + 1] = (unsigned char)((p->count[i] - 1) >> 8);
    }
    q += 2ull * (unsigned long long)p->nstrands;
    for (int i = 0; i < p->nstrands; i++)
        for (int j = 0; j < p->count[i] * 3; j++) put_f32(q + 4 * (p->first[i] * 3 + j), p->xyz[p->first[i] * 3 + j]);
    q += 12ull * (unsigned long long)p->npoints;
    if (p->thickness)
        for (long i = 0; i < p->npoints; i++) put_f32(q + 4 * i, p->thickness[i]);
    int rc = sp_file_write_atomic(path, b, total, err);
    free(b);
    return rc;
}

/* ---------------------------------------------------------------- fitting */

void hr_import_opts_default(hr_import_opts *o)
{
    memset(o, 0, sizeof *o);
    o->scale = 0.01f;
    o->res = 256;
    o->fill_texels = 4;
}

void hr_resample_polyline(const float *xyz, int n, float out[HR_NPTS * 3])
{
    if (n < 2) {
        for (int j = 0; j < HR_NPTS; j++)
            for (int k = 0; k < 3; k++) out[j * 3 + k] = n ? xyz[k] : 0.f;
        return;
    }
    double total = 0;
    for (int i = 1; i < n; i++) {
        double dx = xyz[i * 3] - xyz[i * 3 - 3], dy = xyz[i * 3 + 1] - xyz[i * 3 - 2], dz = xyz[i * 3 + 2] - xyz[i * 3 - 1];
        total += sqrt(dx * dx + dy * dy + dz * dz);
    }
    int seg = 1;
    double acc = 0, seglen = 0;
    {
        double dx = xyz[3] - xyz[0], dy = xyz[4] - xyz[1], dz = xyz[5] - xyz[2];
        seglen = sqrt(dx * dx + dy * dy + dz * dz);
    }
    for (int j = 0; j < HR_NPTS; j++) {
        double target = total * j / (HR_NPTS - 1);
        while (seg < n - 1 && acc + seglen < target) {
            acc += seglen;
            seg++;
            double dx = xyz[seg * 3] - xyz[seg * 3 - 3], dy = xyz[seg * 3 + 1] - xyz[seg * 3 - 2], dz = xyz[seg * 3 + 2] - xyz[seg * 3 - 1];
            seglen = sqrt(dx * dx + dy * dy + dz * dz);
        }
        double f = seglen > 0 ? (target - acc) / seglen : 0;
        if (f < 0) f = 0;
        if (f > 1) f = 1;
        for (int k = 0; k < 3; k++)
            out[j * 3 + k] = (float)(xyz[(seg - 1) * 3 + k] + f * (xyz[seg * 3 + k] - xyz[(seg - 1) * 3 + k]));
    }
}

int hr_style_from_polys(const hr_polys *p, const hr_scalp *s, const hr_mesh *m, const hr_import_opts *o,
                        float max_root_dist_m, hr_style *out, int *nused, sp_err *err)
{
    memset(out, 0, sizeof *out);
    hr_mesh tm = *m;
    tm.pos = m->tmpl;
    hr_posed *posed;
    if (hr_posed_build(s, &tm, &posed, err)) return -1;
    int res = o->res > 0 ? o->res : 256;
    if (hr_style_alloc(out, res, err)) {
        hr_posed_free(posed);
        return -1;
    }
    size_t nt = (size_t)res * (size_t)res;
    float *wsum = calloc(nt, sizeof(float));
    if (!wsum) {
        hr_posed_free(posed);
        hr_style_free(out);
        return sp_err_set(err, "hair import: out of memory");
    }
    int used = 0;
    for (int i = 0; i < p->nstrands; i++) {
        if (p->count[i] < 2) continue;
        const float *x = p->xyz + p->first[i] * 3;
        float u, v;
        if (hr_scalp_uv_of(x, &u, &v) > 1.f) continue;
        int tri;
        float bary[3], root[3], t[3], b[3], n[3];
        if (hr_scalp_locate(s, u, v, &tri, bary)) continue;
        hr_posed_frame(posed, tri, bary, root, t, b, n);
        float dx = x[0] - root[0], dy = x[1] - root[1], dz = x[2] - root[2];
        if (sqrtf(dx * dx + dy * dy + dz * dz) > max_root_dist_m) continue;
        float pts[HR_NPTS * 3], tbn[HR_NPTS * 3], coef[HR_NCOEF];
        hr_resample_polyline(x, p->count[i], pts);
        for (int j = 0; j < HR_NPTS; j++) {
            float d[3] = {pts[j * 3] - pts[0], pts[j * 3 + 1] - pts[1], pts[j * 3 + 2] - pts[2]};
            tbn[j * 3] = d[0] * t[0] + d[1] * t[1] + d[2] * t[2];
            tbn[j * 3 + 1] = d[0] * b[0] + d[1] * b[1] + d[2] * b[2];
            tbn[j * 3 + 2] = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
        }
        hr_strand_fit_points(tbn, coef);
        int ti = (int)(u * (float)res), tj = (int)(v * (float)res);
        ti = ti < 0 ? 0 : (ti >= res ? res - 1 : ti);
        tj = tj < 0 ? 0 : (tj >= res ? res - 1 : tj);
        size_t tx = (size_t)tj * (size_t)res + (size_t)ti;
        for (int k = 0; k < HR_NCOEF; k++) out->coef[tx * HR_NCOEF + (size_t)k] += coef[k];
        wsum[tx] += 1.f;
        used++;
    }
    for (size_t tx = 0; tx < nt; tx++)
        if (wsum[tx] > 0.f) {
            for (int k = 0; k < HR_NCOEF; k++) out->coef[tx * HR_NCOEF + (size_t)k] /= wsum[tx];
            out->density[tx] = 1.f;
        }
    /* grow into empty neighbours: each round fills texels with filled 4-neighbours by their mean */
    unsigned char *filled = malloc(nt);
    if (!filled) {
        free(wsum);
        hr_posed_free(posed);
        hr_style_free(out);
        return sp_err_set(err, "hair import: out of memory");
    }
    for (int round = 0; round < o->fill_texels; round++) {
        for (size_t tx = 0; tx < nt; tx++) filled[tx] = out->density[tx] > 0.f;
        for (int j = 0; j < res; j++)
            for (int i = 0; i < res; i++) {
                size_t tx = (size_t)j * (size_t)res + (size_t)i;
                if (filled[tx]) continue;
                float acc[HR_NCOEF] = {0};
                int c = 0;
                const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
                for (int q = 0; q < 4; q++) {
                    int a = i + di[q], bb = j + dj[q];
                    if (a < 0 || bb < 0 || a >= res || bb >= res) continue;
                    size_t nx = (size_t)bb * (size_t)res + (size_t)a;
                    if (!filled[nx]) continue;
                    for (int k = 0; k < HR_NCOEF; k++) acc[k] += out->coef[nx * HR_NCOEF + (size_t)k];
                    c++;
                }
                if (!c) continue;
                for (int k = 0; k < HR_NCOEF; k++) out->coef[tx * HR_NCOEF + (size_t)k] = acc[k] / (float)c;
                out->density[tx] = 1.f;
            }
    }
    free(filled);
    free(wsum);
    hr_posed_free(posed);
    if (nused) *nused = used;
    if (used == 0) {
        hr_style_free(out);
        return sp_err_set(err, "hair import: none of the %d strands has its root on the scalp (within %.1f mm)",
                          p->nstrands, max_root_dist_m * 1000.f);
    }
    return 0;
}

int hr_hair_import(const char *path, const hr_scalp *s, const hr_mesh *m, const hr_import_opts *o, hr_style *out,
                   int *nused, sp_err *err)
{
    hr_polys p;
    if (hr_hair_read(path, &p, err)) return -1;
    for (long i = 0; i < p.npoints; i++) {
        float *x = p.xyz + i * 3, q[3] = {x[0], x[1], x[2]};
        if (o->z_up) { q[1] = x[2]; q[2] = -x[1]; }
        for (int k = 0; k < 3; k++) x[k] = o->scale * q[k] + o->offset[k];
    }
    int rc = hr_style_from_polys(&p, s, m, o, 0.01f, out, nused, err);
    if (rc) sp_err_prefix(err, "%s", path);
    hr_polys_free(&p);
    return rc;
}
