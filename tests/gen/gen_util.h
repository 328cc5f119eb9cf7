/* Helpers for the generator's end-to-end tests: run the real binary, compare trees. */
#ifndef GEN_UTIL_H
#define GEN_UTIL_H

#include <dirent.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "sp_file.h"
#include "sp_test.h"

/* Runs a shell command (formatted), returns its exit code; stderr goes to err_path if given. */
static inline int gu_run(const char *err_path, const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    char full[8400];
    if (err_path) snprintf(full, sizeof full, "%s 2>%s", cmd, err_path);
    else snprintf(full, sizeof full, "%s", cmd);
    int st = system(full);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128;
}

static inline char *gu_read(const char *path, size_t *len)
{
    char *d = NULL;
    sp_err e;
    if (sp_file_read_all(path, &d, len, &e)) return NULL;
    return d;
}

/* 1 if the two files exist and have identical bytes. */
static inline int gu_same_file(const char *a, const char *b)
{
    size_t la, lb;
    char *da = gu_read(a, &la), *db = gu_read(b, &lb);
    int same = da && db && la == lb && !memcmp(da, db, la);
    free(da);
    free(db);
    return same;
}

/* Compares every regular file of a/sub with b/sub; returns the number of files compared, or
 * -1 on the first difference or missing file (printed). */
static inline int gu_same_dir(const char *a, const char *b, const char *sub)
{
    char da[4096], db[4096];
    sp_pathf(da, sizeof da, "%s/%s", a, sub);
    sp_pathf(db, sizeof db, "%s/%s", b, sub);
    DIR *d = opendir(da);
    if (!d) { fprintf(stderr, "cannot open %s\n", da); return -1; }
    struct dirent *e;
    int n = 0;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        char fa[8300], fb[8300];
        sp_pathf(fa, sizeof fa, "%s/%s", da, e->d_name);
        sp_pathf(fb, sizeof fb, "%s/%s", db, e->d_name);
        if (!gu_same_file(fa, fb)) {
            fprintf(stderr, "differ: %s vs %s\n", fa, fb);
            closedir(d);
            return -1;
        }
        n++;
    }
    closedir(d);
    return n;
}

#endif
