/* hm_st: the safetensors container of the model file.
 *
 * Layout (https://github.com/huggingface/safetensors): 8-byte little-endian header length N,
 * N bytes of JSON {"name": {"dtype", "shape", "data_offsets": [begin, end]}, ...,
 * "__metadata__": {string: string}}, then the raw little-endian tensor bytes; offsets are
 * relative to the start of the byte buffer. We pad the header with spaces to a multiple of 8
 * and align every tensor to 64 bytes, so a reader can map tensors in place. A Python user opens
 * the file with safetensors.numpy.load_file.
 *
 * Integrity: every tensor's CRC-32 and one over the header itself live in __metadata__ (see
 * hm_internal.h), so a flipped bit anywhere in the file is an error at load instead of a head
 * 2 km wide or a NaN that aborts inside Embree. The header CRC is computed with its own 8 hex
 * digits set to '0' (it cannot include itself); every other byte of prefix, JSON and padding
 * is covered. zlib's crc32 runs at several GB/s, a few tens of ms for the 50 MB model.
 * The reader trusts nothing: lengths, offsets and shape products are checked against the
 * file before any tensor byte is touched, and all failures are bad input (sp_err_input). */
#include "hm_internal.h"

#include <cjson/cJSON.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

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

#define HDR_CRC_KEY "header_crc32"

static uint32_t crc_bytes(const void *p, size_t n) { return (uint32_t)crc32_z(0L, (const Bytef *)p, n); }

/* Position of the unique occurrence of pat in [b, b+n), or -1 (none or more than one). */
static long find_once(const char *b, size_t n, const char *pat)
{
    size_t m = strlen(pat);
    long at = -1;
    for (size_t i = 0; m <= n && i + m <= n; i++)
        if (b[i] == pat[0] && memcmp(b + i, pat, m) == 0) {
            if (at >= 0) return -1;
            at = (long)i;
        }
    return at;
}

/* CRC of prefix + header + padding with the 8 digits at hdr[pos..pos+8) counted as '0'. */
static uint32_t header_crc(const char *buf, size_t hdr_end, size_t pos)
{
    uLong c = crc32_z(0L, (const Bytef *)buf, pos);
    c = crc32_z(c, (const Bytef *)"00000000", 8);
    return (uint32_t)crc32_z(c, (const Bytef *)buf + pos + 8, hdr_end - pos - 8);
}

static void put_hex8(char *d, uint32_t v)
{
    static const char hx[] = "0123456789abcdef";
    for (int k = 0; k < 8; k++) d[k] = hx[(v >> (28 - 4 * k)) & 15u];
}

static int get_hex8(const char *s, uint32_t *v)
{
    if (strlen(s) != 8) return -1;
    uint32_t x = 0;
    for (int k = 0; k < 8; k++) {
        char c = s[k];
        int d = c >= '0' && c <= '9' ? c - '0' : (c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1);
        if (d < 0) return -1;
        x = x << 4 | (uint32_t)d;
    }
    *v = x;
    return 0;
}

int hm_st_write(hm_st_writer *w, const char *path, sp_err *err)
{
    for (int i = 0; i < w->n; i++) {
        char key[80], hex[9];
        snprintf(key, sizeof key, "crc32.%s", w->t[i].name);
        put_hex8(hex, crc_bytes(w->t[i].data, w->t[i].nbytes));
        hex[8] = 0;
        if (hm_st_meta(w, key, hex, err)) return -1;
    }
    if (hm_st_meta(w, HDR_CRC_KEY, "00000000", err)) return -1;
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
    long at = find_once((const char *)buf, 8 + hpad, "\"" HDR_CRC_KEY "\":\"");
    if (at < 0) { free(buf); return sp_err_set(err, "%s: internal error: header checksum field not unique", path); }
    size_t pos = (size_t)at + strlen("\"" HDR_CRC_KEY "\":\"");
    put_hex8((char *)buf + pos, header_crc((const char *)buf, 8 + hpad, pos));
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

#define REBUILD "rebuild it with 'sphear-gen model build'"

/* A JSON number that is a non-negative integer <= max. */
static int json_uint(const cJSON *n, double max, uint64_t *out)
{
    if (!cJSON_IsNumber(n) || !(n->valuedouble >= 0) || n->valuedouble > max || floor(n->valuedouble) != n->valuedouble)
        return -1;
    *out = (uint64_t)n->valuedouble;
    return 0;
}

/* lenient (hm_st_reseal): only the byte range must be well-formed. */
static int parse_entry(hm_st_file *f, const cJSON *o, hm_st_entry *e, int lenient, sp_err *err)
{
    const char *path = f->path, *name = o->string;
    if (strlen(name) >= sizeof e->name)
        return sp_err_input(err, "%s: model file is corrupt: tensor name \"%.40s...\" is %zu characters, at most %zu expected",
                            path, name, strlen(name), sizeof e->name - 1);
    snprintf(e->name, sizeof e->name, "%s", name);
    const cJSON *dt = cJSON_GetObjectItemCaseSensitive(o, "dtype");
    const cJSON *sh = cJSON_GetObjectItemCaseSensitive(o, "shape");
    const cJSON *of = cJSON_GetObjectItemCaseSensitive(o, "data_offsets");
    if (!cJSON_IsObject(o) || !cJSON_IsString(dt) || !cJSON_IsArray(sh) || !cJSON_IsArray(of))
        return sp_err_input(err, "%s: model file is corrupt: tensor '%s' needs \"dtype\" (string), \"shape\" and "
                            "\"data_offsets\" (arrays)", path, name);
    size_t ds = dtype_size(dt->valuestring);
    if (lenient && !ds) ds = 1;
    if (!ds || strlen(dt->valuestring) >= sizeof e->dtype)
        return sp_err_input(err, "%s: model file is corrupt: tensor '%s' has dtype \"%.16s\", expected one of "
                            "F32 F16 F64 I8 I16 I32 I64 U8 U32", path, name, dt->valuestring);
    snprintf(e->dtype, sizeof e->dtype, "%s", dt->valuestring);
    int nd = cJSON_GetArraySize(sh);
    if (lenient && nd > 4) nd = 0;
    if (nd > 4)
        return sp_err_input(err, "%s: model file is corrupt: tensor '%s' has %d dimensions, at most 4 expected", path, name, nd);
    e->ndim = nd;
    uint64_t n = ds;
    int zero = 0, over = 0;
    for (int i = 0; i < nd; i++) {
        uint64_t d;
        if (json_uint(cJSON_GetArrayItem(sh, i), 9007199254740992.0, &d)) {
            if (!lenient)
                return sp_err_input(err, "%s: model file is corrupt: tensor '%s' shape[%d] is not a non-negative integer",
                                    path, name, i);
            d = 0;
        }
        e->shape[i] = (int64_t)d;
        if (d == 0) zero = 1;
        else if (n > UINT64_MAX / d) over = 1;
        else n *= d;
    }
    uint64_t b, en;
    if (cJSON_GetArraySize(of) != 2 || json_uint(cJSON_GetArrayItem(of, 0), 9007199254740992.0, &b) ||
        json_uint(cJSON_GetArrayItem(of, 1), 9007199254740992.0, &en) || en < b)
        return sp_err_input(err, "%s: model file is corrupt: tensor '%s' data_offsets must be two integers "
                            "[begin, end] with 0 <= begin <= end", path, name);
    if (zero) n = 0;
    if (!lenient && (over || n != en - b))
        return sp_err_input(err, "%s: model file is corrupt: tensor '%s' (%s, %d dimensions) needs %s%" PRIu64 " bytes, its "
                            "data_offsets [%" PRIu64 ", %" PRIu64 ") hold %" PRIu64, path, name, e->dtype, nd,
                            over ? "more than " : "", over ? UINT64_MAX : n, b, en, en - b);
    e->begin = (size_t)b;
    e->end = (size_t)en;
    return 0;
}

/* Parses and validates f->buf[0, f->len) (path, buf, len, own already set). strict = 0 (for
 * hm_st_reseal) skips the header CRC and checks only the entries' byte ranges. */
static int parse_file(hm_st_file *f, int strict, sp_err *err)
{
    const char *path = f->path;
    if (f->len < 8)
        return sp_err_input(err, "%s: model file is truncated: it has %zu bytes, a model file starts with an 8-byte "
                            "header length and a header (%s)", path, f->len, REBUILD);
    uint64_t hl = 0;
    for (int k = 0; k < 8; k++) hl |= (uint64_t)(unsigned char)f->buf[k] << (8 * k);
    if (hl > f->len - 8)
        return sp_err_input(err, "%s: model file is truncated or corrupt: it has %zu bytes, but its header length "
                            "says the header alone needs %" PRIu64 " bytes after the 8-byte prefix (%s)", path, f->len, hl, REBUILD);
    if (hl < 2 || hl > (1u << 26))
        return sp_err_input(err, "%s: model file is corrupt: header length %" PRIu64 " bytes, expected 2..%u (%s)",
                            path, hl, 1u << 26, REBUILD);
    f->header_len = (size_t)hl;
    f->header = cJSON_ParseWithLength(f->buf + 8, (size_t)hl);
    if (!f->header || !cJSON_IsObject(f->header))
        return sp_err_input(err, "%s: model file is corrupt: its %" PRIu64 "-byte header is not a JSON object (%s)", path, hl, REBUILD);
    f->data = f->buf + 8 + hl;
    f->data_len = f->len - 8 - (size_t)hl;
    const cJSON *meta = cJSON_GetObjectItemCaseSensitive(f->header, "__metadata__");
    if (meta && !cJSON_IsObject(meta))
        return sp_err_input(err, "%s: model file is corrupt: __metadata__ is not an object (%s)", path, REBUILD);
    for (const cJSON *m = meta ? meta->child : NULL; m; m = m->next)
        if (!cJSON_IsString(m))
            return sp_err_input(err, "%s: model file is corrupt: __metadata__ value \"%.60s\" is not a string (%s)", path,
                                m->string ? m->string : "", REBUILD);
    const char *hc = hm_st_meta_get(f, HDR_CRC_KEY);
    if (hc && strict) {
        const char *pat = "\"" HDR_CRC_KEY "\":\"";
        long at = find_once(f->buf + 8, (size_t)hl, pat);
        uint32_t want;
        if (at < 0 || get_hex8(hc, &want))
            return sp_err_input(err, "%s: model file is corrupt (header checksum field damaged); %s", path, REBUILD);
        size_t pos = 8 + (size_t)at + strlen(pat);
        if (pos + 8 > 8 + hl || header_crc(f->buf, 8 + (size_t)hl, pos) != want)
            return sp_err_input(err, "%s: model file is corrupt (checksum mismatch in the header); %s", path, REBUILD);
        f->header_crc = 1;
    }
    int n = 0;
    for (const cJSON *o = f->header->child; o; o = o->next) n++;
    f->e = calloc((size_t)n + 1, sizeof *f->e);
    if (!f->e) return sp_err_set(err, "%s: out of memory", path);
    size_t last_end = 0;
    const char *last = NULL;
    for (const cJSON *o = f->header->child; o; o = o->next) {
        if (!strcmp(o->string, "__metadata__")) continue;
        for (int i = 0; i < f->ne; i++)
            if (!strcmp(f->e[i].name, o->string))
                return sp_err_input(err, "%s: model file is corrupt: tensor '%.63s' appears twice in the header", path, o->string);
        hm_st_entry *e = &f->e[f->ne];
        if (parse_entry(f, o, e, !strict, err)) return -1;
        f->ne++;
        if (e->end > last_end) { last_end = e->end; last = e->name; }
    }
    if (last_end > f->data_len)
        return sp_err_input(err, "%s: model file is truncated: it has %zu bytes, its header describes %zu (tensor '%s' "
                            "ends at byte %zu); %s", path, f->len, 8 + (size_t)hl + last_end, last,
                            8 + (size_t)hl + last_end, REBUILD);
    return 0;
}

int hm_st_open(const char *path, hm_st_file *f, sp_err *err)
{
    memset(f, 0, sizeof *f);
    snprintf(f->path, sizeof f->path, "%s", path);
    if (!sp_path_exists(path)) return sp_err_input(err, "%s: model file not found (build it with `sphear-gen model build -o %s`)", path, path);
    if (sp_file_read_all(path, &f->buf, &f->len, err)) return sp_err_mark_input(err);
    f->own = 1;
    if (parse_file(f, 1, err)) { hm_st_close(f); return -1; }
    return 0;
}

int hm_st_open_mem(const char *name, const void *buf, size_t len, hm_st_file *f, sp_err *err)
{
    memset(f, 0, sizeof *f);
    snprintf(f->path, sizeof f->path, "%s", name);
    f->buf = (char *)(uintptr_t)buf; /* not written through: own = 0 */
    f->len = len;
    if (parse_file(f, 1, err)) { hm_st_close(f); return -1; }
    return 0;
}

int hm_st_verify(const hm_st_file *f, sp_err *err)
{
    for (int i = 0; i < f->ne; i++) {
        const hm_st_entry *e = &f->e[i];
        char key[80];
        snprintf(key, sizeof key, "crc32.%s", e->name);
        const char *hx = hm_st_meta_get(f, key);
        uint32_t want;
        if (!hx || get_hex8(hx, &want))
            return sp_err_input(err, "%s: model file is corrupt (no valid checksum for tensor '%s'); %s", f->path, e->name, REBUILD);
        if (crc_bytes(f->data + e->begin, e->end - e->begin) != want)
            return sp_err_input(err, "%s: model file is corrupt (checksum mismatch in tensor '%s'); %s", f->path, e->name, REBUILD);
    }
    return 0;
}

int hm_st_reseal(char *buf, size_t len, sp_err *err)
{
    hm_st_file f;
    memset(&f, 0, sizeof f);
    snprintf(f.path, sizeof f.path, "(memory)");
    f.buf = buf;
    f.len = len;
    int rc = -1;
    if (parse_file(&f, 0, err)) goto done;
    char *hdr = buf + 8;
    for (int i = 0; i < f.ne; i++) {
        char pat[96];
        snprintf(pat, sizeof pat, "\"crc32.%s\":\"", f.e[i].name);
        long at = find_once(hdr, f.header_len, pat);
        if (at < 0 || (size_t)at + strlen(pat) + 8 > f.header_len) {
            sp_err_set(err, "reseal: no unique checksum field for tensor '%s'", f.e[i].name);
            goto done;
        }
        put_hex8(hdr + at + strlen(pat), crc_bytes(f.data + f.e[i].begin, f.e[i].end - f.e[i].begin));
    }
    {
        const char *pat = "\"" HDR_CRC_KEY "\":\"";
        long at = find_once(hdr, f.header_len, pat);
        if (at < 0 || (size_t)at + strlen(pat) + 8 > f.header_len) { sp_err_set(err, "reseal: no unique header checksum field"); goto done; }
        size_t pos = 8 + (size_t)at + strlen(pat);
        put_hex8(buf + pos, header_crc(buf, 8 + f.header_len, pos));
    }
    rc = 0;
done:
    f.own = 0;
    hm_st_close(&f);
    return rc;
}

void hm_st_close(hm_st_file *f)
{
    cJSON_Delete(f->header);
    free(f->e);
    if (f->own) free(f->buf);
    memset(f, 0, sizeof *f);
}

const char *hm_st_meta_get(const hm_st_file *f, const char *key)
{
    cJSON *m = cJSON_GetObjectItemCaseSensitive(f->header, "__metadata__");
    cJSON *v = cJSON_IsObject(m) ? cJSON_GetObjectItemCaseSensitive(m, key) : NULL;
    return cJSON_IsString(v) ? v->valuestring : NULL;
}

int hm_st_get(const hm_st_file *f, const char *name, const char *dtype, int ndim,
              const int64_t *expect_shape, hm_st_tensor *out, sp_err *err)
{
    const hm_st_entry *e = NULL;
    for (int i = 0; i < f->ne && !e; i++)
        if (!strcmp(f->e[i].name, name)) e = &f->e[i];
    if (!e) return sp_err_input(err, "%s: model file is corrupt or incomplete: tensor '%s' missing; %s", f->path, name, REBUILD);
    if (strcmp(e->dtype, dtype) != 0)
        return sp_err_input(err, "%s: model file is corrupt: tensor '%s' has dtype %s, expected %s", f->path, name, e->dtype, dtype);
    if (e->ndim != ndim)
        return sp_err_input(err, "%s: model file is corrupt: tensor '%s' has %d dimensions, expected %d", f->path, name, e->ndim, ndim);
    for (int i = 0; i < ndim; i++)
        if (expect_shape && expect_shape[i] >= 0 && e->shape[i] != expect_shape[i])
            return sp_err_input(err, "%s: model file is corrupt: tensor '%s' dimension %d is %lld, expected %lld", f->path,
                                name, i, (long long)e->shape[i], (long long)expect_shape[i]);
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "%s", name);
    snprintf(out->dtype, sizeof out->dtype, "%s", dtype);
    out->ndim = ndim;
    for (int i = 0; i < ndim; i++) out->shape[i] = e->shape[i];
    out->data = f->data + e->begin;
    out->nbytes = e->end - e->begin;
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
