/* test_write_faults: image writers under a file-size limit and on a full disk.
 *
 * A writer that cannot store the whole file must say so, name the file, and leave nothing
 * behind: neither the final name nor a temporary sibling. Each case runs in a forked child so
 * that the limit (RLIMIT_FSIZE, with SIGXFSZ ignored as a careful shell does) stays out of
 * this process; the child also arms alarm(60), so a writer that hangs (OpenEXR's error
 * handler once deadlocked on its own context mutex) kills the child with SIGALRM and is
 * reported as a hang. That is a hang detector, not a timing assert. This process itself never
 * calls OpenImageIO: its thread pool would not survive a fork (a child of a process with pool
 * threads deadlocks on their locks), so every encode happens in a child.
 *
 * Full disk needs root to mount a tmpfs: a 12 KiB one filled to the last byte (nothing fits,
 * not even an EXR header), then a 256 KiB one that holds a header but not the pixels. Without
 * root, or where mount(2) is refused, that part is skipped with a message and exit code 77
 * (SKIP_RETURN_CODE in extra.cmake); the limit tests still run and still fail the test if
 * they fail. */
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "exr.h"
#include "img.h"
#include "sp_err.h"
#include "sp_file.h"
#include "sp_rng.h"
#include "sp_test.h"

enum { SKIP = 77, W = 256, H = 256 };

/* Noise: no encoder can make it small, so the file size is predictable from the pixels. */
static uint8_t *noise_u8(size_t n, uint64_t seed)
{
    uint8_t *p = malloc(n);
    REQUIRE(p, "oom");
    sp_rng r = sp_rng_make(seed, 1);
    for (size_t i = 0; i < n; i++) p[i] = (uint8_t)(sp_rng_u32(&r) >> 24);
    return p;
}

static float *noise_f(size_t n, uint64_t seed)
{
    float *p = malloc(n * sizeof *p);
    REQUIRE(p, "oom");
    sp_rng r = sp_rng_make(seed, 2);
    for (size_t i = 0; i < n; i++) p[i] = (float)(sp_rng_d01(&r) * 100.0);
    return p;
}

/* Entries of dir other than "keep" (NULL: none kept); prints them. */
static int dir_leftovers(const char *dir, const char *keep)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        if (keep && !strcmp(e->d_name, keep)) continue;
        fprintf(stderr, "  left behind: %s/%s\n", dir, e->d_name);
        n++;
    }
    closedir(d);
    return n;
}

/* One write case, in the child: the write must fail, name the file, leave nothing. */
typedef enum { K_PNG, K_JPEG, K_EXR_OIIO, K_EXR_CORE } kind;
static const char *const k_name[] = {"test.png", "test.jpg", "test.exr", "masks.exr"};

typedef struct fixture {
    uint8_t *rgb8;
    float *rgbf;
    float *plane[3];
} fixture;

static int do_write(kind k, const char *path, const fixture *fx, int w, int h, sp_err *err)
{
    switch (k) {
    case K_PNG: return img_write_u8(path, w, h, 3, fx->rgb8, 0, err);
    case K_JPEG: return img_write_u8(path, w, h, 3, fx->rgb8, 100, err);
    case K_EXR_OIIO: return img_write_float(path, w, h, 3, fx->rgbf, 0, err);
    case K_EXR_CORE: {
        exr_channel ch[] = {{"R", EXR_T_FLOAT, fx->plane[0]}, {"G", EXR_T_FLOAT, fx->plane[1]},
                            {"label", EXR_T_UINT, fx->plane[2]}};
        return exr_write(path, w, h, 3, ch, err);
    }
    }
    return -1;
}

/* Child body: returns the exit code (0 as expected, 1 failed). */
static int expect_failure(kind k, const char *dir, const char *keep, const fixture *fx, int w, int h)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, k_name[k]);
    sp_err err = {{0}, SP_ERR_RUNTIME};
    int rc = do_write(k, path, fx, w, h, &err);
    int bad = 0;
    if (rc != -1) {
        fprintf(stderr, "  %s: write returned %d, expected -1 (the file cannot fit)\n", path, rc);
        bad = 1;
    } else {
        printf("  %s: %s\n", k_name[k], err.msg);
        if (!strstr(err.msg, path)) {
            fprintf(stderr, "  %s: error does not name the file: %s\n", path, err.msg);
            bad = 1;
        }
    }
    if (sp_path_exists(path)) {
        fprintf(stderr, "  %s: exists after a failed write\n", path);
        bad = 1;
    }
    if (dir_leftovers(dir, keep) != 0) bad = 1;
    return bad;
}

/* Runs fn in a child under alarm(60); 0 when the child exits 0. */
typedef int (*child_fn)(const void *arg);

static int in_child(const char *what, child_fn fn, const void *arg)
{
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    REQUIRE(pid >= 0, "fork: %s", strerror(errno));
    if (pid == 0) {
        alarm(60);
        int rc = fn(arg);
        fflush(stdout);
        fflush(stderr);
        _exit(rc);
    }
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
    if (WIFSIGNALED(st)) {
        int sig = WTERMSIG(st);
        CHECK(0, "%s: child killed by signal %d%s", what, sig, sig == SIGALRM ? " (hung for 60 s)" : "");
        return -1;
    }
    CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 0, "%s: child exit status %d", what, WEXITSTATUS(st));
    return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? 0 : -1;
}

/* ---- RLIMIT_FSIZE ------------------------------------------------------------------------ */

enum { LIMIT = 40 * 1024 };

typedef struct limit_case {
    const fixture *fx;
    const char *dir;
} limit_case;

static int limit_child(const void *arg)
{
    const limit_case *lc = arg;
    signal(SIGXFSZ, SIG_IGN);
    struct rlimit rl = {LIMIT, LIMIT};
    if (setrlimit(RLIMIT_FSIZE, &rl) != 0) {
        fprintf(stderr, "setrlimit: %s\n", strerror(errno));
        return 1;
    }
    int bad = 0;
    for (int k = K_PNG; k <= K_EXR_CORE; k++) bad |= expect_failure((kind)k, lc->dir, NULL, lc->fx, W, H);

    /* What fits under the limit is still written, whole. */
    char path[4096];
    snprintf(path, sizeof path, "%s/small.png", lc->dir);
    sp_err err = {{0}, SP_ERR_RUNTIME};
    if (img_write_u8(path, 8, 8, 3, lc->fx->rgb8, 0, &err) != 0) {
        fprintf(stderr, "  a small PNG under the limit failed: %s\n", err.msg);
        bad = 1;
    } else {
        int w, h, c;
        float *f;
        if (img_read_float(path, &w, &h, &c, &f, &err) != 0 || w != 8 || h != 8 || c != 3) {
            fprintf(stderr, "  small PNG does not read back: %s\n", err.msg);
            bad = 1;
        } else {
            free(f);
        }
        remove(path);
    }
    return bad;
}

/* The files must really be too big for the limit, or the test proves nothing. */
static int sizes_child(const void *arg)
{
    const fixture *fx = arg;
    sp_err err = {{0}, SP_ERR_RUNTIME};
    void *b;
    size_t len[3];
    int rc = img_encode_u8("png", W, H, 3, fx->rgb8, 0, &b, &len[0], &err);
    if (rc == 0) free(b);
    if (rc == 0 && (rc = img_encode_u8("jpg", W, H, 3, fx->rgb8, 100, &b, &len[1], &err)) == 0) free(b);
    if (rc == 0 && (rc = img_encode_float("exr", W, H, 3, fx->rgbf, 0, &b, &len[2], &err)) == 0) free(b);
    if (rc) {
        fprintf(stderr, "encode: %s\n", err.msg);
        return 1;
    }
    printf("%dx%d noise: PNG %zu bytes, JPEG q100 %zu, EXR float %zu; RLIMIT_FSIZE %d\n", W, H, len[0],
           len[1], len[2], LIMIT);
    return !(len[0] > LIMIT && len[1] > LIMIT && len[2] > LIMIT);
}

static void test_fsize_limit(const fixture *fx)
{
    sp_err err = {{0}, SP_ERR_RUNTIME};
    REQUIRE(in_child("encoded sizes exceed the limit", sizes_child, fx) == 0, "the test images fit the limit");
    char dir[] = "test_out_img/fsize.XXXXXX";
    REQUIRE(sp_mkdirs("test_out_img", &err) == 0, "%s", err.msg);
    REQUIRE(mkdtemp(dir), "mkdtemp: %s", strerror(errno));
    limit_case lc = {fx, dir};
    in_child("RLIMIT_FSIZE writes", limit_child, &lc);
    CHECK(dir_leftovers(dir, NULL) == 0, "files left in %s", dir);
    rmdir(dir);
}

/* ---- full disk ----------------------------------------------------------------------------- */

typedef struct disk_case {
    const fixture *fx;
    const char *dir;
    const char *keep; /* the filler file */
    int w, h;
} disk_case;

static int disk_child(const void *arg)
{
    const disk_case *dc = arg;
    int bad = 0;
    for (int k = K_PNG; k <= K_EXR_CORE; k++) bad |= expect_failure((kind)k, dc->dir, dc->keep, dc->fx, dc->w, dc->h);
    return bad;
}

/* Fills the file system at dir to the last byte; 0 when it reports ENOSPC. */
static int fill(const char *path)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) return -1;
    char buf[512];
    memset(buf, 0x42, sizeof buf);
    int rc = -1;
    for (int i = 0; i < 1 << 16; i++) {
        size_t chunk = i < 64 ? sizeof buf : 1; /* then byte by byte for the last block */
        if (write(fd, buf, chunk) < 0) {
            rc = errno == ENOSPC ? 0 : -1;
            break;
        }
    }
    close(fd);
    return rc;
}

/* 1 if run, 0 if skipped. */
static int test_full_disk(const fixture *fx)
{
    if (geteuid() != 0) {
        printf("SKIP full-disk cases: not root, cannot mount a small tmpfs\n");
        return 0;
    }
    sp_err err = {{0}, SP_ERR_RUNTIME};
    REQUIRE(sp_mkdirs("test_out_img", &err) == 0, "%s", err.msg);
    const char *sizes[] = {"size=12k", "size=256k"};
    for (int s = 0; s < 2; s++) {
        char dir[] = "test_out_img/disk.XXXXXX";
        REQUIRE(mkdtemp(dir), "mkdtemp: %s", strerror(errno));
        if (mount("tmpfs", dir, "tmpfs", MS_NOSUID | MS_NODEV, sizes[s]) != 0) {
            printf("SKIP full-disk cases: mount -t tmpfs -o %s on %s: %s\n", sizes[s], dir, strerror(errno));
            rmdir(dir);
            return 0;
        }
        disk_case dc = {fx, dir, NULL, W, H};
        char filler[4200];
        if (s == 0) {
            /* Nothing fits: the disk is full before the first header byte. */
            snprintf(filler, sizeof filler, "%s/filler", dir);
            CHECK(fill(filler) == 0, "could not fill %s", dir);
            dc.keep = "filler";
            printf("tmpfs %s, filled:\n", sizes[s]);
        } else {
            /* Headers fit, pixels do not: 512x512 noise is ~800 KiB as PNG, EXR or JPEG q100. */
            dc.w = 2 * W;
            dc.h = 2 * H;
            printf("tmpfs %s, empty, %dx%d images:\n", sizes[s], dc.w, dc.h);
        }
        char what[64];
        snprintf(what, sizeof what, "full disk (%s)", sizes[s]);
        in_child(what, disk_child, &dc);
        if (umount(dir) != 0) {
            CHECK(0, "umount %s: %s", dir, strerror(errno));
            continue;
        }
        rmdir(dir);
    }
    return 1;
}

int main(void)
{
    size_t n = (size_t)(2 * W) * (2 * H);
    fixture fx;
    fx.rgb8 = noise_u8(n * 3, 1);
    fx.rgbf = noise_f(n * 3, 2);
    for (int c = 0; c < 3; c++) fx.plane[c] = noise_f(n, 3 + (uint64_t)c);

    test_fsize_limit(&fx);
    int ran = test_full_disk(&fx);

    free(fx.rgb8);
    free(fx.rgbf);
    for (int c = 0; c < 3; c++) free(fx.plane[c]);
    int rc = sp_test_result();
    if (rc == 0 && !ran) {
        printf("SKIP: the full-disk cases did not run (see above); the file-size limit cases passed\n");
        return SKIP;
    }
    return rc;
}
