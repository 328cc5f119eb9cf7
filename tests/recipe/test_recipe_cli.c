/* test_recipe_cli: `sphear-gen check` as a user runs it (the real binary, $SPHEAR_BIN).
 *
 * Shipped recipes exit 0 and print a resolved recipe that is itself valid and checks again;
 * recipes with a typo'd key, a wrong type, an out-of-range value or an impossible distribution
 * exit 3 with "file:line:col: key.path: ..." on stderr; a bad --set exits 3 naming "--set";
 * bad usage exits 2; `check --doc` lists every schema key and docs/recipes.md carries it.
 * `--set=k=v` is `--set k=v`, any number of --set are taken (a run parses them with the same
 * code: tests/gen/test_cli_input.c), a recipe with several mistakes gets them all on stderr,
 * and `check --help` prints its usage and exits 0.
 * (Each start of the binary costs ~0.5 s of dynamic linking, so the finer cases of each
 * mistake are tested through the API in test_recipe.c.) */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "recipe.h"
#include "sp_test.h"

static const char *bin;

/* Runs "bin check args" with stdout to out_path and stderr to err_path; returns exit code. */
static int run(const char *args, const char *out_path, const char *err_path)
{
    static char cmd[20000];
    int w = snprintf(cmd, sizeof cmd, "'%s' check %s >'%s' 2>'%s'", bin, args, out_path, err_path);
    REQUIRE(w > 0 && (size_t)w < sizeof cmd, "command line too long for the test's buffer");
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return calloc(1, 1);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = calloc((size_t)n + 1, 1);
    if (fread(b, 1, (size_t)n, f) != (size_t)n) b[0] = 0;
    fclose(f);
    return b;
}

static char tmpd[] = "/tmp/rcp_cli_XXXXXX";
static char outp[256], errp[256];

static void bad_file(const char *name, const char *text, const char *want_pos, const char *also)
{
    char path[256], args[600];
    snprintf(path, sizeof path, "%s/%s", tmpd, name);
    FILE *f = fopen(path, "w");
    REQUIRE(f, "%s", path);
    fputs(text, f);
    fclose(f);
    snprintf(args, sizeof args, "'%s'", path);
    int rc = run(args, outp, errp);
    char *e = slurp(errp);
    char want[512];
    snprintf(want, sizeof want, "%s:%s", path, want_pos);
    CHECK(rc == 3, "%s: exit %d, want 3 (stderr: %s)", name, rc, e);
    CHECK(!strncmp(e, want, strlen(want)), "%s: stderr '%s' does not start with '%s'", name, e, want);
    CHECK(strstr(e, also), "%s: stderr '%s' lacks '%s'", name, e, also);
    printf("%-22s exit %d: %s", name, rc, e);
    free(e);
}

int main(void)
{
    bin = sp_test_env("SPHEAR_BIN", "./sphear-gen");
    const char *src = sp_test_env("SPHEAR_SOURCE_DIR", ".");
    REQUIRE(mkdtemp(tmpd), "mkdtemp");
    snprintf(outp, sizeof outp, "%s/out", tmpd);
    snprintf(errp, sizeof errp, "%s/err", tmpd);

    const char *shipped[] = {"quickstart.toml", "landmarks.toml", "dense.toml"};
    for (int i = 0; i < 3; i++) {
        char args[2048], res[300];
        snprintf(args, sizeof args, "'%s/recipes/%s'", src, shipped[i]);
        int rc = run(args, outp, errp);
        char *e = slurp(errp);
        CHECK(rc == 0, "check %s: exit %d: %s", shipped[i], rc, e);
        free(e);
        /* the printed resolved recipe loads equal to the original */
        snprintf(res, sizeof res, "%s/resolved.toml", tmpd);
        rename(outp, res);
        rcp_recipe *a, *b;
        sp_err err;
        char orig[2048];
        snprintf(orig, sizeof orig, "%s/recipes/%s", src, shipped[i]);
        if (rcp_load(orig, NULL, 0, &a, &err) == 0) {
            if (rcp_load(res, NULL, 0, &b, &err) == 0) {
                CHECK(rcp_equal(a, b), "%s: printed resolved recipe differs", shipped[i]);
                rcp_free(b);
            } else CHECK(0, "%s", err.msg);
            rcp_free(a);
        } else CHECK(0, "%s", err.msg);
        printf("%-22s exit 0, printed recipe loads back equal\n", shipped[i]);
    }

    bad_file("typo.toml", "[camera]\nfov_dge = 30\n", "2:1: camera.fov_dge:", "did you mean 'camera.fov_deg'?");
    bad_file("type.toml", "[image]\nwidth = \"256\"\n", "2:9: image.width:", "expected an integer, found string");
    bad_file("range.toml", "[image]\nheight = 8\n", "2:10: image.height:", "outside the valid range [16, 4096]");
    bad_file("dist.toml", "[head]\nyaw_deg = { uniform = [40, -40] }\n", "2:23: head.yaw_deg:", "a <= b");
    bad_file("syntax.toml", "[image]\nwidth = 25 6\n", "2:12:", "expected a newline");

    char args[2048];
    snprintf(args, sizeof args, "'%s/recipes/quickstart.toml' --set image.width=9999", src);
    int rc = run(args, outp, errp);
    char *e = slurp(errp);
    CHECK(rc == 3 && !strncmp(e, "--set image.width:", 18), "bad --set: exit %d: %s", rc, e);
    printf("%-22s exit %d: %s", "--set image.width=9999", rc, e);
    free(e);

    snprintf(args, sizeof args, "'%s/recipes/quickstart.toml' --set image.width=512 --set hair.style=afro", src);
    rc = run(args, outp, errp);
    e = slurp(outp);
    CHECK(rc == 0 && strstr(e, "\nwidth = 512\n") && strstr(e, "\nstyle = \"afro\"\n"), "good --set: exit %d", rc);
    free(e);

    /* --set=k=v is --set k=v */
    snprintf(args, sizeof args, "'%s/recipes/quickstart.toml' --set=image.width=9999", src);
    rc = run(args, outp, errp);
    e = slurp(errp);
    CHECK(rc == 3 && !strncmp(e, "--set image.width:", 18), "bad --set=: exit %d: %s", rc, e);
    free(e);
    /* 300 overrides (more than the 256 a run used to take), the last one winning */
    {
        size_t o = (size_t)snprintf(args, sizeof args, "'%s/recipes/quickstart.toml'", src);
        static char many[16384];
        memcpy(many, args, o + 1);
        for (int i = 0; i < 300; i++)
            o += (size_t)snprintf(many + o, sizeof many - o, i % 2 ? " --set image.width=%d" : " --set=image.width=%d", 16 + i);
        snprintf(many + o, sizeof many - o, " --set=image.height=128");
        rc = run(many, outp, errp);
        e = slurp(outp);
        char *ee = slurp(errp);
        CHECK(rc == 0 && strstr(e, "\nwidth = 315\n") && strstr(e, "\nheight = 128\n"), "300 --set: exit %d: %s", rc, ee);
        printf("%-22s exit %d\n", "301 --set", rc);
        free(e);
        free(ee);
    }

    /* every mistake, each on its own line with its position */
    {
        char path[256];
        snprintf(path, sizeof path, "%s/two.toml", tmpd);
        FILE *f = fopen(path, "w");
        REQUIRE(f, "%s", path);
        fputs("[image]\nwidth = 8\n[camera]\nfov_dge = 30\n", f);
        fclose(f);
        snprintf(args, sizeof args, "'%s' --set image.spp=0", path);
        rc = run(args, outp, errp);
        e = slurp(errp);
        char l1[400], l2[400];
        snprintf(l1, sizeof l1, "%s:2:9: image.width: 8 is outside the valid range", path);
        snprintf(l2, sizeof l2, "\n%s:4:1: camera.fov_dge: unknown key", path);
        CHECK(rc == 3 && !strncmp(e, l1, strlen(l1)) && strstr(e, l2) && strstr(e, "\n--set image.spp: 0 is outside"),
              "three mistakes: exit %d: %s", rc, e);
        printf("%-22s exit %d:\n%s", "three mistakes", rc, e);
        free(e);
    }

    CHECK(run("--help", outp, errp) == 0, "check --help: exit 0");
    e = slurp(outp);
    CHECK(!strncmp(e, "usage: sphear-gen check", 23), "check --help prints the usage: %s", e);
    free(e);
    CHECK(run("-n 3 x.toml", outp, errp) == 2, "a run option is not a check option: exit 2");

    CHECK(run("", outp, errp) == 2, "no recipe: exit 2");
    CHECK(run("--bogus x.toml", outp, errp) == 2, "unknown option: exit 2");
    CHECK(run("/nonexistent/x.toml", outp, errp) == 3, "missing file: exit 3");

    CHECK(run("--doc", outp, errp) == 0, "--doc");
    char *gen = slurp(outp);
    for (int i = 0; i < rcp_schema_len; i++) {
        char pat[128];
        snprintf(pat, sizeof pat, "`%s`", rcp_schema[i].path);
        CHECK(strstr(gen, pat), "--doc lacks %s", rcp_schema[i].path);
    }
    /* docs/recipes.md carries the generated reference verbatim, so it cannot drift from the
     * schema (defaults, ranges, docs) */
    char docp[2048];
    snprintf(docp, sizeof docp, "%s/docs/recipes.md", src);
    e = slurp(docp);
    CHECK(gen[0] && strstr(e, gen),
          "docs/recipes.md is out of date with gen/recipe/recipe_schema.c: replace the text between the "
          "GENERATED markers by the output of `sphear-gen check --doc`");
    free(e);
    free(gen);

    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpd);
    CHECK(system(cmd) == 0, "cleanup");
    return sp_test_result();
}
