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

int cmd_check(int argc, char **argv)
{
    (void)argc;
    fprintf(stderr, "sphear-gen %s: not available yet\n", argv[0]);
    return CMD_EXIT_UNAVAILABLE;
}
