/* exr: multi-channel EXR writing and reading on OpenEXR's C core API.
 *
 * Writing: one scanline part, ZIP (16 lines per chunk), every channel planar in the caller's
 * memory. Half channels are converted here (round to nearest even) into a temporary plane so
 * that the core library only ever copies native types: its pack routines then need no
 * conversion path, and what is written is exactly exr_float_to_half of the input.
 * The file image is built in memory (the core's write_fn into a growing buffer), its header
 * and chunk table are read back from memory, and only then does exr_write hand the bytes to
 * sp_file_write_atomic: a full disk is one failed write of ours, reported, never a half file
 * and never a stall inside the core (see the error capture below).
 *
 * Reading: any single-level scanline or tiled first part; one channel is decoded in its
 * native type and widened (half -> float is exact). Error messages of the core library are
 * captured through its error callback (instead of its default print to stderr) and put into
 * the sp_err together with the file name; a truncated or corrupt file is an error, and the
 * values read from its header (data window, tile size, lines per chunk) are checked before
 * they are used. */
#include "exr.h"

#include <OpenEXR/openexr.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sp_file.h"

/* ---- half conversion ------------------------------------------------------------------- */

uint16_t exr_float_to_half(float f)
{
    uint32_t x;
    memcpy(&x, &f, 4);
    uint32_t sign = (x >> 16) & 0x8000u;
    uint32_t ax = x & 0x7fffffffu;
    if (ax >= 0x7f800000u) /* inf or NaN: keep NaN a (quiet) NaN */
        return (uint16_t)(sign | 0x7c00u | (ax > 0x7f800000u ? 0x200u | ((ax >> 13) & 0x3ffu) : 0u));
    if (ax >= 0x477ff000u) return (uint16_t)(sign | 0x7c00u); /* rounds to >= 65520: inf */
    if (ax < 0x38800000u) {                                      /* half subnormal or zero */
        if (ax < 0x33000000u) return (uint16_t)sign;             /* < 2^-25: rounds to 0 */
        uint32_t e = ax >> 23;
        uint32_t m = (ax & 0x7fffffu) | 0x800000u;
        uint32_t shift = 126u - e; /* 14..24 */
        uint32_t hm = m >> shift;
        uint32_t rem = m & ((1u << shift) - 1u), half = 1u << (shift - 1u);
        if (rem > half || (rem == half && (hm & 1u))) hm++;
        return (uint16_t)(sign | hm);
    }
    uint32_t h = ((ax - 0x38000000u) >> 13);
    uint32_t rem = ax & 0x1fffu;
    if (rem > 0x1000u || (rem == 0x1000u && (h & 1u))) h++; /* may carry into the exponent: right */
    return (uint16_t)(sign | h);
}

float exr_half_to_float(uint16_t h)
{
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16;
    uint32_t e = (h >> 10) & 0x1fu, m = h & 0x3ffu, x;
    if (e == 0) {
        if (m == 0) x = sign;
        else { /* subnormal: normalise */
            e = 113;
            while (!(m & 0x400u)) { m <<= 1; e--; }
            x = sign | (e << 23) | ((m & 0x3ffu) << 13);
        }
    } else if (e == 31) x = sign | 0x7f800000u | (m << 13);
    else x = sign | ((e + 112u) << 23) | (m << 13);
    float f;
    memcpy(&f, &x, 4);
    return f;
}

/* ---- error capture --------------------------------------------------------------------- */

/* The core calls the error handler with its context mutex held (exr_write_header ->
 * exr_on_error), so the handler must not call back into the context: exr_get_user_data takes
 * that mutex again and never returns. The message buffer is found through a thread-local
 * pointer instead, set by every entry point below around its calls into the core (the core
 * reports errors on the thread that caused them). */
typedef struct exr_msgbuf {
    char msg[512];
} exr_msgbuf;

static _Thread_local exr_msgbuf *exr_tl_msg;

static void exr_on_error(exr_const_context_t ctxt, exr_result_t code, const char *msg)
{
    (void)ctxt;
    exr_msgbuf *b = exr_tl_msg;
    if (b && !b->msg[0]) /* the first message is the cause; later ones are consequences */
        snprintf(b->msg, sizeof b->msg, "%s (%s)", msg ? msg : "", exr_get_error_code_as_string(code));
}

/* Starts capturing into b; returns the previous buffer for exr_capture_end. */
static exr_msgbuf *exr_capture_begin(exr_msgbuf *b)
{
    exr_msgbuf *prev = exr_tl_msg;
    b->msg[0] = 0;
    exr_tl_msg = b;
    return prev;
}

static void exr_capture_end(exr_msgbuf *prev) { exr_tl_msg = prev; }

static exr_context_initializer_t exr_init(void)
{
    exr_context_initializer_t ci = EXR_DEFAULT_CONTEXT_INITIALIZER;
    ci.error_handler_fn = exr_on_error;
    return ci;
}

static int exr_fail(sp_err *err, const char *label, const char *what, exr_result_t rv,
                    const exr_msgbuf *b)
{
    return sp_err_set(err, "%s: %s: %s", label, what,
                      b->msg[0] ? b->msg : exr_get_default_error_message(rv));
}

/* ---- file images in memory ------------------------------------------------------------- */

/* The output "file" of exr_encode: a growing buffer written with pwrite semantics (the core
 * writes the chunk offset table last, at an offset before the chunks). */
typedef struct exr_membuf {
    uint8_t *p;
    size_t len, cap;
    int oom;
} exr_membuf;

static int64_t exr_mem_write(exr_const_context_t ctxt, void *ud, const void *buf, uint64_t sz,
                             uint64_t off, exr_stream_error_func_ptr_t error_cb)
{
    (void)ctxt;
    (void)error_cb; /* reported by the caller through m->oom, not through the core */
    exr_membuf *m = ud;
    if (off > SIZE_MAX / 2 || sz > SIZE_MAX / 2) { m->oom = 1; return -1; }
    size_t end = (size_t)off + (size_t)sz;
    if (end > m->cap) {
        size_t cap = m->cap ? m->cap : 65536;
        while (cap < end) cap *= 2;
        uint8_t *np = realloc(m->p, cap);
        if (!np) { m->oom = 1; return -1; }
        m->p = np;
        m->cap = cap;
    }
    if (off > m->len) memset(m->p + m->len, 0, (size_t)off - m->len);
    memcpy(m->p + off, buf, (size_t)sz);
    if (end > m->len) m->len = end;
    return (int64_t)sz;
}

/* A file image to read from (exr_encode's check). */
typedef struct exr_memsrc {
    const uint8_t *p;
    size_t len;
} exr_memsrc;

static int64_t exr_mem_read(exr_const_context_t ctxt, void *ud, void *buf, uint64_t sz,
                            uint64_t off, exr_stream_error_func_ptr_t error_cb)
{
    (void)ctxt;
    (void)error_cb;
    const exr_memsrc *m = ud;
    if (off >= m->len) return 0;
    size_t n = m->len - (size_t)off < sz ? m->len - (size_t)off : (size_t)sz;
    memcpy(buf, m->p + off, n);
    return (int64_t)n;
}

static int64_t exr_mem_size(exr_const_context_t ctxt, void *ud)
{
    (void)ctxt;
    return (int64_t)((const exr_memsrc *)ud)->len;
}

/* ---- writing --------------------------------------------------------------------------- */

static int exr_check_args(int w, int h, int nchannels, const exr_channel *channels, sp_err *err)
{
    if (w <= 0 || h <= 0) return sp_err_set(err, "image size %dx%d must be positive", w, h);
    if (nchannels < 1 || nchannels > 64)
        return sp_err_set(err, "%d channels, expected 1..64", nchannels);
    if (!channels) return sp_err_set(err, "no channel array");
    for (int i = 0; i < nchannels; i++) {
        const exr_channel *c = &channels[i];
        if (!c->name || !c->name[0] || strlen(c->name) > 255)
            return sp_err_set(err, "channel %d has an empty or too long name", i);
        if (c->type != EXR_T_UINT && c->type != EXR_T_HALF && c->type != EXR_T_FLOAT)
            return sp_err_set(err, "channel '%s' has unknown type %d", c->name, (int)c->type);
        if (!c->data) return sp_err_set(err, "channel '%s' has no data", c->name);
        for (int j = 0; j < i; j++)
            if (!strcmp(channels[j].name, c->name))
                return sp_err_set(err, "channel name '%s' given twice", c->name);
    }
    return 0;
}

/* Header, data window, channel count and every chunk's place in the file image must read
 * back: catches a truncated or misassembled buffer for the price of parsing the header and
 * the offset table (the pixels are not decompressed). */
static int exr_check_image(const uint8_t *p, size_t len, int w, int h, int nchannels, sp_err *err)
{
    exr_memsrc src = {p, len};
    exr_context_initializer_t ci = exr_init();
    ci.user_data = &src;
    ci.read_fn = exr_mem_read;
    ci.size_fn = exr_mem_size;
    exr_msgbuf mb;
    exr_msgbuf *prev = exr_capture_begin(&mb);
    exr_context_t ctx = NULL;
    int rc = -1;
    exr_result_t rv = exr_start_read(&ctx, "memory", &ci);
    const exr_attr_chlist_t *cl = NULL;
    exr_attr_box2i_t dw;
    int lines = 0;
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_channels(ctx, 0, &cl);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_data_window(ctx, 0, &dw);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_scanlines_per_chunk(ctx, 0, &lines);
    if (rv != EXR_ERR_SUCCESS) {
        exr_fail(err, "EXR encoder", "the encoded header does not read back", rv, &mb);
        goto done;
    }
    if (dw.min.x != 0 || dw.min.y != 0 || dw.max.x != w - 1 || dw.max.y != h - 1 ||
        cl->num_channels != nchannels || lines < 1) {
        sp_err_set(err, "EXR encoder: the encoded header reads back as %dx%d x %d channels, not %dx%d x %d",
                   dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1, cl->num_channels, w, h, nchannels);
        goto done;
    }
    for (int y = 0; y < h; y += lines) {
        exr_chunk_info_t cinfo;
        rv = exr_read_scanline_chunk_info(ctx, 0, y, &cinfo);
        if (rv == EXR_ERR_SUCCESS && cinfo.data_offset + cinfo.packed_size > len) rv = EXR_ERR_CORRUPT_CHUNK;
        if (rv != EXR_ERR_SUCCESS) {
            exr_fail(err, "EXR encoder", "an encoded chunk does not read back", rv, &mb);
            goto done;
        }
    }
    rc = 0;
done:
    exr_finish(&ctx);
    exr_capture_end(prev);
    return rc;
}

/* The encoder proper; the caller has checked the arguments and set up error capture. */
static int exr_encode_impl(int w, int h, int nchannels, const exr_channel *channels,
                           const uint8_t **plane, exr_membuf *mem, exr_msgbuf *mb, sp_err *err)
{
    exr_context_initializer_t ci = exr_init();
    ci.user_data = mem;
    ci.write_fn = exr_mem_write;
    exr_context_t ctx = NULL;
    exr_result_t rv = exr_start_write(&ctx, "memory", EXR_WRITE_FILE_DIRECTLY, &ci);
    if (rv != EXR_ERR_SUCCESS) {
        exr_finish(&ctx);
        return exr_fail(err, "EXR encoder", "cannot start", rv, mb);
    }

    int part = -1;
    exr_encode_pipeline_t enc;
    int enc_live = 0;
    rv = exr_add_part(ctx, "main", EXR_STORAGE_SCANLINE, &part);
    if (rv == EXR_ERR_SUCCESS)
        rv = exr_initialize_required_attr_simple(ctx, part, w, h, EXR_COMPRESSION_ZIP);
    for (int i = 0; rv == EXR_ERR_SUCCESS && i < nchannels; i++) {
        exr_pixel_type_t pt = channels[i].type == EXR_T_UINT ? EXR_PIXEL_UINT
                              : channels[i].type == EXR_T_HALF ? EXR_PIXEL_HALF
                                                               : EXR_PIXEL_FLOAT;
        rv = exr_add_channel(ctx, part, channels[i].name, pt, EXR_PERCEPTUALLY_LINEAR, 1, 1);
    }
    if (rv == EXR_ERR_SUCCESS) rv = exr_write_header(ctx);
    if (rv != EXR_ERR_SUCCESS) {
        exr_finish(&ctx);
        return exr_fail(err, "EXR encoder", mem->oom ? "out of memory writing the header" : "cannot write header", rv, mb);
    }

    int lines = 16;
    rv = exr_get_scanlines_per_chunk(ctx, part, &lines);
    if (rv == EXR_ERR_SUCCESS && lines < 1) rv = EXR_ERR_INVALID_ARGUMENT; /* cannot happen */
    for (int y = 0; y < h && rv == EXR_ERR_SUCCESS; y += lines) {
        exr_chunk_info_t cinfo;
        rv = exr_write_scanline_chunk_info(ctx, part, y, &cinfo);
        if (rv != EXR_ERR_SUCCESS) break;
        rv = enc_live ? exr_encoding_update(ctx, part, &cinfo, &enc)
                      : exr_encoding_initialize(ctx, part, &cinfo, &enc);
        if (rv != EXR_ERR_SUCCESS) break;
        if (!enc_live) enc_live = 1; /* initialised: destroy it whatever happens next */
        for (int c = 0; c < enc.channel_count; c++) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            int src = -1;
            for (int i = 0; i < nchannels; i++)
                if (!strcmp(channels[i].name, ch->channel_name)) { src = i; break; }
            if (src < 0) { rv = EXR_ERR_INVALID_ARGUMENT; break; } /* cannot happen */
            int bpe = ch->bytes_per_element;
            ch->user_bytes_per_element = (int16_t)bpe;
            ch->user_data_type = ch->data_type;
            ch->user_pixel_stride = bpe;
            ch->user_line_stride = bpe * w;
            ch->encode_from_ptr = plane[src] + (size_t)y * (size_t)w * (size_t)bpe;
        }
        if (rv != EXR_ERR_SUCCESS) break;
        if (y == 0) {
            rv = exr_encoding_choose_default_routines(ctx, part, &enc);
            if (rv != EXR_ERR_SUCCESS) break;
        }
        rv = exr_encoding_run(ctx, part, &enc);
    }
    if (enc_live) exr_encoding_destroy(ctx, &enc);
    if (rv != EXR_ERR_SUCCESS) {
        exr_finish(&ctx);
        return exr_fail(err, "EXR encoder", mem->oom ? "out of memory writing pixels" : "cannot write pixels", rv, mb);
    }
    rv = exr_finish(&ctx); /* writes the chunk offset table */
    if (rv != EXR_ERR_SUCCESS || mem->oom)
        return exr_fail(err, "EXR encoder", mem->oom ? "out of memory finishing the file" : "cannot finish the file", rv, mb);
    return 0;
}

int exr_encode(int w, int h, int nchannels, const exr_channel *channels, void **bytes,
               size_t *len, sp_err *err)
{
    *bytes = NULL;
    *len = 0;
    if (exr_check_args(w, h, nchannels, channels, err)) return -1;

    size_t npix = (size_t)w * (size_t)h;
    /* Native-typed planes, in the caller's order; half ones converted here. */
    const uint8_t **plane = calloc((size_t)nchannels, sizeof *plane);
    uint16_t **halfbuf = calloc((size_t)nchannels, sizeof *halfbuf);
    exr_membuf mem = {NULL, 0, 0, 0};
    int rc = -1;
    if (!plane || !halfbuf) { sp_err_set(err, "EXR encoder: out of memory"); goto done; }
    for (int i = 0; i < nchannels; i++) {
        if (channels[i].type == EXR_T_HALF) {
            halfbuf[i] = malloc(npix * sizeof(uint16_t));
            if (!halfbuf[i]) { sp_err_set(err, "EXR encoder: out of memory"); goto done; }
            const float *src = channels[i].data;
            for (size_t k = 0; k < npix; k++) halfbuf[i][k] = exr_float_to_half(src[k]);
            plane[i] = (const uint8_t *)halfbuf[i];
        } else {
            plane[i] = channels[i].data;
        }
    }
    exr_msgbuf mb;
    exr_msgbuf *prev = exr_capture_begin(&mb);
    rc = exr_encode_impl(w, h, nchannels, channels, plane, &mem, &mb, err);
    exr_capture_end(prev);
    if (rc == 0) rc = exr_check_image(mem.p, mem.len, w, h, nchannels, err);

done:
    if (halfbuf)
        for (int i = 0; i < nchannels; i++) free(halfbuf[i]);
    free(halfbuf);
    free(plane);
    if (rc == 0) {
        *bytes = mem.p;
        *len = mem.len;
    } else {
        free(mem.p);
    }
    return rc;
}

int exr_write(const char *path, int w, int h, int nchannels, const exr_channel *channels,
              sp_err *err)
{
    void *bytes;
    size_t len;
    if (exr_encode(w, h, nchannels, channels, &bytes, &len, err)) return sp_err_prefix(err, "%s", path);
    int rc = sp_file_write_atomic(path, bytes, len, err);
    free(bytes);
    if (rc && err && !strstr(err->msg, path)) sp_err_prefix(err, "%s", path);
    return rc;
}

/* ---- reading --------------------------------------------------------------------------- */

static exr_type exr_from_pixel(exr_pixel_type_t t)
{
    return t == EXR_PIXEL_UINT ? EXR_T_UINT : t == EXR_PIXEL_HALF ? EXR_T_HALF : EXR_T_FLOAT;
}

static int exr_open_read(const char *path, exr_context_t *ctx, exr_msgbuf *mb, sp_err *err)
{
    exr_context_initializer_t ci = exr_init();
    exr_result_t rv = exr_start_read(ctx, path, &ci);
    if (rv != EXR_ERR_SUCCESS) {
        exr_finish(ctx);
        return exr_fail(err, path, "cannot read as EXR", rv, mb);
    }
    return 0;
}

void exr_free_names(char **names, int n)
{
    if (!names) return;
    for (int i = 0; i < n; i++) free(names[i]);
    free(names);
}

static int exr_list_impl(const char *path, int *w, int *h, int *n, char ***names,
                         exr_type **types, exr_msgbuf *mb, sp_err *err)
{
    exr_context_t ctx = NULL;
    if (exr_open_read(path, &ctx, mb, err)) return -1;
    const exr_attr_chlist_t *cl = NULL;
    exr_attr_box2i_t dw;
    exr_result_t rv = exr_get_channels(ctx, 0, &cl);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_data_window(ctx, 0, &dw);
    if (rv != EXR_ERR_SUCCESS) {
        exr_fail(err, path, "cannot read header", rv, mb);
        exr_finish(&ctx);
        return -1;
    }
    int64_t W = (int64_t)dw.max.x - dw.min.x + 1, H = (int64_t)dw.max.y - dw.min.y + 1;
    if (W <= 0 || H <= 0 || W > INT32_MAX || H > INT32_MAX) {
        sp_err_set(err, "%s: unreasonable data window", path);
        exr_finish(&ctx);
        return -1;
    }
    *w = (int)W;
    *h = (int)H;
    char **nm = calloc((size_t)cl->num_channels + 1, sizeof *nm);
    exr_type *ty = calloc((size_t)cl->num_channels + 1, sizeof *ty);
    if (!nm || !ty) goto oom;
    for (int i = 0; i < cl->num_channels; i++) {
        nm[i] = malloc((size_t)cl->entries[i].name.length + 1);
        if (!nm[i]) goto oom;
        memcpy(nm[i], cl->entries[i].name.str, (size_t)cl->entries[i].name.length);
        nm[i][cl->entries[i].name.length] = 0;
        ty[i] = exr_from_pixel(cl->entries[i].pixel_type);
    }
    *n = cl->num_channels;
    *names = nm;
    if (types) *types = ty;
    else free(ty);
    exr_finish(&ctx);
    return 0;
oom:
    exr_free_names(nm, cl->num_channels);
    free(ty);
    exr_finish(&ctx);
    return sp_err_set(err, "%s: out of memory", path);
}

/* Decodes one chunk's channel `ci` into dst (native type, image-sized, row stride W). */
static exr_result_t exr_decode_chunk(exr_context_t ctx, const exr_chunk_info_t *cinfo,
                                     exr_decode_pipeline_t *dec, int *live, int chidx,
                                     uint8_t *dst, int bpe, int W, int x0, int y0)
{
    exr_result_t rv = *live ? exr_decoding_update(ctx, 0, cinfo, dec)
                            : exr_decoding_initialize(ctx, 0, cinfo, dec);
    if (rv != EXR_ERR_SUCCESS) return rv;
    for (int c = 0; c < dec->channel_count; c++) {
        exr_coding_channel_info_t *ch = &dec->channels[c];
        if (c != chidx) { ch->decode_to_ptr = NULL; continue; }
        ch->user_bytes_per_element = (int16_t)bpe;
        ch->user_data_type = ch->data_type;
        ch->user_pixel_stride = bpe;
        ch->user_line_stride = bpe * W;
        ch->decode_to_ptr = dst + ((size_t)(cinfo->start_y - y0) * (size_t)W +
                                   (size_t)(cinfo->start_x - x0)) * (size_t)bpe;
    }
    if (!*live) {
        *live = 1;
        rv = exr_decoding_choose_default_routines(ctx, 0, dec);
        if (rv != EXR_ERR_SUCCESS) return rv;
    }
    return exr_decoding_run(ctx, 0, dec);
}

static int exr_read_impl(const char *path, const char *channel, int *w, int *h, exr_type *type,
                         void **data, exr_msgbuf *mb, sp_err *err)
{
    exr_context_t ctx = NULL;
    if (exr_open_read(path, &ctx, mb, err)) return -1;
    const exr_attr_chlist_t *cl = NULL;
    exr_attr_box2i_t dw;
    exr_storage_t st;
    exr_result_t rv = exr_get_channels(ctx, 0, &cl);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_data_window(ctx, 0, &dw);
    if (rv == EXR_ERR_SUCCESS) rv = exr_get_storage(ctx, 0, &st);
    if (rv != EXR_ERR_SUCCESS) {
        exr_fail(err, path, "cannot read header", rv, mb);
        exr_finish(&ctx);
        return -1;
    }
    int chidx = -1;
    for (int i = 0; i < cl->num_channels; i++)
        if (!strcmp(cl->entries[i].name.str, channel)) chidx = i;
    if (chidx < 0) {
        char list[600];
        size_t o = 0;
        list[0] = 0;
        for (int i = 0; i < cl->num_channels && o + 4 < sizeof list; i++) {
            int k = snprintf(list + o, sizeof list - o, "%s%s", i ? ", " : "", cl->entries[i].name.str);
            if (k < 0) break;
            o += (size_t)k < sizeof list - o ? (size_t)k : sizeof list - o - 1;
        }
        sp_err_set(err, "%s: no channel '%s' (the file has: %s)", path, channel, list);
        exr_finish(&ctx);
        return -1;
    }
    const exr_attr_chlist_entry_t *ce = &cl->entries[chidx];
    if (ce->x_sampling != 1 || ce->y_sampling != 1) {
        sp_err_set(err, "%s: channel '%s' is subsampled, which is not supported", path, channel);
        exr_finish(&ctx);
        return -1;
    }
    if (st != EXR_STORAGE_SCANLINE && st != EXR_STORAGE_TILED) {
        sp_err_set(err, "%s: deep images are not supported", path);
        exr_finish(&ctx);
        return -1;
    }
    int64_t W64 = (int64_t)dw.max.x - dw.min.x + 1, H64 = (int64_t)dw.max.y - dw.min.y + 1;
    if (W64 <= 0 || H64 <= 0 || (double)W64 * (double)H64 > 1.0e9) {
        sp_err_set(err, "%s: unreasonable data window %lldx%lld", path, (long long)W64, (long long)H64);
        exr_finish(&ctx);
        return -1;
    }
    int W = (int)W64, H = (int)H64;
    exr_type t = exr_from_pixel(ce->pixel_type);
    int bpe = t == EXR_T_HALF ? 2 : 4;
    size_t npix = (size_t)W * (size_t)H;
    uint8_t *raw = calloc(npix, (size_t)bpe);
    if (!raw) {
        exr_finish(&ctx);
        return sp_err_set(err, "%s: out of memory", path);
    }
    exr_decode_pipeline_t dec;
    int live = 0;
    if (st == EXR_STORAGE_SCANLINE) {
        int lines = 1;
        rv = exr_get_scanlines_per_chunk(ctx, 0, &lines);
        if (rv == EXR_ERR_SUCCESS && lines < 1) rv = EXR_ERR_INVALID_ATTR;
        for (int y = dw.min.y; rv == EXR_ERR_SUCCESS && y <= dw.max.y; y += lines) {
            exr_chunk_info_t cinfo;
            rv = exr_read_scanline_chunk_info(ctx, 0, y, &cinfo);
            if (rv == EXR_ERR_SUCCESS)
                rv = exr_decode_chunk(ctx, &cinfo, &dec, &live, chidx, raw, bpe, W, dw.min.x, dw.min.y);
        }
    } else {
        uint32_t tx, ty;
        exr_tile_level_mode_t lm;
        exr_tile_round_mode_t rm;
        rv = exr_get_tile_descriptor(ctx, 0, &tx, &ty, &lm, &rm);
        if (rv == EXR_ERR_SUCCESS && (tx < 1 || ty < 1)) rv = EXR_ERR_INVALID_ATTR;
        int nx = rv ? 0 : (int)(((uint32_t)W + tx - 1) / tx), ny = rv ? 0 : (int)(((uint32_t)H + ty - 1) / ty);
        for (int j = 0; rv == EXR_ERR_SUCCESS && j < ny; j++)
            for (int i = 0; rv == EXR_ERR_SUCCESS && i < nx; i++) {
                exr_chunk_info_t cinfo;
                rv = exr_read_tile_chunk_info(ctx, 0, i, j, 0, 0, &cinfo);
                if (rv == EXR_ERR_SUCCESS)
                    rv = exr_decode_chunk(ctx, &cinfo, &dec, &live, chidx, raw, bpe, W, dw.min.x, dw.min.y);
            }
    }
    if (rv == EXR_ERR_FEATURE_NOT_IMPLEMENTED) {
        /* OpenEXR 3.1's core has no DWAA/DWAB decoder; OpenImageIO (C++ library) has. */
        exr_compression_t comp = EXR_COMPRESSION_NONE;
        exr_get_compression(ctx, 0, &comp);
        sp_err_set(err, "%s: its compression (%s) is not supported by this OpenEXR core library; "
                   "read it with img_read_float", path,
                   comp == EXR_COMPRESSION_DWAA ? "DWAA" : comp == EXR_COMPRESSION_DWAB ? "DWAB" : "unknown");
        free(raw);
        if (live) exr_decoding_destroy(ctx, &dec);
        exr_finish(&ctx);
        return -1;
    }
    if (live) exr_decoding_destroy(ctx, &dec);
    if (rv != EXR_ERR_SUCCESS) {
        exr_fail(err, path, "cannot decode pixels (truncated or corrupt?)", rv, mb);
        free(raw);
        exr_finish(&ctx);
        return -1;
    }
    exr_finish(&ctx);
    if (t == EXR_T_HALF) {
        float *f = malloc(npix * sizeof *f);
        if (!f) {
            free(raw);
            return sp_err_set(err, "%s: out of memory", path);
        }
        const uint16_t *hv = (const uint16_t *)raw;
        for (size_t k = 0; k < npix; k++) f[k] = exr_half_to_float(hv[k]);
        free(raw);
        *data = f;
    } else {
        *data = raw;
    }
    *w = W;
    *h = H;
    if (type) *type = t;
    return 0;
}

/* Public readers: error capture around the core calls (see exr_on_error). */
int exr_list(const char *path, int *w, int *h, int *n, char ***names, exr_type **types, sp_err *err)
{
    *n = 0;
    *names = NULL;
    if (types) *types = NULL;
    exr_msgbuf mb;
    exr_msgbuf *prev = exr_capture_begin(&mb);
    int rc = exr_list_impl(path, w, h, n, names, types, &mb, err);
    exr_capture_end(prev);
    return rc;
}

int exr_read(const char *path, const char *channel, int *w, int *h, exr_type *type, void **data,
             sp_err *err)
{
    *data = NULL;
    if (!channel || !channel[0]) return sp_err_set(err, "%s: no channel name given", path);
    exr_msgbuf mb;
    exr_msgbuf *prev = exr_capture_begin(&mb);
    int rc = exr_read_impl(path, channel, w, h, type, data, &mb, err);
    exr_capture_end(prev);
    return rc;
}
