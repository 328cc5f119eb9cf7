#!/usr/bin/env bash
# cluster.slurm_array: a dataset made by a Slurm array job on a private single-node Slurm,
# one task killed mid-run (SIGKILL of its process) and requeued, then finalized by the dependent
# job (afterany); the result must equal one unsharded process byte for byte (every sample file, the
# records, manifest.jsonl, splits), the splits must be disjoint and cover the set.
# Also: two processes on one shard (the second refuses), a stale lock of a killed process
# (taken over), finalize of an incomplete set (exit 5, the missing sample and its command),
# status. Exits 77 only when Slurm cannot start here (slurm_env.sh says why).
set -uo pipefail
BIN=${SPHEAR_BIN:?SPHEAR_BIN not set}
SRC=${SPHEAR_SOURCE_DIR:?SPHEAR_SOURCE_DIR not set}
: "${SPHEAR_MODEL:?SPHEAR_MODEL not set}"
W=$(pwd)/test_cluster
rm -rf "$W" && mkdir -p "$W" || exit 1
W=$(cd "$W" && pwd)
fails=0
check() { # check "what" command...
  local what=$1; shift
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; fails=$((fails + 1)); fi
}
die() { echo "FAIL: $*"; exit 1; }

N=16
SHARDS=4
RECIPE=$SRC/recipes/quickstart.toml
POOL=5
# 5 identities over 16 samples, and large val/test fractions so every split gets identities
SETS=(--set image.width=32 --set image.height=32 --set image.spp=1 --set hair.style=bald
      --set head.identity_pool=$POOL --set dataset.split_val=0.3 --set dataset.split_test=0.3)

# ---- one process: the reference -----------------------------------------------------------
t0=$(date +%s.%N)
"$BIN" "$RECIPE" -n $N -o "$W/ref" "${SETS[@]}" --threads 2 2>"$W/ref.err" || die "reference run: $(tail -3 "$W/ref.err")"
t1=$(date +%s.%N)
echo "one process, 2 threads: $N samples in $(echo "$t1 - $t0" | bc) s"

# ---- the shard lock: a second process on a running shard refuses; a dead owner's lock is taken
L=$W/lock
# the owner must still be running when the second process looks: samples of seconds each
LSETS=("${SETS[@]}" --set image.width=96 --set image.height=96 --set image.spp=256)
"$BIN" "$RECIPE" -n 8 -o "$L" "${LSETS[@]}" --shard 0/2 --threads 1 2>"$W/lock1.err" &
p1=$!
for i in $(seq 1 300); do [ -f "$L/locks/shard-0-of-2.lock" ] && break; sleep 0.05; done
"$BIN" "$RECIPE" -n 8 -o "$L" "${LSETS[@]}" --shard 0/2 --threads 1 2>"$W/lock2.err"
rc2=$?
check "a second process on shard 0/2 refuses (exit $rc2)" test $rc2 -ne 0
check "  and names the owner's pid" grep -q "being made by process $p1 on host" "$W/lock2.err"
kill -9 $p1 2>/dev/null; wait $p1 2>/dev/null
check "the killed owner left its lock" test -f "$L/locks/shard-0-of-2.lock"
"$BIN" "$RECIPE" -n 8 -o "$L" "${LSETS[@]}" --shard 0/2 --threads 1 2>"$W/lock3.err"
check "a new run takes the dead process's lock over and finishes" grep -q "removed the stale lock" "$W/lock3.err"
check "  and releases it at its end" test ! -f "$L/locks/shard-0-of-2.lock"
"$BIN" finalize "$L" >"$W/fin_incomplete.out" 2>&1
rc=$?
check "finalize of a half-made set exits 5 (got $rc)" test $rc -eq 5
check "  and lists a missing sample" grep -q "missing: sample 000001" "$W/fin_incomplete.out"
check "  with the command that makes it (--shard 1/2 has never run: the fallback)" grep -q "no shard recorded a command" "$W/fin_incomplete.out"
check "  and writes no manifest.jsonl" test ! -f "$L/manifest.jsonl"
check "a sharded run writes its own manifest only" test -f "$L/manifest.shard-0-of-2.jsonl"

# ---- Slurm ----------------------------------------------------------------------------------
source "$SRC/tests/cluster/slurm_env.sh"
trap slurm_stop EXIT
slurm_start "$W/slurm"
rc=$?
[ $rc -eq 77 ] && exit 77
[ $rc -ne 0 ] && die "slurm_start: $rc"

D=$W/array
"$BIN" submit --help >/dev/null || die "submit --help"
"$BIN" finalize --help >/dev/null || die "finalize --help"
"$BIN" status --help >/dev/null || die "status --help"
t0=$(date +%s.%N)
"$BIN" submit "$RECIPE" -o "$D" --shards $SHARDS --cpus 1 -n $N "${SETS[@]}" >"$W/submit.out" 2>"$W/submit.err" ||
  die "submit: $(cat "$W/submit.err")"
cat "$W/submit.err"
AJ=$(awk '/^array_job/ {print $2}' "$W/submit.out")
FJ=$(awk '/^finalize_job/ {print $2}' "$W/submit.out")
[ -n "$AJ" ] && [ -n "$FJ" ] || die "no job ids in: $(cat "$W/submit.out")"
check "job.sh is an array of $SHARDS with --requeue" grep -q -- "--array=0-$((SHARDS - 1))" "$D/slurm/job.sh"

# kill task 1 mid-run: when its shard has a sample but not all, SIGKILL the process that holds
# the shard's lock (as a node failure would), then requeue the task
victim=""
for i in $(seq 1 1200); do
  nrec=$(ls "$D/records" 2>/dev/null | awk -F. '($1 + 0) % 4 == 1' | wc -l)
  if [ -f "$D/locks/shard-1-of-4.lock" ] && [ "$nrec" -ge 1 ] && [ "$nrec" -lt $((N / SHARDS)) ]; then
    victim=$(sed -n 's/^pid=//p' "$D/locks/shard-1-of-4.lock")
    [ -n "$victim" ] && kill -9 "$victim" 2>/dev/null && break
    victim=""
  fi
  sleep 0.05
done
[ -n "$victim" ] || die "task 1 was never caught mid-run"
echo "killed task ${AJ}_1 (pid $victim) with $nrec of $((N / SHARDS)) samples of its shard done"
for i in $(seq 1 300); do
  st=$(scontrol show job "${AJ}_1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1)
  [ "$st" != RUNNING ] && [ "$st" != COMPLETING ] && break
  sleep 0.1
done
echo "task ${AJ}_1 after the kill: $st"
check "the killed task did not complete" test "$st" != COMPLETED
"$BIN" status "$D" >"$W/status_killed.out" 2>&1
cat "$W/status_killed.out"
scontrol requeue "${AJ}_1" || die "scontrol requeue ${AJ}_1"
# Slurm holds a requeued job back (BeginTime ~2 min ahead); a test need not wait for that
scontrol update JobId="${AJ}_1" StartTime=now 2>/dev/null || true

# the finalize job runs after every task succeeded
for i in $(seq 1 1500); do
  fs=$(scontrol show job "$FJ" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1)
  case "$fs" in COMPLETED|FAILED|CANCELLED|TIMEOUT) break ;; esac
  sleep 0.1
done
t1=$(date +%s.%N)
echo "Slurm array of $SHARDS shards (1 CPU each) + finalize: $N samples in $(echo "$t1 - $t0" | bc) s (a task killed and requeued)"
check "the finalize job completed (state '$fs')" test "$fs" = COMPLETED
cat "$D"/slurm/logs/finalize_*.out 2>/dev/null
check "finalize found every sample" grep -q "all $N samples present" "$D"/slurm/logs/finalize_*.out
check "the killed task ran again (restart 1 in its log)" grep -q "restart 1" "$D/slurm/logs/${AJ}_1.out"
check "shard 1's status counts 2 runs" grep -q '"runs":2' "$D/status/shard-1-of-4.json"
"$BIN" status "$D" >"$W/status_done.out" 2>&1
cat "$W/status_done.out"
check "status: all done, no failures" grep -q "$N of $N samples done" "$W/status_done.out"

# ---- equal to one process, byte for byte ----------------------------------------------------
for d in images annotations masks records; do
  check "$d/ equals the one-process run" diff -r "$W/ref/$d" "$D/$d"
done
for f in manifest.jsonl splits/train.txt splits/val.txt splits/test.txt metadata.jsonl labels.json recipe.lock.toml; do
  check "$f equals the one-process run" cmp "$W/ref/$f" "$D/$f"
done
n_img=$(ls "$D/images" | wc -l)
check "$N images" test "$n_img" -eq $N
# splits: disjoint, covering 0..N-1
all=$(cat "$D"/splits/*.txt | sort)
check "splits cover the set" test "$(echo "$all" | wc -l)" -eq $N
check "splits are disjoint" test "$(echo "$all" | uniq -d | wc -l)" -eq 0
# by identity: sample i shows identity i % POOL; no identity in two splits
for sp in train val test; do
  awk -v p=$POOL '{print ($1 + 0) % p}' "$D/splits/$sp.txt" | sort -u > "$W/ids_$sp"
done
nonempty=0
for sp in train val test; do [ -s "$W/ids_$sp" ] && nonempty=$((nonempty + 1)); done
check "identities fall into $nonempty splits (at least 2)" test $nonempty -ge 2
check "no identity in two splits" test "$(cat "$W"/ids_* | sort | uniq -d | wc -l)" -eq 0
idvec() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['params']['head.identity'][:5])" "$1"; }
check "samples 0 and $POOL show one identity" test "$(idvec "$D/annotations/000000.json")" = "$(idvec "$D/annotations/$(printf %06d $POOL).json")"
check "samples 0 and 1 show two identities" test "$(idvec "$D/annotations/000000.json")" != "$(idvec "$D/annotations/000001.json")"
check "splits/ holds only train, val, test" test "$(ls "$D/splits" | tr '\n' ' ')" = "test.txt train.txt val.txt "

if [ $fails -ne 0 ]; then
  echo "$fails check(s) failed; logs in $D/slurm/logs and $W/slurm/log"
  exit 1
fi
echo "cluster.slurm_array: all checks passed"
