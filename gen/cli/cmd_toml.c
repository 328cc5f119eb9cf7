/* cmd_toml: `sphear-gen toml-decode` (the toml-test decoder protocol: TOML on stdin, tagged
 * JSON on stdout and exit 0, or a message on stderr and exit 1; --batch decodes many files in
 * one process for the suite test). `sphear-gen check` lives in cmd_run.c, so that it reads
 * its command line with the same parser as a run. */
#include "cmd.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "toml.h"

/* Decodes one document: tagged JSON to out and 0, or the message to errf and 1. */
static int decode_one(const char *buf, size_t len, const char *name, FILE *out, FILE *errf)
{
    sp_err err;
    tml_doc *doc;
    if (tml_parse(buf, len, name, &doc, &err)) {
        fprintf(errf, "%s\n", err.msg);
        return CMD_EXIT_FAIL;
    }
    int rc = tml_write_tagged_json(doc, out);
    tml_free(doc);
    return rc ? CMD_EXIT_FAIL : CMD_EXIT_OK;
}

static char *read_stream(FILE *f, size_t *len)
{
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    if (!buf) return NULL;
    for (;;) {
        if (n == cap) {
            char *nb = realloc(buf, cap *= 2);
            if (!nb) { free(buf); return NULL; }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    *len = n;
    return buf;
}

/* --batch: file names on stdin, one a line; for each, "@@ EXIT LENGTH NAME\n" then LENGTH
 * bytes (the tagged JSON, or the error message) and a newline. The same decoder as the
 * one-document protocol in one process, for running whole suites quickly. */
static int decode_batch(void)
{
    char line[4096];
    while (fgets(line, sizeof line, stdin)) {
        line[strcspn(line, "\r\n")] = 0;
        if (!line[0]) continue;
        char *payload = NULL;
        size_t plen = 0;
        FILE *m = open_memstream(&payload, &plen);
        if (!m) return CMD_EXIT_FAIL;
        FILE *f = fopen(line, "rb");
        int rc;
        if (!f) {
            fprintf(m, "%s: cannot open", line);
            rc = CMD_EXIT_FAIL;
        } else {
            size_t len;
            char *buf = read_stream(f, &len);
            fclose(f);
            rc = buf ? decode_one(buf, len, line, m, m) : CMD_EXIT_FAIL;
            free(buf);
        }
        fclose(m);
        printf("@@ %d %zu %s\n", rc, plen, line);
        fwrite(payload, 1, plen, stdout);
        fputc('\n', stdout);
        free(payload);
    }
    return ferror(stdout) ? CMD_EXIT_FAIL : CMD_EXIT_OK;
}

int cmd_toml_decode(int argc, char **argv)
{
    if (argc == 2 && !strcmp(argv[1], "--batch")) return decode_batch();
    if (argc > 1) {
        fprintf(stderr, "usage: sphear-gen toml-decode < FILE.toml   (toml-test decoder protocol)\n"
                        "       sphear-gen toml-decode --batch < LIST (file names, one a line)\n");
        return CMD_EXIT_USAGE;
    }
    size_t len;
    char *buf = read_stream(stdin, &len);
    if (!buf) return CMD_EXIT_FAIL;
    int rc = decode_one(buf, len, "stdin", stdout, stderr);
    free(buf);
    return rc;
}
