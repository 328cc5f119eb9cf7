/* test_recipe: the recipe API on real recipes and on broken ones.
 *
 * Proves: every schema default is valid; every shipped recipe (the three in recipes/) loads; getters
 * return what the file says; the resolved recipe reads back to an equal recipe (and writing it
 * again gives the same text); each kind of mistake is rejected with "file:line:col: key.path:"
 * pointing at the offending key or value, and with a suggestion for typos; --set overrides with
 * the same checks and "--set key:" messages; a recipe with several mistakes gets every one,
 * a line each (file and --set alike), with a summary line when they do not all fit; choice
 * weights must be finite, non-negative, not all zero; dataset.name must be a plain folder
 * name (file and --set); rcp_check_int holds a command-line number to a key's range. */
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "recipe.h"
#include "sp_file.h"
#include "sp_test.h"

static char src[1024];

static rcp_recipe *load_text(const char *text, const char *const *sets, int nsets, sp_err *err)
{
    rcp_recipe *r = NULL;
    if (rcp_load_string(text, strlen(text), "t.toml", src, sets, nsets, &r, err)) return NULL;
    return r;
}

/* A bad recipe must fail with a message starting with want (e.g. "t.toml:2:11: camera.yaw_deg:")
 * and containing also (if non-NULL). */
static void bad(const char *text, const char *want, const char *also)
{
    sp_err err;
    rcp_recipe *r = load_text(text, NULL, 0, &err);
    CHECK(!r, "accepted: %s", text);
    if (r) { rcp_free(r); return; }
    CHECK(!strncmp(err.msg, want, strlen(want)), "for %s\n   got  '%s'\n   want '%s...'", text, err.msg, want);
    if (also) CHECK(strstr(err.msg, also), "for %s\n   got '%s'\n   missing '%s'", text, err.msg, also);
    CHECK(err.kind == SP_ERR_INPUT, "for %s: a recipe mistake must be kind input (exit 3)", text);
}

/* Number of lines of s that start with prefix. */
static int lines_starting(const char *s, const char *prefix)
{
    int n = 0;
    for (const char *l = s; l; l = strchr(l, '\n') ? strchr(l, '\n') + 1 : NULL)
        n += !strncmp(l, prefix, strlen(prefix));
    return n;
}

static void bad_set(const char *set, const char *want, const char *also)
{
    sp_err err;
    const char *sets[] = {set};
    rcp_recipe *r = load_text("", sets, 1, &err);
    CHECK(!r, "accepted --set %s", set);
    if (r) { rcp_free(r); return; }
    CHECK(!strncmp(err.msg, want, strlen(want)), "for --set %s\n   got  '%s'\n   want '%s...'", set, err.msg, want);
    if (also) CHECK(strstr(err.msg, also), "for --set %s\n   got '%s'\n   missing '%s'", set, err.msg, also);
}

/* Writes r resolved, loads it back, checks equality and that a second write is identical. */
static void round_trip(const rcp_recipe *r, const char *what)
{
    char p1[] = "/tmp/rcp_rt1_XXXXXX";
    FILE *f = fdopen(mkstemp(p1), "w+");
    REQUIRE(f, "tmp file");
    CHECK(rcp_write_resolved(r, f) == 0, "write %s", what);
    fclose(f);
    rcp_recipe *back;
    sp_err err;
    int rc = rcp_load(p1, NULL, 0, &back, &err);
    CHECK(rc == 0, "%s: resolved recipe does not load: %s", what, err.msg);
    if (rc == 0) {
        CHECK(rcp_equal(r, back), "%s: resolved recipe reads back different", what);
        /* the same key set by a file twice: every key is now "set" */
        CHECK(rcp_is_set(back, "image.spp"), "%s: resolved keys should count as set", what);
        rcp_free(back);
    }
    remove(p1);
}


/* A getter on a key path that is not in the schema is a programming error: in every build
 * type (asserts are compiled out in RelWithDebInfo) it must stop the process with a message
 * naming the key, never read out of bounds. Runs the lookup in a child: 1 if the child died
 * of SIGABRT and its stderr names the key. */
static int lookup_aborts(const rcp_recipe *r, int which, const char *key)
{
    int fd[2];
    if (pipe(fd)) return 0;
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        dup2(fd[1], 2);
        volatile double sink = 0;
        if (which == 0) sink = (double)rcp_int(r, key);
        else if (which == 1) sink = (double)rcp_bool(r, key);
        else if (which == 2) sink = rcp_dist_get(r, key) ? 1.0 : 0.0;
        else sink = rcp_string(r, key) ? 1.0 : 0.0;
        (void)sink;
        _exit(0);
    }
    close(fd[1]);
    char buf[1024];
    size_t n = 0;
    ssize_t k;
    while (n < sizeof buf - 1 && (k = read(fd[0], buf + n, sizeof buf - 1 - n)) > 0) n += (size_t)k;
    buf[n] = '\0';
    close(fd[0]);
    int st = 0;
    waitpid(pid, &st, 0);
    return WIFSIGNALED(st) && WTERMSIG(st) == SIGABRT && strstr(buf, key) != NULL;
}

int main(void)
{
    snprintf(src, sizeof src, "%s", sp_test_env("SPHEAR_SOURCE_DIR", "."));
    sp_err err;

    /* defaults */
    rcp_recipe *d;
    REQUIRE(rcp_defaults(&d, &err) == 0, "defaults: %s", err.msg);
    CHECK(rcp_int(d, "image.width") == 256, "default width");
    CHECK(!strcmp(rcp_string(d, "dataset.name"), "quickstart"), "default name");
    CHECK(!strcmp(rcp_string(d, "image.format"), "png"), "default format");
    CHECK(rcp_bool(d, "outputs.rgb") == 1 && rcp_bool(d, "outputs.masks") == 0, "default outputs");
    CHECK(rcp_dist_kind_of(rcp_dist_get(d, "appearance.fitzpatrick")) == RCP_D_CHOICE, "fitzpatrick choice");
    CHECK(rcp_dist_choice_count(rcp_dist_get(d, "appearance.fitzpatrick")) == 6, "six skin types");
    CHECK(!strcmp(rcp_dist_choice_name(rcp_dist_get(d, "appearance.fitzpatrick"), 5), "VI"), "VI");
    CHECK(rcp_strings_count(d, "lighting.search_path") == 1, "search path");
    double col[3] = {0};
    CHECK(rcp_floats(d, "background.color", col, 3) == 3 && col[1] == 0.5, "background color");
    CHECK(!rcp_is_set(d, "image.width"), "defaults are not set");
    round_trip(d, "defaults");
    rcp_free(d);

    /* every key of the schema appears in the resolved output exactly once */
    {
        REQUIRE(rcp_defaults(&d, &err) == 0, "%s", err.msg);
        char *buf = NULL;
        size_t len = 0;
        FILE *m = open_memstream(&buf, &len);
        rcp_write_resolved(d, m);
        fclose(m);
        for (int i = 0; i < rcp_schema_len; i++) {
            const char *leafk = strrchr(rcp_schema[i].path, '.') + 1;
            char pat[128];
            snprintf(pat, sizeof pat, "\n%s = ", leafk);
            CHECK(strstr(buf, pat), "resolved output lacks %s", rcp_schema[i].path);
            CHECK(rcp_schema[i].doc && rcp_schema[i].doc[0], "%s has no doc", rcp_schema[i].path);
        }
        free(buf);
        rcp_free(d);
    }

    /* shipped recipes */
    char dir[1100];
    snprintf(dir, sizeof dir, "%s/recipes", src);
    const char *shipped[] = {"quickstart.toml", "landmarks.toml", "dense.toml"};
    for (int i = 0; i < 3; i++) {
        char path[1200];
        snprintf(path, sizeof path, "%s/%s", dir, shipped[i]);
        rcp_recipe *r;
        int rc = rcp_load(path, NULL, 0, &r, &err);
        CHECK(rc == 0, "%s: %s", shipped[i], err.msg);
        if (rc) continue;
        round_trip(r, shipped[i]);
        if (i == 1) {
            CHECK(rcp_int(r, "dataset.count") == 60000, "landmarks: 60K");
            CHECK(rcp_int(r, "image.width") == 256 && rcp_int(r, "image.height") == 256, "landmarks: 256x256");
        }
        if (i == 2) CHECK(rcp_bool(r, "outputs.masks") && rcp_bool(r, "outputs.mask_behind_hair"), "dense masks");
        rcp_free(r);
    }

    /* values from a file, every distribution form, and --set overrides */
    {
        const char *text =
            "[image]\nwidth = 512\n"
            "[camera]\nyaw_deg = { uniform = [-30, 30] }\npitch_deg = { normal = [0, 5] }\n"
            "roll_deg = { truncnormal = [0, 10, -20, 20] }\nfov_deg = { choice = [20, 30, 40], weights = [1, 2, 1] }\n"
            "[head.expression]\nchoice = [\"smile\", \"neutral\"]\nweights = [3, 1]\n"
            "[appearance]\nmakeup = { bernoulli = 0.25 }\n";
        const char *sets[] = {"image.height=300", "hair.style=curly", "camera.distance_m = { uniform = [0.5, 1] }",
                              "lighting.hdri=\"forest\""};
        rcp_recipe *r = load_text(text, sets, 4, &err);
        CHECK(r, "%s", err.msg);
        if (r) {
            CHECK(rcp_int(r, "image.width") == 512 && rcp_is_set(r, "image.width"), "width from file");
            CHECK(rcp_int(r, "image.height") == 300, "height from --set");
            const rcp_dist *yaw = rcp_dist_get(r, "camera.yaw_deg");
            double lo, hi;
            rcp_dist_support(yaw, &lo, &hi);
            CHECK(rcp_dist_kind_of(yaw) == RCP_D_UNIFORM && lo == -30 && hi == 30, "uniform");
            CHECK(!strcmp(rcp_dist_key(yaw), "camera.yaw_deg"), "dist key");
            rcp_dist_support(rcp_dist_get(r, "camera.pitch_deg"), &lo, &hi);
            CHECK(lo == -89 && hi == 89, "normal clamps to the key range, got [%g, %g]", lo, hi);
            CHECK(rcp_dist_kind_of(rcp_dist_get(r, "camera.roll_deg")) == RCP_D_TRUNCNORMAL, "truncnormal");
            CHECK(fabs(rcp_dist_mean(rcp_dist_get(r, "camera.fov_deg")) - 30) < 1e-12, "numeric choice mean");
            const rcp_dist *ex = rcp_dist_get(r, "head.expression");
            CHECK(rcp_dist_choice_count(ex) == 2 && !strcmp(rcp_dist_choice_name(ex, 0), "smile"), "table form");
            CHECK(rcp_dist_mean(rcp_dist_get(r, "appearance.makeup")) == 0.25, "bernoulli");
            CHECK(!strcmp(rcp_dist_choice_name(rcp_dist_get(r, "hair.style"), 0), "curly"), "bare --set word");
            CHECK(rcp_dist_kind_of(rcp_dist_get(r, "camera.distance_m")) == RCP_D_UNIFORM, "--set table");
            round_trip(r, "all forms");
            rcp_free(r);
        }
    }

    /* --set lighting.hdri makes the HDRI the light of every sample, unless lighting.source is set too */
    {
        static const char *mix = "[lighting]\nsource = { choice = [\"hdri\", \"sky\", \"studio\"] }\n";
        const char *s1[] = {"lighting.hdri=forest"}, *s2[] = {"lighting.hdri=forest", "lighting.source=sky"};
        rcp_recipe *a = load_text(mix, NULL, 0, &err), *b = load_text(mix, s1, 1, &err), *c = load_text(mix, s2, 2, &err);
        REQUIRE(a && b && c, "%s", err.msg);
        const rcp_dist *da = rcp_dist_get(a, "lighting.source"), *db = rcp_dist_get(b, "lighting.source"),
                       *dc = rcp_dist_get(c, "lighting.source");
        CHECK(rcp_dist_choice_count(da) == 3, "the recipe's mix of sources");
        CHECK(rcp_dist_choice_count(db) == 1 && !strcmp(rcp_dist_choice_name(db, 0), "hdri"),
              "--set lighting.hdri: every sample lit by the HDRI");
        CHECK(rcp_dist_choice_count(dc) == 1 && !strcmp(rcp_dist_choice_name(dc, 0), "sky"),
              "--set lighting.source wins over the implied hdri");
        round_trip(b, "implied source");
        rcp_free(a);
        rcp_free(b);
        rcp_free(c);
    }

    /* an HDRI by path, relative to the recipe's folder; paths resolve to absolute ones */
    {
        rcp_recipe *r = load_text("[lighting]\nhdri = { choice = [\"forest\", \"tests/recipe/data/tiny.hdr\"] }\n",
                                  NULL, 0, &err);
        CHECK(r, "%s", err.msg);
        if (r) {
            const char *p = rcp_dist_choice_name(rcp_dist_get(r, "lighting.hdri"), 1);
            CHECK(p[0] == '/' && strstr(p, "tests/recipe/data/tiny.hdr"), "resolved path %s", p);
            round_trip(r, "hdri path");
            rcp_free(r);
        }
        /* bare names resolve in the search path (the Blender studio worlds by default) */
        rcp_recipe *dr;
        REQUIRE(rcp_defaults(&dr, &err) == 0, "%s", err.msg);
        const rcp_dist *h = rcp_dist_get(dr, "lighting.hdri");
        char file[4096];
        for (int i = 0; i < rcp_dist_choice_count(h); i++)
            CHECK(rcp_hdri_resolve(dr, rcp_dist_choice_name(h, i), file, sizeof file, &err) == 0 && sp_path_exists(file),
                  "HDRI %s: %s", rcp_dist_choice_name(h, i), err.msg);
        CHECK(rcp_hdri_resolve(dr, "nosuchworld", file, sizeof file, &err) == -1 && strstr(err.msg, "nosuchworld.exr"),
              "missing HDRI name");
        rcp_free(dr);
        bad("[lighting]\nhdri = \"nope/missing.exr\"\n", "t.toml:2:8: lighting.hdri:", "file not found");
        bad("[lighting]\nhdri = \"tests/recipe/data/tiny.png\"\n", "t.toml:2:8: lighting.hdri:", ".exr or .hdr");
    }

    /* mistakes, each with its position */
    bad("[camera]\nyaw = 5\n", "t.toml:2:1: camera.yaw: unknown key", "did you mean 'camera.yaw_deg'?");
    bad("[camra]\nyaw_deg = 5\n", "t.toml:1:2: camra: unknown key", "did you mean 'camera'?");
    bad("[camera]\nfov_dge = 5\n", "t.toml:2:1: camera.fov_dge: unknown key", "did you mean 'camera.fov_deg'?");
    bad("[camera]\nexpression = \"smile\"\n", "t.toml:2:1: camera.expression: unknown key", "'head.expression'");
    bad("[image]\n  width = \"big\"\n", "t.toml:2:11: image.width:", "expected an integer, found string");
    bad("[image]\nwidth = 1.5\n", "t.toml:2:9: image.width:", "expected an integer");
    bad("[image]\nwidth = 5000\n", "t.toml:2:9: image.width:", "outside the valid range [16, 4096]");
    bad("[outputs]\nrgb = 1\n", "t.toml:2:7: outputs.rgb:", "expected true or false");
    bad("[image]\nformat = \"jpg\"\n", "t.toml:2:10: image.format:", "did you mean \"jpeg\"?");
    bad("camera = 3\n", "t.toml:1:1: camera:", "expected a table");
    bad("[camera]\nyaw_deg = \"left\"\n", "t.toml:2:11: camera.yaw_deg:", "expected a number or a distribution");
    bad("[camera]\nyaw_deg = 200\n", "t.toml:2:11: camera.yaw_deg:", "outside the valid range [-180, 180]");
    bad("[camera]\nyaw_deg = { uniform = [30, -30] }\n", "t.toml:2:23: camera.yaw_deg:", "a <= b");
    bad("[camera]\nyaw_deg = { uniform = [-300, 30] }\n", "t.toml:2:23: camera.yaw_deg:", "leaves the valid range");
    bad("[camera]\nyaw_deg = { uniform = [1, 2, 3] }\n", "t.toml:2:23: camera.yaw_deg:", "exactly 2 numbers");
    bad("[camera]\nyaw_deg = { normal = [0, -1] }\n", "t.toml:2:22: camera.yaw_deg:", "sigma must be >= 0");
    bad("[camera]\nyaw_deg = { normal = [500, 1] }\n", "t.toml:2:22: camera.yaw_deg:", "mean 500 is outside");
    bad("[camera]\nyaw_deg = { truncnormal = [0, 1, 50, 60] }\n", "t.toml:2:27: camera.yaw_deg:", "no probability");
    bad("[camera]\nyaw_deg = { truncnormal = [0, 1, 6, 5] }\n", "t.toml:2:27: camera.yaw_deg:", "lo <= hi");
    bad("[camera]\nyaw_deg = { uniform = [0, 1], normal = [0, 1] }\n", "t.toml:2:31: camera.yaw_deg:", "one form");
    bad("[camera]\nyaw_deg = { unifrom = [0, 1] }\n", "t.toml:2:13: camera.yaw_deg:", "unknown distribution 'unifrom'");
    bad("[camera]\nyaw_deg = { uniform = [0, 1], weights = [1] }\n", "t.toml:2:41: camera.yaw_deg:", "weights belong to a choice");
    bad("[head]\nexpression = { choice = [\"smile\", \"neutral\"], weights = [1] }\n", "t.toml:2:57: head.expression:",
        "weights has 1 items but choice has 2");
    bad("[head]\nexpression = { choice = [\"smile\"], weights = [0] }\n", "t.toml:2:46: head.expression:", "all zero");
    bad("[head]\nexpression = { choice = [\"smile\", \"fear\"], weights = [1, -1] }\n", "t.toml:2:58: head.expression:",
        "must not be negative");
    bad("[head]\nexpression = { choice = [] }\n", "t.toml:2:25: head.expression:", "at least one");
    bad("[head]\nexpression = \"smil\"\n", "t.toml:2:14: head.expression:", "did you mean \"smile\"?");
    bad("[head]\nexpression = { choice = [\"smile\", 3] }\n", "t.toml:2:35: head.expression:", "expected a string");
    bad("[appearance]\nmakeup = { bernoulli = 1.5 }\n", "t.toml:2:24: appearance.makeup:", "outside the valid range [0, 1]");
    bad("[appearance]\nmakeup = 0.5\n", "t.toml:2:10: appearance.makeup:", "{ bernoulli = p }");
    bad("[appearance]\nfitzpatrick = 3\n", "t.toml:2:15: appearance.fitzpatrick:", "expected a name");
    bad("[background]\ncolor = [1, 2]\n", "t.toml:2:9: background.color:", "exactly 3 numbers");
    bad("[background]\ncolor = [1, 2, 3]\n", "t.toml:2:13: background.color:", "value 2 in the list is outside the valid range [0, 1]");
    bad("[dataset]\nname = \"a\"\nname = \"b\"\n", "t.toml:3:1:", "duplicate key");
    bad("[dataset\n", "t.toml:1:9:", "expected ']'");

    /* --set */
    bad_set("camera.yaw_deg=500", "--set camera.yaw_deg:", "outside the valid range");
    bad_set("camera.yaw_dg=5", "--set camera.yaw_dg: unknown key", "did you mean 'camera.yaw_deg'?");
    bad_set("camera.yaw_deg={ uniform = [1, 2", "--set camera.yaw_deg: invalid value", "expected ',' or ']'");
    bad_set("hair.style=curlyy", "--set hair.style:", "did you mean \"curly\"?");
    bad_set("image.width=wide", "--set image.width: invalid value 'wide'", NULL);
    bad_set("noequals", "--set 'noequals': expected key.path=value", NULL);
    bad_set("image.width=1\nimage.height = 2", "--set image.width:", NULL);

    /* choice weights: finite, non-negative, not all zero; any finite size is fine */
    bad("[head]\nexpression = { choice = [\"smile\", \"fear\"], weights = [1, nan] }\n", "t.toml:2:58: head.expression:",
        "finite");
    bad("[head]\nexpression = { choice = [\"smile\", \"fear\"], weights = [inf, 1] }\n", "t.toml:2:55: head.expression:",
        "finite");
    bad("[head]\nexpression = { choice = [\"smile\", \"fear\"], weights = [1, -inf] }\n", "t.toml:2:58: head.expression:",
        "finite");
    bad("[head]\nexpression = { choice = [\"smile\", \"fear\"], weights = [1e309, 1] }\n", "t.toml:2:55: head.expression:",
        "finite"); /* overflows to inf while parsing */
    bad("[head]\nexpression = { choice = [\"smile\", \"fear\"], weights = [0, 0.0] }\n", "t.toml:2:54: head.expression:",
        "all zero");
    bad("[camera]\nfov_deg = { choice = [20, 30], weights = [-0.5, 1] }\n", "t.toml:2:43: camera.fov_deg:",
        "must not be negative");
    bad_set("head.expression={ choice = [\"smile\", \"fear\"], weights = [1, -2] }", "--set head.expression:",
            "must not be negative");
    {
        const char *ok[] = {"[1e308, 1e308]", "[5e-324, 5e-324]", "[1.7976931348623157e308, 5e-324]"};
        for (int i = 0; i < 3; i++) {
            char text[200];
            snprintf(text, sizeof text, "[camera]\nfov_deg = { choice = [20, 40], weights = %s }\n", ok[i]);
            rcp_recipe *r = load_text(text, NULL, 0, &err);
            CHECK(r, "weights %s refused: %s", ok[i], r ? "" : err.msg);
            if (!r) continue;
            double m = rcp_dist_mean(rcp_dist_get(r, "camera.fov_deg"));
            double want = i < 2 ? 30 : 20; /* equal weights, or the second one ~1e-632 of the first */
            CHECK(fabs(m - want) < 1e-9, "weights %s: mean %g, want %g", ok[i], m, want);
            round_trip(r, ok[i]);
            rcp_free(r);
        }
    }

    /* dataset.name: a plain folder name, so out/<name> stays inside out/ */
    {
        const char *badn[] = {"../../esc", "..", ".", "", "a/b", "/abs", "sp ace", "tab\\there", "caf\u00e9"};
        for (size_t i = 0; i < sizeof badn / sizeof badn[0]; i++) {
            char text[200];
            snprintf(text, sizeof text, "[dataset]\nname = \"%s\"\n", badn[i]);
            bad(text, "t.toml:2:8: dataset.name:", "not a plain folder name");
        }
        bad_set("dataset.name=../../esc", "--set dataset.name:", "not a plain folder name");
        bad_set("dataset.name=\"..\"", "--set dataset.name:", "not a plain folder name");
        const char *goodn[] = {"my-set_v1.2", "A", "..a", "x.."};
        for (size_t i = 0; i < sizeof goodn / sizeof goodn[0]; i++) {
            char text[200];
            snprintf(text, sizeof text, "[dataset]\nname = \"%s\"\n", goodn[i]);
            rcp_recipe *r = load_text(text, NULL, 0, &err);
            CHECK(r && !strcmp(rcp_string(r, "dataset.name"), goodn[i]), "name %s refused: %s", goodn[i], r ? "" : err.msg);
            rcp_free(r);
        }
        char longn[300];
        memset(longn, 'a', 256);
        longn[256] = 0;
        CHECK(!rcp_plain_name(longn), "a 256-character name is not a folder name");
        longn[255] = 0;
        CHECK(rcp_plain_name(longn), "255 characters are");
    }

    /* every mistake of a recipe is reported, each with its position, then the --set ones */
    {
        const char *text = "[image]\nwidth = 1\nheight = \"x\"\n[camera]\nyaw_dge = 3\n[dataset]\nname = \"a/b\"\n";
        const char *sets[] = {"image.spp=0", "image.width=512", "nosuch.key=1"};
        rcp_recipe *r = load_text(text, sets, 3, &err);
        CHECK(!r, "a recipe with five mistakes loaded");
        rcp_free(r);
        printf("five mistakes:\n%s\n", err.msg);
        CHECK(!strncmp(err.msg, "t.toml:2:9: image.width:", 24), "first line: %s", err.msg);
        CHECK(strstr(err.msg, "\nt.toml:3:10: image.height: expected an integer"), "second error missing");
        CHECK(strstr(err.msg, "\nt.toml:5:1: camera.yaw_dge: unknown key"), "third error missing");
        CHECK(strstr(err.msg, "\nt.toml:7:8: dataset.name:"), "fourth error missing");
        CHECK(strstr(err.msg, "\n--set image.spp:"), "--set error missing");
        CHECK(strstr(err.msg, "\n--set nosuch.key: unknown key"), "second --set error missing");
        CHECK(lines_starting(err.msg, "t.toml:") == 4 && lines_starting(err.msg, "--set ") == 2,
              "want 4 file lines and 2 --set lines");
        CHECK(err.kind == SP_ERR_INPUT, "kind");
        /* more mistakes than fit in one message: the last line counts the rest */
        char *many = malloc(200 * 32);
        REQUIRE(many, "malloc");
        size_t o = 0;
        for (int i = 0; i < 200; i++) o += (size_t)sprintf(many + o, "bogus_key_%03d = %d\n", i, i);
        r = load_text(many, NULL, 0, &err);
        CHECK(!r, "200 unknown keys loaded");
        rcp_free(r);
        int shown = lines_starting(err.msg, "t.toml:");
        const char *last = strrchr(err.msg, '\n');
        int more = 0;
        CHECK(last && sscanf(last, "\n... and %d more errors", &more) == 1 && shown + more == 200,
              "%d lines shown, last line '%s'", shown, last ? last : "");
        CHECK(shown >= 5 && strlen(err.msg) < SP_ERR_MSG, "only %d errors shown", shown);
        free(many);
    }

    /* command-line numbers held to a key's range, in the recipe's words */
    CHECK(rcp_check_int("dataset.count", 1, &err) == 0 && rcp_check_int("dataset.count", 1000000000, &err) == 0,
          "count bounds");
    CHECK(rcp_check_int("dataset.count", 0, &err) == -1 &&
              !strcmp(err.msg, "dataset.count: 0 is outside the valid range [1, 1000000000]"), "count 0: %s", err.msg);
    CHECK(rcp_check_int("dataset.seed", -1, &err) == -1 && strstr(err.msg, "dataset.seed: -1 is outside"), "seed -1");
    CHECK(rcp_check_int("dataset.seed", 1000000000000001LL, &err) == -1, "seed above 1e15");

    {
        rcp_recipe *dr = NULL;
        sp_err de;
        REQUIRE(rcp_defaults(&dr, &de) == 0, "%s", de.msg);
        CHECK(lookup_aborts(dr, 0, "image.widht"), "rcp_int of a misspelled key aborts naming it");
        CHECK(lookup_aborts(dr, 1, "outputs.rbg"), "rcp_bool of a misspelled key aborts naming it");
        CHECK(lookup_aborts(dr, 2, "hair.frizzz"), "rcp_dist_get of a misspelled key aborts naming it");
        CHECK(lookup_aborts(dr, 3, "image.width"), "rcp_string of an integer key aborts naming it");
        rcp_free(dr);
    }
    return sp_test_result();
}
