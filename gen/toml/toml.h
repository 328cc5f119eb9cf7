/* toml: a complete TOML 1.0 parser producing a read-only DOM.
 *
 * No C TOML library is packaged for Debian 12, so this is our own, held to the official
 * toml-test suite (tests/toml/test_toml_suite.c) and fuzzed (tests/toml/fuzz_toml.c).
 * The whole document is parsed into a tml_doc that owns every node; nodes are referred to by
 * integer handles (tml_node) into the document's node array, not by pointers, so a handle is
 * trivially copyable and the document frees in one call.
 *
 * Every key and every value carries the line:column (1-based; columns count bytes) where it
 * starts in the source, so that layers above (gen/recipe) can point their own errors at it.
 * Every parse error names "<name>:line:col:", what was found and what was expected. */
#ifndef TML_TOML_H
#define TML_TOML_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "sp_err.h"

typedef struct tml_doc tml_doc;

/* A node handle; TML_NONE means "no such node". */
typedef int32_t tml_node;
#define TML_NONE ((tml_node)-1)

typedef enum tml_type {
    TML_TABLE,
    TML_ARRAY,
    TML_STRING,
    TML_INT,
    TML_FLOAT,
    TML_BOOL,
    TML_DATETIME,       /* offset date-time: 1979-05-27T07:32:00Z */
    TML_DATETIME_LOCAL, /* 1979-05-27T07:32:00 */
    TML_DATE_LOCAL,     /* 1979-05-27 */
    TML_TIME_LOCAL      /* 07:32:00 */
} tml_type;

typedef struct tml_pos {
    int line, col; /* 1-based; 0:0 for nodes not from the source (the root table) */
} tml_pos;

/* Parses len bytes of src (need not be NUL-terminated). name is used in error messages
 * (a file path, or "--set"). On success *out is the caller's to free with tml_free. */
int tml_parse(const char *src, size_t len, const char *name, tml_doc **out, sp_err *err);
/* Reads and parses a file (plain or gzip). Errors name the path. Caller frees with tml_free. */
int tml_parse_file(const char *path, tml_doc **out, sp_err *err);
void tml_free(tml_doc *doc);

/* The root table. */
tml_node tml_root(const tml_doc *doc);
tml_type tml_node_type(const tml_doc *doc, tml_node n);
/* Where the value starts in the source. */
tml_pos tml_node_pos(const tml_doc *doc, tml_node n);
/* "table", "array", "string", "integer", "float", "bool", "datetime", ... for messages. */
const char *tml_type_name(tml_type t);

/* Tables: entries in document order. */
size_t tml_table_len(const tml_doc *doc, tml_node table);
/* Key of entry i (NUL-terminated; keys may contain an escaped NUL, so klen gives the real
 * length if non-NULL). Valid while doc lives. */
const char *tml_table_key(const tml_doc *doc, tml_node table, size_t i, size_t *klen);
/* Where the key of entry i starts (for a dotted key a.b.c, the position of its own part). */
tml_pos tml_table_key_pos(const tml_doc *doc, tml_node table, size_t i);
tml_node tml_table_value(const tml_doc *doc, tml_node table, size_t i);
/* Value under key (exact match), or TML_NONE. */
tml_node tml_table_get(const tml_doc *doc, tml_node table, const char *key);

/* Arrays. */
size_t tml_array_len(const tml_doc *doc, tml_node array);
tml_node tml_array_item(const tml_doc *doc, tml_node array, size_t i);

/* Scalars; calling an accessor on a node of another type is a programming error (assert). */
const char *tml_string(const tml_doc *doc, tml_node n, size_t *len); /* NUL-terminated, UTF-8 */
int64_t tml_int(const tml_doc *doc, tml_node n);
double tml_float(const tml_doc *doc, tml_node n);
int tml_bool(const tml_doc *doc, tml_node n);
/* The four datetime types: their text, normalised to RFC 3339 form (upper-case 'T' and 'Z',
 * a 'T' between date and time), otherwise as written (fraction digits kept). */
const char *tml_datetime(const tml_doc *doc, tml_node n);
/* A number as double: TML_INT or TML_FLOAT (assert otherwise). */
double tml_number(const tml_doc *doc, tml_node n);

/* Writes the document as the toml-test tagged JSON ({"type":"integer","value":"42"} ...). */
int tml_write_tagged_json(const tml_doc *doc, FILE *f);

/* Writes s as a TOML basic string with quotes and escapes (for writers of TOML). */
void tml_write_string(FILE *f, const char *s, size_t len);
/* Writes a double as a TOML float that reads back to exactly the same value. */
void tml_write_float(FILE *f, double v);

#endif
