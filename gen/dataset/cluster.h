/* cluster: many processes writing one dataset folder (the tasks of a Slurm array, the pods of a
 * Kubernetes Indexed Job, shells on a few machines), coordinated by files alone.
 *
 * The folder may be on NFS: nothing here relies on flock or fcntl locks (NFS does not honour
 * them everywhere), only on what NFS keeps atomic: creating a name exclusively (link(2) of a
 * complete temporary, sp_file_create_exclusive) and renaming within one folder. Every process
 * writes only files no other process writes:
 *   OUT/locks/shard-K-of-N.lock             held while shard K of N runs (owner host, pid, start)
 *   OUT/status/shard-K-of-N.json            that shard's progress (cl_progress), rewritten
 *                                           atomically every few seconds and at the end
 *   OUT/manifest.shard-K-of-N.jsonl         that shard's records, written at its end
 * and the dataset-level files (manifest.jsonl, splits, COCO, card, viewer) are written once, by
 * `sphear-gen finalize` (ds_finalize), or by an unsharded run at its end.
 *
 * A lock is stale, and taken over, when its owner ran on this host (and PID namespace) and that
 * process is gone, or when it was not refreshed for CL_LOCK_STALE_S (the owner refreshes its
 * mtime every CL_LOCK_BEAT_S from a thread, so a node that died frees its shards after that). */
#ifndef CLUSTER_H
#define CLUSTER_H

#include <stdint.h>
#include <stdio.h>

#include "sp_err.h"

#define CL_LOCK_BEAT_S 30
#define CL_LOCK_STALE_S 600

/* A held shard lock (opaque). */
typedef struct cl_lock cl_lock;

/* Takes OUT/locks/shard-K-of-N.lock for this process (breaking a stale one). -1 with err naming
 * the owner (host, pid, since when) when another live process holds it. *out is the caller's to
 * release. */
int cl_lock_take(const char *dir, int k, int n, cl_lock **out, sp_err *err);
/* Stops the refresh thread and removes the lock (if it is still this process's). NULL is ok. */
void cl_lock_release(cl_lock *l);

/* One shard's progress, as written to OUT/status/shard-K-of-N.json. */
typedef struct cl_progress {
    int k, n;                 /* shard K of N (0 of 1: an unsharded run) */
    int64_t count;            /* samples in the dataset (-n) */
    int64_t todo;             /* samples of this shard */
    int64_t done;             /* of those, complete (found done or made) */
    int64_t made;             /* made by this process */
    int64_t runs;             /* processes that ran this shard, this one included */
    double started, updated;  /* wall-clock seconds (epoch) */
    const char *state;        /* "running", "finished", "failed" */
    char error[512];          /* the failure, when state is "failed" */
    char command[2048];       /* a command line that resumes this shard */
    char recipe[1024];        /* the recipe's path as the run was given it (the card names it) */
} cl_progress;

/* Reads the previous status of shard K/N (to count runs); 0 if there was one. */
int cl_progress_read_runs(const char *dir, int k, int n, int64_t *runs);
/* Writes OUT/status/shard-K-of-N.json atomically. */
int cl_progress_write(const char *dir, const cl_progress *p, sp_err *err);

/* The count the runs recorded (every status file must agree), into *count: 1 found, 0 none,
 * -1 (err) when shards disagree. */
int cl_recorded_count(const char *dir, int64_t *count, sp_err *err);
/* The resume command the status file of the shard owning sample unit u records (u % N == K of
 * any sharding found), into buf; 0 found, -1 none. */
int cl_resume_command(const char *dir, int64_t u, char *buf, size_t n);

/* The recipe path the status files record (the first found), into buf; 0 found, -1 none. */
int cl_recorded_recipe(const char *dir, char *buf, size_t n);

/* `sphear-gen status`: done/total, per shard, rate, time left, failures, from the files alone;
 * printed to f. Returns 0, or -1 (err) when dir holds no dataset. */
int cl_status_print(const char *dir, FILE *f, sp_err *err);

#endif
