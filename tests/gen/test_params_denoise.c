/* image.denoise and image.noise_threshold: the schema defaults (denoise on, threshold 0), the
 * recipe values reach the typed sample, the params JSON carries them and reads them back
 * (JSON -> sample -> JSON is the same text), and a threshold outside [0, 1] in a params file is
 * refused naming the member. */
#include <stdio.h>
#include <string.h>

#include "jw.h"
#include "recipe.h"
#include "sample.h"
#include "sp_test.h"

static const char on_text[] = "[image]\nwidth = 32\nheight = 32\n";
static const char off_text[] = "[image]\nwidth = 32\nheight = 32\ndenoise = false\nnoise_threshold = 0.015\n";

static void round_trip(const char *text, size_t len, int want_dn, double want_thr)
{
    sp_err err;
    rcp_recipe *r;
    REQUIRE(rcp_load_string(text, len, "dn.toml", NULL, NULL, 0, &r, &err) == 0, "%s", err.msg);
    smp_sample s, t;
    REQUIRE(smp_init(&s, r, &err) == 0 && smp_init(&t, NULL, &err) == 0, "%s", err.msg);
    REQUIRE(smp_draw(&s, 5, 1, &err) == 0, "%s", err.msg);
    CHECK(s.image.denoise == want_dn, "denoise %d, expected %d", s.image.denoise, want_dn);
    CHECK(s.image.noise_threshold == want_thr, "noise_threshold %g, expected %g", s.image.noise_threshold, want_thr);
    jw w1, w2;
    jw_init(&w1);
    jw_init(&w2);
    smp_write_json(&s, &w1);
    CHECK(strstr(w1.buf, "\"denoise\"") && strstr(w1.buf, "\"noise_threshold\""), "keys missing from params JSON");
    CHECK(smp_from_json(&t, w1.buf, w1.len, &err) == 0, "from_json: %s", err.msg);
    CHECK(t.image.denoise == want_dn && t.image.noise_threshold == want_thr, "values not read back (%d %g)",
          t.image.denoise, t.image.noise_threshold);
    smp_write_json(&t, &w2);
    CHECK(w1.len == w2.len && !memcmp(w1.buf, w2.buf, w1.len), "JSON -> sample -> JSON differs");
    /* out of range */
    char *bad = strstr(w1.buf, "\"noise_threshold\":");
    if (bad) {
        char *num = bad + strlen("\"noise_threshold\":");
        while (*num == ' ') num++;
        char *end = num;
        while (*end && *end != ',' && *end != '}') end++;
        char buf[65536];
        snprintf(buf, sizeof buf, "%.*s2%s", (int)(num - w1.buf), w1.buf, end);
        smp_sample u;
        REQUIRE(smp_init(&u, NULL, &err) == 0, "%s", err.msg);
        CHECK(smp_from_json(&u, buf, strlen(buf), &err) != 0 && strstr(err.msg, "noise_threshold"),
              "threshold 2 accepted or error does not name the member (%s)", err.msg);
        smp_free(&u);
    }
    jw_free(&w1);
    jw_free(&w2);
    smp_free(&s);
    smp_free(&t);
    rcp_free(r);
}

int main(void)
{
    round_trip(on_text, sizeof on_text - 1, 1, 0.0);
    round_trip(off_text, sizeof off_text - 1, 0, 0.015);
    return sp_test_result();
}
