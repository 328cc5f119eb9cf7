/* tarw: a minimal POSIX ustar writer for WebDataset-style shards.
 *
 * A shard holds whole samples: "000123.png", "000123.json", "000123.exr" as consecutive
 * members sharing a key, which is what WebDataset's loader groups by. Members carry a
 * fixed mtime (0), uid/gid 0 and mode 0644 so shards are byte-identical across runs.
 * The shard is written under a temporary name and renamed when closed. tarw_read_each reads
 * such shards back (for the dataset-level exports of the webdataset layout). */
#ifndef TARW_H
#define TARW_H

#include <stddef.h>
#include <stdio.h>

#include "sp_err.h"

typedef struct tarw tarw;

/* Opens a shard for writing at path (through a temporary name). NULL on failure. */
tarw *tarw_open(const char *path, sp_err *err);
int tarw_add(tarw *t, const char *name, const void *data, size_t len, sp_err *err);
/* Writes the end-of-archive blocks, closes and renames into place; frees t either way. */
int tarw_close(tarw *t, sp_err *err);
/* Discards a shard being written (no file appears); frees t. */
void tarw_abort(tarw *t);

/* Reads a shard written by tarw (ustar, regular members): calls fn for every member with its
 * name and bytes (valid during the call); fn returns 0 to go on, non-zero to stop (returned).
 * A truncated or malformed archive is an error naming path. */
int tarw_read_each(const char *path, int (*fn)(void *user, const char *name, const void *data,
                                                size_t len, sp_err *err),
                   void *user, sp_err *err);

#endif
