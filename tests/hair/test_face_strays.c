/* test_face_strays: scalp hair in front of the face comes only as locks, never as single strands.
 * For every style over several seeds on the real ICT head (neutral, unposed: head frame = template
 * frame), the strands are projected with a frontal orthographic camera (+z towards the camera) and
 * every scalp-hair segment whose midpoint projects into the face (between the brows and the chin,
 * inside the outer brow ends) and lies in front of the eye corners' depth minus 3 cm is a crossing
 * segment; a crossing segment is in a lock when at least LOCK_N points of other strands lie within
 * LOCK_R of its midpoint. The number of crossing segments not in a lock must be 0 (the old
 * point-wise face keep-out let wavy strands zig-zag from cheek to cheek: hundreds per head). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hr_gen.h"
#include "hr_test_ict.h"
#include "sp_labels.h"
#include "sp_test.h"

#define LOCK_N 8
#define LOCK_R 0.004f /* metres */

int main(void)
{
    sp_err err;
    hr_test_head h;
    if (hr_test_head_load(&h, 0, NULL, NULL, &err)) {
        fprintf(stderr, "skip: %s\n", err.msg);
        return 77;
    }
    hr_mesh m = hr_test_head_view(&h, 1);
    hr_scalp *sc;
    REQUIRE(hr_scalp_build(&m, &sc, &err) == 0, "%s", err.msg);
    float marks[26 * 3];
    hr_face_marks mk;
    hr_test_face_marks(&h, &mk, marks);
    /* the face rectangle from the brows: top at the lowest brow point, bottom 9 cm below (above the
     * ICT chin), sides at 0.8 x the outer brow ends; depth: in front of the eye corners - 3 cm */
    float top = 1e9f, xr = 0.f, zc = 0.f;
    for (int s = 0; s < 2; s++)
        for (int i = 0; i < mk.nbrow[s]; i++) {
            top = fminf(top, mk.brow[s][i * 3 + 1] * 0.01f);
            xr = fmaxf(xr, fabsf(mk.brow[s][i * 3]) * 0.01f);
        }
    for (int s = 0; s < 2; s++) zc += 0.5f * mk.upper[s][2] * 0.01f;
    float bot = top - 0.09f, xh = 0.8f * xr, zmin = zc - 0.03f;
    printf("face rectangle: y %.3f..%.3f m, |x| < %.3f m, z > %.3f m\n", (double)bot, (double)top, (double)xh, (double)zmin);
    CHECK(top < 0.2f && xh > 0.03f, "face marks not found");
    long worst = 0;
    for (int st = 0; st < HR_STYLE_COUNT; st++)
        for (uint64_t seed = 1; seed <= 3; seed++) {
            hr_params p;
            hr_params_default(&p, st);
            p.seed = seed * 7919u;
            p.strand_count = 6000;
            for (int d = 0; d < HR_CODE_DIM; d++) p.code[d] = 0.8f * sinf((float)(seed * 13 + (uint64_t)d)); /* varied code */
            hr_strands s;
            REQUIRE(hr_generate(&p, sc, NULL, &m, &s, &err) == 0, "%s", err.msg);
            long crossing = 0, stray = 0;
            for (int i = 0; i < s.nstrands; i++) {
                if (s.label[i] != SP_LABEL_HAIR) continue;
                for (int j = 1; j < s.count[i]; j++) {
                    const float *a = s.xyz + (s.first[i] + j - 1) * 3, *b = a + 3;
                    float mid[3] = {0.5f * (a[0] + b[0]), 0.5f * (a[1] + b[1]), 0.5f * (a[2] + b[2])};
                    if (!(mid[1] < top && mid[1] > bot && fabsf(mid[0]) < xh && mid[2] > zmin)) continue;
                    crossing++;
                    int near = 0;
                    for (int o = 0; o < s.nstrands && near < LOCK_N; o++) {
                        if (o == i || s.label[o] != SP_LABEL_HAIR) continue;
                        for (int q = 0; q < s.count[o]; q++) {
                            const float *x = s.xyz + (s.first[o] + q) * 3;
                            float dx = x[0] - mid[0], dy = x[1] - mid[1], dz = x[2] - mid[2];
                            if (dx * dx + dy * dy + dz * dz < LOCK_R * LOCK_R) { near++; break; }
                        }
                    }
                    stray += near < LOCK_N;
                }
            }
            if (crossing || stray)
                printf("style %-14s seed %llu: %ld segments in front of the face, %ld not in a lock\n", hr_style_name(st),
                       (unsigned long long)seed, crossing, stray);
            if (stray > worst) worst = stray;
            CHECK(stray == 0, "%s seed %llu: %ld stray segments across the face", hr_style_name(st), (unsigned long long)seed, stray);
            hr_strands_free(&s);
        }
    printf("worst stray segments across the face: %ld\n", worst);
    hr_scalp_free(sc);
    hr_test_head_free(&h);
    return sp_test_result();
}
