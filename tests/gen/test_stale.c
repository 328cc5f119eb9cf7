/* test_stale: temporaries of killed runs are removed by the next run, in every folder a run
 * writes, and the resumed dataset has the bytes of a run that was never killed.
 *
 * 1. A webdataset run (shards of 2) is killed (SIGKILL) while its first shard's temporary
 *    "shards/shard-000000.tar.tmp.<host>.<pid>.<token>" is open; the next run removes it and
 *    gives the shards and records of an uninterrupted run, byte for byte.
 * 2. Temporaries of this host with a dead pid planted in the viewer's folders (view/,
 *    view/img, view/seg, view/tmpl, view/depth: written at the end of every run, so a run killed
 *    there leaves them) and in shards/ are removed by the next run; one of a live process (this
 *    test) is kept in each, as is a fresh one of another host.
 * Needs the fixture model (SPHEAR_MODEL), the binary (SPHEAR_BIN) and the checkout. */
#define _XOPEN_SOURCE 700 /* realpath, kill */
#include <errno.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "gen_util.h"

#define TINY "--set image.width=64 --set image.height=64 --set image.spp=1 --set hair.style=bald"
#define WDS "--set dataset.layout=webdataset --set dataset.shard_size=2"

static const char *bin;
static char recipe[4096], work[4096];

/* Number of entries of dir whose name contains pat. */
static int count_named(const char *dir, const char *pat)
{
    DIR *d = opendir(dir);
    if (!d) return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) n += strstr(e->d_name, pat) != NULL;
    closedir(d);
    return n;
}

static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static void touch(const char *path)
{
    FILE *f = fopen(path, "wb");
    REQUIRE(f, "create %s", path);
    fputs("partial", f);
    fclose(f);
}

/* 1: kill a run while a shard is being written, resume, compare with a clean run. */
static void test_killed_shard(void)
{
    char ref[4200], ds[4200], shards[4300];
    sp_pathf(ref, sizeof ref, "%s/ref", work);
    sp_pathf(ds, sizeof ds, "%s/killed", work);
    sp_pathf(shards, sizeof shards, "%s/shards", ds);
    REQUIRE(gu_run(NULL, "'%s' '%s' -n 4 -o '%s' " TINY " " WDS " 2>/dev/null", bin, recipe, ref) == 0, "reference run");

    pid_t pid = fork();
    REQUIRE(pid >= 0, "fork");
    if (pid == 0) {
        /* the same run as the reference; its shard temporary is open while 2 samples render */
        execl(bin, bin, recipe, "-n", "4", "-o", ds, "--set", "image.width=64", "--set", "image.height=64",
              "--set", "image.spp=1", "--set", "hair.style=bald", "--set", "dataset.layout=webdataset",
              "--set", "dataset.shard_size=2", (char *)NULL);
        _exit(127);
    }
    int seen = 0;
    for (int t = 0; t < 60000 && !seen; t += 2) { /* at most 2 minutes */
        seen = count_named(shards, ".tmp.") > 0;
        if (!seen) {
            int st;
            if (waitpid(pid, &st, WNOHANG) == pid) break; /* finished before it was caught */
            sleep_ms(2);
        }
    }
    REQUIRE(seen, "the run finished or failed before its shard temporary was seen");
    kill(pid, SIGKILL);
    waitpid(pid, NULL, 0);
    int left = count_named(shards, ".tmp.");
    CHECK(left == 1, "the killed run left %d shard temporaries (want 1)", left);
    printf("killed run: %d shard temporary left in %s\n", left, shards);

    REQUIRE(gu_run(NULL, "'%s' '%s' -n 4 -o '%s' " TINY " " WDS " 2>/dev/null", bin, recipe, ds) == 0, "resume");
    CHECK(count_named(shards, ".tmp.") == 0, "the resumed run left the killed run's shard temporary");
    CHECK(gu_same_dir(ref, ds, "shards") == 2, "resumed shards differ from an uninterrupted run");
    CHECK(gu_same_dir(ref, ds, "records") == 4, "resumed records differ from an uninterrupted run");
    printf("resumed: temporary removed, 2 shards and 4 records identical to an uninterrupted run\n");
}

/* 2: planted temporaries in every folder a run writes, of a dead process, a live one and
 * another host. */
static void test_planted(void)
{
    char ds[4200];
    sp_pathf(ds, sizeof ds, "%s/planted", work);
    REQUIRE(gu_run(NULL, "'%s' '%s' -n 2 -o '%s' " TINY " " WDS " 2>/dev/null", bin, recipe, ds) == 0, "run");
    /* this host's key, from a name this process makes: ".tmp.<host>.<pid>.<token>" */
    char tmp[4400], host[9];
    sp_err e;
    REQUIRE(sp_file_tmp_name("x", tmp, sizeof tmp, &e) == 0, "tmp name");
    memcpy(host, strstr(tmp, ".tmp.") + 5, 8);
    host[8] = 0;
    unsigned other = (unsigned)strtoul(host, NULL, 16) ^ 1u;
    pid_t dead = fork();
    if (dead == 0) _exit(0);
    waitpid(dead, NULL, 0);
    static const char *const subs[] = {"shards", "view", "view/img", "view/seg", "view/tmpl", "view/depth"};
    enum { NSUB = sizeof subs / sizeof *subs };
    char dead_t[NSUB][4600], live_t[NSUB][4600], other_t[NSUB][4600];
    for (int k = 0; k < NSUB; k++) {
        char d[4400];
        sp_pathf(d, sizeof d, "%s/%s", ds, subs[k]);
        REQUIRE(sp_mkdirs(d, &e) == 0, "%s", e.msg);
        sp_pathf(dead_t[k], sizeof dead_t[k], "%s/000000.png.tmp.%s.%ld.0000000a", d, host, (long)dead);
        sp_pathf(live_t[k], sizeof live_t[k], "%s/000000.png.tmp.%s.%ld.0000000b", d, host, (long)getpid());
        sp_pathf(other_t[k], sizeof other_t[k], "%s/000000.png.tmp.%08x.%ld.0000000c", d, other, (long)dead);
        touch(dead_t[k]);
        touch(live_t[k]);
        touch(other_t[k]);
    }
    REQUIRE(gu_run(NULL, "'%s' '%s' -n 2 -o '%s' " TINY " " WDS " 2>/dev/null", bin, recipe, ds) == 0, "resume");
    for (int k = 0; k < NSUB; k++) {
        CHECK(!sp_path_exists(dead_t[k]), "%s: a temporary of a dead process of this host was kept", subs[k]);
        CHECK(sp_path_exists(live_t[k]), "%s: a temporary of a live process was removed", subs[k]);
        CHECK(sp_path_exists(other_t[k]), "%s: a fresh temporary of another host was removed", subs[k]);
        remove(live_t[k]);
        remove(other_t[k]);
    }
    printf("planted temporaries in shards/ and view/*: dead removed, live and other host's kept\n");
}

int main(void)
{
    bin = sp_test_need_env("SPHEAR_BIN");
    const char *src = sp_test_need_env("SPHEAR_SOURCE_DIR");
    sp_test_need_env("SPHEAR_MODEL");
    snprintf(recipe, sizeof recipe, "%s/recipes/quickstart.toml", src);
    char rel[4096];
    snprintf(rel, sizeof rel, "%s/test_gen_stale", sp_test_env("TMPDIR_TEST", "."));
    gu_run(NULL, "rm -rf '%s'", rel);
    sp_err e;
    REQUIRE(sp_mkdirs(rel, &e) == 0, "%s", e.msg);
    REQUIRE(realpath(rel, work), "realpath %s", rel);
    test_killed_shard();
    test_planted();
    if (!sp_test_failures) gu_run(NULL, "rm -rf '%s'", work);
    return sp_test_result();
}
