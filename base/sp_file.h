/* sp_file: files that are either whole or absent.
 *
 * Every output of the project goes through here: data is written to "<path>.tmp.<pid>",
 * flushed, and renamed over <path>, so a killed run never leaves a half file under a real
 * name. Readers never see a partially written file. */
#ifndef SP_FILE_H
#define SP_FILE_H


#include <stddef.h>
#include <stdio.h>

#include "sp_err.h"

/* Writes len bytes atomically to path. */
int sp_file_write_atomic(const char *path, const void *data, size_t len, sp_err *err);

/* Temporary sibling name for path, into buf (for writers that need a path, e.g. image
 * libraries). Commit it with sp_file_commit, or remove it with sp_file_abort. */
int sp_file_tmp_name(const char *path, char *buf, size_t bufsize, sp_err *err);
int sp_file_commit(const char *tmp, const char *path, sp_err *err);
void sp_file_abort(const char *tmp);

/* Reads a whole file (plain or gzip-compressed, detected by content) into a NUL-terminated
 * buffer. On success *out is malloc'd and the caller's responsibility to free. */
int sp_file_read_all(const char *path, char **out, size_t *len, sp_err *err);

/* mkdir -p. */
int sp_mkdirs(const char *path, sp_err *err);

/* 1 if a regular file or directory exists at path. */
int sp_path_exists(const char *path);

/* snprintf for paths: returns 0, or -1 when the result did not fit (buf then holds a
 * truncated string). Callers bound their inputs (the run directory is checked once). */
int sp_pathf(char *buf, size_t n, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#endif
