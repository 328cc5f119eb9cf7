/* Sample parameters depend on (recipe seed, index, key) alone: drawing twice gives the same
 * values, other indices give other values, and changing one key of the recipe leaves every
 * other key's draw untouched (each key has its own stream). Draws stay in their ranges. */
#include <math.h>
#include <string.h>

#include "recipe.h"
#include "sample.h"
#include "sp_test.h"

static const char text[] =
    "[camera]\nyaw_deg = { uniform = [-30, 30] }\n"
    "[head]\nyaw_deg = { normal = [0, 20] }\nexpression = { choice = [\"smile\", \"random\"] }\n";

int main(void)
{
    sp_err err;
    rcp_recipe *r, *r2;
    REQUIRE(rcp_load_string(text, sizeof text - 1, "t.toml", NULL, NULL, 0, &r, &err) == 0, "%s", err.msg);
    const char *set[] = {"head.pitch_deg={ uniform = [-5, 5] }"};
    REQUIRE(rcp_load_string(text, sizeof text - 1, "t.toml", NULL, set, 1, &r2, &err) == 0, "%s", err.msg);
    smp_sample a, b, c;
    REQUIRE(smp_init(&a, r, &err) == 0 && smp_init(&b, r, &err) == 0 && smp_init(&c, r2, &err) == 0, "init");

    int differs = 0;
    double lo = 1e9, hi = -1e9;
    for (uint64_t i = 0; i < 200; i++) {
        REQUIRE(smp_draw(&a, 42, i, &err) == 0, "%s", err.msg);
        REQUIRE(smp_draw(&b, 42, i, &err) == 0, "%s", err.msg);
        REQUIRE(smp_draw(&c, 42, i, &err) == 0, "%s", err.msg);
        CHECK(!memcmp(a.draws, b.draws, sizeof *a.draws * (size_t)rcp_schema_len), "same draw, index %llu", (unsigned long long)i);
        CHECK(!memcmp(&a.head, &b.head, sizeof a.head), "same head params");
        CHECK(a.camera.yaw_deg == c.camera.yaw_deg,
              "another key's override must not move camera.yaw_deg");
        CHECK(!memcmp(a.head.identity, c.head.identity, sizeof a.head.identity), "identity unchanged");
        differs += c.head.head_pitch_deg != 0.0f;
        double y = a.camera.yaw_deg;
        if (y < lo) lo = y;
        if (y > hi) hi = y;
        CHECK(y >= -30 && y <= 30, "uniform in range: %f", y);
        double hy = a.head.head_yaw_deg;
        CHECK(hy >= -90 && hy <= 90, "head yaw clamped to its key range: %f", hy);
    }
    CHECK(differs > 190, "the override applies (%d of 200 nonzero)", differs);
    CHECK(lo < -25 && hi > 25, "uniform spreads over its support [%f, %f]", lo, hi);

    smp_draw(&a, 42, 0, &err);
    smp_draw(&b, 42, 1, &err);
    CHECK(a.camera.yaw_deg != b.camera.yaw_deg, "indices differ");
    CHECK(memcmp(a.head.identity, b.head.identity, sizeof a.head.identity), "identities differ");
    smp_draw(&b, 43, 0, &err);
    CHECK(a.camera.yaw_deg != b.camera.yaw_deg, "recipe seeds differ");

    /* identity prior: N(0, 1) per mode */
    double m = 0, v = 0;
    int nn = 0;
    for (uint64_t i = 0; i < 100; i++) {
        smp_draw(&a, 5, i, &err);
        for (int k = 0; k < HM_N_IDENTITY; k++) { m += a.head.identity[k]; v += a.head.identity[k] * a.head.identity[k]; nn++; }
    }
    m /= nn;
    v = v / nn - m * m;
    CHECK(fabs(m) < 0.05 && fabs(v - 1) < 0.05, "identity ~ N(0,1): mean %.3f var %.3f", m, v);
    printf("identity prior over %d draws: mean %.4f var %.4f\n", nn, m, v);
    smp_free(&a);
    smp_free(&b);
    smp_free(&c);
    rcp_free(r);
    rcp_free(r2);
    return sp_test_result();
}
