/* fuzz_toml: libFuzzer target for the TOML parser and the recipe loader on top of it.
 *
 * Built only with -DSPHEAR_FUZZ=ON and clang (tests/toml/extra.cmake). Each input is parsed;
 * if it parses, every node is visited through the public accessors and the document is
 * written as tagged JSON (to /dev/null), then the same bytes go through the recipe loader.
 * Properties checked besides memory safety (abort on violation): every parse error starts with
 * "fuzz:LINE:COL: " with LINE, COL >= 1; every recipe error names the file or "--set"; a
 * recipe that loads writes a resolved recipe that loads back equal.
 * Crashing inputs found here are kept in tests/toml/regress/ and replayed by the normal test
 * toml.test_toml_regress. Run:  ./fuzz_toml -max_total_time=600 corpus/ seeds/ */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "recipe.h"
#include "toml.h"

static size_t walk(const tml_doc *d, tml_node n)
{
    size_t k = 1;
    tml_pos p = tml_node_pos(d, n);
    (void)p;
    switch (tml_node_type(d, n)) {
    case TML_TABLE:
        for (size_t i = 0; i < tml_table_len(d, n); i++) {
            size_t kl;
            const char *key = tml_table_key(d, n, i, &kl);
            (void)key;
            (void)tml_table_key_pos(d, n, i);
            k += walk(d, tml_table_value(d, n, i));
        }
        break;
    case TML_ARRAY:
        for (size_t i = 0; i < tml_array_len(d, n); i++) k += walk(d, tml_array_item(d, n, i));
        break;
    case TML_STRING: (void)tml_string(d, n, NULL); break;
    case TML_INT: (void)tml_int(d, n); break;
    case TML_FLOAT: (void)tml_float(d, n); break;
    case TML_BOOL: (void)tml_bool(d, n); break;
    default: (void)tml_datetime(d, n); break;
    }
    return k;
}

static FILE *devnull;

static void check_pos(const char *msg, const char *name)
{
    size_t n = strlen(name);
    int line = 0, col = 0;
    if (strncmp(msg, name, n) || sscanf(msg + n, ":%d:%d:", &line, &col) != 2 || line < 1 || col < 1) {
        fprintf(stderr, "error message without a valid position: %s\n", msg);
        abort();
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!devnull) devnull = fopen("/dev/null", "w");
    sp_err err;
    tml_doc *doc;
    if (tml_parse((const char *)data, size, "fuzz", &doc, &err) == 0) {
        walk(doc, tml_root(doc));
        tml_write_tagged_json(doc, devnull);
        tml_free(doc);
    } else {
        check_pos(err.msg, "fuzz");
    }
    rcp_recipe *r;
    if (rcp_load_string((const char *)data, size, "fuzz.toml", "/nonexistent", NULL, 0, &r, &err) == 0) {
        char *buf = NULL;
        size_t len = 0;
        FILE *m = open_memstream(&buf, &len);
        rcp_write_resolved(r, m);
        fclose(m);
        rcp_recipe *back;
        if (rcp_load_string(buf, len, "resolved.toml", "/", NULL, 0, &back, &err)) {
            fprintf(stderr, "resolved recipe does not load: %s\n", err.msg);
            abort();
        }
        if (!rcp_equal(r, back)) {
            fprintf(stderr, "resolved recipe loads back different\n");
            abort();
        }
        rcp_free(back);
        free(buf);
        rcp_free(r);
    } else if (strncmp(err.msg, "fuzz.toml:", 10)) {
        fprintf(stderr, "recipe error without the file name: %s\n", err.msg);
        abort();
    }
    return 0;
}
