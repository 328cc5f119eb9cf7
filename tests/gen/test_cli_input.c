/* test_cli_input: the command line and the input files are checked before any work.
 *
 * Runs the real binary ($SPHEAR_BIN) the way a user does and proves, for each fault found by
 * the fault probe:
 *  - -n and --seed are held to the ranges of dataset.count and dataset.seed (exit 2, in the
 *    recipe's words), -n 0 is refused ("nothing to render") and leaves a finished dataset's
 *    manifest as it was; --threads to 1..256, the render pool's limit (RT_MAX_THREADS), where it
 *    used to accept 1024 and the pool silently used 256;
 *  - --only outside the run's samples (from -n or the recipe), outside --shard, or with the
 *    webdataset layout exits 2 naming the range, before the output folder is made;
 *  - a run takes --set=k=v and any number of --set, like check (test_recipe_cli.c);
 *  - dataset.name cannot take a run outside out/ (exit 3 naming --set);
 *  - --help prints no literal "%%", `preview --help` and `RECIPE --help` print their usage;
 *  - `check` decodes every HDRI lighting.hdri can draw: a truncated copy of a Blender studio
 *    world (by path, and by name through lighting.search_path) and a missing one exit 3
 *    naming the file; the intact copy passes; `preview` refuses the truncated one the same way;
 *  - pl_check_inputs itself: the default recipe's eight Blender worlds pass; NaN, infinite,
 *    clearly negative values, one channel and a truncated file are errors of kind input
 *    naming the file and the pixel; slight negative ringing passes.
 *  - a model file that is missing (named by --model or $SPHEAR_MODEL), a folder, empty or
 *    corrupt exits 3 (bad input) from a run, preview and model export, naming the file (and
 *    where its name came from), before any output is made; --help documents exactly the exit
 *    codes 0..3 (there is no feature a build can lack, so no code 4);
 * None of this needs the model: every refusal happens before the model is loaded. Runs that
 * must be refused name a model file that does not exist (NOMODEL), so a binary that fails to
 * refuse them stops at the model instead of rendering (the test then fails on the exit code). */
#define _XOPEN_SOURCE 700 /* realpath, mkdtemp */
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "sp_paths.h"
#include <sys/wait.h>

#include "img.h"
#include "pipeline_inputs.h"
#include "recipe.h"
#include "sp_test.h"

#define NOMODEL "--model /nonexistent/sphear-head.safetensors"

static const char *bin, *src;
static char tmpl[] = "/tmp/cli_input_XXXXXX", tmpd[1024];
static char outp[PATH_MAX], errp[PATH_MAX], quick[PATH_MAX + 64];
static char *out_text, *err_text; /* of the last run */

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return calloc(1, 1);
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = calloc((size_t)n + 1, 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) b[0] = 0;
    fclose(f);
    return b;
}

/* Runs "bin ARGS" (from folder cwd if non-NULL); keeps stdout and stderr; returns the exit code. */
static int run_in(const char *cwd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static int run_in(const char *cwd, const char *fmt, ...)
{
    static char args[20000], cmd[21000];
    va_list ap;
    va_start(ap, fmt);
    int w = vsnprintf(args, sizeof args, fmt, ap);
    va_end(ap);
    REQUIRE(w > 0 && (size_t)w < sizeof args, "arguments too long for the test's buffer");
    w = snprintf(cmd, sizeof cmd, "%s%s%s'%s' %s >'%s' 2>'%s'", cwd ? "cd '" : "", cwd ? cwd : "", cwd ? "' && " : "",
                 bin, args, outp, errp);
    REQUIRE(w > 0 && (size_t)w < sizeof cmd, "command too long");
    int st = system(cmd);
    free(out_text);
    free(err_text);
    out_text = slurp(outp);
    err_text = slurp(errp);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}
#define run(...) run_in(NULL, __VA_ARGS__)

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    REQUIRE(f, "cannot write %s", path);
    fputs(text, f);
    fclose(f);
}

/* Copies the first keep bytes of from (all of it if keep == 0) to to; returns the size of from. */
static long copy_prefix(const char *from, const char *to, long keep)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    REQUIRE(a && b, "copy %s -> %s", from, to);
    fseek(a, 0, SEEK_END);
    long n = ftell(a);
    fseek(a, 0, SEEK_SET);
    if (keep <= 0 || keep > n) keep = n;
    char *buf = malloc((size_t)n);
    REQUIRE(buf && fread(buf, 1, (size_t)n, a) == (size_t)n, "read %s", from);
    REQUIRE(fwrite(buf, 1, (size_t)keep, b) == (size_t)keep, "write %s", to);
    free(buf);
    fclose(a);
    fclose(b);
    return n;
}

/* Expects exit code want and stderr containing each of the NULL-terminated strings. */
static void expect(const char *what, int rc, int want, ...)
{
    va_list ap;
    va_start(ap, want);
    CHECK(rc == want, "%s: exit %d, want %d (stderr: %s)", what, rc, want, err_text);
    for (const char *s = va_arg(ap, const char *); s; s = va_arg(ap, const char *))
        CHECK(strstr(err_text, s), "%s: stderr lacks '%s': %s", what, s, err_text);
    va_end(ap);
    printf("%-36s exit %d: %s%s", what, rc, err_text, err_text[0] && err_text[strlen(err_text) - 1] == '\n' ? "" : "\n");
}

static void cli_numbers(void)
{
    char dir[PATH_MAX + 32];
    snprintf(dir, sizeof dir, "%s/n0", tmpd);
    expect("-n 0", run("'%s' -n 0 -o '%s'", quick, dir), 2,
           "-n: dataset.count: 0 is outside the valid range [1, 1000000000]", "nothing to render", NULL);
    CHECK(!exists(dir), "-n 0 made the output folder %s", dir);
    expect("-n 1000000001", run("'%s' -n 1000000001 -o '%s' " NOMODEL, quick, dir), 2,
           "dataset.count: 1000000001 is outside the valid range [1, 1000000000]", NULL);
    expect("-n -3", run("'%s' -n -3 -o '%s' " NOMODEL, quick, dir), 2, "dataset.count: -3 is outside", NULL);
    expect("-n abc", run("'%s' -n abc -o '%s' " NOMODEL, quick, dir), 2, "-n expects an integer", NULL);
    expect("--seed 1000000000000001", run("'%s' --seed 1000000000000001 -o '%s' " NOMODEL, quick, dir), 2,
           "--seed: dataset.seed: 1000000000000001 is outside the valid range [0, 1000000000000000]", NULL);
    expect("--seed=-1", run("'%s' --seed=-1 -o '%s' " NOMODEL, quick, dir), 2, "dataset.seed: -1 is outside", NULL);
    CHECK(!exists(dir), "a refused command line made the output folder");

    /* a finished dataset: -n 0 used to rewrite its manifest empty */
    char done[PATH_MAX + 32], man[PATH_MAX + 64];
    snprintf(done, sizeof done, "%s/done", tmpd);
    snprintf(man, sizeof man, "%s/manifest.jsonl", done);
    REQUIRE(mkdir(done, 0777) == 0, "mkdir %s", done);
    const char *lines = "{\"id\": \"000000\"}\n{\"id\": \"000001\"}\n";
    write_file(man, lines);
    expect("-n 0 on a finished dataset", run("'%s' -n 0 -o '%s'", quick, done), 2, "nothing to render", NULL);
    char *after = slurp(man);
    CHECK(!strcmp(after, lines), "-n 0 changed the manifest of a finished dataset to '%s'", after);
    free(after);
    /* --threads: at most the render pool's limit (256, RT_MAX_THREADS), never silently capped */
    expect("--threads 257", run("'%s' --threads 257 -o '%s' " NOMODEL, quick, dir), 2,
           "--threads 257: expected 1..256", NULL);
    expect("--threads 1024", run("'%s' --threads=1024 -o '%s' " NOMODEL, quick, dir), 2, "expected 1..256", NULL);
    expect("--threads 0", run("'%s' --threads 0 -o '%s' " NOMODEL, quick, dir), 2, "expected 1..256", NULL);
    expect("preview --threads 300", run("preview '%s' --threads 300 -o '%s/p.png' " NOMODEL, quick, tmpd), 2,
           "--threads 300: expected 1..256", NULL);
    /* the limit itself is accepted: the run goes on to the (missing) model */
    expect("--threads 256", run("'%s' --threads 256 -o '%s' " NOMODEL, quick, dir), 3, "model file not found", NULL);
    CHECK(!exists(dir), "a refused command line made the output folder");
    /* preview: the same ranges */
    expect("preview -n 0", run("preview '%s' -n 0 -o '%s/p.png' " NOMODEL, quick, tmpd), 2, "dataset.count: 0 is outside", NULL);
    expect("preview --seed -5", run("preview '%s' --seed -5 -o '%s/p.png' " NOMODEL, quick, tmpd), 2, "dataset.seed: -5", NULL);
}

static void cli_only(void)
{
    char dir[PATH_MAX + 32];
    snprintf(dir, sizeof dir, "%s/only", tmpd);
    expect("--only 2 -n 2", run("'%s' -n 2 --only 2 -o '%s' " NOMODEL, quick, dir), 2, "--only 2", "0..1", "-n 2", NULL);
    expect("--only 8 (dataset.count 8)", run("'%s' --only 8 -o '%s' " NOMODEL, quick, dir), 2, "0..7", "dataset.count 8", NULL);
    expect("--only=5 --set dataset.count=3", run("'%s' --only=5 --set dataset.count=3 -o '%s' " NOMODEL, quick, dir), 2, "0..2",
           NULL);
    expect("--only 1 --shard 0/2", run("'%s' -n 4 --only 1 --shard 0/2 -o '%s' " NOMODEL, quick, dir), 2, "not in --shard 0/2",
           NULL);
    expect("--only with webdataset", run("'%s' --only 0 --set dataset.layout=webdataset -o '%s' " NOMODEL, quick, dir), 2,
           "dataset.layout=files", NULL);
    expect("--only -1", run("'%s' --only -1 -o '%s' " NOMODEL, quick, dir), 2, "--only -1", NULL);
    CHECK(!exists(dir), "a refused --only made the output folder");
}

static void cli_sets_and_names(void)
{
    char dir[PATH_MAX + 32];
    snprintf(dir, sizeof dir, "%s/sets", tmpd);
    expect("run --set=image.width=9999", run("'%s' --set=image.width=9999 -o '%s' " NOMODEL, quick, dir), 3,
           "--set image.width: 9999 is outside the valid range [16, 4096]", NULL);
    /* 300 overrides, then a bad one: the run reads all of them (it used to stop at 256) */
    static char many[16384];
    size_t o = 0;
    for (int i = 0; i < 300; i++) o += (size_t)snprintf(many + o, sizeof many - o, "--set image.width=64 ");
    expect("run with 301 --set", run("'%s' %s--set=image.width=3 -o '%s' " NOMODEL, quick, many, dir), 3,
           "--set image.width: 3 is outside", NULL);
    expect("run --doc", run("'%s' --doc", quick), 2, "unknown option '--doc'", NULL);
    CHECK(!exists(dir), "a refused recipe made the output folder");

    /* dataset.name must not climb out of out/: run from a scratch folder two levels deep */
    char deep[PATH_MAX + 32], esc[PATH_MAX + 32];
    snprintf(deep, sizeof deep, "%s/a", tmpd);
    REQUIRE(mkdir(deep, 0777) == 0, "mkdir");
    snprintf(deep, sizeof deep, "%s/a/b", tmpd);
    REQUIRE(mkdir(deep, 0777) == 0, "mkdir");
    snprintf(esc, sizeof esc, "%s/a/esc", tmpd);
    expect("--set dataset.name=../../esc", run_in(deep, "'%s' -n 1 --set image.spp=1 --set dataset.name=../../esc", quick), 3,
           "--set dataset.name:", "not a plain folder name", NULL);
    char recipe[PATH_MAX + 32];
    snprintf(recipe, sizeof recipe, "%s/esc.toml", tmpd);
    write_file(recipe, "[dataset]\ncount = 1\nname = \"../../esc\"\n[image]\nspp = 1\n");
    expect("dataset.name = \"../../esc\"", run_in(deep, "'%s'", recipe), 3, "esc.toml:3:8: dataset.name:", NULL);
    CHECK(!exists(esc), "a run wrote %s, outside out/", esc);
}

static void cli_help(void)
{
    CHECK(run("--help") == 0, "--help: exit 0");
    CHECK(!strstr(out_text, "%%"), "--help prints a literal %%%%");
    CHECK(strstr(out_text, "i % N == K"), "--help lacks the --shard rule: %s", out_text);
    CHECK(run("preview --help") == 0 && !strncmp(out_text, "usage: sphear-gen preview", 25),
          "preview --help: exit 0 and its usage (stdout: %s, stderr: %s)", out_text, err_text);
    CHECK(run("'%s' --help", quick) == 0 && !strncmp(out_text, "usage: sphear-gen RECIPE", 24), "RECIPE --help");
    expect("preview --only", run("preview '%s' --only 3 " NOMODEL, quick), 2, "sphear-gen preview: unknown option '--only'", NULL);
    printf("--help, preview --help, RECIPE --help: exit 0 with their usage\n");
}

/* ---- input files -------------------------------------------------------------------------- */

static const char *world = SP_BLENDER_HDRI_DIR;

static void check_hdris(void)
{
    char city[PATH_MAX], trunc[PATH_MAX + 32], good[PATH_MAX + 32], worlds[PATH_MAX + 32], wcity[PATH_MAX + 64];
    snprintf(city, sizeof city, "%s/city.exr", world);
    REQUIRE(exists(city), "%s is missing: install the blender-data package (the recipes' HDRIs)", city);
    snprintf(trunc, sizeof trunc, "%s/trunc.exr", tmpd);
    snprintf(good, sizeof good, "%s/good.exr", tmpd);
    long n = copy_prefix(city, trunc, 0);
    copy_prefix(city, trunc, n / 2);
    copy_prefix(city, good, 0);

    char recipe[PATH_MAX + 32];
    snprintf(recipe, sizeof recipe, "%s/hdri_path.toml", tmpd);
    write_file(recipe, "[lighting]\nhdri = { choice = [\"good.exr\", \"trunc.exr\"] }\n");
    expect("check, truncated HDRI by path", run("check '%s'", recipe), 3, "lighting.hdri", trunc, NULL);
    CHECK(!strstr(err_text, "good.exr"), "blames the intact file: %s", err_text);

    expect("preview, truncated HDRI", run("preview '%s' -n 1 -o '%s/p.png' " NOMODEL, recipe, tmpd), 3, "lighting.hdri",
           trunc, NULL);

    snprintf(worlds, sizeof worlds, "%s/worlds", tmpd);
    REQUIRE(mkdir(worlds, 0777) == 0, "mkdir");
    snprintf(wcity, sizeof wcity, "%s/city.exr", worlds);
    copy_prefix(city, wcity, n - 1000);
    snprintf(recipe, sizeof recipe, "%s/hdri_name.toml", tmpd);
    char text[PATH_MAX * 2];
    snprintf(text, sizeof text, "[lighting]\nhdri = \"city\"\nsearch_path = [\"%s\", \"%s\"]\n", worlds, world);
    write_file(recipe, text);
    expect("check, truncated HDRI by name", run("check '%s'", recipe), 3, "lighting.hdri", wcity, NULL);

    snprintf(text, sizeof text, "[lighting]\nhdri = { choice = [\"night\", \"good.exr\"] }\nsearch_path = [\"%s\"]\n", worlds);
    write_file(recipe, text);
    expect("check, HDRI name not in search_path", run("check '%s'", recipe), 3, "no night.exr", worlds, NULL);

    snprintf(recipe, sizeof recipe, "%s/hdri_good.toml", tmpd);
    write_file(recipe, "[lighting]\nhdri = \"good.exr\"\n");
    CHECK(run("check '%s'", recipe) == 0 && strstr(out_text, "good.exr"), "intact copy: %s", err_text);
    CHECK(run("check '%s/recipes/quickstart.toml'", src) == 0, "quickstart (the Blender worlds): %s", err_text);
    printf("%-36s exit 0\n", "check, intact HDRI and the shipped worlds");
}

/* Writes a w x h float EXR with c channels, every value v except value bad at index bad_i. */
static void exr(const char *path, int w, int h, int c, float v, size_t bad_i, float bad)
{
    size_t n = (size_t)w * (size_t)h * (size_t)c;
    float *d = malloc(n * sizeof *d);
    REQUIRE(d, "malloc");
    for (size_t i = 0; i < n; i++) d[i] = i == bad_i ? bad : v;
    sp_err err;
    REQUIRE(img_write_float(path, w, h, c, d, 0, &err) == 0, "%s", err.msg);
    free(d);
}

/* pl_check_inputs on a recipe whose only HDRI is path: returns its result, err filled. */
static int check_one(const char *path, sp_err *err)
{
    char set[PATH_MAX + 32];
    REQUIRE(strlen(path) + 20 < sizeof set, "path too long: %s", path);
    memcpy(set, "lighting.hdri=\"", 15);
    memcpy(set + 15, path, strlen(path));
    set[15 + strlen(path)] = '"';
    set[16 + strlen(path)] = '\0';
    const char *sets[] = {set};
    rcp_recipe *r;
    REQUIRE(rcp_load_string("", 0, "t.toml", NULL, sets, 1, &r, err) == 0, "%s", err->msg);
    int rc = pl_check_inputs(r, err);
    rcp_free(r);
    return rc;
}

static void api_check_inputs(void)
{
    sp_err err;
    rcp_recipe *d;
    REQUIRE(rcp_defaults(&d, &err) == 0, "%s", err.msg);
    CHECK(pl_check_inputs(d, &err) == 0, "the default recipe's Blender worlds: %s", err.msg);
    rcp_free(d);

    struct {
        const char *name;
        int c;
        size_t bad_i;
        float bad;
        const char *want; /* NULL: accepted */
    } cases[] = {
        {"nan.exr", 3, 5, NAN, "pixel (1, 0) channel 2 is NaN"},
        {"inf.exr", 3, 9, INFINITY, "pixel (3, 0) channel 0 is +inf"},
        {"neg.exr", 3, 14, -1.0f, "pixel (0, 1) channel 2 is -1, below"},
        {"ring.exr", 3, 14, -0.001f, NULL}, /* ringing of a filtered map: 0.1% of the mean */
        {"ok.exr", 4, 0, 2.0f, NULL},       /* RGBA is 3+ channels */
        {"grey.exr", 1, 0, 1.0f, "1 channel, expected RGB"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char path[PATH_MAX + 32];
        snprintf(path, sizeof path, "%s/%s", tmpd, cases[i].name);
        exr(path, 4, 2, cases[i].c, 1.0f, cases[i].bad_i, cases[i].bad);
        int rc = check_one(path, &err);
        if (!cases[i].want) {
            CHECK(rc == 0, "%s refused: %s", cases[i].name, err.msg);
            printf("pl_check_inputs %-20s accepted\n", cases[i].name);
            continue;
        }
        CHECK(rc == -1 && err.kind == SP_ERR_INPUT, "%s: rc %d kind %d", cases[i].name, rc, (int)err.kind);
        CHECK(rc == -1 && strstr(err.msg, path) && strstr(err.msg, cases[i].want), "%s: '%s' lacks the path or '%s'",
              cases[i].name, err.msg, cases[i].want);
        printf("pl_check_inputs %-20s %s\n", cases[i].name, err.msg);
    }
    char trunc[PATH_MAX + 32];
    snprintf(trunc, sizeof trunc, "%s/trunc.exr", tmpd);
    int rc = check_one(trunc, &err);
    CHECK(rc == -1 && err.kind == SP_ERR_INPUT && strstr(err.msg, trunc), "truncated: rc %d: %s", rc, err.msg);
    printf("pl_check_inputs %-20s %s\n", "trunc.exr", err.msg);
}

/* Bad model files: exit 3 naming the file, from every command that loads the model. */
static void cli_model_files(void)
{
    char missing[PATH_MAX + 32], folder[PATH_MAX + 32], empty[PATH_MAX + 32], corrupt[PATH_MAX + 32];
    char dir[PATH_MAX + 32];
    snprintf(missing, sizeof missing, "%s/missing.safetensors", tmpd);
    snprintf(folder, sizeof folder, "%s/folder.safetensors", tmpd);
    snprintf(empty, sizeof empty, "%s/empty.safetensors", tmpd);
    snprintf(corrupt, sizeof corrupt, "%s/corrupt.safetensors", tmpd);
    snprintf(dir, sizeof dir, "%s/model_out", tmpd);
    REQUIRE(mkdir(folder, 0777) == 0, "mkdir %s", folder);
    write_file(empty, "");
    /* an 8-byte header length far beyond the file, then bytes that are not JSON */
    write_file(corrupt, "zzzzzzzzthis is not json");
    const struct { const char *name, *path, *want; } cases[] = {
        {"missing", missing, "not found"}, {"folder", folder, "folder"},
        {"empty", empty, "truncated"}, {"corrupt", corrupt, "corrupt"}};
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char what[128];
        snprintf(what, sizeof what, "run, %s model", cases[i].name);
        expect(what, run("'%s' -n 1 -o '%s' --model '%s'", quick, dir, cases[i].path), 3, cases[i].path,
               cases[i].want, NULL);
        CHECK(!exists(dir), "%s: the output folder was made", what);
        snprintf(what, sizeof what, "preview, %s model", cases[i].name);
        expect(what, run("preview '%s' -n 1 -o '%s/p.png' --model '%s'", quick, tmpd, cases[i].path), 3,
               cases[i].path, cases[i].want, NULL);
        snprintf(what, sizeof what, "model export, %s model", cases[i].name);
        expect(what, run("model export -o '%s' --model '%s'", dir, cases[i].path), 3, cases[i].path, NULL);
    }
    /* the name from $SPHEAR_MODEL: the message says where it came from */
    char cmdline[PATH_MAX * 6];
    snprintf(cmdline, sizeof cmdline, "SPHEAR_MODEL='%s' '%s' '%s' -n 1 -o '%s' 2>'%s'", missing, bin, quick, dir, errp);
    int st = system(cmdline);
    free(err_text);
    err_text = slurp(errp);
    expect("run, $SPHEAR_MODEL names a missing file", WIFEXITED(st) ? WEXITSTATUS(st) : -1, 3, missing,
           "$SPHEAR_MODEL", NULL);
    CHECK(!exists(dir), "a run with a missing model made the output folder");

    /* the documented exit codes are the ones the code has */
    expect("--help", run("--help"), 0, NULL);
    CHECK(strstr(out_text, "Exit codes: 0 ok, 1 runtime failure, 2 bad command line, 3 bad input") &&
              !strstr(out_text, "4 feature"),
          "--help documents another set of exit codes: %s", out_text);
}

int main(void)
{
    bin = sp_test_need_env("SPHEAR_BIN");
    src = sp_test_need_env("SPHEAR_SOURCE_DIR");
    REQUIRE(mkdtemp(tmpl), "mkdtemp");
    char real[PATH_MAX];
    REQUIRE(realpath(tmpl, real) && strlen(real) < 1000, "realpath"); /* paths in messages are resolved ones */
    memcpy(tmpd, real, strlen(real) + 1);
    snprintf(outp, sizeof outp, "%s/stdout", tmpd);
    snprintf(errp, sizeof errp, "%s/stderr", tmpd);
    snprintf(quick, sizeof quick, "%s/recipes/quickstart.toml", src);

    cli_numbers();
    cli_only();
    cli_sets_and_names();
    cli_help();
    check_hdris();
    api_check_inputs();
    cli_model_files();

    free(out_text);
    free(err_text);
    char cmd[PATH_MAX + 16];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpd);
    CHECK(system(cmd) == 0, "cleanup");
    return sp_test_result();
}
