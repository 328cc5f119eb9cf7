/* jw: a small JSON writer into a growable buffer.
 *
 * Annotations must be byte-identical for the same sample whatever the machine state, so
 * numbers are printed with fixed formats chosen per field (jw_num with a precision), not
 * with a "shortest round-trip" printer. Commas between members are handled by the writer:
 * callers only open, name and close. Out-of-memory is sticky: jw_ok() tells at the end. */
#ifndef JW_H
#define JW_H

#include <stddef.h>
#include <stdint.h>

typedef struct jw {
    char *buf;
    size_t len, cap;
    int depth;
    unsigned char first[64]; /* per nesting level: no member written yet */
    int after_key; /* a key was written; its value comes next */
    int failed;
} jw;

void jw_init(jw *w);           /* empty writer; jw_free releases the buffer */
void jw_free(jw *w);
int jw_ok(const jw *w);        /* 1 unless an allocation failed */

void jw_obj_begin(jw *w);      /* { */
void jw_obj_end(jw *w);        /* } */
void jw_arr_begin(jw *w);      /* [ */
void jw_arr_end(jw *w);        /* ] */
void jw_key(jw *w, const char *k);               /* "k": (inside an object) */
void jw_str(jw *w, const char *s);               /* escaped string value */
void jw_num(jw *w, double v, int decimals);      /* fixed-point; NaN/inf become null */
void jw_int(jw *w, int64_t v);
void jw_bool(jw *w, int v);
void jw_null(jw *w);
void jw_raw(jw *w, const char *text);            /* pre-formatted JSON value */
void jw_newline(jw *w);                          /* a '\n' (between top-level members) */

/* Arrays of numbers, one call each. */
void jw_num_array(jw *w, const float *v, int n, int decimals);

#endif
