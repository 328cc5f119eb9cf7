/* Fault tests of a dataset run through the real binary: writes that fail (file size limit, full
 * disk), runs racing into one folder, a lost lock, tampered records, stale temporaries of other
 * hosts and PID namespaces, the manifest, and the cost estimate and progress within a sample.
 *
 * Every case checks what a user relies on: a failed write exits non-zero and commits no sample,
 * the next run rebuilds it byte-identical to a run that never failed, and nothing from another
 * recipe or seed is ever mixed in. Cases that need root (tmpfs mounts, PID namespaces) print
 * SKIP and make the test exit 77 (ctest: skipped) when they cannot run; they never pass
 * silently. */
#define _GNU_SOURCE /* realpath, utimes, mount */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <unistd.h>
#include <zlib.h>

#include <cJSON.h>

#include "gen_util.h"
#include "img.h"
#include "sp_rng.h"

static const char *bin, *recipe;
static char work[4096];
static int skipped;

#define TINY "--set image.width=64 --set image.height=64 --set image.spp=1 --set hair.style=bald"

/* Runs a shell command with RLIMIT_FSIZE = limit bytes (0: none) and SIGXFSZ ignored, so writes
 * past the limit fail with EFBIG as on a quota; returns the exit code. */
static int run_limited(long limit, const char *errf, const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    pid_t pid = fork();
    if (pid == 0) {
        if (errf) {
            int fd = open(errf, O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (fd >= 0) dup2(fd, 2);
        }
        signal(SIGXFSZ, SIG_IGN);
        if (limit > 0) {
            struct rlimit rl = {(rlim_t)limit, (rlim_t)limit};
            setrlimit(RLIMIT_FSIZE, &rl);
        }
        execl("/bin/sh", "sh", "-c", cmd, (char *)NULL);
        _exit(127);
    }
    int st;
    waitpid(pid, &st, 0);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

static int contains(const char *path, const char *needle)
{
    char *t = gu_read(path, NULL);
    int r = t && strstr(t, needle);
    if (!r) fprintf(stderr, "%s: expected to contain '%s', has: %s\n", path, needle, t ? t : "(none)");
    free(t);
    return r;
}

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

static int temps_left(const char *ds)
{
    static const char *const subs[] = {"", "images", "annotations", "masks", "records", "shards"};
    int n = 0;
    for (size_t i = 0; i < sizeof subs / sizeof *subs; i++) {
        char d[4200];
        sp_pathf(d, sizeof d, "%s/%s", ds, subs[i]);
        n += count_named(d, ".tmp.");
    }
    return n;
}

/* Same bytes in every data folder the layout has. */
static int same_dataset(const char *a, const char *b, int wds)
{
    if (wds) return gu_same_dir(a, b, "shards") >= 0 && gu_same_dir(a, b, "records") >= 0;
    int ok = gu_same_dir(a, b, "images") > 0 && gu_same_dir(a, b, "annotations") > 0 &&
             gu_same_dir(a, b, "records") > 0;
    char m[4200];
    sp_pathf(m, sizeof m, "%s/masks", a);
    if (ok && count_named(m, ".exr")) ok = gu_same_dir(a, b, "masks") > 0;
    return ok;
}

/* ---- 1. a write that fails commits nothing; the next run rebuilds it ------------------- */

typedef struct wcase {
    const char *name, *sets;
    const char *fails; /* the file that cannot be written: the limit is one byte below its size
                          in a run without a limit (the files written before it are smaller,
                          which the error message naming this file confirms) */
    int wds;
} wcase;

static void test_write_failures(void)
{
    static const wcase cases[] = {
        {"png", "--set image.width=128 --set image.height=128", "images/000000.png", 0},
        {"jpeg", "--set image.format=jpeg --set image.width=160 --set image.height=160",
         "images/000000.jpg", 0},
        {"exr_image", "--set image.format=exr", "images/000000.exr", 0},
        {"masks_exr", "", "masks/000000.exr", 0},
        {"json", "--set outputs.masks=false", "annotations/000000.json", 0},
        {"tar", "--set dataset.layout=webdataset --set dataset.shard_size=2",
         "shards/shard-000000.tar", 1},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++) {
        const wcase *c = &cases[k];
        char ref[4200], ds[4200], errf[4200], f[8400];
        sp_pathf(ref, sizeof ref, "%s/wref_%s", work, c->name);
        sp_pathf(ds, sizeof ds, "%s/w_%s", work, c->name);
        sp_pathf(errf, sizeof errf, "%s/w_%s.err", work, c->name);
        int rc = run_limited(0, errf, "%s %s -n 2 -o %s " TINY " %s", bin, recipe, ref, c->sets);
        REQUIRE(rc == 0, "%s: reference run exit %d", c->name, rc);
        struct stat st;
        sp_pathf(f, sizeof f, "%s/%s", ref, c->fails);
        REQUIRE(stat(f, &st) == 0, "%s: reference has no %s", c->name, c->fails);
        long limit = (long)st.st_size - 1;
        rc = run_limited(limit, errf, "%s %s -n 2 -o %s " TINY " %s", bin, recipe, ds, c->sets);
        CHECK(rc == 1, "%s: run with a %ld-byte file size limit exit %d (want 1)", c->name, limit, rc);
        CHECK(contains(errf, c->fails) && contains(errf, "File too large"), "%s: error names the file", c->name);
        sp_pathf(f, sizeof f, "%s/records/000000.json", ds);
        CHECK(!sp_path_exists(f), "%s: sample 0 has a record after its write failed", c->name);
        sp_pathf(f, sizeof f, "%s/%s", ds, c->fails);
        CHECK(!sp_path_exists(f), "%s: %s exists after its write failed", c->name, c->fails);
        CHECK(temps_left(ds) == 0, "%s: temporary files left", c->name);
        rc = run_limited(0, errf, "%s %s -n 2 -o %s " TINY " %s", bin, recipe, ds, c->sets);
        CHECK(rc == 0, "%s: the next run exit %d", c->name, rc);
        CHECK(same_dataset(ref, ds, c->wds), "%s: rebuilt dataset differs from a run that never failed", c->name);
        printf("write failure %-9s: limit %6ld B -> exit 1, nothing committed, rebuilt identical\n",
               c->name, limit);
    }
}

/* ---- 2. a full disk ends the run with an error (never a hang) -------------------------- */

static void test_full_disk(void)
{
    if (geteuid() != 0) {
        printf("SKIP full disk: needs root to mount a small tmpfs\n");
        skipped = 1;
        return;
    }
    static const char *const sizes[] = {"12k", "300k"};
    for (int k = 0; k < 2; k++) {
        char mnt[4200], ds[4300], errf[4200], copy[4200], ref[4200];
        sp_pathf(mnt, sizeof mnt, "%s/full%d", work, k);
        sp_pathf(ds, sizeof ds, "%s/ds", mnt);
        sp_pathf(errf, sizeof errf, "%s/full%d.err", work, k);
        sp_pathf(copy, sizeof copy, "%s/full%d_copy", work, k);
        sp_pathf(ref, sizeof ref, "%s/full_ref", work);
        mkdir(mnt, 0755);
        char opts[64];
        snprintf(opts, sizeof opts, "size=%s", sizes[k]);
        if (mount("tmpfs", mnt, "tmpfs", 0, opts) != 0) {
            printf("SKIP full disk: cannot mount tmpfs: %s\n", strerror(errno));
            skipped = 1;
            return;
        }
        /* timeout is the hang detector: a hung run is killed and fails the check below */
        int rc = run_limited(0, errf, "timeout 300 %s %s -n 12 -o %s " TINY, bin, recipe, ds);
        CHECK(rc == 1, "full disk (%s): exit %d (want 1; 124 = hung)", sizes[k], rc);
        CHECK(contains(errf, "No space left on device"), "full disk: error says why");
        CHECK(temps_left(ds) == 0, "full disk: temporary files left");
        /* what was committed is sound: resumed on a roomy disk it equals a clean run */
        gu_run(NULL, "rm -rf %s && cp -r %s %s", copy, ds, copy);
        umount(mnt);
        if (k == 0) CHECK(gu_run(NULL, "%s %s -n 12 -o %s " TINY " 2>/dev/null", bin, recipe, ref) == 0, "ref");
        rc = gu_run(NULL, "%s %s -n 12 -o %s " TINY " 2>/dev/null", bin, recipe, copy);
        CHECK(rc == 0 && same_dataset(ref, copy, 0), "full disk (%s): resumed copy differs", sizes[k]);
        printf("full disk %-4s: exit 1 with 'No space left on device', resumed identical\n", sizes[k]);
    }
}

/* ---- 3. two runs racing into one new folder never mix ---------------------------------- */

static uint64_t lock_seed(const char *ds)
{
    char p[4300];
    sp_pathf(p, sizeof p, "%s/recipe.lock.toml", ds);
    char *t = gu_read(p, NULL);
    const char *s = t ? strstr(t, "run_seed = ") : NULL;
    uint64_t v = s ? strtoull(s + 11, NULL, 10) : ~0ull;
    free(t);
    return v;
}

/* 1 if every record of ds has the seed of run seed `seed`. */
static int records_of_seed(const char *ds, uint64_t seed, int n)
{
    for (int i = 0; i < n; i++) {
        char p[4300], want[32];
        sp_pathf(p, sizeof p, "%s/records/%06d.json", ds, i);
        char *t = gu_read(p, NULL);
        if (!t) continue;
        snprintf(want, sizeof want, "0x%016llx", (unsigned long long)sp_hash2(seed, (uint64_t)i));
        int ok = strstr(t, want) != NULL;
        free(t);
        if (!ok) return 0;
    }
    return 1;
}

static void test_race(void)
{
    int both = 0, mixed = 0;
    const int reps = 10;
    for (int k = 0; k < reps; k++) {
        char ds[4200];
        sp_pathf(ds, sizeof ds, "%s/race%d", work, k);
        /* both processes start at once (one shell, two background jobs) */
        int rc = gu_run(NULL, "(%s %s -n 2 -o %s " TINY " --seed 1 2>/dev/null; echo $? > %s.a) & "
                        "(%s %s -n 2 -o %s " TINY " --seed 2 2>/dev/null; echo $? > %s.b) & wait",
                        bin, recipe, ds, ds, bin, recipe, ds, ds);
        REQUIRE(rc == 0, "race shell");
        char fa[4300], fb[4300];
        sp_pathf(fa, sizeof fa, "%s.a", ds);
        sp_pathf(fb, sizeof fb, "%s.b", ds);
        char *a = gu_read(fa, NULL), *b = gu_read(fb, NULL);
        int ea = a ? atoi(a) : -1, eb = b ? atoi(b) : -1;
        free(a);
        free(b);
        both += ea == 0 && eb == 0;
        CHECK((ea == 0 && eb == 3) || (ea == 3 && eb == 0), "race %d: exits %d and %d (want 0 and 3)", k, ea, eb);
        uint64_t s = lock_seed(ds);
        if (!records_of_seed(ds, s, 2)) mixed++;
    }
    CHECK(both == 0 && mixed == 0, "race: %d of %d both succeeded, %d mixed", both, reps, mixed);
    printf("race: %d pairs of runs (seeds 1 and 2, one folder): one wins, the other exits 3, none mixed\n", reps);
}

/* ---- 4. a lost lock, a different seed, tampered records, the manifest ------------------ */

static void write_json(const char *path, cJSON *j)
{
    char *t = cJSON_PrintUnformatted(j);
    sp_err e;
    REQUIRE(t && sp_file_write_atomic(path, t, strlen(t), &e) == 0, "write %s", path);
    cJSON_free(t);
}

static void test_lock_and_records(void)
{
    char ds[4200], ref[4200], p[4300], errf[4200];
    sp_pathf(ds, sizeof ds, "%s/lock", work);
    sp_pathf(ref, sizeof ref, "%s/lock_ref", work);
    sp_pathf(errf, sizeof errf, "%s/lock.err", work);
    REQUIRE(gu_run(NULL, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true 2>/dev/null", bin, recipe, ref) == 0, "ref");
    REQUIRE(gu_run(NULL, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true 2>/dev/null", bin, recipe, ds) == 0, "run");
    char lockp[4300], *lock0;
    sp_pathf(lockp, sizeof lockp, "%s/recipe.lock.toml", ds);
    lock0 = gu_read(lockp, NULL);
    REQUIRE(lock0, "lock written");

    /* the lock removed, another seed: refused, nothing rewritten */
    remove(lockp);
    int rc = gu_run(errf, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true --seed 5", bin, recipe, ds);
    CHECK(rc == 3 && contains(errf, "another recipe, seed"), "lost lock + --seed 5: exit %d", rc);
    CHECK(!sp_path_exists(lockp), "a lock claiming seed 5 was written over seed-0 samples");
    CHECK(same_dataset(ref, ds, 0), "samples changed by a refused run");
    /* the same seed again: accepted, the lock comes back as it was */
    rc = gu_run(NULL, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true 2>/dev/null", bin, recipe, ds);
    char *lock1 = gu_read(lockp, NULL);
    CHECK(rc == 0 && lock1 && !strcmp(lock0, lock1), "lost lock, same recipe: exit %d, lock restored", rc);
    free(lock1);
    /* an existing lock is never rewritten, and a different recipe is refused by it */
    struct stat st0, st1;
    stat(lockp, &st0);
    rc = gu_run(errf, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true --set image.spp=2", bin, recipe, ds);
    stat(lockp, &st1);
    CHECK(rc == 3 && contains(errf, "different recipe"), "other recipe into the folder: exit %d", rc);
    CHECK(st0.st_ino == st1.st_ino && st0.st_mtime == st1.st_mtime, "lock rewritten");

    /* an emptied crc32 map: the sample is made again (its image had been deleted) */
    sp_pathf(p, sizeof p, "%s/records/000001.json", ds);
    char *t = gu_read(p, NULL);
    cJSON *j = cJSON_Parse(t);
    free(t);
    REQUIRE(j, "record parses");
    cJSON_ReplaceItemInObjectCaseSensitive(j, "crc32", cJSON_CreateObject());
    write_json(p, j);
    cJSON_Delete(j);
    sp_pathf(p, sizeof p, "%s/images/000001.png", ds);
    remove(p);
    rc = gu_run(NULL, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true 2>/dev/null", bin, recipe, ds);
    CHECK(rc == 0 && sp_path_exists(p) && same_dataset(ref, ds, 0), "emptied crc32 map: sample not rebuilt");

    /* a record of another recipe (its hash changed): refused, naming the record */
    sp_pathf(p, sizeof p, "%s/records/000002.json", ds);
    t = gu_read(p, NULL);
    j = cJSON_Parse(t);
    free(t);
    cJSON_ReplaceItemInObjectCaseSensitive(j, "recipe", cJSON_CreateString("deadbeef"));
    write_json(p, j);
    cJSON_Delete(j);
    rc = gu_run(errf, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true", bin, recipe, ds);
    CHECK(rc == 3 && contains(errf, "records/000002.json"), "foreign record: exit %d", rc);
    remove(p);
    REQUIRE(gu_run(NULL, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true 2>/dev/null", bin, recipe, ds) == 0, "rebuild");

    /* an annotation without width (CRC fixed up so it counts as done): a clear error, no crash */
    sp_pathf(p, sizeof p, "%s/annotations/000003.json", ds);
    t = gu_read(p, NULL);
    j = cJSON_Parse(t);
    free(t);
    cJSON_DeleteItemFromObjectCaseSensitive(j, "width");
    write_json(p, j);
    cJSON_Delete(j);
    t = gu_read(p, NULL);
    char hex[9];
    snprintf(hex, sizeof hex, "%08lx", crc32(0, (const Bytef *)t, (uInt)strlen(t)));
    free(t);
    char rp[4300];
    sp_pathf(rp, sizeof rp, "%s/records/000003.json", ds);
    t = gu_read(rp, NULL);
    j = cJSON_Parse(t);
    free(t);
    cJSON_ReplaceItemInObjectCaseSensitive(cJSON_GetObjectItemCaseSensitive(j, "crc32"),
                                           "annotations/000003.json", cJSON_CreateString(hex));
    write_json(rp, j);
    cJSON_Delete(j);
    rc = gu_run(errf, "%s %s -n 4 -o %s " TINY " --set outputs.coco=true", bin, recipe, ds);
    CHECK(rc == 3 && contains(errf, "annotations/000003.json"), "COCO export of a bad annotation: exit %d", rc);

    /* the manifest lists every record, also after a shorter run, and is rebuilt when lost */
    char man[4300];
    sp_pathf(man, sizeof man, "%s/manifest.jsonl", ref);
    remove(man);
    rc = gu_run(NULL, "%s %s -n 2 -o %s " TINY " --set outputs.coco=true 2>/dev/null", bin, recipe, ref);
    t = gu_read(man, NULL);
    int lines = 0;
    for (const char *c = t; c && *c; c++) lines += *c == '\n';
    CHECK(rc == 0 && lines == 4, "manifest after a -n 2 run of a 4-sample set: %d lines", lines);
    free(t);
    /* --only with a huge -n renders one sample, no scan over the count */
    rc = gu_run(NULL, "timeout 600 %s %s -n 1000000000 --only 1 -o %s " TINY " --set outputs.coco=true 2>/dev/null",
                bin, recipe, ref);
    CHECK(rc == 0, "--only 1 with -n 1e9: exit %d", rc);
    free(lock0);
    printf("lock and records: lost lock + other seed refused (3), lock restored, foreign record refused, "
           "emptied CRCs rebuilt, bad annotation is an error, manifest from records\n");
}

/* ---- 5. stale temporaries: only this host's dead processes', or old ones --------------- */

static void touch_file(const char *path, long age_s)
{
    FILE *f = fopen(path, "wb");
    REQUIRE(f, "create %s", path);
    fputs("partial", f);
    fclose(f);
    if (age_s) {
        struct timeval tv[2];
        gettimeofday(&tv[0], NULL);
        tv[0].tv_sec -= age_s;
        tv[1] = tv[0];
        utimes(path, tv);
    }
}

static void test_stale_temps(void)
{
    char ds[4200], img[4300], tmp[4400];
    sp_pathf(ds, sizeof ds, "%s/stale", work);
    REQUIRE(gu_run(NULL, "%s %s -n 1 -o %s " TINY " 2>/dev/null", bin, recipe, ds) == 0, "run");
    sp_pathf(img, sizeof img, "%s/images/000000.png", ds);
    sp_err e;
    REQUIRE(sp_file_tmp_name(img, tmp, sizeof tmp, &e) == 0, "tmp name");
    /* our host key from a name this process made: ".tmp.<host>.<pid>.<token>" */
    const char *t = strstr(tmp, ".tmp.");
    char host[9];
    memcpy(host, t + 5, 8);
    host[8] = 0;
    pid_t dead = fork();
    if (dead == 0) _exit(0);
    waitpid(dead, NULL, 0);
    char mine_dead[4400], other_fresh[4400], other_old[4400], legacy[4400], mine_live[4400];
    sp_pathf(mine_dead, sizeof mine_dead, "%s.tmp.%s.%ld.00000001", img, host, (long)dead);
    sp_pathf(mine_live, sizeof mine_live, "%s.tmp.%s.%ld.00000002", img, host, (long)getpid());
    sp_pathf(other_fresh, sizeof other_fresh, "%s.tmp.%08x.%ld.00000003", img,
             (unsigned)strtoul(host, NULL, 16) ^ 1u, (long)dead);
    sp_pathf(other_old, sizeof other_old, "%s.tmp.%08x.%ld.00000004", img,
             (unsigned)strtoul(host, NULL, 16) ^ 1u, (long)dead);
    sp_pathf(legacy, sizeof legacy, "%s.tmp.%ld", img, (long)dead);
    touch_file(mine_dead, 0);
    touch_file(mine_live, 0);
    touch_file(other_fresh, 0);
    touch_file(other_old, 3 * 24 * 3600);
    touch_file(legacy, 0);
    REQUIRE(gu_run(NULL, "%s %s -n 1 -o %s " TINY " 2>/dev/null", bin, recipe, ds) == 0, "resume");
    CHECK(!sp_path_exists(mine_dead), "this host's temp of a dead process kept");
    CHECK(sp_path_exists(mine_live), "this host's temp of a live process removed");
    CHECK(sp_path_exists(other_fresh), "another host's (or PID namespace's) fresh temp removed");
    CHECK(!sp_path_exists(other_old), "another host's 3-day-old temp kept");
    CHECK(sp_path_exists(legacy), "an unknown temp name removed before it is old");
    remove(mine_live);
    remove(other_fresh);
    remove(legacy);
    printf("stale temps: dead local removed, live local kept, other host fresh kept, other host old removed\n");

    /* shards in separate PID namespaces writing one folder at once (webdataset: a shard's
     * temporary lives while its samples render) */
    if (geteuid() != 0 || gu_run(NULL, "unshare --pid --fork true 2>/dev/null") != 0) {
        printf("SKIP PID-namespace shards: unshare --pid needs root\n");
        skipped = 1;
        return;
    }
    char a[4200], b[4200];
    sp_pathf(a, sizeof a, "%s/pidns", work);
    sp_pathf(b, sizeof b, "%s/pidns_ref", work);
    const char *W = "--set dataset.layout=webdataset --set dataset.shard_size=2 --set image.spp=4";
    int rc = gu_run(NULL, "(unshare --pid --fork %s %s -n 8 -o %s " TINY " %s --shard 0/2 2>/dev/null; echo $? > %s.0) & "
                    "(sleep 0.5; unshare --pid --fork %s %s -n 8 -o %s " TINY " %s --shard 1/2 2>/dev/null; echo $? > %s.1) & wait",
                    bin, recipe, a, W, a, bin, recipe, a, W, a);
    REQUIRE(rc == 0, "pidns shell");
    char f0[4300], f1[4300];
    sp_pathf(f0, sizeof f0, "%s.0", a);
    sp_pathf(f1, sizeof f1, "%s.1", a);
    char *x0 = gu_read(f0, NULL), *x1 = gu_read(f1, NULL);
    CHECK(x0 && x1 && atoi(x0) == 0 && atoi(x1) == 0, "PID-namespace shards: exits %s %s", x0 ? x0 : "?", x1 ? x1 : "?");
    free(x0);
    free(x1);
    REQUIRE(gu_run(NULL, "%s %s -n 8 -o %s " TINY " %s 2>/dev/null", bin, recipe, b, W) == 0, "ref");
    CHECK(same_dataset(b, a, 1), "PID-namespace shards differ from one run");
    printf("PID-namespace shards 0/2 and 1/2 into one folder: both succeed, equal to one run\n");
}

/* ---- 6. the cost estimate and progress within a sample --------------------------------- */

static void test_cost_and_progress(void)
{
    char errf[4200], ds[4200];
    sp_pathf(errf, sizeof errf, "%s/cost.err", work);
    sp_pathf(ds, sizeof ds, "%s/cost", work);
    /* a run prints its estimate before the first sample */
    int rc = gu_run(errf, "%s %s -n 1 -o %s " TINY, bin, recipe, ds);
    CHECK(rc == 0 && contains(errf, "1 sample to make at 64x64, 1 spp: about"), "estimate line");
    /* on a terminal the line shows the sample in progress (script gives the run a pty) */
    char out[4200];
    sp_pathf(out, sizeof out, "%s/progress.txt", work);
    rc = gu_run(NULL, "script -qfec \"%s %s -n 1 -o %s_tty --set image.width=256 --set image.height=256 "
                "--set image.spp=64 --set hair.style=short\" %s >/dev/null", bin, recipe, ds, out);
    CHECK(rc == 0 && contains(out, "sample 1:") && contains(out, "%"), "progress within a sample on a tty");
}

/* ---- 7. bad input files: a truncated HDRI, a truncated gzip recipe ------------------- */

static void test_bad_inputs(void)
{
    char hdr[4200], bad[4200], ds[4200], errf[4200], gz[4200];
    sp_pathf(hdr, sizeof hdr, "%s/env.exr", work);
    sp_pathf(bad, sizeof bad, "%s/env_truncated.exr", work);
    sp_pathf(ds, sizeof ds, "%s/badhdri", work);
    sp_pathf(errf, sizeof errf, "%s/bad.err", work);
    /* a real lat-long EXR, and a copy cut in half */
    float px[64 * 32 * 3];
    for (int i = 0; i < 64 * 32 * 3; i++) px[i] = 0.2f + 0.6f * (float)(i % 7) / 7.0f;
    sp_err e;
    REQUIRE(img_write_float(hdr, 64, 32, 3, px, 1, &e) == 0, "%s", e.msg);
    size_t len;
    char *d = gu_read(hdr, &len);
    REQUIRE(d && sp_file_write_atomic(bad, d, len / 2, &e) == 0, "truncated copy");
    free(d);
    int rc = gu_run(errf, "%s %s -n 2 -o %s " TINY " --set lighting.hdri=\\\"%s\\\"", bin, recipe, ds, hdr);
    CHECK(rc == 0, "a good HDRI by path: exit %d", rc);
    char ds2[4300];
    sp_pathf(ds2, sizeof ds2, "%s_2", ds);
    rc = gu_run(errf, "%s %s -n 2 -o %s " TINY " --set lighting.hdri=\\\"%s\\\"", bin, recipe, ds2, bad);
    CHECK(rc == 3 && contains(errf, "env_truncated.exr"), "truncated HDRI: exit %d (want 3, naming the file)", rc);
    char rec[4400];
    sp_pathf(rec, sizeof rec, "%s/records", ds2);
    CHECK(count_named(rec, ".json") == 0, "a sample was written with a broken HDRI");

    /* a gzip-compressed recipe cut short: an error, not a recipe with keys missing */
    sp_pathf(gz, sizeof gz, "%s/recipe.toml.gz", work);
    REQUIRE(gu_run(NULL, "gzip -c %s | head -c 300 > %s", recipe, gz) == 0, "gzip");
    rc = gu_run(errf, "%s check %s", bin, gz);
    CHECK(rc == 3 && contains(errf, "truncated"), "truncated gzip recipe: exit %d", rc);
    /* a dataset folder given where a recipe belongs: a clear error pointing at view */
    rc = gu_run(errf, "%s preview %s -n 1", bin, ds);
    CHECK(rc == 3 && contains(errf, "is a folder") && contains(errf, "sphear-gen view"), "preview DIR: exit %d", rc);
    printf("bad inputs: truncated HDRI exit 3 naming it, no sample; truncated gzip recipe exit 3; "
           "preview of a folder exit 3 pointing at view\n");
}

/* ---- 8. durability: every file synced before its rename, every folder after it -------- */

/* Reads an strace log of one run (syscalls openat, close, fsync, rename, link) and checks that
 * every rename or link of a temporary was preceded by an fsync of that temporary and followed
 * by an fsync of the folder, and that each sample's record is renamed after its files. */
static void check_trace(const char *trace)
{
    FILE *f = fopen(trace, "r");
    REQUIRE(f, "open %s", trace);
    static char fdpath[1024][512];
    static char synced[256][512], pending[256][512];
    int nsynced = 0, npending = 0, renames = 0, bad_file = 0, bad_order = 0;
    int last_data_rename = -1, record_rename = -1, k = 0;
    char line[2048];
    while (fgets(line, sizeof line, f)) {
        char *c = strchr(line, ' '); /* after the pid column (padded with spaces) */
        if (!c) continue;
        while (*c == ' ') c++;
        char a[512], b[512];
        int fd;
        if (sscanf(c, "openat(%*[^\"]\"%511[^\"]\"%*[^=]= %d", a, &fd) == 2 && fd >= 0 && fd < 1024) {
            snprintf(fdpath[fd], sizeof fdpath[fd], "%s", a);
        } else if (sscanf(c, "close(%d)", &fd) == 1 && fd >= 0 && fd < 1024) {
            fdpath[fd][0] = 0;
        } else if (sscanf(c, "fsync(%d)", &fd) == 1 && fd >= 0 && fd < 1024) {
            if (nsynced < 256) snprintf(synced[nsynced++], 512, "%s", fdpath[fd]);
            int w = 0; /* renames whose folder this syncs are done */
            for (int i = 0; i < npending; i++) {
                char d[512];
                memcpy(d, pending[i], sizeof d);
                d[sizeof d - 1] = 0;
                char *sl = strrchr(d, '/');
                if (sl) *sl = 0;
                if (strcmp(d, fdpath[fd])) memmove(pending[w++], pending[i], 512);
            }
            npending = w;
        } else if (sscanf(c, "rename(\"%511[^\"]\", \"%511[^\"]\"", a, b) == 2 ||
                   sscanf(c, "link(\"%511[^\"]\", \"%511[^\"]\"", a, b) == 2) {
            renames++;
            int ok = 0;
            for (int i = 0; i < nsynced && !ok; i++) ok = !strcmp(synced[i], a);
            if (!ok) { bad_file++; fprintf(stderr, "renamed without fsync: %s\n", a); }
            if (npending < 256) snprintf(pending[npending++], 512, "%s", b);
            if (strstr(b, "/records/")) record_rename = k;
            else if (strstr(b, "/images/") || strstr(b, "/masks/") || strstr(b, "/annotations/")) {
                last_data_rename = k;
                if (record_rename >= 0) bad_order++;
            }
            k++;
        }
    }
    fclose(f);
    CHECK(renames >= 6, "trace has %d renames", renames);
    CHECK(bad_file == 0, "%d files renamed before they were synced", bad_file);
    CHECK(npending == 0, "%d renames not followed by a sync of their folder (first: %s)", npending,
          npending ? pending[0] : "");
    CHECK(record_rename > last_data_rename && bad_order == 0, "the record must come after the sample's files");
    printf("durability: %d renames, each after an fsync of its file and followed by one of its folder; "
           "the record last\n", renames);
}

static void test_durability(void)
{
    if (gu_run(NULL, "strace -qq -e trace=fsync true 2>/dev/null") != 0) {
        printf("SKIP durability: strace cannot trace here (not installed or ptrace not allowed)\n");
        skipped = 1;
        return;
    }
    char ds[4200], tr[4200];
    sp_pathf(ds, sizeof ds, "%s/durable", work);
    sp_pathf(tr, sizeof tr, "%s/durable.trace", work);
    /* LeakSanitizer cannot run under ptrace: leaks are checked by every other case */
    int rc = gu_run(NULL, "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 strace -f -qq -e "
                    "trace=openat,close,fsync,fdatasync,rename,link -o %s %s %s -n 1 -o %s " TINY
                    " 2>/dev/null", tr, bin, recipe, ds);
    REQUIRE(rc == 0, "traced run exit %d", rc);
    check_trace(tr);
}

int main(void)
{
    bin = sp_test_need_env("SPHEAR_BIN");
    const char *src = sp_test_need_env("SPHEAR_SOURCE_DIR");
    sp_test_need_env("SPHEAR_MODEL");
    static char rp[4096];
    snprintf(rp, sizeof rp, "%s/recipes/quickstart.toml", src);
    recipe = rp;
    snprintf(work, sizeof work, "%s/test_gen_faults", sp_test_env("TMPDIR_FAULTS", "."));
    gu_run(NULL, "rm -rf %s", work);
    sp_err e;
    REQUIRE(sp_mkdirs(work, &e) == 0, "%s", e.msg);
    char abs[4096];
    REQUIRE(realpath(work, abs), "realpath");
    snprintf(work, sizeof work, "%s", abs);

    /* SPHEAR_FAULTS_ONLY=name runs one case (for working on it); ctest runs them all */
    const char *only = sp_test_env("SPHEAR_FAULTS_ONLY", "");
    static const struct { const char *name; void (*fn)(void); } cases[] = {
        {"write", test_write_failures}, {"full_disk", test_full_disk}, {"race", test_race},
        {"lock", test_lock_and_records}, {"stale", test_stale_temps},
        {"cost", test_cost_and_progress}, {"inputs", test_bad_inputs}, {"durability", test_durability}};
    for (size_t k = 0; k < sizeof cases / sizeof *cases; k++)
        if (!*only || !strcmp(only, cases[k].name)) cases[k].fn();
    int r = sp_test_result();
    if (r == 0) gu_run(NULL, "rm -rf %s", work);
    if (r == 0 && skipped) {
        printf("some cases were SKIPPED (see above)\n");
        return 77;
    }
    return r;
}
