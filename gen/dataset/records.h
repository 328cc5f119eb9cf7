/* records: the list of finished samples of a dataset folder.
 *
 * A sample is finished when DIR/records/NNNNNN.json exists (gen/dataset/dataset.c writes it last); the
 * dataset run, its exports and the viewer all find the samples by listing that folder, here. */
#ifndef RECORDS_H
#define RECORDS_H

#include <stddef.h>
#include <stdint.h>

#include "sp_err.h"

/* Index of a record file name "NNNNNN.json" (digits only), or -1. */
int64_t rec_index(const char *name);

/* Indices of the record files in DIR/records, sorted ascending; *idx is malloc'd (caller frees,
 * NULL when there are none). A folder that cannot be opened is bad input naming it. */
int rec_list(const char *dir, int64_t **idx, size_t *n, sp_err *err);

/* qsort/bsearch comparator of int64_t. */
int rec_cmp_index(const void *a, const void *b);

#endif
