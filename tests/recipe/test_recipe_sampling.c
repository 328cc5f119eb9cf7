/* test_recipe_sampling: every distribution kind samples what it says, with fixed seeds.
 *
 * For each kind, N draws from a fixed sp_rng stream are compared with the distribution:
 * uniform, normal and truncnormal by mean and variance against the closed forms (tolerance
 * 5 standard errors) and by a Kolmogorov-Smirnov statistic against the exact CDF (critical
 * value for p = 0.001); weighted choices by chi-square (p = 0.001); bernoulli by the
 * proportion. Also: samples stay in the support, zero weights are never chosen, equal
 * streams give equal samples (sampling uses only the rng it is given), and every kind draws
 * the same amount of randomness. Weights at the limits of double (1e308, subnormal 5e-324) draw
 * every item with the frequency their ratios say, through rcp_dist_sample_choice and through
 * whole samples (smp_draw), as a run draws them. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "recipe.h"
#include "sample.h"
#include "sp_rng.h"
#include "sp_test.h"

#define N 100000

static double Phi(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }
static double pdf(double z) { return 0.3989422804014327 * exp(-0.5 * z * z); }

static rcp_recipe *with(const char *set)
{
    sp_err err;
    rcp_recipe *r = NULL;
    const char *sets[] = {set};
    if (rcp_load_string("", 0, "t.toml", NULL, sets, 1, &r, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        exit(1);
    }
    return r;
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

/* KS statistic of sorted samples against cdf(x; p). */
static double ks(double *x, int n, double (*cdf)(double, const double *), const double *p)
{
    qsort(x, (size_t)n, sizeof *x, cmpd);
    double d = 0;
    for (int i = 0; i < n; i++) {
        double F = cdf(x[i], p);
        double a = fabs(F - (double)i / n), b = fabs((double)(i + 1) / n - F);
        if (a > d) d = a;
        if (b > d) d = b;
    }
    return d;
}

static double cdf_uniform(double x, const double *p) { return (x - p[0]) / (p[1] - p[0]); }
static double cdf_normal(double x, const double *p) { return Phi((x - p[0]) / p[1]); }
static double cdf_trunc(double x, const double *p)
{
    double A = Phi((p[2] - p[0]) / p[1]), B = Phi((p[3] - p[0]) / p[1]);
    return (Phi((x - p[0]) / p[1]) - A) / (B - A);
}

/* Draws N samples of key, checks support, mean, variance, and KS against cdf (if given). */
static void moments(const char *set, const char *key, double mean, double var, double (*cdf)(double, const double *),
                    const double *p, double lo, double hi)
{
    rcp_recipe *r = with(set);
    const rcp_dist *d = rcp_dist_get(r, key);
    sp_rng rng = sp_rng_make(12345, sp_hash_str(set));
    double *x = malloc(N * sizeof *x);
    double s = 0, s2 = 0, mn = INFINITY, mx = -INFINITY;
    for (int i = 0; i < N; i++) {
        x[i] = rcp_dist_sample(d, &rng);
        s += x[i];
        if (x[i] < mn) mn = x[i];
        if (x[i] > mx) mx = x[i];
    }
    double m = s / N;
    for (int i = 0; i < N; i++) s2 += (x[i] - m) * (x[i] - m);
    double v = s2 / (N - 1);
    double se = sqrt(var / N);
    printf("%-45s mean %.4f (want %.4f)  var %.4f (want %.4f)  range [%.3f, %.3f]\n", set, m, mean, v, var, mn, mx);
    CHECK(fabs(m - mean) < 5 * se, "%s: mean %g, want %g (se %g)", set, m, mean, se);
    CHECK(fabs(v - var) < 0.03 * var, "%s: variance %g, want %g", set, v, var);
    CHECK(mn >= lo && mx <= hi, "%s: samples [%g, %g] leave [%g, %g]", set, mn, mx, lo, hi);
    CHECK(fabs(rcp_dist_mean(d) - mean) < 1e-9 * (1 + fabs(mean)), "%s: rcp_dist_mean %g, want %g", set,
          rcp_dist_mean(d), mean);
    if (cdf) {
        double D = ks(x, N, cdf, p);
        printf("%-45s KS D*sqrt(N) = %.3f (critical 1.95)\n", "", D * sqrt(N));
        CHECK(D * sqrt(N) < 1.95, "%s: KS statistic %g too large", set, D * sqrt(N));
    }
    free(x);
    rcp_free(r);
}

static void truncnormal(double mu, double s, double a, double b)
{
    char set[200];
    snprintf(set, sizeof set, "camera.yaw_deg={ truncnormal = [%g, %g, %g, %g] }", mu, s, a, b);
    double al = (a - mu) / s, be = (b - mu) / s, Z = Phi(be) - Phi(al);
    double mean = mu + s * (pdf(al) - pdf(be)) / Z;
    double var = s * s * (1 + (al * pdf(al) - be * pdf(be)) / Z - pow((pdf(al) - pdf(be)) / Z, 2));
    double p[4] = {mu, s, a, b};
    moments(set, "camera.yaw_deg", mean, var, cdf_trunc, p, a, b);
}

static void chi_square(const char *set, const char *key, const double *w, int k)
{
    rcp_recipe *r = with(set);
    const rcp_dist *d = rcp_dist_get(r, key);
    CHECK(rcp_dist_choice_count(d) == k, "%s: %d items", set, rcp_dist_choice_count(d));
    sp_rng rng = sp_rng_make(777, sp_hash_str(key));
    int cnt[32] = {0};
    for (int i = 0; i < N; i++) {
        int c = rcp_dist_sample_choice(d, &rng);
        REQUIRE(c >= 0 && c < k, "index %d", c);
        cnt[c]++;
    }
    double W = 0, chi = 0, wmax = 0;
    int dof = -1;
    for (int i = 0; i < k; i++) wmax = w[i] > wmax ? w[i] : wmax;
    for (int i = 0; i < k; i++) W += w[i] / wmax; /* w may be near overflow or subnormal */
    for (int i = 0; i < k; i++) {
        if (w[i] == 0) {
            CHECK(cnt[i] == 0, "%s: zero-weight item %d chosen %d times", set, i, cnt[i]);
            continue;
        }
        double e = N * (w[i] / wmax) / W;
        chi += (cnt[i] - e) * (cnt[i] - e) / e;
        dof++;
    }
    /* chi-square critical values at p = 0.001 for 1..13 degrees of freedom */
    static const double crit[] = {0, 10.83, 13.82, 16.27, 18.47, 20.52, 22.46, 24.32, 26.12, 27.88, 29.59, 31.26, 32.91, 34.53};
    printf("%-45s chi2 %.2f with %d dof (critical %.2f)\n", set, chi, dof, crit[dof]);
    CHECK(chi < crit[dof], "%s: chi-square %g >= %g", set, chi, crit[dof]);
    rcp_free(r);
}

int main(void)
{
    /* constant */
    {
        rcp_recipe *r = with("camera.yaw_deg=12.5");
        sp_rng rng = sp_rng_make(1, 2);
        CHECK(rcp_dist_sample(rcp_dist_get(r, "camera.yaw_deg"), &rng) == 12.5, "constant");
        rcp_free(r);
    }
    double pu[2] = {-30, 60};
    moments("camera.yaw_deg={ uniform = [-30, 60] }", "camera.yaw_deg", 15, 90.0 * 90 / 12, cdf_uniform, pu, -30, 60);
    double pn[2] = {10, 20};
    moments("camera.yaw_deg={ normal = [10, 20] }", "camera.yaw_deg", 10, 400, cdf_normal, pn, -180, 180);
    /* a normal clamped hard by the key's range [0, 1]: mean of clamp(X) in closed form */
    {
        double mu = 0.9, s = 0.3, a = (0 - mu) / s, b = (1 - mu) / s;
        double mean = 1 * (1 - Phi(b)) + mu * (Phi(b) - Phi(a)) + s * (pdf(a) - pdf(b));
        double e2 = (1 - Phi(b)) + (mu * mu + s * s) * (Phi(b) - Phi(a)) + s * s * (a * pdf(a) - b * pdf(b)) +
                    2 * mu * s * (pdf(a) - pdf(b));
        moments("head.blink={ normal = [0.9, 0.3] }", "head.blink", mean, e2 - mean * mean, NULL, NULL, 0, 1);
    }
    truncnormal(0, 30, -75, 75);
    truncnormal(5, 10, 0, 8);
    truncnormal(0, 1, 3, 6);     /* far upper tail: the mirrored sampler */
    truncnormal(0, 1, -6, -3.5); /* far lower tail */
    {
        double p[3] = {0.5, 0.25, 0.25};
        moments("camera.fov_deg={ choice = [20, 30, 40], weights = [2, 1, 1] }", "camera.fov_deg", 27.5,
                p[0] * 56.25 + p[1] * 6.25 + p[2] * 156.25, NULL, NULL, 20, 40);
    }
    {
        double w[] = {3, 1, 0, 6};
        chi_square("head.expression={ choice = [\"smile\", \"fear\", \"kiss\", \"random\"], weights = [3, 1, 0, 6] }",
                   "head.expression", w, 4);
        double e[14];
        for (int i = 0; i < 14; i++) e[i] = 1;
        chi_square("hair.style={ choice = [\"bald\", \"buzz\", \"short\", \"crew\", \"side_part\", \"bob\", \"shoulder\", "
                   "\"long_straight\", \"long_wavy\", \"curly\", \"afro\", \"ponytail\", \"bun\", \"receding\"] }",
                   "hair.style", e, 14);
    }
    /* weights near the limits of double: the ratios decide, not the rounding of a sum */
    {
        double big[] = {1e308, 1e308}, huge3[] = {1.7976931348623157e308, 1.7976931348623157e308, 8.988465674311579e307},
               tiny[] = {5e-324, 5e-324}, tiny3[] = {5e-324, 1e-323, 1.5e-323};
        chi_square("head.expression={ choice = [\"smile\", \"fear\"], weights = [1e308, 1e308] }", "head.expression", big, 2);
        chi_square("head.expression={ choice = [\"smile\", \"fear\", \"kiss\"], weights = [1.7976931348623157e308, "
                   "1.7976931348623157e308, 8.988465674311579e307] }", "head.expression", huge3, 3);
        chi_square("head.expression={ choice = [\"smile\", \"fear\"], weights = [5e-324, 5e-324] }", "head.expression", tiny, 2);
        chi_square("head.expression={ choice = [\"smile\", \"fear\", \"kiss\"], weights = [5e-324, 1e-323, 1.5e-323] }",
                   "head.expression", tiny3, 3);
        double mixed[] = {1, 3, 0, 2};
        chi_square("hair.style={ choice = [\"bob\", \"afro\", \"bun\", \"buzz\"], weights = [1e-310, 3e-310, 0, 2e-310] }",
                   "hair.style", mixed, 4);
        /* a numeric choice: values and mean */
        double p[3] = {0.4, 0.4, 0.2};
        moments("camera.fov_deg={ choice = [20, 30, 40], weights = [1e308, 1e308, 5e307] }", "camera.fov_deg",
                28, p[0] * 64 + p[1] * 4 + p[2] * 144, NULL, NULL, 20, 40);
    }
    /* the same through whole samples, as a run draws them: sample i's hair.style over many i */
    {
        const char *sets[] = {"hair.style={ choice = [\"bob\", \"afro\", \"curly\"], weights = [5e-324, 1e-323, 5e-324] }",
                              "lighting.hdri={ choice = [\"city\", \"night\"], weights = [1e308, 1e308] }"};
        sp_err err;
        rcp_recipe *r = NULL;
        REQUIRE(rcp_load_string("", 0, "t.toml", NULL, sets, 2, &r, &err) == 0, "%s", err.msg);
        smp_sample s;
        REQUIRE(smp_init(&s, r, &err) == 0, "%s", err.msg);
        enum { M = 20000 };
        int style[3] = {0}, hdri[2] = {0};
        for (int i = 0; i < M; i++) {
            REQUIRE(smp_draw(&s, 42, (uint64_t)i, &err) == 0, "sample %d: %s", i, err.msg);
            const char *st = hr_style_name(s.hair.p.style), *h = s.lighting.hdri;
            style[!strcmp(st, "bob") ? 0 : !strcmp(st, "afro") ? 1 : 2]++;
            hdri[!strcmp(h, "night")]++;
        }
        double es[3] = {M * 0.25, M * 0.5, M * 0.25}, chi_s = 0, chi_h = 0;
        for (int k = 0; k < 3; k++) chi_s += (style[k] - es[k]) * (style[k] - es[k]) / es[k];
        for (int k = 0; k < 2; k++) chi_h += (hdri[k] - M * 0.5) * (hdri[k] - M * 0.5) / (M * 0.5);
        printf("%-45s bob %d afro %d curly %d: chi2 %.2f (critical 13.82)\n", "smp_draw hair.style [w, 2w, w], w=5e-324",
               style[0], style[1], style[2], chi_s);
        printf("%-45s city %d night %d: chi2 %.2f (critical 10.83)\n", "smp_draw lighting.hdri [1e308, 1e308]", hdri[0],
               hdri[1], chi_h);
        CHECK(chi_s < 13.82, "subnormal weights through smp_draw: chi-square %g", chi_s);
        CHECK(chi_h < 10.83, "1e308 weights through smp_draw: chi-square %g", chi_h);
        smp_free(&s);
        rcp_free(r);
    }
    /* bernoulli */
    {
        rcp_recipe *r = with("appearance.makeup={ bernoulli = 0.3 }");
        const rcp_dist *d = rcp_dist_get(r, "appearance.makeup");
        sp_rng rng = sp_rng_make(99, 1);
        int k = 0;
        for (int i = 0; i < N; i++) k += rcp_dist_sample_flag(d, &rng);
        double p = (double)k / N, se = sqrt(0.3 * 0.7 / N);
        printf("%-45s p %.4f (want 0.3)\n", "appearance.makeup={ bernoulli = 0.3 }", p);
        CHECK(fabs(p - 0.3) < 5 * se, "bernoulli p %g", p);
        rcp_free(r);
        r = with("appearance.makeup=true");
        d = rcp_dist_get(r, "appearance.makeup");
        for (int i = 0; i < 100; i++) CHECK(rcp_dist_sample_flag(d, &rng) == 1, "true flag");
        rcp_free(r);
    }
    /* determinism: same stream, same values; another stream, other values */
    {
        rcp_recipe *r = with("camera.yaw_deg={ truncnormal = [0, 30, -75, 75] }");
        const rcp_dist *d = rcp_dist_get(r, "camera.yaw_deg");
        sp_rng a = sp_rng_make(5, 6), b = sp_rng_make(5, 6), c = sp_rng_make(5, 7);
        int same = 1, diff = 0;
        for (int i = 0; i < 1000; i++) {
            double x = rcp_dist_sample(d, &a), y = rcp_dist_sample(d, &b), z = rcp_dist_sample(d, &c);
            same &= x == y;
            diff += x != z;
        }
        CHECK(same, "equal streams gave different samples");
        CHECK(diff > 990, "different streams gave equal samples");
        rcp_free(r);
    }
    /* every kind consumes the same randomness: the stream after one draw is the same */
    {
        const char *forms[] = {"camera.yaw_deg=3", "camera.yaw_deg={ uniform = [0, 1] }",
                               "camera.yaw_deg={ normal = [0, 1] }", "camera.yaw_deg={ truncnormal = [0, 1, -1, 2] }",
                               "camera.yaw_deg={ choice = [1, 2] }"};
        sp_rng ref = sp_rng_make(3, 4);
        rcp_recipe *r0 = with(forms[0]);
        rcp_dist_sample(rcp_dist_get(r0, "camera.yaw_deg"), &ref);
        rcp_free(r0);
        for (int i = 1; i < 5; i++) {
            rcp_recipe *r = with(forms[i]);
            sp_rng g = sp_rng_make(3, 4);
            rcp_dist_sample(rcp_dist_get(r, "camera.yaw_deg"), &g);
            CHECK(g.state == ref.state, "%s draws a different amount than a constant", forms[i]);
            rcp_free(r);
        }
        rcp_recipe *r = with("hair.style=bob");
        sp_rng g = sp_rng_make(3, 4);
        rcp_dist_sample_choice(rcp_dist_get(r, "hair.style"), &g);
        CHECK(g.state == ref.state, "a named choice draws a different amount");
        rcp_free(r);
        r = with("appearance.makeup={ bernoulli = 0.5 }");
        g = sp_rng_make(3, 4);
        rcp_dist_sample_flag(rcp_dist_get(r, "appearance.makeup"), &g);
        CHECK(g.state == ref.state, "a flag draws a different amount");
        rcp_free(r);
    }
    return sp_test_result();
}
