/* The draws of lighting.hdri folders and the background modes, without rendering:
 *  - 5000 samples over a folder of 10 maps: every file drawn, counts uniform (chi-square, 9
 *    degrees of freedom, below the 0.999 quantile 27.9);
 *  - the annotation round trip of the new background fields (image, zoom, crop_pos; texture,
 *    color2, scale, angle_deg, texture_seed; a drawn colour): JSON -> sample -> JSON identical
 *    and the fields read back to the same bits;
 *  - the sc_env cache stays within its byte bound over 40 distinct maps (and keeps hits). */
#define _XOPEN_SOURCE 700
#include <math.h>

#include "gen_util.h"
#include "img.h"
#include "jw.h"
#include "recipe.h"
#include "sample.h"
#include "sc_env.h"

static char root[4096];

static rcp_recipe *load(const char *text)
{
    rcp_recipe *r = NULL;
    sp_err err;
    if (rcp_load_string(text, strlen(text), "bg-test.toml", root, NULL, 0, &r, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return NULL;
    }
    return r;
}

static void round_trip(rcp_recipe *r, int mode, const char *what)
{
    smp_sample s, t;
    sp_err err;
    REQUIRE(smp_init(&s, r, &err) == 0 && smp_init(&t, NULL, &err) == 0, "init");
    REQUIRE(smp_draw(&s, 3, 1, &err) == 0, "%s", err.msg);
    CHECK(s.background.mode == mode, "%s: mode drawn", what);
    jw w1, w2;
    jw_init(&w1);
    jw_init(&w2);
    smp_write_json(&s, &w1);
    CHECK(smp_from_json(&t, w1.buf, w1.len, &err) == 0, "%s: from_json: %s", what, err.msg);
    smp_write_json(&t, &w2);
    CHECK(w1.len == w2.len && !memcmp(w1.buf, w2.buf, w1.len), "%s: JSON -> sample -> JSON identical", what);
    CHECK(!memcmp(&s.background, &t.background, sizeof s.background), "%s: background fields read back bit-exact", what);
    if (mode == SMP_BG_IMAGE) CHECK(strstr(w1.buf, "\"crop_pos\"") && strstr(w1.buf, "p0.png"), "%s: crop recorded", what);
    if (mode == SMP_BG_TEXTURE) CHECK(strstr(w1.buf, "\"texture_seed\""), "%s: texture recorded", what);
    if (mode == SMP_BG_HDRI) CHECK(!strstr(w1.buf, "\"zoom\"") && !strstr(w1.buf, "\"color2\""), "%s: no fields of other modes", what);
    jw_free(&w1);
    jw_free(&w2);
    smp_free(&s);
    smp_free(&t);
}

int main(void)
{
    sp_pathf(root, sizeof root, "%s/test_gen_params_background", sp_test_env("TMPDIR_TEST", "."));
    REQUIRE(gu_run(NULL, "rm -rf %s && mkdir -p %s/maps %s/photos", root, root, root) == 0, "mkdir");
    sp_err err;
    float map[16 * 8 * 3];
    for (int m = 0; m < 40; m++) {
        for (int i = 0; i < 16 * 8 * 3; i++) map[i] = 0.1f + 0.01f * (float)m;
        char p[4300];
        sp_pathf(p, sizeof p, "%s/maps/%s%02d.exr", root, m < 10 ? "a" : "b", m);
        REQUIRE(img_write_float(p, 16, 8, 3, map, 1, &err) == 0, "%s", err.msg);
    }
    uint8_t px[8 * 8 * 3] = {0};
    char pp[4300];
    sp_pathf(pp, sizeof pp, "%s/photos/p0.png", root);
    REQUIRE(img_write_u8(pp, 8, 8, 3, px, 90, &err) == 0, "%s", err.msg);

    /* uniform draws over the 10 "a" maps */
    rcp_recipe *r = load("[lighting]\nhdri = \"maps/a*.exr\"\n");
    REQUIRE(r, "recipe");
    smp_sample s;
    REQUIRE(smp_init(&s, r, &err) == 0, "init");
    int count[10] = {0}, other = 0;
    const int N = 5000;
    for (int i = 0; i < N; i++) {
        REQUIRE(smp_draw(&s, 7, (uint64_t)i, &err) == 0, "%s", err.msg);
        const char *b = strrchr(s.lighting.hdri_path, '/');
        int k = b && b[1] == 'a' ? atoi(b + 2) : -1;
        if (k >= 0 && k < 10) count[k]++;
        else other++;
    }
    double chi = 0;
    for (int k = 0; k < 10; k++) chi += (count[k] - N / 10.0) * (count[k] - N / 10.0) / (N / 10.0);
    printf("5000 draws of 10 maps: chi-square %.2f (9 dof; 0.999 quantile 27.88), counts", chi);
    for (int k = 0; k < 10; k++) printf(" %d", count[k]);
    printf("\n");
    CHECK(other == 0, "every draw names a file of the glob (%d did not)", other);
    CHECK(chi < 27.88, "uniform draws (chi-square %.2f)", chi);
    smp_free(&s);
    rcp_free(r);

    /* round trips */
    r = load("[background]\nmode = \"image\"\nimages = [\"photos/\"]\n");
    REQUIRE(r, "recipe");
    round_trip(r, SMP_BG_IMAGE, "image");
    rcp_free(r);
    r = load("[background]\nmode = \"texture\"\ntexture = \"noise\"\n");
    REQUIRE(r, "recipe");
    round_trip(r, SMP_BG_TEXTURE, "texture");
    rcp_free(r);
    r = load("[background]\nmode = \"color\"\ncolor_random = true\ncolor_min = [0.1, 0.2, 0.3]\ncolor_max = [0.4, 0.5, 0.6]\n");
    REQUIRE(r, "recipe");
    round_trip(r, SMP_BG_COLOR, "drawn colour");
    {
        smp_sample c;
        REQUIRE(smp_init(&c, r, &err) == 0 && smp_draw(&c, 3, 1, &err) == 0, "draw");
        CHECK(c.background.color[0] >= 0.1 && c.background.color[0] <= 0.4 && c.background.color[2] >= 0.3 &&
                  c.background.color[2] <= 0.6 && c.background.color[0] != 0.5,
              "the colour is drawn in [color_min, color_max]");
        smp_free(&c);
    }
    rcp_free(r);
    r = load("");
    REQUIRE(r, "recipe");
    round_trip(r, SMP_BG_HDRI, "default");
    rcp_free(r);

    /* the cache's byte bound: 40 maps of 16x8, a bound of 5 maps' worth */
    sc_env_cache *c = sc_env_cache_new(1000, SC_ENV_BLUR);
    REQUIRE(c, "cache");
    char p[4300];
    sp_pathf(p, sizeof p, "%s/maps/a00.exr", root);
    const sc_env *e0 = sc_env_cache_get(c, p, &err);
    REQUIRE(e0, "%s", err.msg);
    size_t one = sc_env_bytes(e0);
    sc_env_cache_set_budget(c, 5 * one);
    for (int m = 0; m < 40; m++) {
        sp_pathf(p, sizeof p, "%s/maps/%s%02d.exr", root, m < 10 ? "a" : "b", m);
        REQUIRE(sc_env_cache_get(c, p, &err), "%s", err.msg);
        CHECK(sc_env_cache_bytes(c) <= 5 * one, "map %d: %zu bytes held, bound %zu", m, sc_env_cache_bytes(c), 5 * one);
    }
    printf("cache: %zu bytes per 16x8 map, %d held, peak %zu bytes (bound %zu)\n", one, sc_env_cache_count(c),
           sc_env_cache_peak_bytes(c), 5 * one);
    CHECK(sc_env_cache_count(c) == 5 && sc_env_cache_peak_bytes(c) <= 5 * one, "LRU keeps 5 maps");
    /* the most recent is a hit (same pointer), the oldest was evicted */
    const sc_env *last = sc_env_cache_get(c, p, &err);
    CHECK(last && sc_env_cache_get(c, p, &err) == last && sc_env_cache_count(c) == 5, "a hit loads nothing");
    sc_env_cache_free(c);
    if (!sp_test_failures) gu_run(NULL, "rm -rf %s", root);
    return sp_test_result();
}
