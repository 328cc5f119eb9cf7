/* hm_st: the safetensors container of the model file.
 *
 * Layout (https://github.com/huggingface/safetensors): 8-byte little-endian header length N,
 * N bytes of JSON {"name": {"dtype", "shape", "data_offsets": [begin, end]}, ...,
 * "__metadata__": {string: string}}, then the raw little-endian tensor bytes; offsets are
 * relative to the start of the byte buffer. We pad the header with spaces to a multiple of 8
 * and align every tensor to 64 bytes, so a reader can map tensors in place. A Python user opens
 * the file with safetensors.numpy.load_file. */
#include "hm_internal.h"

#include <cjson/cJSON.h>
#include <stdlib.h>
#include <string.h>

#include "sp_file.h"

void hm_st_init(hm_st_writer *w) { memset(w, 0, sizeof *w); }

void hm_st_free(hm_st_writer *w)
{
    free(w->t);
    cJSON_Delete(w->meta);
    memset(w, 0, sizeof *w);
}

static size_t dtype_size(const char *d)
{
    if (!strcmp(d, "F32") || !strcmp(d, "I32") || !strcmp(d, "U32")) return 4;
    if (!strcmp(d, "F16") || !strcmp(d, "I16")) return 2;
    if (!strcmp(d, "U8") || !strcmp(d, "I8")) return 1;
    if (!strcmp(d, "F64") || !strcmp(d, "I64")) return 8;
    return 0;
}

int hm_st_add(hm_st_writer *w, const char *name, const char *dtype, int ndim, const int64_t *shape,
              const void *data, sp_err *err)
{
    if (w->n == w->cap) {
        int nc = w->cap ? 2 * w->cap : 32;
        hm_st_tensor *t = realloc(w->t, (size_t)nc * sizeof *t);
        if (!t) return sp_err_set(err, "out of memory");
        w->t = t;
        w->cap = nc;
    }
    hm_st_tensor *t = &w->t[w->n++];
    memset(t, 0, sizeof *t);
    snprintf(t->name, sizeof t->name, "%s", name);
    snprintf(t->dtype, sizeof t->dtype, "%s", dtype);
    t->ndim = ndim;
    size_t n = dtype_size(dtype);
    for (int i = 0; i < ndim; i++) { t->shape[i] = shape[i]; n *= (size_t)shape[i]; }
    t->data = data;
    t->nbytes = n;
    return 0;
}

int hm_st_meta(hm_st_writer *w, const char *key, const char *value, sp_err *err)
{
    if (!w->meta && !(w->meta = cJSON_CreateObject())) return sp_err_set(err, "out of memory");
    if (!cJSON_AddStringToObject(w->meta, key, value)) return sp_err_set(err, "out of memory");
    return 0;
}

int hm_st_write(hm_st_writer *w, const char *path, sp_err *err)
{
    cJSON *h = cJSON_CreateObject();
    if (!h) return sp_err_set(err, "out of memory");
    if (w->meta) cJSON_AddItemReferenceToObject(h, "__metadata__", w->meta);
    size_t off = 0;
    for (int i = 0; i < w->n; i++) {
        hm_st_tensor *t = &w->t[i];
        off = (off + 63) & ~(size_t)63;
        cJSON *o = cJSON_AddObjectToObject(h, t->name);
        cJSON_AddStringToObject(o, "dtype", t->dtype);
        cJSON *sh = cJSON_AddArrayToObject(o, "shape");
        for (int k = 0; k < t->ndim; k++) cJSON_AddItemToArray(sh, cJSON_CreateNumber((double)t->shape[k]));
        cJSON *of = cJSON_AddArrayToObject(o, "data_offsets");
        cJSON_AddItemToArray(of, cJSON_CreateNumber((double)off));
        cJSON_AddItemToArray(of, cJSON_CreateNumber((double)(off + t->nbytes)));
        off += t->nbytes;
    }
    char *js = cJSON_PrintUnformatted(h);
    cJSON_Delete(h);
    if (!js) return sp_err_set(err, "out of memory");
    size_t hl = strlen(js), hpad = (hl + 7) & ~(size_t)7;
    size_t total = 8 + hpad + off;
    unsigned char *buf = calloc(1, total);
    if (!buf) { free(js); return sp_err_set(err, "%s: out of memory (%zu bytes)", path, total); }
    for (int k = 0; k < 8; k++) buf[k] = (unsigned char)((uint64_t)hpad >> (8 * k));
    memcpy(buf + 8, js, hl);
    memset(buf + 8 + hl, ' ', hpad - hl);
    free(js);
    size_t o2 = 0;
    for (int i = 0; i < w->n; i++) {
        o2 = (o2 + 63) & ~(size_t)63;
        memcpy(buf + 8 + hpad + o2, w->t[i].data, w->t[i].nbytes);
        o2 += w->t[i].nbytes;
    }
    int rc = sp_file_write_atomic(path, buf, total, err);
    free(buf);
    return rc;
}

int hm_st_open(const char *path, hm_st_file *f, sp_err *err)
{
    memset(f, 0, sizeof *f);
    snprintf(f->path, sizeof f->path, "%s", path);
    if (!sp_path_exists(path)) return sp_err_set(err, "%s: model file not found (build it with `sphear-gen model build -o %s`)", path, path);
    if (sp_file_read_all(path, &f->buf, &f->len, err)) return -1;
    if (f->len < 8) { hm_st_close(f); return sp_err_set(err, "%s: truncated (%zu bytes; not a model file)", path, f->len); }
    uint64_t hl = 0;
    for (int k = 0; k < 8; k++) hl |= (uint64_t)(unsigned char)f->buf[k] << (8 * k);
    if (hl < 2 || hl > f->len - 8 || hl > (1u << 26)) {
        hm_st_close(f);
        return sp_err_set(err, "%s: bad safetensors header length %llu (file has %zu bytes)", path,
                          (unsigned long long)hl, f->len);
    }
    f->header = cJSON_ParseWithLength(f->buf + 8, (size_t)hl);
    if (!f->header || !cJSON_IsObject(f->header)) {
        hm_st_close(f);
        return sp_err_set(err, "%s: safetensors header is not a JSON object (corrupt file?)", path);
    }
    f->data = f->buf + 8 + hl;
    f->data_len = f->len - 8 - (size_t)hl;
    return 0;
}

void hm_st_close(hm_st_file *f)
{
    cJSON_Delete(f->header);
    free(f->buf);
    memset(f, 0, sizeof *f);
}

const char *hm_st_meta_get(const hm_st_file *f, const char *key)
{
    cJSON *m = cJSON_GetObjectItemCaseSensitive(f->header, "__metadata__");
    cJSON *v = m ? cJSON_GetObjectItemCaseSensitive(m, key) : NULL;
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

int hm_st_get(const hm_st_file *f, const char *name, const char *dtype, int ndim,
              const int64_t *expect_shape, hm_st_tensor *out, sp_err *err)
{
    cJSON *o = cJSON_GetObjectItemCaseSensitive(f->header, name);
    if (!cJSON_IsObject(o)) return sp_err_set(err, "%s: tensor \"%s\" missing", f->path, name);
    cJSON *dt = cJSON_GetObjectItemCaseSensitive(o, "dtype");
    cJSON *sh = cJSON_GetObjectItemCaseSensitive(o, "shape");
    cJSON *of = cJSON_GetObjectItemCaseSensitive(o, "data_offsets");
    if (!cJSON_IsString(dt) || !cJSON_IsArray(sh) || !cJSON_IsArray(of) || cJSON_GetArraySize(of) != 2)
        return sp_err_set(err, "%s: tensor \"%s\": malformed header entry", f->path, name);
    if (strcmp(dt->valuestring, dtype) != 0)
        return sp_err_set(err, "%s: tensor \"%s\": dtype %s, expected %s", f->path, name, dt->valuestring, dtype);
    if (cJSON_GetArraySize(sh) != ndim)
        return sp_err_set(err, "%s: tensor \"%s\": %d dimensions, expected %d", f->path, name, cJSON_GetArraySize(sh), ndim);
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "%s", name);
    snprintf(out->dtype, sizeof out->dtype, "%s", dtype);
    out->ndim = ndim;
    size_t n = dtype_size(dtype);
    for (int i = 0; i < ndim; i++) {
        cJSON *d = cJSON_GetArrayItem(sh, i);
        if (!cJSON_IsNumber(d) || d->valuedouble < 0)
            return sp_err_set(err, "%s: tensor \"%s\": bad shape", f->path, name);
        out->shape[i] = (int64_t)d->valuedouble;
        if (expect_shape && expect_shape[i] >= 0 && out->shape[i] != expect_shape[i])
            return sp_err_set(err, "%s: tensor \"%s\": dimension %d is %lld, expected %lld", f->path,
                              name, i, (long long)out->shape[i], (long long)expect_shape[i]);
        n *= (size_t)out->shape[i];
    }
    double b = cJSON_GetArrayItem(of, 0)->valuedouble, e = cJSON_GetArrayItem(of, 1)->valuedouble;
    if (b < 0 || e < b || (size_t)e > f->data_len || (size_t)(e - b) != n)
        return sp_err_set(err, "%s: tensor \"%s\": byte range [%.0f, %.0f) does not fit the file "
                          "(%zu data bytes, %zu expected; truncated?)", f->path, name, b, e, f->data_len, n);
    out->data = f->data + (size_t)b;
    out->nbytes = n;
    return 0;
}

uint16_t hm_f32_to_f16(float f)
{
    union { float f; uint32_t u; } v = {f};
    uint32_t x = v.u, sign = (x >> 16) & 0x8000u;
    int32_t e = (int32_t)((x >> 23) & 0xff) - 127 + 15;
    uint32_t m = x & 0x7fffffu;
    if (((x >> 23) & 0xff) == 0xff) return (uint16_t)(sign | 0x7c00u | (m ? 0x200u : 0));
    if (e >= 31) return (uint16_t)(sign | 0x7c00u);
    if (e <= 0) {
        if (e < -10) return (uint16_t)sign;
        m |= 0x800000u;
        uint32_t shift = (uint32_t)(14 - e);
        uint32_t r = m >> shift, rem = m & ((1u << shift) - 1), half = 1u << (shift - 1);
        if (rem > half || (rem == half && (r & 1))) r++;
        return (uint16_t)(sign | r);
    }
    uint32_t r = ((uint32_t)e << 10) | (m >> 13), rem = m & 0x1fffu;
    if (rem > 0x1000u || (rem == 0x1000u && (r & 1))) r++;
    return (uint16_t)(sign | r);
}

float hm_f16_to_f32(uint16_t h)
{
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16, e = (h >> 10) & 0x1f, m = h & 0x3ffu, x;
    if (e == 0) {
        if (m == 0) x = sign;
        else {
            e = 127 - 15 + 1;
            while (!(m & 0x400u)) { m <<= 1; e--; }
            x = sign | (e << 23) | ((m & 0x3ffu) << 13);
        }
    } else if (e == 31) x = sign | 0x7f800000u | (m << 13);
    else x = sign | ((e + 127 - 15) << 23) | (m << 13);
    union { uint32_t u; float f; } v = {x};
    return v.f;
}
