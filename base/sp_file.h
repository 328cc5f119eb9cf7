/* sp_file: files that are either whole or absent, and on disk once committed.
 *
 * Every output of the project goes through here: data is written to a temporary sibling
 * "<path>.tmp.<host>.<pid>.<token>" with every write checked, synced (fsync), renamed over
 * <path>, and the folder synced, so a killed run never leaves a half file under a real name,
 * a write error (full disk, file size limit) never leaves a file at all, and after a power loss
 * a file that was reported written is there. Readers never see a partially written file.
 *
 * <host> hashes host name, boot id and PID namespace: sp_file_remove_stale_temps removes
 * temporaries of this host and namespace whose process is gone, and any other temporary only
 * when it is older than SP_FILE_STALE_AGE_S (another machine on a shared folder, or another PID
 * namespace, may still be writing it). */
#ifndef SP_FILE_H
#define SP_FILE_H


#include <stddef.h>
#include <stdio.h>

#include "sp_err.h"

/* Age (seconds) after which a temporary of another host or PID namespace counts as stale. */
#define SP_FILE_STALE_AGE_S (24 * 3600)

/* Writes len bytes atomically and durably to path (replacing it). -1 with err naming path and
 * the cause (e.g. "No space left on device", "File too large"); then nothing was written. */
int sp_file_write_atomic(const char *path, const void *data, size_t len, sp_err *err);

/* Creates path with these bytes only if it does not exist (atomic also on NFS: link(2) of a
 * complete, synced temporary). Returns 0 created, 1 it already existed (left untouched), -1 on
 * error. */
int sp_file_create_exclusive(const char *path, const void *data, size_t len, sp_err *err);

/* Temporary sibling name for path, into buf (for writers that stream into a file, e.g. tar
 * shards). Commit it with sp_file_commit (fsync, rename, fsync of the folder), or remove it
 * with sp_file_abort. The writer must have checked its own writes and close. */
int sp_file_tmp_name(const char *path, char *buf, size_t bufsize, sp_err *err);
int sp_file_commit(const char *tmp, const char *path, sp_err *err);
void sp_file_abort(const char *tmp);

/* This host's key (host name, boot id, PID namespace; the <host> of temporary names), for other
 * files that must tell this host's processes from those of other hosts. */
unsigned sp_file_host_key(void);

/* Removes the stale temporaries (see the top of this file) in folder dir; returns how many. */
int sp_file_remove_stale_temps(const char *dir);

/* Reads a whole file (plain or gzip-compressed, detected by content) into a NUL-terminated
 * buffer. On success *out is malloc'd and the caller's responsibility to free. */
int sp_file_read_all(const char *path, char **out, size_t *len, sp_err *err);

/* mkdir -p. */
int sp_mkdirs(const char *path, sp_err *err);

/* 1 if a regular file or directory exists at path. */
int sp_path_exists(const char *path);
/* 1 if a regular file (not a folder) exists at path. */
int sp_path_exists_file(const char *path);

/* snprintf for paths: returns 0, or -1 when the result did not fit (buf then holds a
 * truncated string). Callers bound their inputs (the run directory is checked once). */
int sp_pathf(char *buf, size_t n, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#endif
