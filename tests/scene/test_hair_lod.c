/* test_hair_lod: the dataset's level of detail keeps coverage without a sparse mesh of a few very
 * wide strands: for a 33k-strand style at a 140-pixel face (a 256^2 landmarks image), sc_hair_lod
 * keeps at least n / SC_HAIR_LOD_MAX_WIDEN scalp strands, widens none by more than
 * SC_HAIR_LOD_MAX_WIDEN, keeps the projected coverage sum (width x length over scalp strands)
 * within 3 %, and leaves face hair alone. (The old rule kept ~9.8k strands widened 3.4x.) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "sc_hair.h"
#include "sp_labels.h"
#include "sp_test.h"

static double coverage(const hr_strands *s, long *nh)
{
    double c = 0;
    *nh = 0;
    for (int i = 0; i < s->nstrands; i++) {
        if (s->label[i] != SP_LABEL_HAIR) continue;
        ++*nh;
        for (int j = 1; j < s->count[i]; j++) {
            long q = s->first[i] + j;
            const float *a = s->xyz + 3 * (q - 1), *b = s->xyz + 3 * q;
            float d = sqrtf((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) + (b[2] - a[2]) * (b[2] - a[2]));
            c += (double)d * (double)(s->radius[q - 1] + s->radius[q]);
        }
    }
    return c;
}

int main(void)
{
    enum { N = 33000, FACE = 200, K = 12 };
    hr_strands s = {0};
    s.nstrands = N + FACE;
    s.npoints = (long)s.nstrands * K;
    s.count = malloc(sizeof(int) * (size_t)s.nstrands);
    s.first = malloc(sizeof(long) * (size_t)s.nstrands);
    s.label = malloc((size_t)s.nstrands);
    s.melanin = malloc(sizeof(float) * 2 * (size_t)s.nstrands);
    s.xyz = malloc(sizeof(float) * 3 * (size_t)s.npoints);
    s.radius = malloc(sizeof(float) * (size_t)s.npoints);
    REQUIRE(s.count && s.first && s.label && s.melanin && s.xyz && s.radius, "out of memory");
    for (int i = 0; i < s.nstrands; i++) {
        s.count[i] = K;
        s.first[i] = (long)i * K;
        s.label[i] = i < N ? SP_LABEL_HAIR : SP_LABEL_EYELASHES;
        s.melanin[2 * i] = 1.f;
        s.melanin[2 * i + 1] = 0.2f;
        float ang = 6.2832f * (float)i / (float)s.nstrands;
        for (int j = 0; j < K; j++) {
            long q = (long)i * K + j;
            s.xyz[3 * q] = 0.1f * cosf(ang);
            s.xyz[3 * q + 1] = 0.1f - 0.03f * (float)j;
            s.xyz[3 * q + 2] = 0.1f * sinf(ang);
            s.radius[q] = 40e-6f * (1.f - 0.05f * (float)j);
        }
    }
    sp_err err;
    hr_strands d;
    REQUIRE(sc_hair_lod(&s, 140.f, 7, &d, &err) == 0, "%s", err.msg);
    long n0, n1;
    double c0 = coverage(&s, &n0), c1 = coverage(&d, &n1);
    float maxw = 0.f;
    for (int i = 0; i < d.nstrands; i++)
        for (int j = 0; j < d.count[i]; j++) {
            long q = d.first[i] + j;
            maxw = fmaxf(maxw, d.radius[q] / (40e-6f * (1.f - 0.05f * (float)j)));
        }
    long nface = (long)d.nstrands - n1;
    printf("LOD at a 140 px face: %ld -> %ld scalp strands, widest x%.2f, coverage %+.2f %%, face hair %ld\n", n0, n1,
           (double)maxw, 100.0 * (c1 / c0 - 1.0), nface);
    CHECK((float)n1 >= 0.97f * (float)N / SC_HAIR_LOD_MAX_WIDEN, "kept %ld of %d scalp strands", n1, N);
    CHECK(maxw <= SC_HAIR_LOD_MAX_WIDEN * 1.0001f, "a strand widened x%g", (double)maxw);
    CHECK(fabs(c1 / c0 - 1.0) < 0.03, "coverage changed by %g %%", 100.0 * (c1 / c0 - 1.0));
    CHECK(nface == FACE && maxw >= 1.5f, "face hair %ld (want %d), widest x%g", nface, FACE, (double)maxw);
    hr_strands_free(&d);
    hr_strands_free(&s);
    return sp_test_result();
}
