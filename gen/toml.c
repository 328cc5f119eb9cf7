/* toml: skeleton (the parser lands in the next commit). */
#include "toml.h"

#include <assert.h>

int tml_parse(const char *src, size_t len, const char *name, tml_doc **out, sp_err *err)
{
    (void)src; (void)len; *out = NULL;
    return sp_err_set(err, "%s: TOML parser not available yet", name);
}
int tml_parse_file(const char *path, tml_doc **out, sp_err *err) { return tml_parse("", 0, path, out, err); }
void tml_free(tml_doc *doc) { (void)doc; }
tml_node tml_root(const tml_doc *doc) { (void)doc; return 0; }
tml_type tml_node_type(const tml_doc *doc, tml_node n) { (void)doc; (void)n; return TML_TABLE; }
tml_pos tml_node_pos(const tml_doc *doc, tml_node n) { (void)doc; (void)n; tml_pos p = {0, 0}; return p; }
const char *tml_type_name(tml_type t) { (void)t; return "?"; }
size_t tml_table_len(const tml_doc *doc, tml_node t) { (void)doc; (void)t; return 0; }
const char *tml_table_key(const tml_doc *doc, tml_node t, size_t i, size_t *klen) { (void)doc; (void)t; (void)i; (void)klen; return ""; }
tml_pos tml_table_key_pos(const tml_doc *doc, tml_node t, size_t i) { (void)i; return tml_node_pos(doc, t); }
tml_node tml_table_value(const tml_doc *doc, tml_node t, size_t i) { (void)doc; (void)t; (void)i; return TML_NONE; }
tml_node tml_table_get(const tml_doc *doc, tml_node t, const char *key) { (void)doc; (void)t; (void)key; return TML_NONE; }
size_t tml_array_len(const tml_doc *doc, tml_node a) { (void)doc; (void)a; return 0; }
tml_node tml_array_item(const tml_doc *doc, tml_node a, size_t i) { (void)doc; (void)a; (void)i; return TML_NONE; }
const char *tml_string(const tml_doc *doc, tml_node n, size_t *len) { (void)doc; (void)n; (void)len; return ""; }
int64_t tml_int(const tml_doc *doc, tml_node n) { (void)doc; (void)n; return 0; }
double tml_float(const tml_doc *doc, tml_node n) { (void)doc; (void)n; return 0; }
int tml_bool(const tml_doc *doc, tml_node n) { (void)doc; (void)n; return 0; }
const char *tml_datetime(const tml_doc *doc, tml_node n) { (void)doc; (void)n; return ""; }
double tml_number(const tml_doc *doc, tml_node n) { (void)doc; (void)n; return 0; }
int tml_write_tagged_json(const tml_doc *doc, FILE *f) { (void)doc; (void)f; return -1; }
void tml_write_string(FILE *f, const char *s, size_t len) { (void)f; (void)s; (void)len; }
void tml_write_float(FILE *f, double v) { (void)f; (void)v; }
