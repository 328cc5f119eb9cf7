/* sp_err: formatting helpers for error messages; see sp_err.h. */
#include "sp_err.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int sp_err_set(sp_err *err, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->kind = SP_ERR_RUNTIME;
    }
    return -1;
}

int sp_err_input(sp_err *err, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->msg, sizeof err->msg, fmt, ap);
        va_end(ap);
        err->kind = SP_ERR_INPUT;
    }
    return -1;
}

int sp_err_mark_input(sp_err *err)
{
    if (err) err->kind = SP_ERR_INPUT;
    return -1;
}

int sp_err_prefix(sp_err *err, const char *fmt, ...)
{
    if (err) {
        char head[SP_ERR_MSG], old[SP_ERR_MSG];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(head, sizeof head, fmt, ap);
        va_end(ap);
        memcpy(old, err->msg, sizeof old);
        old[sizeof old - 1] = 0;
        /* Truncation is acceptable here: the head of the message is the useful part. */
        size_t hn = strlen(head), on = strlen(old), cap = sizeof err->msg - 1, k = 0;
        for (size_t i = 0; i < hn && k < cap; i++) err->msg[k++] = head[i];
        for (size_t i = 0; i < 2 && k < cap; i++) err->msg[k++] = ": "[i];
        for (size_t i = 0; i < on && k < cap; i++) err->msg[k++] = old[i];
        err->msg[k] = 0;
    }
    return -1;
}
