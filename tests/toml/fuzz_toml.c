/* fuzz_toml: libFuzzer target for the TOML parser and the recipe loader on top of it.
 *
 * Built only with -DSPHEAR_FUZZ=ON and clang (tests/toml/extra.cmake). Each input is parsed;
 * if it parses, every node is visited through the public accessors and the document is
 * written as tagged JSON (to /dev/null), then the same bytes go through the recipe loader.
 * Crashing inputs found here are kept in tests/toml/regress/ and replayed by the normal test
 * toml.test_toml_regress. Run:  ./fuzz_toml -max_total_time=600 corpus/ seeds/ */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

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

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!devnull) devnull = fopen("/dev/null", "w");
    sp_err err;
    tml_doc *doc;
    if (tml_parse((const char *)data, size, "fuzz", &doc, &err) == 0) {
        walk(doc, tml_root(doc));
        tml_write_tagged_json(doc, devnull);
        tml_free(doc);
    }
    rcp_recipe *r;
    if (rcp_load_string((const char *)data, size, "fuzz.toml", "/nonexistent", NULL, 0, &r, &err) == 0) {
        rcp_write_resolved(r, devnull);
        rcp_free(r);
    }
    return 0;
}
