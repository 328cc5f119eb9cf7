/* rt_sampler: the first 2^m samples of every dimension pair of a pixel form a (0, m, 2)-net
 * (each elementary box of area 2^-m, in all 2^a x 2^(m-a) shapes, holds exactly one point),
 * which is what makes them lower-noise than independent numbers; values are in [0,1), depend
 * only on (seed, pixel, index, pair), and differ between pixels and pairs. */
#include <stdio.h>

#include "rt_sampler.h"
#include "sp_test.h"

int main(void)
{
    rt_sampler_init();
    int bad = 0, checked = 0;
    for (int m = 2; m <= 8; m += 2) {
        int n = 1 << m;
        for (uint64_t pixel = 0; pixel < 20; pixel++)
            for (int pair = 0; pair < 8; pair++) {
                static float xs[256], ys[256];
                for (int k = 0; k < n; k++) {
                    rt_sampler s = rt_sampler_make(5, pixel, (uint32_t)k);
                    for (int p = 0; p <= pair; p++) rt_sampler_2d(&s, &xs[k], &ys[k]);
                    if (!(xs[k] >= 0 && xs[k] < 1 && ys[k] >= 0 && ys[k] < 1)) bad++;
                }
                for (int a = 0; a <= m; a++) {
                    int nx = 1 << a, ny = 1 << (m - a);
                    static int cnt[256];
                    for (int i = 0; i < n; i++) cnt[i] = 0;
                    for (int k = 0; k < n; k++) cnt[(int)(xs[k] * (float)nx) * ny + (int)(ys[k] * (float)ny)]++;
                    for (int i = 0; i < n; i++)
                        if (cnt[i] != 1) { bad++; break; }
                    checked++;
                }
            }
    }
    /* decorrelation: pixels and pairs do not repeat each other's values */
    rt_sampler a = rt_sampler_make(5, 1, 0), b = rt_sampler_make(5, 2, 0), c = rt_sampler_make(6, 1, 0);
    float a0, a1, b0, b1, c0, c1, a2, a3;
    rt_sampler_2d(&a, &a0, &a1);
    rt_sampler_2d(&a, &a2, &a3);
    rt_sampler_2d(&b, &b0, &b1);
    rt_sampler_2d(&c, &c0, &c1);
    printf("(0,m,2)-net checks: %d box partitions, %d failures\n", checked, bad);
    CHECK(bad == 0, "%d stratification failures", bad);
    CHECK(a0 != b0 && a0 != c0 && a0 != a2, "values repeat across pixels/seeds/pairs");
    return sp_test_result();
}
