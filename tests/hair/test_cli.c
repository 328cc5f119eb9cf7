/* test_cli: the `sphear-gen hair` command on real files: list styles, export a named style as
 * a style file and as evaluated .hair strands, import the .hair back into a texture, load both
 * textures and compare them where both grow hair; bad input gives the input exit code. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "hr_io.h"
#include "sp_test.h"

/* An environment variable ctest sets; the test is skipped (exit 77) without it. */
static const char *need_env(const char *name)
{
    const char *v = getenv(name);
    if (!v || !*v) {
        printf("SKIP: $%s not set (ctest sets it; see tests/CMakeLists.txt)\n", name);
        exit(77);
    }
    return v;
}

static int run(const char *args)
{
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "%s hair %s > hair_cli.log 2>&1", need_env("SPHEAR_BIN"), args);
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

int main(void)
{
    CHECK(run("styles") == 0, "hair styles failed");
    REQUIRE(run("export --style shoulder -o hair_cli.sph") == 0, "export .sph failed");
    REQUIRE(run("export --style shoulder --strands 6000 -o hair_cli.hair") == 0, "export .hair failed");
    REQUIRE(run("import hair_cli.hair -o hair_cli_back.sph") == 0, "import failed");
    sp_err err;
    hr_style a, b;
    REQUIRE(hr_style_load("hair_cli.sph", &a, &err) == 0, "%s", err.msg);
    REQUIRE(hr_style_load("hair_cli_back.sph", &b, &err) == 0, "%s", err.msg);
    CHECK(a.res == 256 && b.res == 256, "resolutions %d %d", a.res, b.res);
    /* compare the strands the two textures describe, texel by texel where both grow hair:
     * evaluated at 100 points, mean point distance */
    float w[100 * HR_NB], pa[300], pb[300];
    hr_eval_matrix(100, w);
    double sum = 0;
    long n = 0;
    for (long t = 0; t < 256L * 256; t += 7) {
        if (a.density[t] < 0.9f || b.density[t] < 0.9f) continue;
        hr_strand_eval_tbn(a.coef + t * HR_NCOEF, 100, w, pa);
        hr_strand_eval_tbn(b.coef + t * HR_NCOEF, 100, w, pb);
        for (int j = 0; j < 100; j++)
            sum += sqrt((pa[j * 3] - pb[j * 3]) * (pa[j * 3] - pb[j * 3]) + (pa[j * 3 + 1] - pb[j * 3 + 1]) * (pa[j * 3 + 1] - pb[j * 3 + 1]) +
                        (pa[j * 3 + 2] - pb[j * 3 + 2]) * (pa[j * 3 + 2] - pb[j * 3 + 2]));
        n += 100;
    }
    double mean_mm = n ? sum / (double)n * 1000 : 1e9;
    printf("export -> .hair (6000 strands, 32 points) -> import: %ld texels compared, mean strand distance %.2f mm\n",
           n / 100, mean_mm);
    CHECK(n > 100 * 1000, "too few texels compared (%ld)", n / 100);
    /* the .hair strands carry clumping, frizz and 32-point sampling; the texture is smooth */
    CHECK(mean_mm < 8.0, "re-imported style differs by %.2f mm", mean_mm);
    hr_style_free(&a);
    hr_style_free(&b);
    CHECK(run("import no-such-file.hair -o x.sph") == 3, "missing input must give exit code 3");
    CHECK(run("render --style no_such_style -o x.png") != 0, "unknown style accepted");
    CHECK(run("frobnicate") == 2, "unknown subcommand must be a usage error");
    remove("hair_cli.sph");
    remove("hair_cli.hair");
    remove("hair_cli_back.sph");
    remove("hair_cli.log");
    return sp_test_result();
}
