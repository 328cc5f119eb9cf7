/* toml: a complete TOML 1.0 parser into an index-based DOM.
 *
 * Design. The document is one array of nodes (tnode) owned by tml_doc; tables and arrays hold
 * node indices, never pointers, because the node array grows (and moves) while parsing.
 * The parser is recursive descent over a NUL-terminated copy of the input (embedded NULs are
 * rejected up front, so '\0' means end of input everywhere), after one pass that validates
 * UTF-8 and reports the first bad byte by line:column.
 *
 * The subtle part of TOML is which tables may be reopened. Every table carries how it came to
 * exist, and the rules follow from that:
 *   T_EXPLICIT  defined by a [header] (or an element of [[array]]): never again by a header,
 *               and never extended by dotted keys;
 *   T_IMPLICIT  created as an intermediate of a header ([a.b] creates a): may be defined by a
 *               header once, later (then it becomes explicit); not extended by dotted keys;
 *   T_DOTTED    created by a dotted key (a.b = 1 creates a): extended only by more dotted keys of
 *               the same section, never defined by a header, but a header may pass through it
 *               ([a.c] after a.b = 1 is fine);
 *   T_INLINE    an inline table: sealed, nothing may pass into it afterwards.
 * Arrays are either A_STATIC (a literal [..], sealed) or A_AOT (made by [[..]], headers
 * descend into their last element).
 *
 * Errors: every error returns -1 with "name:line:col: message" in the sp_err, where message
 * says what was found and what was expected. Columns count bytes from 1. */
#include "toml.h"

#include <assert.h>
#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "sp_file.h"

enum {
    T_EXPLICIT = 1,
    T_IMPLICIT = 2,
    T_DOTTED = 4,
    T_INLINE = 8,
    A_AOT = 16,
    A_STATIC = 32
};

/* Nesting limit for arrays and inline tables (keeps hostile inputs off the C stack). */
#define TML_MAX_DEPTH 256

typedef struct tentry {
    char *key;
    size_t klen;
    tml_pos kpos;
    tml_node val;
} tentry;

typedef struct tnode {
    uint8_t type, flags;
    tml_pos pos;
    union {
        int64_t i;
        double f;
        int b;
        struct {
            char *s;
            size_t len;
        } str; /* strings and date-times */
        struct {
            tentry *e;
            size_t n, cap;
        } tab;
        struct {
            tml_node *items;
            size_t n, cap;
        } arr;
    } u;
} tnode;

struct tml_doc {
    tnode *nodes;
    size_t n, cap;
};

/* ------------------------------------------------------------------------------------ */
/* Document building                                                                     */

static tml_node new_node(tml_doc *d, tml_type t, tml_pos pos)
{
    if (d->n == d->cap) {
        size_t cap = d->cap ? d->cap * 2 : 64;
        tnode *nn = realloc(d->nodes, cap * sizeof *nn);
        if (!nn) return TML_NONE;
        d->nodes = nn;
        d->cap = cap;
    }
    tnode *n = &d->nodes[d->n];
    memset(n, 0, sizeof *n);
    n->type = (uint8_t)t;
    n->pos = pos;
    return (tml_node)d->n++;
}

static int table_add(tml_doc *d, tml_node t, char *key, size_t klen, tml_pos kpos, tml_node v)
{
    tnode *n = &d->nodes[t];
    if (n->u.tab.n == n->u.tab.cap) {
        size_t cap = n->u.tab.cap ? n->u.tab.cap * 2 : 4;
        tentry *e = realloc(n->u.tab.e, cap * sizeof *e);
        if (!e) return -1;
        n->u.tab.e = e;
        n->u.tab.cap = cap;
    }
    tentry *e = &n->u.tab.e[n->u.tab.n++];
    e->key = key;
    e->klen = klen;
    e->kpos = kpos;
    e->val = v;
    return 0;
}

static int array_add(tml_doc *d, tml_node a, tml_node v)
{
    tnode *n = &d->nodes[a];
    if (n->u.arr.n == n->u.arr.cap) {
        size_t cap = n->u.arr.cap ? n->u.arr.cap * 2 : 4;
        tml_node *it = realloc(n->u.arr.items, cap * sizeof *it);
        if (!it) return -1;
        n->u.arr.items = it;
        n->u.arr.cap = cap;
    }
    n->u.arr.items[n->u.arr.n++] = v;
    return 0;
}

static tentry *table_find(const tml_doc *d, tml_node t, const char *key, size_t klen)
{
    const tnode *n = &d->nodes[t];
    for (size_t i = 0; i < n->u.tab.n; i++) {
        tentry *e = &n->u.tab.e[i];
        if (e->klen == klen && !memcmp(e->key, key, klen)) return e;
    }
    return NULL;
}

void tml_free(tml_doc *d)
{
    if (!d) return;
    for (size_t i = 0; i < d->n; i++) {
        tnode *n = &d->nodes[i];
        switch (n->type) {
        case TML_TABLE:
            for (size_t k = 0; k < n->u.tab.n; k++) free(n->u.tab.e[k].key);
            free(n->u.tab.e);
            break;
        case TML_ARRAY: free(n->u.arr.items); break;
        case TML_STRING:
        case TML_DATETIME:
        case TML_DATETIME_LOCAL:
        case TML_DATE_LOCAL:
        case TML_TIME_LOCAL: free(n->u.str.s); break;
        default: break;
        }
    }
    free(d->nodes);
    free(d);
}

/* ------------------------------------------------------------------------------------ */
/* Growable byte buffer for strings                                                      */

typedef struct sbuf {
    char *s;
    size_t n, cap;
} sbuf;

static int sb_put(sbuf *b, const char *s, size_t n)
{
    if (b->n + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 32;
        while (cap < b->n + n + 1) cap *= 2;
        char *ns = realloc(b->s, cap);
        if (!ns) return -1;
        b->s = ns;
        b->cap = cap;
    }
    memcpy(b->s + b->n, s, n);
    b->n += n;
    b->s[b->n] = 0;
    return 0;
}

static int sb_putc(sbuf *b, char c) { return sb_put(b, &c, 1); }

/* Appends code point cp as UTF-8. */
static int sb_utf8(sbuf *b, uint32_t cp)
{
    char u[4];
    size_t n;
    if (cp < 0x80) { u[0] = (char)cp; n = 1; }
    else if (cp < 0x800) { u[0] = (char)(0xC0 | (cp >> 6)); u[1] = (char)(0x80 | (cp & 0x3F)); n = 2; }
    else if (cp < 0x10000) {
        u[0] = (char)(0xE0 | (cp >> 12)); u[1] = (char)(0x80 | ((cp >> 6) & 0x3F));
        u[2] = (char)(0x80 | (cp & 0x3F)); n = 3;
    } else {
        u[0] = (char)(0xF0 | (cp >> 18)); u[1] = (char)(0x80 | ((cp >> 12) & 0x3F));
        u[2] = (char)(0x80 | ((cp >> 6) & 0x3F)); u[3] = (char)(0x80 | (cp & 0x3F)); n = 4;
    }
    return sb_put(b, u, n);
}

/* ------------------------------------------------------------------------------------ */
/* Parser state and errors                                                               */

typedef struct P {
    const char *s, *p;      /* whole input (NUL-terminated copy), cursor */
    const char *line_start; /* first byte of the current line */
    int line;
    const char *name;
    tml_doc *doc;
    sp_err *err;
    int depth;
} P;

static tml_pos pos_of(const P *P_, const char *at)
{
    tml_pos r;
    r.line = P_->line;
    r.col = (int)(at - P_->line_start) + 1;
    return r;
}

static tml_pos here(const P *P_) { return pos_of(P_, P_->p); }

/* Describes the byte at c for "found ..." parts of messages. */
static const char *found(const char *c, char *buf, size_t n)
{
    unsigned char u = (unsigned char)*c;
    if (u == 0) snprintf(buf, n, "end of file");
    else if (u == '\n' || (u == '\r' && c[1] == '\n')) snprintf(buf, n, "end of line");
    else if (u < 0x20 || u == 0x7F) snprintf(buf, n, "control character U+%04X", u);
    else if (u >= 0x80) snprintf(buf, n, "'%.*s'", (u >= 0xF0) ? 4 : (u >= 0xE0) ? 3 : 2, c);
    else snprintf(buf, n, "'%c'", u);
    return buf;
}

static int errat(P *P_, tml_pos pos, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
static int errat(P *P_, tml_pos pos, const char *fmt, ...)
{
    char msg[SP_ERR_MSG];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return sp_err_set(P_->err, "%s:%d:%d: %s", P_->name, pos.line, pos.col, msg);
}

static int oom(P *P_) { return errat(P_, here(P_), "out of memory"); }

/* Consumes a newline at p (LF or CRLF); returns 1 if there was one. */
static int eat_newline(P *P_)
{
    if (P_->p[0] == '\n') P_->p += 1;
    else if (P_->p[0] == '\r' && P_->p[1] == '\n') P_->p += 2;
    else return 0;
    P_->line++;
    P_->line_start = P_->p;
    return 1;
}

static void skip_ws(P *P_)
{
    while (*P_->p == ' ' || *P_->p == '\t') P_->p++;
}

static int is_ctrl(unsigned char c) { return (c < 0x20 && c != '\t') || c == 0x7F; }

/* p at '#': skips the comment up to (not including) the end of line. */
static int skip_comment(P *P_)
{
    assert(*P_->p == '#');
    P_->p++;
    for (;;) {
        unsigned char c = (unsigned char)*P_->p;
        if (c == 0 || c == '\n') return 0;
        if (c == '\r') {
            if (P_->p[1] == '\n') return 0;
            return errat(P_, here(P_), "bare carriage return in a comment (expected CR LF)");
        }
        if (is_ctrl(c))
            return errat(P_, here(P_), "control character U+%04X is not allowed in a comment", c);
        P_->p++;
    }
}

/* Whitespace, newlines and comments (inside arrays). */
static int skip_ws_nl(P *P_)
{
    for (;;) {
        skip_ws(P_);
        if (*P_->p == '#') {
            if (skip_comment(P_)) return -1;
        }
        if (!eat_newline(P_)) {
            if (*P_->p == '\r')
                return errat(P_, here(P_), "bare carriage return (expected CR LF)");
            return 0;
        }
    }
}

/* After an expression: optional whitespace and comment, then a newline or end of file. */
static int expect_eol(P *P_, const char *after)
{
    char b[40];
    skip_ws(P_);
    if (*P_->p == '#' && skip_comment(P_)) return -1;
    if (*P_->p == 0 || eat_newline(P_)) return 0;
    return errat(P_, here(P_), "expected a newline or end of file after %s, found %s", after,
                 found(P_->p, b, sizeof b));
}

/* ------------------------------------------------------------------------------------ */
/* UTF-8 validation (whole input, before parsing)                                        */

static int check_utf8(P *P_, const char *s, size_t len)
{
    const unsigned char *u = (const unsigned char *)s;
    int line = 1;
    size_t ls = 0;
    for (size_t i = 0; i < len;) {
        unsigned c = u[i];
        size_t n;
        uint32_t cp, min;
        if (c == 0) {
            tml_pos p = {line, (int)(i - ls) + 1};
            return errat(P_, p, "NUL byte (U+0000) is not allowed in TOML");
        }
        if (c < 0x80) {
            if (c == '\n') { line++; ls = i + 1; }
            i++;
            continue;
        }
        if ((c & 0xE0) == 0xC0) { n = 2; cp = c & 0x1F; min = 0x80; }
        else if ((c & 0xF0) == 0xE0) { n = 3; cp = c & 0x0F; min = 0x800; }
        else if ((c & 0xF8) == 0xF0) { n = 4; cp = c & 0x07; min = 0x10000; }
        else goto bad;
        if (i + n > len) goto bad;
        for (size_t k = 1; k < n; k++) {
            if ((u[i + k] & 0xC0) != 0x80) goto bad;
            cp = (cp << 6) | (u[i + k] & 0x3F);
        }
        if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) goto bad;
        i += n;
        continue;
    bad:;
        tml_pos p = {line, (int)(i - ls) + 1};
        return errat(P_, p, "invalid UTF-8 (byte 0x%02X); a TOML file must be UTF-8 encoded", c);
    }
    return 0;
}

/* ------------------------------------------------------------------------------------ */
/* Strings                                                                               */

static int hexval(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* p at the backslash of an escape in a basic string; appends its value. */
static int escape(P *P_, sbuf *b)
{
    const char *at = P_->p;
    char c = P_->p[1];
    char o;
    switch (c) {
    case 'b': o = '\b'; break;
    case 't': o = '\t'; break;
    case 'n': o = '\n'; break;
    case 'f': o = '\f'; break;
    case 'r': o = '\r'; break;
    case '"': o = '"'; break;
    case '\\': o = '\\'; break;
    case 'u':
    case 'U': {
        int nd = c == 'u' ? 4 : 8;
        uint32_t cp = 0;
        for (int k = 0; k < nd; k++) {
            int h = hexval(P_->p[2 + k]);
            if (h < 0)
                return errat(P_, pos_of(P_, at),
                             "invalid unicode escape: \\%c needs exactly %d hex digits", c, nd);
            cp = cp * 16 + (uint32_t)h;
        }
        if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
            return errat(P_, pos_of(P_, at),
                         "unicode escape \\%c%.*s is not a Unicode scalar value (expected "
                         "0..D7FF or E000..10FFFF)",
                         c, nd, P_->p + 2);
        P_->p += 2 + nd;
        return sb_utf8(b, cp) ? oom(P_) : 0;
    }
    default: {
        char f[40];
        return errat(P_, pos_of(P_, at),
                     "invalid escape sequence '\\' followed by %s (expected one of \\b \\t \\n "
                     "\\f \\r \\\" \\\\ \\uXXXX \\UXXXXXXXX)",
                     found(P_->p + 1, f, sizeof f));
    }
    }
    P_->p += 2;
    return sb_putc(b, o) ? oom(P_) : 0;
}

/* p at the opening quote(s). Parses any of the four string forms into b.
 * keys_only: multi-line forms are refused (keys). */
static int parse_string(P *P_, sbuf *b, int keys_only)
{
    tml_pos spos = here(P_);
    char q = *P_->p;
    int literal = q == '\'';
    int multi = P_->p[1] == q && P_->p[2] == q;
    if (multi && keys_only)
        return errat(P_, here(P_), "a multi-line string cannot be a key");
    if (sb_put(b, "", 0)) return oom(P_);
    if (!multi) {
        P_->p++;
        for (;;) {
            unsigned char c = (unsigned char)*P_->p;
            if (c == (unsigned char)q) { P_->p++; return 0; }
            if (c == 0)
                return errat(P_, spos, "unterminated string (expected a closing %c)", q);
            if (c == '\n' || c == '\r')
                return errat(P_, here(P_),
                             "end of line inside a single-line string (expected a closing %c; "
                             "use %c%c%c for multi-line strings)",
                             q, q, q, q);
            if (c == '\\' && !literal) {
                if (escape(P_, b)) return -1;
                continue;
            }
            if (is_ctrl(c))
                return errat(P_, here(P_),
                             "control character U+%04X must be escaped in a string", c);
            if (sb_putc(b, (char)c)) return oom(P_);
            P_->p++;
        }
    }
    P_->p += 3;
    eat_newline(P_); /* a newline right after the opening delimiter is trimmed */
    for (;;) {
        unsigned char c = (unsigned char)*P_->p;
        if (c == (unsigned char)q) {
            int n = 0;
            while (P_->p[n] == q) n++;
            if (n >= 3) {
                if (n > 5)
                    return errat(P_, here(P_),
                                 "too many quotes: at most two may precede the closing %c%c%c",
                                 q, q, q);
                for (int k = 0; k < n - 3; k++)
                    if (sb_putc(b, q)) return oom(P_);
                P_->p += n;
                return 0;
            }
            for (int k = 0; k < n; k++)
                if (sb_putc(b, q)) return oom(P_);
            P_->p += n;
            continue;
        }
        if (c == 0)
            return errat(P_, spos,
                         "unterminated multi-line string (expected a closing %c%c%c)", q, q, q);
        if (c == '\n' || c == '\r') {
            if (!eat_newline(P_))
                return errat(P_, here(P_), "bare carriage return in a string (expected CR LF)");
            if (sb_putc(b, '\n')) return oom(P_);
            continue;
        }
        if (c == '\\' && !literal) {
            const char *t = P_->p + 1;
            while (*t == ' ' || *t == '\t') t++;
            if (*t == '\n' || (*t == '\r' && t[1] == '\n')) {
                /* line-ending backslash: trim whitespace and newlines up to the next text */
                P_->p = t;
                for (;;) {
                    skip_ws(P_);
                    if (!eat_newline(P_)) break;
                }
                if (*P_->p == '\r')
                    return errat(P_, here(P_), "bare carriage return in a string (expected CR LF)");
                continue;
            }
            if (escape(P_, b)) return -1;
            continue;
        }
        if (is_ctrl(c))
            return errat(P_, here(P_), "control character U+%04X must be escaped in a string", c);
        if (sb_putc(b, (char)c)) return oom(P_);
        P_->p++;
    }
}

/* ------------------------------------------------------------------------------------ */
/* Keys                                                                                  */

typedef struct kpart {
    char *s;
    size_t len;
    tml_pos pos;
} kpart;

typedef struct keypath {
    kpart *v;
    int n, cap;
} keypath;

static void key_free(keypath *k)
{
    for (int i = 0; i < k->n; i++) free(k->v[i].s);
    free(k->v);
    k->v = NULL;
    k->n = k->cap = 0;
}

static int is_bare(char c)
{
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '-';
}

/* Parses a (dotted) key at p. */
static int parse_key(P *P_, keypath *k)
{
    char f[40];
    for (;;) {
        sbuf b = {0};
        tml_pos pos = here(P_);
        char c = *P_->p;
        if (c == '"' || c == '\'') {
            if (parse_string(P_, &b, 1)) { free(b.s); return -1; }
        } else if (is_bare(c)) {
            const char *s = P_->p;
            while (is_bare(*P_->p)) P_->p++;
            if (sb_put(&b, s, (size_t)(P_->p - s))) return oom(P_);
        } else {
            return errat(P_, pos, "expected a key (bare key of A-Za-z0-9_- or a quoted string), "
                                  "found %s", found(P_->p, f, sizeof f));
        }
        if (k->n == k->cap) {
            int cap = k->cap ? k->cap * 2 : 4;
            kpart *nv = realloc(k->v, (size_t)cap * sizeof *nv);
            if (!nv) { free(b.s); return oom(P_); }
            k->v = nv;
            k->cap = cap;
        }
        k->v[k->n].s = b.s;
        k->v[k->n].len = b.n;
        k->v[k->n].pos = pos;
        k->n++;
        skip_ws(P_);
        if (*P_->p != '.') return 0;
        P_->p++;
        skip_ws(P_);
    }
}

/* "a.b.c" of the first n parts, for messages (quotes parts that are not bare). */
static const char *key_text(const keypath *k, int n, char *buf, size_t size)
{
    size_t o = 0;
    buf[0] = 0;
    for (int i = 0; i < n && o + 4 < size; i++) {
        int bare = k->v[i].len > 0;
        for (size_t j = 0; j < k->v[i].len; j++)
            if (!is_bare(k->v[i].s[j])) bare = 0;
        int w = snprintf(buf + o, size - o, bare ? "%s%s" : "%s\"%s\"", i ? "." : "", k->v[i].s);
        if (w < 0) break;
        o += (size_t)w;
        if (o >= size) { o = size - 1; break; }
    }
    return buf;
}

/* ------------------------------------------------------------------------------------ */
/* Numbers and date-times                                                                */

static int is_tokc(char c)
{
    return is_bare(c) || c == '+' || c == '.' || c == ':';
}

static int digits_ok(const char *s, size_t n, int base)
{
    /* n >= 1 digits of base with single underscores between digits */
    if (n == 0) return 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (c == '_') {
            if (i == 0 || i + 1 == n || s[i + 1] == '_') return 0;
            continue;
        }
        int v = hexval(c);
        if (v < 0 || v >= base) return 0;
    }
    return 1;
}

static int d2(const char *s) { return (s[0] - '0') * 10 + (s[1] - '0'); }
static int alld(const char *s, int n)
{
    for (int i = 0; i < n; i++)
        if (s[i] < '0' || s[i] > '9') return 0;
    return 1;
}

/* Parses HH:MM:SS[.frac] at t (n bytes available); returns bytes used or -1. */
static int parse_time(const char *t, size_t n)
{
    if (n < 8 || !alld(t, 2) || t[2] != ':' || !alld(t + 3, 2) || t[5] != ':' || !alld(t + 6, 2))
        return -1;
    if (d2(t) > 23 || d2(t + 3) > 59 || d2(t + 6) > 60) return -1;
    size_t i = 8;
    if (i < n && t[i] == '.') {
        i++;
        size_t f = i;
        while (i < n && t[i] >= '0' && t[i] <= '9') i++;
        if (i == f) return -1;
    }
    return (int)i;
}

static int leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

static int date_ok(const char *t)
{
    if (!alld(t, 4) || t[4] != '-' || !alld(t + 5, 2) || t[7] != '-' || !alld(t + 8, 2)) return 0;
    int y = (t[0] - '0') * 1000 + (t[1] - '0') * 100 + d2(t + 2);
    int m = d2(t + 5), d = d2(t + 8);
    static const int mdays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    if (m < 1 || m > 12 || d < 1) return 0;
    int md = mdays[m - 1] + (m == 2 && leap(y));
    return d <= md;
}

/* Classifies and checks a date-time token; on success sets *type and writes the normalised
 * text into out (same length). Returns 0 or -1 (not a valid date-time). */
static int parse_datetime(const char *t, size_t n, tml_type *type, char *out)
{
    memcpy(out, t, n);
    out[n] = 0;
    if (n >= 3 && t[2] == ':') {
        int u = parse_time(t, n);
        if (u < 0 || (size_t)u != n) return -1;
        *type = TML_TIME_LOCAL;
        return 0;
    }
    if (n < 10 || !date_ok(t)) return -1;
    if (n == 10) { *type = TML_DATE_LOCAL; return 0; }
    if (t[10] != 'T' && t[10] != 't' && t[10] != ' ') return -1;
    out[10] = 'T';
    int u = parse_time(t + 11, n - 11);
    if (u < 0) return -1;
    size_t i = 11 + (size_t)u;
    if (i == n) { *type = TML_DATETIME_LOCAL; return 0; }
    if (t[i] == 'Z' || t[i] == 'z') {
        out[i] = 'Z';
        if (i + 1 != n) return -1;
    } else if (t[i] == '+' || t[i] == '-') {
        const char *o = t + i + 1;
        if (n - i - 1 != 5 || !alld(o, 2) || o[2] != ':' || !alld(o + 3, 2)) return -1;
        if (d2(o) > 23 || d2(o + 3) > 59) return -1;
    } else {
        return -1;
    }
    *type = TML_DATETIME;
    return 0;
}

/* Strips underscores from s[0..n) into buf. */
static void strip_us(const char *s, size_t n, char *buf)
{
    size_t o = 0;
    for (size_t i = 0; i < n; i++)
        if (s[i] != '_') buf[o++] = s[i];
    buf[o] = 0;
}

/* Number token t (n bytes): integer or float. Returns 0 and fills node, or -1 with a reason. */
static int parse_number(const char *t, size_t n, tnode *nd, const char **why)
{
    const char *r = t;
    size_t rn = n;
    int neg = 0, signed_ = 0;
    if (rn && (r[0] == '+' || r[0] == '-')) {
        neg = r[0] == '-';
        signed_ = 1;
        r++;
        rn--;
    }
    if ((rn == 3) && (!memcmp(r, "inf", 3) || !memcmp(r, "nan", 3))) {
        nd->type = TML_FLOAT;
        nd->u.f = r[0] == 'i' ? (neg ? -INFINITY : INFINITY) : (neg ? -NAN : NAN);
        return 0;
    }
    if (rn >= 2 && r[0] == '0' && (r[1] == 'x' || r[1] == 'o' || r[1] == 'b')) {
        int base = r[1] == 'x' ? 16 : r[1] == 'o' ? 8 : 2;
        if (signed_) { *why = "a sign is not allowed on hexadecimal, octal or binary integers"; return -1; }
        if (!digits_ok(r + 2, rn - 2, base)) {
            *why = base == 16 ? "expected hexadecimal digits (0-9a-f, single '_' between digits) after 0x"
                 : base == 8  ? "expected octal digits (0-7, single '_' between digits) after 0o"
                              : "expected binary digits (0-1, single '_' between digits) after 0b";
            return -1;
        }
        uint64_t v = 0;
        for (size_t i = 2; i < rn; i++) {
            if (r[i] == '_') continue;
            uint64_t d = (uint64_t)hexval(r[i]);
            if (v > (UINT64_MAX - d) / (uint64_t)base) { *why = "integer does not fit in 64 bits"; return -1; }
            v = v * (uint64_t)base + d;
        }
        if (v > (uint64_t)INT64_MAX) { *why = "integer does not fit in 64 bits"; return -1; }
        nd->type = TML_INT;
        nd->u.i = (int64_t)v;
        return 0;
    }
    /* decimal: int-part [frac] [exp] */
    size_t i = 0;
    while (i < rn && (isdigit((unsigned char)r[i]) || r[i] == '_')) i++;
    size_t intn = i;
    if (!digits_ok(r, intn, 10)) {
        *why = "expected a number (digits with single '_' between digits), a date-time, true, false, inf or nan";
        return -1;
    }
    if (intn > 1 && r[0] == '0') { *why = "leading zeros are not allowed in numbers"; return -1; }
    int isfloat = 0;
    if (i < rn && r[i] == '.') {
        size_t f = ++i;
        while (i < rn && (isdigit((unsigned char)r[i]) || r[i] == '_')) i++;
        if (!digits_ok(r + f, i - f, 10)) { *why = "expected digits after the decimal point"; return -1; }
        isfloat = 1;
    }
    if (i < rn && (r[i] == 'e' || r[i] == 'E')) {
        i++;
        if (i < rn && (r[i] == '+' || r[i] == '-')) i++;
        size_t f = i;
        while (i < rn && (isdigit((unsigned char)r[i]) || r[i] == '_')) i++;
        if (!digits_ok(r + f, i - f, 10)) { *why = "expected digits in the exponent"; return -1; }
        isfloat = 1;
    }
    if (i != rn) {
        *why = "expected a number, a date-time, true, false, inf or nan";
        return -1;
    }
    char buf[512];
    if (n >= sizeof buf) { *why = "number too long"; return -1; }
    strip_us(t, n, buf);
    errno = 0;
    if (isfloat) {
        nd->type = TML_FLOAT;
        nd->u.f = strtod(buf, NULL);
    } else {
        char *e;
        long long v = strtoll(buf, &e, 10);
        if (errno == ERANGE) { *why = "integer does not fit in 64 bits"; return -1; }
        nd->type = TML_INT;
        nd->u.i = (int64_t)v;
    }
    return 0;
}

/* ------------------------------------------------------------------------------------ */
/* Values                                                                                */

static int parse_value(P *P_, tml_node *out);
static int keyval(P *P_, tml_node table);

static int parse_array(P *P_, tml_node *out)
{
    char f[40];
    tml_node a = new_node(P_->doc, TML_ARRAY, here(P_));
    if (a == TML_NONE) return oom(P_);
    P_->doc->nodes[a].flags = A_STATIC;
    *out = a;
    P_->p++;
    for (;;) {
        if (skip_ws_nl(P_)) return -1;
        if (*P_->p == ']') { P_->p++; return 0; }
        tml_node v;
        if (parse_value(P_, &v)) return -1;
        if (array_add(P_->doc, a, v)) return oom(P_);
        if (skip_ws_nl(P_)) return -1;
        if (*P_->p == ',') { P_->p++; continue; }
        if (*P_->p == ']') { P_->p++; return 0; }
        return errat(P_, here(P_), "expected ',' or ']' in array, found %s", found(P_->p, f, sizeof f));
    }
}

static int parse_inline(P *P_, tml_node *out)
{
    char f[40];
    tml_node t = new_node(P_->doc, TML_TABLE, here(P_));
    if (t == TML_NONE) return oom(P_);
    P_->doc->nodes[t].flags = T_INLINE;
    *out = t;
    P_->p++;
    skip_ws(P_);
    if (*P_->p == '}') { P_->p++; return 0; }
    for (;;) {
        if (*P_->p == '\n' || *P_->p == '\r')
            return errat(P_, here(P_), "newlines are not allowed inside an inline table");
        if (keyval(P_, t)) return -1;
        skip_ws(P_);
        if (*P_->p == ',') {
            P_->p++;
            skip_ws(P_);
            if (*P_->p == '}')
                return errat(P_, here(P_), "trailing comma in an inline table (expected a key)");
            continue;
        }
        if (*P_->p == '}') { P_->p++; return 0; }
        if (*P_->p == '\n' || *P_->p == '\r' || *P_->p == '#')
            return errat(P_, here(P_), "an inline table must be on one line (expected ',' or '}', found %s)",
                         found(P_->p, f, sizeof f));
        return errat(P_, here(P_), "expected ',' or '}' in inline table, found %s", found(P_->p, f, sizeof f));
    }
}

static int parse_scalar_token(P *P_, tml_node *out)
{
    tml_pos pos = here(P_);
    const char *s = P_->p;
    const char *e = s;
    while (is_tokc(*e)) e++;
    /* a date followed by a space and a time: "1979-05-27 07:32:00" */
    if (e - s == 10 && date_ok(s) && *e == ' ' && alld(e + 1, 2) && e[3] == ':') {
        e++;
        while (is_tokc(*e)) e++;
    }
    size_t n = (size_t)(e - s);
    if (n == 0) {
        char f[40];
        return errat(P_, pos, "expected a value (string, number, boolean, date-time, array or "
                              "inline table), found %s", found(s, f, sizeof f));
    }
    tml_node v = new_node(P_->doc, TML_INT, pos);
    if (v == TML_NONE) return oom(P_);
    tnode *nd = &P_->doc->nodes[v];
    int looks_dt = (n >= 3 && s[2] == ':') || (n >= 5 && alld(s, 4) && s[4] == '-');
    if (n == 4 && !memcmp(s, "true", 4)) { nd->type = TML_BOOL; nd->u.b = 1; }
    else if (n == 5 && !memcmp(s, "false", 5)) { nd->type = TML_BOOL; nd->u.b = 0; }
    else if (looks_dt) {
        tml_type ty;
        char *txt = malloc(n + 1);
        if (!txt) return oom(P_);
        if (parse_datetime(s, n, &ty, txt)) {
            free(txt);
            return errat(P_, pos, "invalid date-time '%.*s' (expected YYYY-MM-DD, HH:MM:SS[.frac], "
                                  "or YYYY-MM-DDTHH:MM:SS[.frac][Z|+HH:MM|-HH:MM] with valid fields)",
                         (int)(n > 64 ? 64 : n), s);
        }
        nd->type = (uint8_t)ty;
        nd->u.str.s = txt;
        nd->u.str.len = n;
    } else {
        const char *why = NULL;
        if (parse_number(s, n, nd, &why))
            return errat(P_, pos, "invalid value '%.*s': %s", (int)(n > 64 ? 64 : n), s, why);
    }
    P_->p = e;
    *out = v;
    return 0;
}

static int parse_value(P *P_, tml_node *out)
{
    char c = *P_->p;
    if (c == '"' || c == '\'') {
        tml_pos pos = here(P_);
        sbuf b = {0};
        if (parse_string(P_, &b, 0)) { free(b.s); return -1; }
        tml_node v = new_node(P_->doc, TML_STRING, pos);
        if (v == TML_NONE) { free(b.s); return oom(P_); }
        P_->doc->nodes[v].u.str.s = b.s;
        P_->doc->nodes[v].u.str.len = b.n;
        *out = v;
        return 0;
    }
    if (c == '[' || c == '{') {
        if (++P_->depth > TML_MAX_DEPTH)
            return errat(P_, here(P_), "arrays and inline tables nested deeper than %d", TML_MAX_DEPTH);
        int r = c == '[' ? parse_array(P_, out) : parse_inline(P_, out);
        P_->depth--;
        return r;
    }
    return parse_scalar_token(P_, out);
}

/* ------------------------------------------------------------------------------------ */
/* Key/value pairs and tables                                                            */

static const char *what(const tnode *n)
{
    if (n->type == TML_TABLE) {
        if (n->flags & T_INLINE) return "an inline table";
        if (n->flags & T_DOTTED) return "a table defined by dotted keys";
        if (n->flags & T_EXPLICIT) return "a table defined by a [header]";
        return "a table created by a [header] of a sub-table";
    }
    if (n->type == TML_ARRAY) return (n->flags & A_AOT) ? "an array of tables" : "an array";
    return "a value";
}

static int keyval(P *P_, tml_node table)
{
    char f[40], kt[256];
    keypath k = {0};
    if (parse_key(P_, &k)) goto fail;
    if (*P_->p != '=') {
        errat(P_, here(P_), "expected '=' after the key '%s', found %s", key_text(&k, k.n, kt, sizeof kt),
              found(P_->p, f, sizeof f));
        goto fail;
    }
    P_->p++;
    skip_ws(P_);
    tml_node t = table;
    for (int i = 0; i + 1 < k.n; i++) {
        tentry *e = table_find(P_->doc, t, k.v[i].s, k.v[i].len);
        if (!e) {
            tml_node nt = new_node(P_->doc, TML_TABLE, k.v[i].pos);
            if (nt == TML_NONE) { oom(P_); goto fail; }
            P_->doc->nodes[nt].flags = T_DOTTED;
            if (table_add(P_->doc, t, k.v[i].s, k.v[i].len, k.v[i].pos, nt)) { oom(P_); goto fail; }
            k.v[i].s = NULL;
            t = nt;
            continue;
        }
        const tnode *n = &P_->doc->nodes[e->val];
        if (n->type != TML_TABLE || !(n->flags & T_DOTTED) || (n->flags & T_INLINE)) {
            errat(P_, k.v[i].pos, "cannot add keys to '%s' with a dotted key: it is already %s (defined at %d:%d)",
                  key_text(&k, i + 1, kt, sizeof kt), what(n), e->kpos.line, e->kpos.col);
            goto fail;
        }
        t = e->val;
    }
    kpart *last = &k.v[k.n - 1];
    tentry *e = table_find(P_->doc, t, last->s, last->len);
    if (e) {
        errat(P_, last->pos, "duplicate key '%s' (first defined at %d:%d)", key_text(&k, k.n, kt, sizeof kt),
              e->kpos.line, e->kpos.col);
        goto fail;
    }
    tml_node v;
    if (parse_value(P_, &v)) goto fail;
    if (table_add(P_->doc, t, last->s, last->len, last->pos, v)) { oom(P_); goto fail; }
    last->s = NULL;
    key_free(&k);
    return 0;
fail:
    key_free(&k);
    return -1;
}

/* p at '['. Parses [a.b] or [[a.b]] and sets *cur to the table keys now go into. */
static int header(P *P_, tml_node *cur)
{
    char f[40], kt[256];
    keypath k = {0};
    tml_pos hpos = here(P_);
    int aot = P_->p[1] == '[';
    P_->p += aot ? 2 : 1;
    skip_ws(P_);
    if (parse_key(P_, &k)) goto fail;
    if (*P_->p != ']' || (aot && P_->p[1] != ']')) {
        errat(P_, here(P_), "expected '%s' to close the table header [%s%s, found %s", aot ? "]]" : "]",
              aot ? "[" : "", key_text(&k, k.n, kt, sizeof kt), found(P_->p, f, sizeof f));
        goto fail;
    }
    P_->p += aot ? 2 : 1;
    if (expect_eol(P_, "a table header")) goto fail;
    tml_doc *d = P_->doc;
    tml_node t = 0;
    for (int i = 0; i + 1 < k.n; i++) {
        tentry *e = table_find(d, t, k.v[i].s, k.v[i].len);
        if (!e) {
            tml_node nt = new_node(d, TML_TABLE, k.v[i].pos);
            if (nt == TML_NONE) { oom(P_); goto fail; }
            d->nodes[nt].flags = T_IMPLICIT;
            if (table_add(d, t, k.v[i].s, k.v[i].len, k.v[i].pos, nt)) { oom(P_); goto fail; }
            k.v[i].s = NULL;
            t = nt;
            continue;
        }
        const tnode *n = &d->nodes[e->val];
        if (n->type == TML_TABLE && !(n->flags & T_INLINE)) { t = e->val; continue; }
        if (n->type == TML_ARRAY && (n->flags & A_AOT)) { t = n->u.arr.items[n->u.arr.n - 1]; continue; }
        errat(P_, k.v[i].pos, "cannot define table [%s]: '%s' is already %s (defined at %d:%d)",
              key_text(&k, k.n, kt, sizeof kt), k.v[i].s, what(n), e->kpos.line, e->kpos.col);
        goto fail;
    }
    kpart *last = &k.v[k.n - 1];
    tentry *e = table_find(d, t, last->s, last->len);
    if (!aot) {
        if (!e) {
            tml_node nt = new_node(d, TML_TABLE, hpos);
            if (nt == TML_NONE) { oom(P_); goto fail; }
            d->nodes[nt].flags = T_EXPLICIT;
            if (table_add(d, t, last->s, last->len, last->pos, nt)) { oom(P_); goto fail; }
            last->s = NULL;
            *cur = nt;
        } else {
            tnode *n = &d->nodes[e->val];
            if (n->type == TML_TABLE && n->flags == T_IMPLICIT) {
                n->flags = T_EXPLICIT;
                *cur = e->val;
            } else {
                errat(P_, hpos, "table [%s] defined twice: '%s' is already %s (defined at %d:%d)",
                      key_text(&k, k.n, kt, sizeof kt), last->s, what(n), e->kpos.line, e->kpos.col);
                goto fail;
            }
        }
    } else {
        tml_node arr;
        if (!e) {
            arr = new_node(d, TML_ARRAY, hpos);
            if (arr == TML_NONE) { oom(P_); goto fail; }
            d->nodes[arr].flags = A_AOT;
            if (table_add(d, t, last->s, last->len, last->pos, arr)) { oom(P_); goto fail; }
            last->s = NULL;
        } else {
            const tnode *n = &d->nodes[e->val];
            if (n->type != TML_ARRAY || !(n->flags & A_AOT)) {
                errat(P_, hpos, "cannot define array of tables [[%s]]: '%s' is already %s (defined at %d:%d)",
                      key_text(&k, k.n, kt, sizeof kt), last->s, what(n), e->kpos.line, e->kpos.col);
                goto fail;
            }
            arr = e->val;
        }
        tml_node nt = new_node(d, TML_TABLE, hpos);
        if (nt == TML_NONE) { oom(P_); goto fail; }
        d->nodes[nt].flags = T_EXPLICIT;
        if (array_add(d, arr, nt)) { oom(P_); goto fail; }
        *cur = nt;
    }
    key_free(&k);
    return 0;
fail:
    key_free(&k);
    return -1;
}

int tml_parse(const char *src, size_t len, const char *name, tml_doc **out, sp_err *err)
{
    *out = NULL;
    P st = {0};
    P *P_ = &st;
    st.name = name ? name : "(toml)";
    st.err = err;
    st.line = 1;
    if (check_utf8(P_, src, len)) return -1;
    char *buf = malloc(len + 1);
    tml_doc *d = calloc(1, sizeof *d);
    if (!buf || !d) {
        free(buf);
        free(d);
        return sp_err_set(err, "%s: out of memory", st.name);
    }
    memcpy(buf, src, len);
    buf[len] = 0;
    st.s = st.p = st.line_start = buf;
    st.doc = d;
    tml_pos p0 = {0, 0};
    tml_node root = new_node(d, TML_TABLE, p0);
    if (root == TML_NONE) { oom(P_); goto fail; }
    d->nodes[root].flags = T_EXPLICIT;
    if (len >= 3 && !memcmp(st.p, "\xEF\xBB\xBF", 3)) {
        st.p += 3;
        st.line_start = st.p;
    }
    tml_node cur = root;
    for (;;) {
        skip_ws(P_);
        char c = *st.p;
        if (c == 0) break;
        if (c == '#') {
            if (skip_comment(P_) || expect_eol(P_, "a comment")) goto fail;
        } else if (c == '\n' || c == '\r') {
            if (!eat_newline(P_)) {
                errat(P_, here(P_), "bare carriage return (expected CR LF)");
                goto fail;
            }
        } else if (c == '[') {
            if (header(P_, &cur)) goto fail;
        } else {
            if (keyval(P_, cur) || expect_eol(P_, "a key/value pair")) goto fail;
        }
    }
    free(buf);
    *out = d;
    return 0;
fail:
    free(buf);
    tml_free(d);
    return -1;
}

int tml_parse_file(const char *path, tml_doc **out, sp_err *err)
{
    char *text;
    size_t len;
    *out = NULL;
    if (sp_file_read_all(path, &text, &len, err)) return -1;
    int r = tml_parse(text, len, path, out, err);
    free(text);
    return r;
}

/* ------------------------------------------------------------------------------------ */
/* Accessors                                                                             */

static const tnode *node(const tml_doc *d, tml_node n)
{
    assert(d && n >= 0 && (size_t)n < d->n);
    return &d->nodes[n];
}

tml_node tml_root(const tml_doc *d) { (void)node(d, 0); return 0; }
tml_type tml_node_type(const tml_doc *d, tml_node n) { return (tml_type)node(d, n)->type; }
tml_pos tml_node_pos(const tml_doc *d, tml_node n) { return node(d, n)->pos; }

const char *tml_type_name(tml_type t)
{
    switch (t) {
    case TML_TABLE: return "table";
    case TML_ARRAY: return "array";
    case TML_STRING: return "string";
    case TML_INT: return "integer";
    case TML_FLOAT: return "float";
    case TML_BOOL: return "bool";
    case TML_DATETIME: return "datetime";
    case TML_DATETIME_LOCAL: return "datetime-local";
    case TML_DATE_LOCAL: return "date-local";
    case TML_TIME_LOCAL: return "time-local";
    }
    return "?";
}

size_t tml_table_len(const tml_doc *d, tml_node t)
{
    const tnode *n = node(d, t);
    assert(n->type == TML_TABLE);
    return n->u.tab.n;
}

const char *tml_table_key(const tml_doc *d, tml_node t, size_t i, size_t *klen)
{
    const tnode *n = node(d, t);
    assert(n->type == TML_TABLE && i < n->u.tab.n);
    if (klen) *klen = n->u.tab.e[i].klen;
    return n->u.tab.e[i].key;
}

tml_pos tml_table_key_pos(const tml_doc *d, tml_node t, size_t i)
{
    const tnode *n = node(d, t);
    assert(n->type == TML_TABLE && i < n->u.tab.n);
    return n->u.tab.e[i].kpos;
}

tml_node tml_table_value(const tml_doc *d, tml_node t, size_t i)
{
    const tnode *n = node(d, t);
    assert(n->type == TML_TABLE && i < n->u.tab.n);
    return n->u.tab.e[i].val;
}

tml_node tml_table_get(const tml_doc *d, tml_node t, const char *key)
{
    assert(node(d, t)->type == TML_TABLE);
    tentry *e = table_find(d, t, key, strlen(key));
    return e ? e->val : TML_NONE;
}

size_t tml_array_len(const tml_doc *d, tml_node a)
{
    const tnode *n = node(d, a);
    assert(n->type == TML_ARRAY);
    return n->u.arr.n;
}

tml_node tml_array_item(const tml_doc *d, tml_node a, size_t i)
{
    const tnode *n = node(d, a);
    assert(n->type == TML_ARRAY && i < n->u.arr.n);
    return n->u.arr.items[i];
}

const char *tml_string(const tml_doc *d, tml_node s, size_t *len)
{
    const tnode *n = node(d, s);
    assert(n->type == TML_STRING);
    if (len) *len = n->u.str.len;
    return n->u.str.s;
}

int64_t tml_int(const tml_doc *d, tml_node v)
{
    const tnode *n = node(d, v);
    assert(n->type == TML_INT);
    return n->u.i;
}

double tml_float(const tml_doc *d, tml_node v)
{
    const tnode *n = node(d, v);
    assert(n->type == TML_FLOAT);
    return n->u.f;
}

int tml_bool(const tml_doc *d, tml_node v)
{
    const tnode *n = node(d, v);
    assert(n->type == TML_BOOL);
    return n->u.b;
}

const char *tml_datetime(const tml_doc *d, tml_node v)
{
    const tnode *n = node(d, v);
    assert(n->type >= TML_DATETIME && n->type <= TML_TIME_LOCAL);
    return n->u.str.s;
}

double tml_number(const tml_doc *d, tml_node v)
{
    const tnode *n = node(d, v);
    assert(n->type == TML_INT || n->type == TML_FLOAT);
    return n->type == TML_INT ? (double)n->u.i : n->u.f;
}

/* ------------------------------------------------------------------------------------ */
/* Writers                                                                               */

static void json_string(FILE *f, const char *s, size_t len)
{
    fputc('"', f);
    for (size_t i = 0; i < len; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c == '"') fputs("\\\"", f);
        else if (c == '\\') fputs("\\\\", f);
        else if (c == '\n') fputs("\\n", f);
        else if (c == '\t') fputs("\\t", f);
        else if (c == '\r') fputs("\\r", f);
        else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

static void json_node(const tml_doc *d, tml_node v, FILE *f)
{
    const tnode *n = node(d, v);
    switch (n->type) {
    case TML_TABLE:
        fputc('{', f);
        for (size_t i = 0; i < n->u.tab.n; i++) {
            if (i) fputc(',', f);
            json_string(f, n->u.tab.e[i].key, n->u.tab.e[i].klen);
            fputc(':', f);
            json_node(d, n->u.tab.e[i].val, f);
        }
        fputc('}', f);
        return;
    case TML_ARRAY:
        fputc('[', f);
        for (size_t i = 0; i < n->u.arr.n; i++) {
            if (i) fputc(',', f);
            json_node(d, n->u.arr.items[i], f);
        }
        fputc(']', f);
        return;
    default: break;
    }
    fprintf(f, "{\"type\":\"%s\",\"value\":", tml_type_name((tml_type)n->type));
    switch (n->type) {
    case TML_STRING: json_string(f, n->u.str.s, n->u.str.len); break;
    case TML_INT: fprintf(f, "\"%" PRId64 "\"", n->u.i); break;
    case TML_FLOAT:
        if (isnan(n->u.f)) fputs("\"nan\"", f);
        else if (isinf(n->u.f)) fputs(n->u.f < 0 ? "\"-inf\"" : "\"inf\"", f);
        else fprintf(f, "\"%.17g\"", n->u.f);
        break;
    case TML_BOOL: fputs(n->u.b ? "\"true\"" : "\"false\"", f); break;
    default: json_string(f, n->u.str.s, n->u.str.len); break;
    }
    fputc('}', f);
}

int tml_write_tagged_json(const tml_doc *d, FILE *f)
{
    json_node(d, tml_root(d), f);
    fputc('\n', f);
    return ferror(f) ? -1 : 0;
}

void tml_write_string(FILE *f, const char *s, size_t len)
{
    fputc('"', f);
    for (size_t i = 0; i < len; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c == '"') fputs("\\\"", f);
        else if (c == '\\') fputs("\\\\", f);
        else if (c == '\n') fputs("\\n", f);
        else if (c == '\t') fputs("\\t", f);
        else if (c == '\r') fputs("\\r", f);
        else if (c < 0x20 || c == 0x7F) fprintf(f, "\\u%04X", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

void tml_write_float(FILE *f, double v)
{
    if (isnan(v)) { fputs("nan", f); return; }
    if (isinf(v)) { fputs(v < 0 ? "-inf" : "inf", f); return; }
    char buf[40];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (strtod(buf, NULL) == v) break;
    }
    if (!strpbrk(buf, ".eE")) strcat(buf, ".0");
    fputs(buf, f);
}
