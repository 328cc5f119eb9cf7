/* jw: JSON writer; see jw.h. */
#include "jw.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void jw_init(jw *w)
{
    memset(w, 0, sizeof *w);
    w->first[0] = 1;
}

void jw_free(jw *w)
{
    free(w->buf);
    memset(w, 0, sizeof *w);
}

int jw_ok(const jw *w) { return !w->failed; }

static void put(jw *w, const char *s, size_t n)
{
    if (w->failed) return;
    if (w->len + n + 1 > w->cap) {
        size_t cap = w->cap ? w->cap : 4096;
        while (w->len + n + 1 > cap) cap *= 2;
        char *nb = realloc(w->buf, cap);
        if (!nb) { w->failed = 1; return; }
        w->buf = nb;
        w->cap = cap;
    }
    memcpy(w->buf + w->len, s, n);
    w->len += n;
    w->buf[w->len] = 0;
}

static void puts_(jw *w, const char *s) { put(w, s, strlen(s)); }

/* Before a value or key at the current level: a comma unless it is the first. */
static void sep(jw *w)
{
    if (w->first[w->depth]) w->first[w->depth] = 0;
    else put(w, ",", 1);
}

/* Values right after a key take no separator. */
static void value_start(jw *w)
{
    if (w->after_key) { w->after_key = 0; return; }
    sep(w);
}

static void open(jw *w, const char *c)
{
    value_start(w);
    puts_(w, c);
    if (w->depth + 1 < (int)sizeof w->first) w->depth++;
    w->first[w->depth] = 1;
}

static void close_(jw *w, const char *c)
{
    if (w->depth > 0) w->depth--;
    puts_(w, c);
}

void jw_obj_begin(jw *w) { open(w, "{"); }
void jw_obj_end(jw *w) { close_(w, "}"); }
void jw_arr_begin(jw *w) { open(w, "["); }
void jw_arr_end(jw *w) { close_(w, "]"); }

static void str_raw(jw *w, const char *s)
{
    put(w, "\"", 1);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        char esc[8];
        switch (*p) {
        case '"': puts_(w, "\\\""); break;
        case '\\': puts_(w, "\\\\"); break;
        case '\n': puts_(w, "\\n"); break;
        case '\r': puts_(w, "\\r"); break;
        case '\t': puts_(w, "\\t"); break;
        default:
            if (*p < 0x20) {
                snprintf(esc, sizeof esc, "\\u%04x", *p);
                puts_(w, esc);
            } else {
                put(w, (const char *)p, 1);
            }
        }
    }
    put(w, "\"", 1);
}

void jw_key(jw *w, const char *k)
{
    sep(w);
    str_raw(w, k);
    put(w, ":", 1);
    w->after_key = 1;
}

void jw_str(jw *w, const char *s)
{
    value_start(w);
    str_raw(w, s ? s : "");
}

void jw_num(jw *w, double v, int decimals)
{
    value_start(w);
    if (!isfinite(v)) { puts_(w, "null"); return; }
    char b[64];
    snprintf(b, sizeof b, "%.*f", decimals, v);
    /* "-0.000" is the same number as "0.000": print one spelling only. */
    if (b[0] == '-') {
        int zero = 1;
        for (const char *p = b + 1; *p; p++)
            if (*p != '0' && *p != '.') { zero = 0; break; }
        if (zero) { puts_(w, b + 1); return; }
    }
    puts_(w, b);
}

void jw_int(jw *w, int64_t v)
{
    value_start(w);
    char b[32];
    snprintf(b, sizeof b, "%lld", (long long)v);
    puts_(w, b);
}

void jw_bool(jw *w, int v)
{
    value_start(w);
    puts_(w, v ? "true" : "false");
}

void jw_null(jw *w)
{
    value_start(w);
    puts_(w, "null");
}

void jw_raw(jw *w, const char *text)
{
    value_start(w);
    puts_(w, text);
}

void jw_newline(jw *w) { put(w, "\n", 1); }

void jw_num_array(jw *w, const float *v, int n, int decimals)
{
    jw_arr_begin(w);
    for (int i = 0; i < n; i++) jw_num(w, v[i], decimals);
    jw_arr_end(w);
}
