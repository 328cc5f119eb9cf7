/* cmd_view: `sphear-gen view DIR` - look at a dataset already on disk (either layout) without
 * rendering: a contact sheet PNG (gen/dataset/viewer.h), or the HTML viewer in DIR/view/ (which every
 * run also writes; --html remakes it, e.g. for a dataset from an older build).
 * The whole command line is checked before any file is read. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cmd.h"
#include "viewer.h"

#define VIEW_MAX 1024

static const char view_usage[] =
    "usage: sphear-gen view DIR [-o sheet.png] [-n N | --only I[,J,...]]\n"
    "       sphear-gen view DIR --html [--max N]\n"
    "\n"
    "Contact sheet of an existing dataset (files or webdataset layout): per sample the image\n"
    "with its landmarks (green visible, red self-occluded, blue behind hair; outside the image\n"
    "not drawn), the segmentation tint and the template coordinates as RGB, with a legend.\n"
    "\n"
    "  -o PATH          sheet to write (default sheet.png)\n"
    "  -n N             the first N samples (default 16, at most 1024)\n"
    "  --only I,J,...   these sample indices\n"
    "  --html           (re)write the HTML viewer DIR/view/index.html instead\n"
    "  --max N          samples in the HTML viewer (default 500)\n"
    "\n"
    "Exit codes: 0 ok, 1 runtime failure, 2 bad command line, 3 missing or corrupt dataset.\n";

static int parse_int(const char *opt, const char *v, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long x = v ? strtol(v, &end, 10) : 0;
    if (!v || !*v || *end || errno || x < lo || x > hi) {
        fprintf(stderr, "sphear-gen view: %s expects an integer in %ld..%ld, got '%s'\n", opt, lo, hi,
                v ? v : "");
        return -1;
    }
    *out = x;
    return 0;
}

/* "3,5,12" -> indices; -1 on anything else. */
static int parse_only(const char *v, long *idx, int *n)
{
    *n = 0;
    if (!v || !*v) return -1;
    const char *p = v;
    for (;;) {
        char *end;
        errno = 0;
        if (*p < '0' || *p > '9') return -1;
        long x = strtol(p, &end, 10);
        if (errno || *n == VIEW_MAX) return -1;
        idx[(*n)++] = x;
        if (!*end) return 0;
        if (*end != ',') return -1;
        p = end + 1;
    }
}

int cmd_view(int argc, char **argv)
{
    const char *dir = NULL, *out = "sheet.png";
    long n = -1, max = 500;
    int html = 0, have_o = 0, have_max = 0, nonly = 0;
    static long only[VIEW_MAX];
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            fputs(view_usage, stdout);
            return CMD_EXIT_OK;
        } else if (!strcmp(s, "-o")) {
            if (!v || !*v) { fprintf(stderr, "sphear-gen view: -o expects a path\n"); return CMD_EXIT_USAGE; }
            out = v;
            have_o = 1;
            i++;
        } else if (!strcmp(s, "-n")) {
            if (parse_int("-n", v, 1, VIEW_MAX, &n)) return CMD_EXIT_USAGE;
            i++;
        } else if (!strcmp(s, "--only")) {
            if (parse_only(v, only, &nonly)) {
                fprintf(stderr, "sphear-gen view: --only expects sample indices I[,J,...], got '%s'\n",
                        v ? v : "");
                return CMD_EXIT_USAGE;
            }
            i++;
        } else if (!strcmp(s, "--max")) {
            if (parse_int("--max", v, 1, 1000000, &max)) return CMD_EXIT_USAGE;
            have_max = 1;
            i++;
        } else if (!strcmp(s, "--html")) {
            html = 1;
        } else if (s[0] == '-' && s[1]) {
            fprintf(stderr, "sphear-gen view: unknown option '%s'\n\n%s", s, view_usage);
            return CMD_EXIT_USAGE;
        } else if (!dir) {
            dir = s;
        } else {
            fprintf(stderr, "sphear-gen view: unexpected argument '%s'\n", s);
            return CMD_EXIT_USAGE;
        }
    }
    if (!dir) {
        fprintf(stderr, "sphear-gen view: missing DIR\n\n%s", view_usage);
        return CMD_EXIT_USAGE;
    }
    if (n > 0 && nonly) {
        fprintf(stderr, "sphear-gen view: -n and --only exclude each other\n");
        return CMD_EXIT_USAGE;
    }
    if (html && (have_o || n > 0 || nonly)) {
        fprintf(stderr, "sphear-gen view: --html writes DIR/view/ and takes only --max\n");
        return CMD_EXIT_USAGE;
    }
    if (!html && have_max) {
        fprintf(stderr, "sphear-gen view: --max goes with --html\n");
        return CMD_EXIT_USAGE;
    }
    sp_err err;
    if (html) {
        if (vw_write_html(dir, (int)max, &err)) {
            fprintf(stderr, "sphear-gen view: %s\n", err.msg);
            return cmd_exit_code(&err);
        }
        fprintf(stderr, "view: wrote %s/view/index.html\n", dir);
        return CMD_EXIT_OK;
    }
    vw_dataset *d;
    if (vw_open(dir, &d, &err)) {
        fprintf(stderr, "sphear-gen view: %s\n", err.msg);
        return cmd_exit_code(&err);
    }
    static size_t ks[VIEW_MAX];
    int count = 0, rc = CMD_EXIT_OK;
    if (nonly) {
        for (int i = 0; i < nonly; i++) {
            ptrdiff_t k = vw_find(d, only[i]);
            if (k < 0) {
                fprintf(stderr, "sphear-gen view: %s/records/%06ld.json: no such sample\n", dir, only[i]);
                vw_close(d);
                return CMD_EXIT_INPUT;
            }
            ks[count++] = (size_t)k;
        }
    } else {
        size_t want = n > 0 ? (size_t)n : 16;
        for (size_t k = 0; k < vw_count(d) && k < want; k++) ks[count++] = k;
        if (!count) {
            fprintf(stderr, "sphear-gen view: %s/records: no samples\n", dir);
            vw_close(d);
            return CMD_EXIT_INPUT;
        }
    }
    if (vw_write_sheet(d, ks, count, out, &err)) {
        fprintf(stderr, "sphear-gen view: %s\n", err.msg);
        rc = cmd_exit_code(&err);
    } else {
        fprintf(stderr, "view: wrote %s (%d samples)\n", out, count);
    }
    vw_close(d);
    return rc;
}
