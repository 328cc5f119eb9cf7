/* model.test_corrupt: a damaged model file is refused at load as bad input, naming the file and
 * what is wrong, and nothing non-finite leaves the evaluator.
 *
 * From a copy of the built model (SPHEAR_MODEL) in memory: 4 bytes XOR 0xFF at the midpoint;
 * every byte of the 8-byte length prefix and of the header JSON XOR 0xFF, and single-bit flips
 * at a spread of header positions; truncation (4000 bytes and other sizes: the message gives the
 * real size); a NaN and an exponent flip written into vertex tensors with the checksums
 * recomputed (hm_st_reseal), so only the value checks can catch them; a version-1 file (no
 * checksums) is refused with a message to rebuild; huge parameters make hm_eval fail cleanly
 * without touching the head. Then the CLI on a corrupt file: exit code 3, the file named on
 * stderr, no sample written. Skips (exit 77) if the model file is missing. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "hm.h"
#include "hm_internal.h"
#include "sp_file.h"
#include "sp_test.h"

#define SKIP 77

static char *g_buf;    /* the pristine model file */
static size_t g_len;
static size_t g_hl;    /* its header length */

/* Loads bytes from memory under the given name; returns 0 if the load failed as bad input and
 * the message names the file and contains want (if non-NULL). */
static int refused(const char *name, const char *b, size_t n, const char *want, const char *what)
{
    hm_model *m = NULL;
    sp_err err;
    memset(&err, 0, sizeof err);
    if (hm_model_load_mem(name, b, n, &m, &err) == 0) {
        hm_model_free(m);
        fprintf(stderr, "%s: loaded\n", what);
        return -1;
    }
    if (err.kind != SP_ERR_INPUT) { fprintf(stderr, "%s: not a bad-input error: %s\n", what, err.msg); return -1; }
    if (!strstr(err.msg, name)) { fprintf(stderr, "%s: message does not name the file: %s\n", what, err.msg); return -1; }
    if (want && !strstr(err.msg, want)) { fprintf(stderr, "%s: message lacks \"%s\": %s\n", what, want, err.msg); return -1; }
    return 0;
}

/* Byte range of a tensor, from the pristine header. */
static void tensor_range(const char *name, size_t *b, size_t *e)
{
    cJSON *h = cJSON_ParseWithLength(g_buf + 8, g_hl);
    REQUIRE(h, "header");
    cJSON *t = cJSON_GetObjectItemCaseSensitive(h, name), *of = cJSON_GetObjectItemCaseSensitive(t, "data_offsets");
    REQUIRE(cJSON_IsArray(of), "tensor %s", name);
    *b = 8 + g_hl + (size_t)cJSON_GetArrayItem(of, 0)->valuedouble;
    *e = 8 + g_hl + (size_t)cJSON_GetArrayItem(of, 1)->valuedouble;
    cJSON_Delete(h);
}

static void test_midpoint(char *w, const char *name)
{
    memcpy(w, g_buf, g_len);
    for (int k = 0; k < 4; k++) w[g_len / 2 + (size_t)k] ^= (char)0xff;
    CHECK(refused(name, w, g_len, "corrupt (checksum mismatch in tensor 'identity_deltas')", "midpoint XOR") == 0, "midpoint");
    /* and the same on disk through hm_model_load */
    const char *p = "test-out/model/corrupt-mid.safetensors";
    sp_err err;
    REQUIRE(sp_file_write_atomic(p, w, g_len, &err) == 0, "%s", err.msg);
    hm_model *m = NULL;
    CHECK(hm_model_load(p, &m, &err) != 0 && err.kind == SP_ERR_INPUT && strstr(err.msg, p) && strstr(err.msg, "corrupt"),
          "on disk: %s", err.msg);
    printf("midpoint XOR: %s\n", err.msg);
    hm_model_free(m);
    /* one flipped bit in the last tensor, too */
    memcpy(w, g_buf, g_len);
    w[g_len - 3] ^= 0x10;
    CHECK(refused(name, w, g_len, "checksum mismatch in tensor 'lid_margin_left_lower'", "last tensor bit") == 0, "last tensor");
}

static void test_header(char *w, const char *name)
{
    int bad = 0;
    size_t end = 8 + g_hl;
    memcpy(w, g_buf, g_len);
    /* every byte of prefix and header XOR 0xFF */
    for (size_t i = 0; i < end; i++) {
        w[i] ^= (char)0xff;
        char what[64];
        snprintf(what, sizeof what, "header byte %zu XOR 0xff", i);
        if (refused(name, w, g_len, NULL, what)) bad++;
        w[i] ^= (char)0xff;
        if (bad > 5) break;
    }
    /* single bits, spread over the header (a CRC-32 catches every one) */
    for (size_t i = 0; i < end && bad <= 5; i += 7)
        for (int bit = 0; bit < 8; bit++) {
            w[i] ^= (char)(1u << bit);
            char what[64];
            snprintf(what, sizeof what, "header byte %zu bit %d", i, bit);
            if (refused(name, w, g_len, NULL, what)) bad++;
            w[i] ^= (char)(1u << bit);
        }
    CHECK(bad == 0, "%d header flips were not refused", bad);
    /* messages for the prefix and for a digit in a shape */
    sp_err err;
    hm_model *m;
    w[7] ^= 0x01;
    CHECK(hm_model_load_mem(name, w, g_len, &m, &err) != 0 && strstr(err.msg, "truncated or corrupt"), "prefix: %s", err.msg);
    printf("length prefix flip: %s\n", err.msg);
    w[7] ^= 0x01;
    char *sh = strstr(w + 8, "\"shape\":[26367");
    REQUIRE(sh && sh < w + end, "template shape in the header");
    sh[12] = '7'; /* 26367 -> 26377 vertices */
    CHECK(hm_model_load_mem(name, w, g_len, &m, &err) != 0 && strstr(err.msg, "corrupt (checksum mismatch in the header)"),
          "shape digit: %s", err.msg);
    printf("header digit: %s\n", err.msg);
    /* with the checksums resealed the shape itself is checked: size found vs expected */
    REQUIRE(hm_st_reseal(w, g_len, &err) == 0, "%s", err.msg);
    CHECK(hm_model_load_mem(name, w, g_len, &m, &err) != 0 && err.kind == SP_ERR_INPUT && strstr(err.msg, "'template'") &&
              strstr(err.msg, "needs 316524 bytes") && strstr(err.msg, "hold 316404"),
          "resealed shape: %s", err.msg);
    printf("resealed header digit: %s\n", err.msg);
}

static void test_truncated(const char *name)
{
    sp_err err;
    const size_t sizes[] = {0, 5, 4000, 8 + 100, g_len / 2, g_len - 1};
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; k++) {
        char want[64];
        snprintf(want, sizeof want, "it has %zu bytes", sizes[k]);
        CHECK(refused(name, g_buf, sizes[k], want, "truncated") == 0, "truncated to %zu", sizes[k]);
    }
    /* on disk, with the expected size in the message */
    const char *p = "test-out/model/corrupt-4000.safetensors";
    REQUIRE(sp_file_write_atomic(p, g_buf, 4000, &err) == 0, "%s", err.msg);
    hm_model *m;
    CHECK(hm_model_load(p, &m, &err) != 0 && err.kind == SP_ERR_INPUT && strstr(err.msg, p) && strstr(err.msg, "4000 bytes"),
          "4000: %s", err.msg);
    printf("truncated to 4000: %s\n", err.msg);
    char want[128];
    snprintf(want, sizeof want, "it has %zu bytes, its header describes %zu", g_len - 1, g_len);
    CHECK(refused(name, g_buf, g_len - 1, want, "truncated by 1") == 0, "truncated by one byte");
}

/* Writes the float bits at a tensor element and reseals. */
static void put_float(char *w, const char *tensor, size_t elem, uint32_t bits, uint32_t xor_bits)
{
    size_t b, e;
    tensor_range(tensor, &b, &e);
    REQUIRE(b + 4 * elem + 4 <= e, "element in range");
    uint32_t u;
    memcpy(&u, w + b + 4 * elem, 4);
    u = xor_bits ? (u ^ xor_bits) : bits;
    memcpy(w + b + 4 * elem, &u, 4);
    sp_err err;
    REQUIRE(hm_st_reseal(w, g_len, &err) == 0, "%s", err.msg);
}

static void test_values(char *w, const char *name)
{
    /* resealing alone gives back a loadable file: the checks below test the values only */
    memcpy(w, g_buf, g_len);
    sp_err err;
    hm_model *m = NULL;
    REQUIRE(hm_st_reseal(w, g_len, &err) == 0, "%s", err.msg);
    CHECK(memcmp(w, g_buf, g_len) == 0, "resealing an intact file changed it");
    REQUIRE(hm_model_load_mem(name, w, g_len, &m, &err) == 0, "%s", err.msg);
    hm_model_free(m);

    put_float(w, "template", 3 * 1000 + 1, 0x7fc00000u, 0); /* NaN */
    CHECK(refused(name, w, g_len, "tensor 'template' element 3001 is NaN", "NaN in template") == 0, "NaN template");
    hm_model_load_mem(name, w, g_len, &m, &err);
    printf("NaN in template (resealed): %s\n", err.msg);
    memcpy(w, g_buf, g_len);
    put_float(w, "template", 7, 0, 0x40000000u); /* exponent's top bit: ~1e38 m */
    CHECK(refused(name, w, g_len, "tensor 'template' element 7", "exponent flip in template") == 0, "exp template");
    memcpy(w, g_buf, g_len);
    put_float(w, "identity_deltas", 12345, 0x7f800000u, 0); /* +inf */
    CHECK(refused(name, w, g_len, "is infinite", "inf in identity_deltas") == 0, "inf delta");
    memcpy(w, g_buf, g_len);
    put_float(w, "expression_deltas", 3 * 26367 * 10 + 500, 0, 0x40000000u);
    CHECK(refused(name, w, g_len, "outside the plausible range", "exponent flip in expression_deltas") == 0, "exp delta");
    hm_model_load_mem(name, w, g_len, &m, &err);
    printf("exponent flip in a delta (resealed): %s\n", err.msg);
    memcpy(w, g_buf, g_len);
    put_float(w, "landmark_weights", 30, 0x7fc00000u, 0);
    CHECK(refused(name, w, g_len, "'landmark_weights'", "NaN landmark weight") == 0, "NaN weight");
    memcpy(w, g_buf, g_len);
    put_float(w, "neck_pivot_blend", 4, 0xbf000000u, 0); /* neck blend end (-0.5 m) below its start */
    CHECK(refused(name, w, g_len, "neck blend", "neck blend") == 0, "neck blend");
    /* an index out of range (resealed) */
    memcpy(w, g_buf, g_len);
    put_float(w, "triangles", 10, 0x7fffffffu, 0);
    CHECK(refused(name, w, g_len, "triangles[3] has vertex 2147483647", "triangle index") == 0, "tri index");
}

static void test_old_version(char *w, const char *name)
{
    memcpy(w, g_buf, g_len);
    char *fv = strstr(w + 8, "\"format_version\":\"2\"");
    REQUIRE(fv && fv < w + 8 + g_hl, "format_version in the header");
    fv[strlen("\"format_version\":\"")] = '1';
    sp_err err;
    REQUIRE(hm_st_reseal(w, g_len, &err) == 0, "%s", err.msg);
    CHECK(refused(name, w, g_len, "rebuild it", "version 1") == 0, "version 1 accepted");
    CHECK(refused(name, w, g_len, "older files carry no checksums", "version 1") == 0, "version 1 message");
}

static void test_eval(void)
{
    hm_model *m;
    sp_err err;
    REQUIRE(hm_model_load_mem("model", g_buf, g_len, &m, &err) == 0, "%s", err.msg);
    hm_head *h = hm_head_new(m);
    REQUIRE(h, "head");
    size_t nb = sizeof(float) * 3 * (size_t)h->nverts;
    float *before = malloc(nb);
    REQUIRE(before, "memory");
    memcpy(before, h->pos, nb);
    hm_params p;
    hm_params_neutral(&p);
    /* a NaN that got past the load checks (poked into the loaded model): hm_eval refuses it */
    float keep = m->tmpl0[3 * 100 + 1];
    m->tmpl0[3 * 100 + 1] = NAN;
    p.identity[0] = 0.5f; /* a new identity: the cached base is recomputed from the template */
    CHECK(hm_eval(m, &p, h, &err) != 0 && strstr(err.msg, "non-finite vertex (part ") && err.kind == SP_ERR_INPUT,
          "NaN template: %s", err.msg);
    printf("NaN in the loaded template: %s\n", err.msg);
    CHECK(memcmp(before, h->pos, nb) == 0, "a failed evaluation wrote positions");
    m->tmpl0[3 * 100 + 1] = keep;
    for (int i = 0; i < HM_N_IDENTITY; i++) p.identity[i] = 1e6f;
    CHECK(hm_eval(m, &p, h, &err) != 0 && strstr(err.msg, "m from the origin"), "far identity: %s", err.msg);
    printf("far identity: %s\n", err.msg);
    hm_params_neutral(&p);
    CHECK(hm_eval(m, &p, h, &err) == 0, "neutral after failure: %s", err.msg);
    free(before);
    hm_head_free(h);
    hm_model_free(m);
}

/* The CLI on a corrupt file: exit 3, the file named, nothing written. */
static void test_cli(char *w)
{
    const char *bin = getenv("SPHEAR_BIN"), *src = getenv("SPHEAR_SOURCE_DIR");
    if (!bin || !src) {
        printf("CLI part skipped: SPHEAR_BIN / SPHEAR_SOURCE_DIR not set\n");
        return;
    }
    char cwd[1024];
    REQUIRE(getcwd(cwd, sizeof cwd), "getcwd");
    char path[1200], out[1200], log[1200], cmd[8192];
    snprintf(path, sizeof path, "%s/test-out/model/corrupt-cli.safetensors", cwd);
    snprintf(out, sizeof out, "%s/test-out/model/corrupt-cli-out", cwd);
    snprintf(log, sizeof log, "%s/test-out/model/corrupt-cli.log", cwd);
    memcpy(w, g_buf, g_len);
    for (int k = 0; k < 4; k++) w[g_len / 2 + (size_t)k] ^= (char)0xff;
    sp_err err;
    REQUIRE(sp_file_write_atomic(path, w, g_len, &err) == 0, "%s", err.msg);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'; '%s' '%s/recipes/quickstart.toml' --model '%s' -n 1 -o '%s' --set image.width=32 "
             "--set image.height=32 --set image.spp=1 --set hair.style=bald > '%s' 2>&1", out, bin, src, path, out, log);
    int rc = system(cmd);
    int code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    char *text = NULL;
    size_t tl = 0;
    REQUIRE(sp_file_read_all(log, &text, &tl, &err) == 0, "%s", err.msg);
    printf("CLI exit %d: %s", code, text);
    CHECK(code == 3, "exit code %d, expected 3", code);
    CHECK(strstr(text, path) && strstr(text, "corrupt"), "stderr does not name the file as corrupt");
    snprintf(cmd, sizeof cmd, "test -z \"$(find '%s' -type f 2>/dev/null)\"", out);
    rc = system(cmd);
    CHECK(WIFEXITED(rc) && WEXITSTATUS(rc) == 0, "the run wrote files under %s", out);
    free(text);
    remove(path);
    remove(log);
}

int main(void)
{
    const char *path = getenv("SPHEAR_MODEL");
    struct stat st;
    if (!path || stat(path, &st) != 0) {
        printf("SKIP: model file %s not found (SPHEAR_MODEL; the model.build fixture makes it)\n", path ? path : "(unset)");
        return SKIP;
    }
    sp_err err;
    REQUIRE(sp_file_read_all(path, &g_buf, &g_len, &err) == 0, "%s", err.msg);
    REQUIRE(g_len > 16, "model file");
    for (int k = 0; k < 8; k++) g_hl |= (size_t)(unsigned char)g_buf[k] << (8 * k);
    REQUIRE(g_hl < g_len, "header length");
    sp_mkdirs("test-out/model", &err);
    char *w = malloc(g_len);
    REQUIRE(w, "memory");
    const char *name = "corrupt-copy.safetensors";
    test_midpoint(w, name);
    test_header(w, name);
    test_truncated(name);
    test_values(w, name);
    test_old_version(w, name);
    test_eval();
    test_cli(w);
    free(w);
    free(g_buf);
    return sp_test_result();
}
