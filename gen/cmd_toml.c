/* cmd_toml: `sphear-gen check` (validate a recipe, print it resolved) and
 * `sphear-gen toml-decode` (the toml-test decoder protocol: TOML on stdin, tagged JSON on
 * stdout and exit 0, or a message on stderr and exit 1). */
#include "cmd.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "recipe.h"
#include "toml.h"

int cmd_toml_decode(int argc, char **argv)
{
    (void)argv;
    if (argc > 1) {
        fprintf(stderr, "usage: sphear-gen toml-decode < FILE.toml\n");
        return CMD_EXIT_USAGE;
    }
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap);
    if (!buf) return CMD_EXIT_FAIL;
    for (;;) {
        if (len == cap) {
            char *nb = realloc(buf, cap *= 2);
            if (!nb) { free(buf); return CMD_EXIT_FAIL; }
            buf = nb;
        }
        size_t got = fread(buf + len, 1, cap - len, stdin);
        len += got;
        if (got == 0) break;
    }
    sp_err err;
    tml_doc *doc;
    int rc = tml_parse(buf, len, "stdin", &doc, &err);
    free(buf);
    if (rc) {
        fprintf(stderr, "%s\n", err.msg);
        return CMD_EXIT_FAIL;
    }
    rc = tml_write_tagged_json(doc, stdout);
    tml_free(doc);
    return rc ? CMD_EXIT_FAIL : CMD_EXIT_OK;
}

static const char check_usage[] =
    "usage: sphear-gen check RECIPE.toml [--set key.path=value]...\n"
    "       sphear-gen check --doc     (print the recipe reference as Markdown)\n"
    "Validates the recipe and prints it fully resolved (every key, defaults filled) as TOML.\n"
    "Exit codes: 0 valid, 2 bad command line, 3 invalid recipe (the message names\n"
    "file:line:column, the key path and what was expected).\n";

int cmd_check(int argc, char **argv)
{
    const char *path = NULL;
    const char **sets = calloc((size_t)argc + 1, sizeof *sets);
    int nsets = 0;
    if (!sets) return CMD_EXIT_FAIL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) {
            fputs(check_usage, stdout);
            free(sets);
            return CMD_EXIT_OK;
        } else if (!strcmp(a, "--doc")) {
            rcp_schema_markdown(stdout);
            free(sets);
            return CMD_EXIT_OK;
        } else if (!strcmp(a, "--set")) {
            if (i + 1 >= argc) {
                fprintf(stderr, "sphear-gen check: --set needs key.path=value\n%s", check_usage);
                free(sets);
                return CMD_EXIT_USAGE;
            }
            sets[nsets++] = argv[++i];
        } else if (!strncmp(a, "--set=", 6)) {
            sets[nsets++] = a + 6;
        } else if (a[0] == '-' && a[1]) {
            fprintf(stderr, "sphear-gen check: unknown option '%s'\n%s", a, check_usage);
            free(sets);
            return CMD_EXIT_USAGE;
        } else if (path) {
            fprintf(stderr, "sphear-gen check: one recipe at a time ('%s' and '%s')\n%s", path, a, check_usage);
            free(sets);
            return CMD_EXIT_USAGE;
        } else {
            path = a;
        }
    }
    if (!path) {
        fprintf(stderr, "sphear-gen check: missing RECIPE.toml\n%s", check_usage);
        free(sets);
        return CMD_EXIT_USAGE;
    }
    rcp_recipe *r;
    sp_err err;
    int rc = rcp_load(path, sets, nsets, &r, &err);
    free(sets);
    if (rc) {
        fprintf(stderr, "%s\n", err.msg);
        return CMD_EXIT_INPUT;
    }
    rc = rcp_write_resolved(r, stdout);
    rcp_free(r);
    return rc ? CMD_EXIT_FAIL : CMD_EXIT_OK;
}
