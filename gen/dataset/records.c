/* records: listing DIR/records; see records.h. */
#include "records.h"

#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "sp_file.h"

int64_t rec_index(const char *name)
{
    const char *dot = strrchr(name, '.');
    if (!dot || strcmp(dot, ".json") || dot == name) return -1;
    int64_t v = 0;
    for (const char *c = name; c < dot; c++) {
        if (*c < '0' || *c > '9' || v > INT64_MAX / 10 - 10) return -1;
        v = v * 10 + (*c - '0');
    }
    return v;
}

int rec_cmp_index(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

int rec_list(const char *dir, int64_t **idx, size_t *n, sp_err *err)
{
    char d[4096];
    *idx = NULL;
    *n = 0;
    if (sp_pathf(d, sizeof d, "%s/records", dir)) return sp_err_set(err, "%s: path too long", dir);
    DIR *dh = opendir(d);
    if (!dh)
        return sp_err_input(err, "%s: cannot open (%s); is this a sphear-gen dataset?", d, strerror(errno));
    size_t cap = 0;
    struct dirent *e;
    while ((e = readdir(dh))) {
        int64_t i = rec_index(e->d_name);
        if (i < 0) continue;
        if (*n == cap) {
            cap = cap ? 2 * cap : 1024;
            int64_t *ni = realloc(*idx, cap * sizeof *ni);
            if (!ni) {
                closedir(dh);
                free(*idx);
                *idx = NULL;
                *n = 0;
                return sp_err_set(err, "out of memory");
            }
            *idx = ni;
        }
        (*idx)[(*n)++] = i;
    }
    closedir(dh);
    if (*n > 1) qsort(*idx, *n, sizeof **idx, rec_cmp_index);
    return 0;
}
