/* sp_err: errors as return values plus a message.
 *
 * Every fallible function in the project returns 0 on success and -1 on failure, and fills
 * a caller-provided sp_err with a message a person can act on: for user input it names the
 * file (and line:column where there is one), what was found and what was expected.
 * Asserts guard internal invariants only, never user input. */
#ifndef SP_ERR_H
#define SP_ERR_H

#include <stddef.h>

#define SP_ERR_MSG 1024

typedef struct sp_err {
    char msg[SP_ERR_MSG];
} sp_err;

/* Formats into err->msg (if err is non-NULL) and returns -1, so `return sp_err_set(...)`. */
int sp_err_set(sp_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Prepends "prefix: " to an existing message (for adding context while unwinding). */
int sp_err_prefix(sp_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#endif
