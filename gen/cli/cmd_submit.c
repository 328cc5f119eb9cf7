/* cmd_submit: `sphear-gen submit RECIPE -o DIR --shards N [...]`: a dataset as one Slurm array
 * job (one task per shard) and a finalize job that depends on it.
 *
 * The finalize job depends on the array with afterany, not afterok: Slurm keeps an array's
 * worst exit code, so after a task failed and was requeued an afterok job would wait for ever
 * (DependencyNeverSatisfied); finalize itself checks that every sample is there.
 * Only standard Slurm: the scripts go to DIR/slurm/ (job.sh, finalize.sh; readable, re-submittable
 * by hand), are given to sbatch, and no daemon of ours runs. Task K runs
 * `sphear-gen RECIPE -o DIR --shard K/N --threads $SLURM_CPUS_PER_TASK` with the run's options;
 * a task that is requeued (--requeue: node failure, preemption, scontrol requeue) resumes and
 * makes exactly what its shard is missing. DIR must be on a filesystem every node sees. */
#define _DEFAULT_SOURCE /* realpath */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "cmd.h"
#include "recipe.h"
#include "sp_file.h"

static const char submit_usage[] =
    "usage: sphear-gen submit RECIPE.toml -o DIR --shards N [--partition P] [--time T]\n"
    "                  [--cpus C] [--mem M] [--max-parallel K] [--dry-run]\n"
    "                  [-n N] [--seed S] [--model FILE] [--set key.path=value]...\n"
    "Renders the dataset on Slurm: writes DIR/slurm/job.sh, an array job of N tasks\n"
    "(--array=0-(N-1)%K), task K running 'sphear-gen RECIPE -o DIR --shard K/N --threads C'\n"
    "(logs DIR/slurm/logs/JOB_TASK.out, --requeue: a requeued task resumes its shard), and\n"
    "DIR/slurm/finalize.sh, run when every task has ended (--dependency=afterany: a task that\n"
    "failed and is requeued is waited for), which checks every sample and writes\n"
    "manifest.jsonl, splits and exports ('sphear-gen finalize DIR'; its log lists what is\n"
    "missing and the commands that make it, exit 5); then submits\n"
    "both with sbatch and prints their job ids. DIR must be visible to every node.\n"
    "  --shards N        tasks (shards), 1..100000\n"
    "  --partition P     Slurm partition (default: the cluster's default)\n"
    "  --time T          time limit per task, Slurm syntax (e.g. 4:00:00)\n"
    "  --cpus C          CPUs per task = render threads (default 1)\n"
    "  --mem M           memory per task, Slurm syntax (e.g. 2G; see docs/dataset.md)\n"
    "  --max-parallel K  at most K tasks at once (default: no limit)\n"
    "  --dry-run         write the scripts and print the sbatch commands, submit nothing\n"
    "  -n, --seed, --model, --set   passed to every task, as for a local run\n"
    "Check progress with 'sphear-gen status DIR' (any node).\n"
    "Exit codes: 0 submitted, 1 runtime failure (sbatch refused), 2 bad command line,\n"
    "3 bad recipe, 4 sbatch not found.\n";

#define WHO "sphear-gen submit"

/* Appends s single-quoted for sh to the file. */
static void q(FILE *f, const char *s)
{
    fputc('\'', f);
    for (; *s; s++) {
        if (*s == '\'') fputs("'\\''", f);
        else fputc(*s, f);
    }
    fputc('\'', f);
}

/* 1 if name is an executable file in a folder of $PATH (path receives it). */
static int on_path(const char *name, char *path, size_t n)
{
    const char *p = getenv("PATH");
    while (p && *p) {
        const char *e = strchr(p, ':');
        size_t l = e ? (size_t)(e - p) : strlen(p);
        if (l && snprintf(path, n, "%.*s/%s", (int)l, p, name) < (int)n && access(path, X_OK) == 0) return 1;
        p = e ? e + 1 : NULL;
    }
    return 0;
}

/* Runs "sbatch --parsable [dep] script"; the job id into id. 0 ok, -1 (printed) otherwise. */
static int sbatch(const char *sb, const char *dep, const char *script, char *id, size_t n)
{
    char *cmd = NULL;
    size_t len = 0;
    FILE *m = open_memstream(&cmd, &len);
    if (!m) return -1;
    q(m, sb);
    fputs(" --parsable ", m);
    if (dep) fprintf(m, "--dependency=afterany:%s ", dep);
    q(m, script);
    if (fclose(m) != 0) { free(cmd); return -1; }
    FILE *p = popen(cmd, "r");
    free(cmd);
    if (!p) {
        fprintf(stderr, WHO ": cannot run sbatch: %s\n", strerror(errno));
        return -1;
    }
    char line[256] = "";
    if (!fgets(line, sizeof line, p)) line[0] = 0;
    int st = pclose(p);
    line[strcspn(line, ";\r\n")] = 0; /* "123" or "123;cluster" */
    if (st != 0 || !line[0]) {
        fprintf(stderr, WHO ": sbatch %s failed (its message is above)\n", script);
        return -1;
    }
    snprintf(id, n, "%s", line);
    return 0;
}

int cmd_submit(int argc, char **argv)
{
    const char *recipe = NULL, *out = NULL, *partition = NULL, *time_limit = NULL, *mem = NULL;
    long shards = 0, cpus = 1, maxpar = 0;
    int dry = 0;
    /* the options every task gets as they are: -n, --seed, --model, --set */
    const char **pass = calloc((size_t)argc + 1, sizeof *pass);
    const char **sets = calloc((size_t)argc + 1, sizeof *sets);
    int npass = 0, nsets = 0, rc = CMD_EXIT_USAGE;
    if (!pass || !sets) { free(pass); free(sets); return CMD_EXIT_FAIL; }
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i];
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            fputs(submit_usage, stdout);
            rc = CMD_EXIT_OK;
            goto done;
        }
        if (!strcmp(s, "--dry-run")) { dry = 1; continue; }
        if (!(s[0] == '-' && s[1])) {
            if (recipe) { fprintf(stderr, WHO ": one recipe at a time ('%s' and '%s')\n", recipe, s); goto done; }
            recipe = s;
            continue;
        }
        char name[32];
        const char *eq = strncmp(s, "--", 2) ? NULL : strchr(s, '='), *v;
        if (eq) {
            snprintf(name, sizeof name, "%.*s", (int)(eq - s < 31 ? eq - s : 31), s);
            v = eq + 1;
        } else {
            snprintf(name, sizeof name, "%s", s);
            v = i + 1 < argc ? argv[++i] : NULL;
        }
        if (!v || !*v) { fprintf(stderr, WHO ": %s expects a value\n", name); goto done; }
        long *num = !strcmp(name, "--shards") ? &shards : !strcmp(name, "--cpus") ? &cpus
                  : !strcmp(name, "--max-parallel") ? &maxpar : NULL;
        if (num) {
            char *end;
            errno = 0;
            long x = strtol(v, &end, 10);
            long hi = num == &shards ? 100000 : 4096;
            if (*end || errno || x < 1 || x > hi) {
                fprintf(stderr, WHO ": %s %s: expected 1..%ld\n", name, v, hi);
                goto done;
            }
            *num = x;
        } else if (!strcmp(name, "-o")) out = v;
        else if (!strcmp(name, "--partition")) partition = v;
        else if (!strcmp(name, "--time")) time_limit = v;
        else if (!strcmp(name, "--mem")) mem = v;
        else if (!strcmp(name, "-n") || !strcmp(name, "--seed") || !strcmp(name, "--model") ||
                 !strcmp(name, "--set")) {
            pass[npass++] = !strcmp(name, "-n") ? "-n" : !strcmp(name, "--seed") ? "--seed"
                          : !strcmp(name, "--model") ? "--model" : "--set";
            pass[npass++] = v;
            if (!strcmp(name, "--set")) sets[nsets++] = v;
        } else {
            fprintf(stderr, WHO ": unknown option '%s' (see " WHO " --help)\n", s);
            goto done;
        }
    }
    if (!recipe || !out || !shards) {
        fprintf(stderr, WHO ": needs RECIPE.toml, -o DIR and --shards N (see " WHO " --help)\n");
        goto done;
    }
    /* the recipe is checked here, not in N failing tasks */
    rcp_recipe *r = NULL;
    sp_err err;
    if (rcp_load(recipe, sets, nsets, &r, &err)) {
        fprintf(stderr, WHO ": %s\n", err.msg);
        rc = CMD_EXIT_INPUT;
        goto done;
    }
    rcp_free(r);
    char sb[4096] = "sbatch";
    if (!dry && !on_path("sbatch", sb, sizeof sb)) {
        fprintf(stderr, WHO ": sbatch not found on PATH: run this on a Slurm login node (or use "
                "--dry-run to write the job scripts only)\n");
        rc = CMD_EXIT_UNAVAILABLE;
        goto done;
    }
    char dir[4096], rpath[4096], exe[4096], cwd[4096], sub[4200], logs[4300];
    rc = CMD_EXIT_FAIL;
    if (sp_mkdirs(out, &err)) { fprintf(stderr, WHO ": %s\n", err.msg); goto done; }
    if (!realpath(out, dir) || !realpath(recipe, rpath) || !getcwd(cwd, sizeof cwd)) {
        fprintf(stderr, WHO ": %s: %s\n", out, strerror(errno));
        goto done;
    }
    ssize_t el = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (el <= 0) { fprintf(stderr, WHO ": cannot find this program's path\n"); goto done; }
    exe[el] = 0;
    sp_pathf(sub, sizeof sub, "%s/slurm", dir);
    sp_pathf(logs, sizeof logs, "%s/logs", sub);
    if (sp_mkdirs(logs, &err)) { fprintf(stderr, WHO ": %s\n", err.msg); goto done; }

    char job[4300], fin[4300];
    sp_pathf(job, sizeof job, "%s/job.sh", sub);
    sp_pathf(fin, sizeof fin, "%s/finalize.sh", sub);
    char *text = NULL;
    size_t len = 0;
    for (int which = 0; which < 2; which++) {
        FILE *f = open_memstream(&text, &len);
        if (!f) goto done;
        fprintf(f, "#!/bin/bash\n# written by sphear-gen submit; submit again by hand with "
                "'sbatch %s'\n", which ? "--dependency=afterany:ARRAY_JOB_ID finalize.sh" : "job.sh");
        fprintf(f, "#SBATCH --job-name=sphear-gen%s\n", which ? "-finalize" : "");
        if (!which) {
            fprintf(f, "#SBATCH --array=0-%ld", shards - 1);
            if (maxpar) fprintf(f, "%%%ld", maxpar);
            fprintf(f, "\n#SBATCH --output=%s/%%A_%%a.out\n#SBATCH --open-mode=append\n"
                    "#SBATCH --requeue\n#SBATCH --cpus-per-task=%ld\n", logs, cpus);
            if (mem) fprintf(f, "#SBATCH --mem=%s\n", mem);
        } else {
            fprintf(f, "#SBATCH --output=%s/finalize_%%j.out\n#SBATCH --cpus-per-task=1\n", logs);
        }
        if (partition) fprintf(f, "#SBATCH --partition=%s\n", partition);
        if (time_limit) fprintf(f, "#SBATCH --time=%s\n", time_limit);
        fputs("set -euo pipefail\ncd ", f);
        q(f, cwd);
        fputs("\n", f);
        if (!which) {
            fprintf(f, "echo \"sphear-gen: shard $SLURM_ARRAY_TASK_ID/%ld on $(hostname), job "
                    "$SLURM_JOB_ID, restart ${SLURM_RESTART_COUNT:-0}\"\nexec ", shards);
            q(f, exe);
            fputc(' ', f);
            q(f, rpath);
            fputs(" -o ", f);
            q(f, dir);
            fprintf(f, " --shard \"$SLURM_ARRAY_TASK_ID/%ld\" --threads \"${SLURM_CPUS_PER_TASK:-%ld}\"", shards, cpus);
            for (int k = 0; k < npass; k++) {
                fputc(' ', f);
                q(f, pass[k]);
            }
        } else {
            fputs("exec ", f);
            q(f, exe);
            fputs(" finalize ", f);
            q(f, dir);
            for (int k = 0; k + 1 < npass; k += 2)
                if (!strcmp(pass[k], "-n")) {
                    fputs(" -n ", f);
                    q(f, pass[k + 1]);
                }
        }
        fputs("\n", f);
        if (fclose(f) != 0) { free(text); goto done; }
        int wrc = sp_file_write_atomic(which ? fin : job, text, len, &err);
        free(text);
        text = NULL;
        if (wrc) { fprintf(stderr, WHO ": %s\n", err.msg); goto done; }
        chmod(which ? fin : job, 0755);
    }
    fprintf(stderr, WHO ": wrote %s and %s\n", job, fin);
    if (dry) {
        printf("sbatch --parsable %s\nsbatch --parsable --dependency=afterany:ARRAY_JOB_ID "
               "%s\n", job, fin);
        rc = CMD_EXIT_OK;
        goto done;
    }
    char aid[128], fid[128];
    if (sbatch(sb, NULL, job, aid, sizeof aid)) goto done;
    if (sbatch(sb, aid, fin, fid, sizeof fid)) {
        fprintf(stderr, WHO ": the array job %s is submitted; finalize it by hand ('sphear-gen "
                "finalize %s') or submit %s after it\n", aid, dir, fin);
        goto done;
    }
    fprintf(stderr, WHO ": array job %s: %ld shard%s%s, logs %s/%s_K.out; finalize job %s runs "
            "when every shard has ended; progress: sphear-gen status %s\n", aid, shards,
            shards == 1 ? "" : "s", maxpar ? " (limited in parallel)" : "", logs, aid, fid, dir);
    printf("array_job %s\nfinalize_job %s\n", aid, fid);
    rc = CMD_EXIT_OK;
done:
    free(pass);
    free(sets);
    return rc;
}
