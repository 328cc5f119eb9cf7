/* cmd_finalize: `sphear-gen finalize DIR` (check every sample, then write the dataset-level
 * files) and `sphear-gen status DIR` (progress of the shards from the files alone). Both read
 * only what the runs wrote (gen/dataset/cluster.h), so they work on any node that sees the
 * folder, while shards are running. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cluster.h"
#include "cmd.h"
#include "dataset.h"

static const char finalize_usage[] =
    "usage: sphear-gen finalize DIR [-n N]\n"
    "Checks that every sample 0..N-1 of the dataset in DIR is complete (its record, its files\n"
    "and their CRC-32s; N is the -n the runs recorded in DIR/status/, else the recipe's\n"
    "dataset.count), then writes the dataset-level files from the samples' records:\n"
    "manifest.jsonl, splits/{train,val,test}.txt, metadata.jsonl (files layout),\n"
    "shards-{train,val,test}.txt (webdataset layout: the shards of each split), README.md,\n"
    "coco_keypoints.json (outputs.coco) and view/. A sample's own files are never changed.\n"
    "Every shard manifest (manifest.shard-K-of-N.jsonl) is cross-checked line by line against\n"
    "the records it was merged from.\n"
    "Missing or damaged samples are listed with the commands that make them (each resumes\n"
    "its shard: it makes exactly what is missing), as are shard manifest lines that disagree\n"
    "with the records; then nothing is written.\n"
    "Exit codes: 0 complete and written, 1 runtime failure, 2 bad command line, 3 DIR holds\n"
    "no dataset (or a damaged lock), 5 samples missing or shard manifests inconsistent.\n";

static const char status_usage[] =
    "usage: sphear-gen status DIR\n"
    "Prints the progress of the dataset in DIR from its files alone: samples done of the\n"
    "total, per shard its state (running, finished, failed, stopped = killed or its node died),\n"
    "done/todo, samples made, rate and host; the overall rate and time left; failures.\n"
    "Works on any machine that sees DIR, while the shards run.\n"
    "Exit codes: 0 ok, 2 bad command line, 3 DIR holds no dataset.\n";

/* One DIR argument and, for finalize, -n N. 1 help printed, -1 error printed, 0 go on. */
static int parse(int argc, char **argv, const char *who, const char *usage, int takes_n,
                 const char **dir, int64_t *count)
{
    *dir = NULL;
    *count = -1;
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i];
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            fputs(usage, stdout);
            return 1;
        }
        if (takes_n && !strcmp(s, "-n")) {
            char *end;
            errno = 0;
            long long v = i + 1 < argc ? strtoll(argv[i + 1], &end, 10) : 0;
            if (i + 1 >= argc || !*argv[i + 1] || *end || errno || v < 1) {
                fprintf(stderr, "%s: -n expects a sample count >= 1\n", who);
                return -1;
            }
            *count = v;
            i++;
            continue;
        }
        if (s[0] == '-' && s[1]) {
            fprintf(stderr, "%s: unknown option '%s' (see %s --help)\n", who, s, who);
            return -1;
        }
        if (*dir) {
            fprintf(stderr, "%s: one folder at a time ('%s' and '%s')\n", who, *dir, s);
            return -1;
        }
        *dir = s;
    }
    if (!*dir) {
        fprintf(stderr, "%s: missing DIR (see %s --help)\n", who, who);
        return -1;
    }
    return 0;
}

int cmd_finalize(int argc, char **argv)
{
    const char *dir;
    int64_t count;
    int rc = parse(argc, argv, "sphear-gen finalize", finalize_usage, 1, &dir, &count);
    if (rc) return rc > 0 ? CMD_EXIT_OK : CMD_EXIT_USAGE;
    sp_err err;
    int64_t missing = 0;
    if (ds_finalize(dir, count, stdout, &missing, &err)) {
        fprintf(stderr, "sphear-gen finalize: %s\n", err.msg);
        return cmd_exit_code(&err);
    }
    return missing ? CMD_EXIT_INCOMPLETE : CMD_EXIT_OK;
}

int cmd_status(int argc, char **argv)
{
    const char *dir;
    int64_t count;
    int rc = parse(argc, argv, "sphear-gen status", status_usage, 0, &dir, &count);
    if (rc) return rc > 0 ? CMD_EXIT_OK : CMD_EXIT_USAGE;
    sp_err err;
    if (cl_status_print(dir, stdout, &err)) {
        fprintf(stderr, "sphear-gen status: %s\n", err.msg);
        return cmd_exit_code(&err);
    }
    return CMD_EXIT_OK;
}
