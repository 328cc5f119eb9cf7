/* fm_canon: decoding the canonical FaceMesh; see fm_canon.h. Both packed and unpacked
 * encodings of the repeated fields are accepted (the package stores vertex_buffer unpacked,
 * one fixed32 per float). */
#include "fm_canon.h"

#include <stdlib.h>
#include <string.h>

#include "sp_file.h"

typedef struct pb { const unsigned char *p, *end; } pb;

static int pb_varint(pb *b, uint64_t *out)
{
    uint64_t r = 0;
    for (int s = 0; s < 64; s += 7) {
        if (b->p >= b->end) return -1;
        unsigned char c = *b->p++;
        r |= (uint64_t)(c & 0x7f) << s;
        if (!(c & 0x80)) { *out = r; return 0; }
    }
    return -1;
}

static int pb_fixed32(pb *b, uint32_t *out)
{
    if (b->end - b->p < 4) return -1;
    *out = (uint32_t)b->p[0] | ((uint32_t)b->p[1] << 8) | ((uint32_t)b->p[2] << 16) | ((uint32_t)b->p[3] << 24);
    b->p += 4;
    return 0;
}

static int pb_skip(pb *b, int wt)
{
    uint64_t v;
    switch (wt) {
    case 0: return pb_varint(b, &v);
    case 1: if (b->end - b->p < 8) return -1; b->p += 8; return 0;
    case 2: if (pb_varint(b, &v) || v > (uint64_t)(b->end - b->p)) return -1; b->p += v; return 0;
    case 5: if (b->end - b->p < 4) return -1; b->p += 4; return 0;
    default: return -1;
    }
}

static float u2f(uint32_t u) { float f; memcpy(&f, &u, 4); return f; }

static int decode_mesh(pb b, float *vb, int *nvb, int cap_vb, uint32_t *ib, int *nib, int cap_ib)
{
    while (b.p < b.end) {
        uint64_t key, len, v;
        if (pb_varint(&b, &key)) return -1;
        int field = (int)(key >> 3), wt = (int)(key & 7);
        if (field == 3 && wt == 5) {
            uint32_t u;
            if (pb_fixed32(&b, &u) || *nvb >= cap_vb) return -1;
            vb[(*nvb)++] = u2f(u);
        } else if (field == 3 && wt == 2) {
            if (pb_varint(&b, &len) || len > (uint64_t)(b.end - b.p) || len % 4) return -1;
            pb s = {b.p, b.p + len};
            b.p += len;
            while (s.p < s.end) {
                uint32_t u;
                if (pb_fixed32(&s, &u) || *nvb >= cap_vb) return -1;
                vb[(*nvb)++] = u2f(u);
            }
        } else if (field == 4 && wt == 0) {
            if (pb_varint(&b, &v) || *nib >= cap_ib) return -1;
            ib[(*nib)++] = (uint32_t)v;
        } else if (field == 4 && wt == 2) {
            if (pb_varint(&b, &len) || len > (uint64_t)(b.end - b.p)) return -1;
            pb s = {b.p, b.p + len};
            b.p += len;
            while (s.p < s.end) {
                if (pb_varint(&s, &v) || *nib >= cap_ib) return -1;
                ib[(*nib)++] = (uint32_t)v;
            }
        } else if (pb_skip(&b, wt))
            return -1;
    }
    return 0;
}

int fm_canon_decode(const unsigned char *buf, size_t len, fm_canon *out, sp_err *err)
{
    memset(out, 0, sizeof *out);
    pb b = {buf, buf + len};
    float vb[5 * FM_NV + 1];
    uint32_t ib[3 * FM_NT + 1];
    int nvb = 0, nib = 0, found = 0;
    while (b.p < b.end) {
        uint64_t key, l;
        if (pb_varint(&b, &key)) return sp_err_set(err, "canonical mesh protobuf: truncated field key");
        int field = (int)(key >> 3), wt = (int)(key & 7);
        if (field == 1 && wt == 2) {
            if (pb_varint(&b, &l) || l > (uint64_t)(b.end - b.p)) return sp_err_set(err, "canonical mesh protobuf: bad canonical_mesh length");
            pb s = {b.p, b.p + l};
            b.p += l;
            if (decode_mesh(s, vb, &nvb, 5 * FM_NV + 1, ib, &nib, 3 * FM_NT + 1))
                return sp_err_set(err, "canonical mesh protobuf: malformed Mesh3d (or more than %d vertices / %d triangles)", FM_NV, FM_NT);
            found = 1;
        } else if (pb_skip(&b, wt))
            return sp_err_set(err, "canonical mesh protobuf: malformed field %d", field);
    }
    if (!found) return sp_err_set(err, "canonical mesh protobuf: no canonical_mesh (field 1)");
    if (nvb != 5 * FM_NV || nib != 3 * FM_NT)
        return sp_err_set(err, "canonical mesh: %d floats and %d indices, expected %d (468 x x,y,z,u,v) and %d (898 triangles)",
                          nvb, nib, 5 * FM_NV, 3 * FM_NT);
    for (int i = 0; i < nib; i++)
        if (ib[i] >= FM_NV) return sp_err_set(err, "canonical mesh: triangle index %u out of range", ib[i]);
    out->nv = FM_NV;
    out->nt = FM_NT;
    for (int i = 0; i < FM_NV; i++) {
        for (int k = 0; k < 3; k++) out->v[3 * i + k] = vb[5 * i + k];
        out->uv[2 * i] = vb[5 * i + 3];
        out->uv[2 * i + 1] = vb[5 * i + 4];
    }
    memcpy(out->tris, ib, sizeof(uint32_t) * 3 * FM_NT);
    return 0;
}

/* Finds "start": N, "end": M of the entry whose filename ends with name in the loader JS. */
static int find_offsets(const char *js, const char *name, long *start, long *end)
{
    const char *p = strstr(js, name);
    if (!p) return -1;
    const char *s = strstr(p, "\"start\""), *e = strstr(p, "\"end\"");
    if (!s || !e) return -1;
    s = strchr(s + 7, ':');
    e = strchr(e + 5, ':');
    if (!s || !e) return -1;
    char *q;
    *start = strtol(s + 1, &q, 10);
    if (q == s + 1) return -1;
    *end = strtol(e + 1, &q, 10);
    if (q == e + 1) return -1;
    return 0;
}

int fm_canon_load(const char *data_path, fm_canon *out, sp_err *err)
{
    char js_path[4096];
    size_t l = strlen(data_path);
    if (l < 5 || l + 16 > sizeof js_path) return sp_err_set(err, "%s: not a .data path", data_path);
    snprintf(js_path, sizeof js_path, "%.*s_loader.js", (int)(l - 5), data_path);
    char *js = NULL, *data = NULL;
    size_t jl, dl;
    if (sp_file_read_all(js_path, &js, &jl, err)) return -1;
    long s, e;
    const char *name = "geometry_pipeline_metadata_landmarks.binarypb";
    if (find_offsets(js, name, &s, &e)) {
        free(js);
        return sp_err_set(err, "%s: no \"start\"/\"end\" entry for %s", js_path, name);
    }
    free(js);
    if (sp_file_read_all(data_path, &data, &dl, err)) return -1;
    if (s < 0 || e <= s || (size_t)e > dl) {
        free(data);
        return sp_err_set(err, "%s: offsets [%ld, %ld) of %s do not fit the file (%zu bytes)", data_path, s, e, name, dl);
    }
    int rc = fm_canon_decode((const unsigned char *)data + s, (size_t)(e - s), out, err);
    if (rc) sp_err_prefix(err, "%s [%ld, %ld)", data_path, s, e);
    free(data);
    return rc;
}
