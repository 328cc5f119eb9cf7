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

/* What kind of failure an error is, so the CLI can map it to its documented exit code.
 * sp_err_set makes a runtime failure; sp_err_input marks bad input (a recipe, model file,
 * HDRI, source file that is missing, corrupt or impossible). */
typedef enum sp_err_kind {
    SP_ERR_RUNTIME = 0, /* exit 1: a render, a write, memory */
    SP_ERR_INPUT = 1    /* exit 3: bad input the user can fix */
} sp_err_kind;

typedef struct sp_err {
    char msg[SP_ERR_MSG];
    sp_err_kind kind;
} sp_err;

/* Formats into err->msg (if err is non-NULL) and returns -1, so `return sp_err_set(...)`. */
int sp_err_set(sp_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* As sp_err_set, for bad input (kind SP_ERR_INPUT). */
int sp_err_input(sp_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Marks an existing error as bad input (when a caller knows better than the callee, e.g. a
 * failed read of a file the user named); returns -1. */
int sp_err_mark_input(sp_err *err);

/* Prepends "prefix: " to an existing message (for adding context while unwinding); keeps
 * the kind. */
int sp_err_prefix(sp_err *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

#endif
