#!/usr/bin/env bash
# Runs the job scripts of docs/sweeps.md (scripts/slurm/shard.sh and merge.sh, the files
# themselves) under a real Slurm: a private one-node cluster whose munged, slurmctld and slurmd
# are started here, as child processes, on a slurm.conf and a munge key in a temporary folder,
# on ports of their own, talking over 127.0.0.1 only. The merged file must equal a one-machine
# run of the same grid in every column but the timing ones.
#
# Usage: tests/slurm/slurm_test.sh sweep|montecarlo ROBOPLACE [SOURCE_DIR]
#        tests/slurm/slurm_test.sh doc [SOURCE_DIR]
#   sweep       the 66-point sweep of the default scene as an array of 4 tasks, then the merge job
#               with --dependency=afterok; then an array of 2 tasks whose task 2 is cancelled
#               half-way (scancel): it keeps every row it finished, the afterok merge never
#               starts, a merge with afterany names the missing ids and fails, and the
#               re-submission of index 2 alone resumes the shard and lets the merge run.
#   montecarlo  the 200-sample Monte Carlo study (seed 1) as an array of 4 tasks, then the merge.
#   doc         docs/sweeps.md shows both job scripts as they are (no Slurm needed).
# Exit codes: 0 passed, 1 failed, 77 skipped (not root, Slurm or munge not installed, or the
# daemons would not start; ctest's SKIP_RETURN_CODE). ROBOPLACE_SLURM_REQUIRED=1 makes a skip
# fail. Every daemon and job started here is stopped and the folder removed on any exit.
set -uo pipefail

mode=${1:-}
if [[ $mode == doc ]]; then
  src=$(realpath "${2:-$(dirname "$0")/../..}")
  status=0
  for script in shard.sh merge.sh; do
    # The fenced block after the line that links the script "as tested".
    listing=$(awk -v link="](../scripts/slurm/$script), as tested:" '
      index($0, link) { found = 1; next }
      found == 1 && /^```/ { found = 2; next }
      found == 2 && /^```/ { exit }
      found == 2 { print }' "$src/docs/sweeps.md")
    if [[ -z $listing ]]; then
      echo "FAIL: docs/sweeps.md has no listing of scripts/slurm/$script after its link"
      status=1
    elif ! diff <(echo "$listing") "$src/scripts/slurm/$script"; then
      echo "FAIL: the listing of scripts/slurm/$script in docs/sweeps.md differs from the file" \
        "(diff above: doc <, file >)"
      status=1
    fi
  done
  ((status == 0)) && echo "PASS: docs/sweeps.md shows scripts/slurm/{shard,merge}.sh as they are"
  exit "$status"
fi
if [[ $mode != sweep && $mode != montecarlo ]] || (($# < 2)); then
  echo "usage: $0 sweep|montecarlo ROBOPLACE [SOURCE_DIR] | doc [SOURCE_DIR]" >&2
  exit 2
fi
roboplace=$(realpath "$2")
src=$(realpath "${3:-$(dirname "$0")/../..}")
scene=$src/data/scenes/phantom_dual_kr6.yaml
shard_sh=$src/scripts/slurm/shard.sh
merge_sh=$src/scripts/slurm/merge.sh
PATH=$PATH:/usr/sbin:/sbin
started=$SECONDS
# The whole test must end (and clean up) well before ctest's TIMEOUT would kill it.
deadline=$((SECONDS + ${ROBOPLACE_SLURM_TEST_BUDGET:-420}))

say() { echo "[slurm_test $mode $((SECONDS - started))s] $*"; }

tmp=""
munged_pid="" ctld_pid="" slurmd_pid="" ref_pid=""
conf=""
array="" merge="" stuck_merge="" partial_merge="" rerun=""  # job ids, set by submit

dump_logs() {
  [[ -n $tmp && -d $tmp ]] || return 0
  local f
  for f in "$tmp"/log/* "$tmp"/work/logs/*; do
    [[ -f $f ]] || continue
    echo "----- ${f#"$tmp"/} (last 25 lines)"
    tail -n 25 "$f"
  done
}

skip() {
  echo "SKIP: slurm_test $mode: $*"
  if [[ ${ROBOPLACE_SLURM_REQUIRED:-0} == 1 ]]; then
    echo "FAIL: ROBOPLACE_SLURM_REQUIRED=1: a skip is a failure"
    dump_logs
    exit 1
  fi
  exit 77
}

fail() {
  echo "FAIL: slurm_test $mode: $*"
  dump_logs
  exit 1
}

# Client commands of the private cluster (the variable is not exported: the processes that carry
# it are exactly this cluster's daemons, job steps and the jobs' processes, see cleanup).
sl() { SLURM_CONF=$conf "$@"; }

alive() { [[ -n $1 ]] && kill -0 "$1" 2>/dev/null; }

stop_pid() {  # PID: SIGTERM, up to 10 s, then SIGKILL
  local pid=$1 i
  alive "$pid" || return 0
  kill -TERM "$pid" 2>/dev/null
  for ((i = 0; i < 100; ++i)); do
    alive "$pid" || break
    sleep 0.1
  done
  alive "$pid" && kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  return 0
}

cleanup() {
  local rc=$? i pid
  trap - EXIT INT TERM
  set +e
  if alive "$ref_pid"; then kill -TERM "$ref_pid"; fi
  [[ -n $ref_pid ]] && wait "$ref_pid" 2>/dev/null
  if alive "$ctld_pid"; then
    sl scancel --quiet --user="$(id -un)" 2>/dev/null
    for ((i = 0; i < 150; ++i)); do
      [[ -z $(sl squeue -h -o %i 2>/dev/null) ]] && break
      sleep 0.1
    done
  fi
  stop_pid "$slurmd_pid"
  stop_pid "$ctld_pid"
  # Whatever is left of this cluster (a job step whose slurmd is gone): the processes whose
  # environment names this cluster's slurm.conf.
  if [[ -n $conf ]]; then
    grep -lsxzF "SLURM_CONF=$conf" /proc/[0-9]*/environ | cut -d/ -f3 | while read -r pid; do
      [[ $pid == "$$" ]] && continue
      echo "cleanup: killing leftover process $pid:" \
        "$(tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null)"
      kill -KILL "$pid" 2>/dev/null
    done
  fi
  stop_pid "$munged_pid"
  [[ -n $tmp ]] && rm -rf "$tmp"
  say "done, exit $rc"
  exit "$rc"
}
trap cleanup EXIT
trap 'fail "interrupted by a signal"' INT TERM

# ---- what is needed --------------------------------------------------------------------------

[[ -x $roboplace ]] || fail "no roboplace executable at '$2'"
[[ -f $shard_sh && -f $merge_sh ]] || fail "no $shard_sh or $merge_sh"
if [[ $(id -u) -ne 0 ]]; then
  skip "needs root: munged, slurmctld and slurmd are started here as root and slurmd runs the" \
    "jobs (run as root, as CI does)"
fi
for cmd in munged munge slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  command -v "$cmd" >/dev/null ||
    skip "'$cmd' is not installed (scripts/install-deps.sh installs slurm-wlm and munge)"
done
host=$(hostname -s)
[[ -n $host ]] || skip "hostname -s is empty"

tmp=$(mktemp -d "${TMPDIR:-/tmp}/roboplace-slurm.XXXXXX") || fail "mktemp -d failed"
chmod 755 "$tmp"
mkdir -p "$tmp"/{munge,state,spool,run,log,work/logs,ref}
conf=$tmp/slurm.conf

# ---- the cluster -----------------------------------------------------------------------------

free_port() {  # a port nobody listens on at 127.0.0.1, other than $1
  local p i
  for ((i = 0; i < 200; ++i)); do
    p=$((20000 + RANDOM % 40000))
    [[ $p == "${1:-}" ]] && continue
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return 0
    fi
  done
  return 1
}

start_munged() {
  head -c 1024 /dev/urandom >"$tmp/munge/munge.key"
  chmod 600 "$tmp/munge/munge.key"
  munged --force --foreground --num-threads=2 --key-file="$tmp/munge/munge.key" \
    --socket="$tmp/munge/munge.socket" --pid-file="$tmp/munge/munged.pid" \
    --seed-file="$tmp/munge/munged.seed" --log-file="$tmp/log/munged.log" \
    >"$tmp/log/munged.out" 2>&1 &
  munged_pid=$!
  local i
  for ((i = 0; i < 100; ++i)); do
    if munge -n -S "$tmp/munge/munge.socket" 2>/dev/null |
      unmunge -S "$tmp/munge/munge.socket" >/dev/null 2>&1; then
      return 0
    fi
    alive "$munged_pid" || break
    sleep 0.1
  done
  return 1
}

write_conf() {  # CTLD_PORT SLURMD_PORT
  : >"$tmp/plugstack.conf"
  cat >"$conf" <<EOF
# A private one-node cluster for tests/slurm/slurm_test.sh.
ClusterName=roboplace-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$1
SlurmdPort=$2
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
PlugStackConfig=$tmp/plugstack.conf
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
KillWait=10
MinJobAge=3600
NodeName=$host NodeAddr=127.0.0.1 NodeHostname=$host CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

start_slurm() {  # returns 0 when the node is idle
  local ctld_port slurmd_port i state
  ctld_port=$(free_port) && slurmd_port=$(free_port "$ctld_port") || return 1
  write_conf "$ctld_port" "$slurmd_port"
  SLURM_CONF=$conf slurmctld -D -f "$conf" >>"$tmp/log/slurmctld.out" 2>&1 &
  ctld_pid=$!
  SLURM_CONF=$conf slurmd -D -f "$conf" -N "$host" >>"$tmp/log/slurmd.out" 2>&1 &
  slurmd_pid=$!
  for ((i = 0; i < 300; ++i)); do
    if ! alive "$ctld_pid" || ! alive "$slurmd_pid"; then break; fi
    state=$(sl sinfo -h -n "$host" -o %T 2>/dev/null)
    [[ $state == idle ]] && return 0
    sleep 0.1
  done
  return 1
}

start_munged || skip "munged would not start: $(tail -n 3 "$tmp/log/munged.out" 2>/dev/null)"
started_slurm=0
for attempt in 1 2 3; do
  if start_slurm; then
    started_slurm=1
    break
  fi
  say "slurm did not come up (attempt $attempt): $(tail -n 2 "$tmp/log/slurmctld.out" \
    "$tmp/log/slurmd.out" 2>/dev/null | tr '\n' ' ')"
  stop_pid "$slurmd_pid"
  stop_pid "$ctld_pid"
  slurmd_pid="" ctld_pid=""
  rm -rf "$tmp/state"/* "$tmp/spool"/*
done
if ((started_slurm == 0)); then
  dump_logs
  skip "slurmctld and slurmd would not start on $conf (logs above)"
fi
say "slurm $(sl sinfo -V | cut -d' ' -f2) up: node $host, 2 CPUs, controller on 127.0.0.1 port" \
  "$(sed -n 's/^SlurmctldPort=//p' "$conf")"

# ---- helpers for jobs ------------------------------------------------------------------------

cd "$tmp/work" || fail "cd $tmp/work"
export ROBOPLACE=$roboplace  # read by shard.sh and merge.sh; sbatch passes the environment on

submit() {  # VAR ARGS...: sbatch ARGS..., the job id into VAR
  local var=$1 id
  shift
  id=$(sl sbatch --parsable "$@" 2>&1) || fail "sbatch $* failed: $id"
  [[ ${id%%;*} =~ ^[0-9]+$ ]] || fail "sbatch $*: no job id in '$id'"
  printf -v "$var" %s "${id%%;*}"
}

job_field() {  # JOB FIELD: the field of every task of JOB, one a line ("4=COMPLETED" for arrays)
  sl scontrol show job -o "$1" 2>/dev/null | awk -v f="$2" '{
    task = ""; value = "";
    for (i = 1; i <= NF; ++i) {
      if ($i ~ /^ArrayTaskId=/) task = substr($i, 13) "=";
      if (index($i, f "=") == 1) value = substr($i, length(f) + 2);
    }
    print task value }' | sort -n
}

busy() {  # JOB STRICT: is a task of JOB pending or running? With STRICT=0, a task pending on a
  # dependency that can never be satisfied counts as ended.
  local text
  text=$(sl scontrol show job -o "$1" 2>&1) || fail "scontrol show job $1: $text"
  awk -v strict="$2" '{
    s = ""; r = ""
    for (i = 1; i <= NF; ++i) {
      if ($i ~ /^JobState=/) s = substr($i, 10)
      if ($i ~ /^Reason=/) r = substr($i, 8)
    }
    live = "^(PENDING|RUNNING|CONFIGURING|COMPLETING|SUSPENDED|" \
           "REQUEUED|RESIZING|SIGNALING|STAGE_OUT)$"
    if (s ~ live &&
        !(s == "PENDING" && r == "DependencyNeverSatisfied" && !strict)) found = 1
  } END { exit !found }' <<<"$text"
}

wait_jobs() {  # JOB... : until no task of them is pending or running, at most until the deadline
  local job
  for job in "$@"; do
    while busy "$job" 1; do
      ((SECONDS < deadline)) ||
        fail "timed out waiting for job $job: $(job_field "$job" JobState | tr '\n' ' ')"
      sleep 0.25
    done
  done
}

expect_state() {  # JOB STATE: every task of JOB ended in STATE
  local states
  states=$(job_field "$1" JobState)
  [[ -n $states ]] || fail "job $1: no state"
  if grep -qv "\(^\|=\)$2\$" <<<"$states"; then
    fail "job $1: expected every task $2, got $(echo "$states" | tr '\n' ' ')"
  fi
}

run_times() {  # JOB: "task=run time" of every task
  job_field "$1" RunTime | tr '\n' ' '
}

rows_of() { tail -n +2 "$1" | grep -c .; }

strip_timing() {  # CSV without the columns whose name ends in "seconds"
  if grep -q '"' "$1"; then fail "$1 has a quoted field: this comparison cannot split it"; fi
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) drop[i] = ($i ~ /seconds$/) }
           { out = ""; sep = ""
             for (i = 1; i <= NF; ++i) if (!drop[i]) { out = out sep $i; sep = "," }
             print out }' "$1"
}

compare_with_reference() {  # MERGED REFERENCE EXPECT
  local merged=$1 reference=$2 expect=$3
  [[ -f $merged ]] || fail "no merged file $merged"
  [[ $(head -n 1 "$merged") == "$(head -n 1 "$reference")" ]] ||
    fail "$merged and $reference have different columns"
  awk -F, -v n="$expect" 'NR > 1 && $1 != NR - 2 { bad = 1 } END { exit bad || NR - 1 != n }' \
    "$merged" || fail "$merged does not hold ids 0..$((expect - 1)) in order"
  local difference
  difference=$(diff <(strip_timing "$reference") <(strip_timing "$merged") | head -n 10)
  [[ -z $difference ]] || fail "$merged differs from the one-machine $reference:"$'\n'"$difference"
  "$roboplace" merge "$merged" --compare "$reference" >/dev/null 2>"$tmp/log/compare.err" ||
    fail "roboplace merge --compare: $(cat "$tmp/log/compare.err")"
  say "$merged equals the one-machine run but for the timing columns ($expect rows)"
}

# The reference: the same grid on this machine alone, run while the cluster works.
start_reference() {  # FILE COMMAND...
  local file=$1
  shift
  ref_start=$(date +%s)
  ref_file=$file
  "$roboplace" "$@" --jobs 2 -o "$file" >"$tmp/log/reference.out" 2>&1 &
  ref_pid=$!
}

wait_reference() {
  local rc=0
  wait "$ref_pid" || rc=$?
  ref_pid=""
  ((rc == 0)) || fail "the one-machine run failed (exit $rc): $(tail -n 3 "$tmp/log/reference.out")"
  say "the one-machine run took $(($(stat -c %Y "$ref_file") - ref_start)) s"
}

# ---- the documented flow: array of 4, merge afterok ------------------------------------------

if [[ $mode == sweep ]]; then
  command=(sweep "$scene")
  expect=66
  out=out/sweep
  merged=sweep.csv
  merge_options=(--report sweep.html --metric min_clearance)
else
  command=(study montecarlo "$scene" --samples 200 --seed 1)
  expect=200
  out=out/mc
  merged=mc.csv
  merge_options=(--report mc.html)
fi
reference=$tmp/ref/$mode.csv
start_reference "$reference" "${command[@]}"

submit array --array=1-4 --cpus-per-task=1 "$shard_sh" 4 "$out" "${command[@]}"
submit merge --dependency=afterok:"$array" "$merge_sh" 4 "$out" "$expect" "$merged" \
  "${merge_options[@]}"
say "submitted array job $array (4 tasks, 1 CPU each) and merge job $merge (afterok:$array)"
wait_jobs "$array" "$merge"
expect_state "$array" COMPLETED
expect_state "$merge" COMPLETED
say "array $array done, task run times: $(run_times "$array")"
grep -q "merged $expect row(s) from 4 file(s)" logs/roboplace-merge-"$merge".log ||
  fail "merge log: $(cat logs/roboplace-merge-"$merge".log)"
[[ -s ${merge_options[1]} ]] || fail "merge wrote no ${merge_options[1]}"
wait_reference
compare_with_reference "$merged" "$reference" "$expect"

if [[ $mode == montecarlo ]]; then
  echo "PASS: slurm_test montecarlo in $((SECONDS - started)) s"
  exit 0
fi

# ---- a task cancelled half-way, the merge naming the missing ids, the re-run of one index ---

out=out2/sweep
submit array --array=1-2 --cpus-per-task=1 "$shard_sh" 2 "$out" "${command[@]}"
submit stuck_merge --dependency=afterok:"$array" "$merge_sh" 2 "$out" 66 sweep2.csv
say "submitted array job $array (2 tasks of 33 points) and merge job $stuck_merge (afterok)"
# Half-way: 1.2 s after task 2 first wrote its file (it rewrites it every 2 s), scancel it; the
# points it finished in that 1.2 s are in no file yet.
until [[ -f $out-2.csv ]]; do
  ((SECONDS < deadline)) || fail "task ${array}_2 wrote no $out-2.csv"
  sleep 0.05
done
sleep 1.2
written=$(rows_of "$out-2.csv")
sl scancel "${array}_2" || fail "scancel ${array}_2 failed"
say "cancelled task ${array}_2; its file had $written row(s)"
wait_jobs "$array"
[[ $(job_field "$array" JobState | tr '\n' ' ') == "1=COMPLETED 2=CANCELLED " ]] ||
  fail "after scancel, tasks of $array: $(job_field "$array" JobState | tr '\n' ' ')" \
    "(expected 1=COMPLETED 2=CANCELLED: did task 2 finish before the scancel?)"
log=logs/roboplace-${array}_2.log
done_rows=$(sed -n 's/^interrupted: \([0-9]*\) of 33 points of this share done.*/\1/p' "$log")
[[ -n $done_rows ]] ||
  fail "task ${array}_2 did not report 'interrupted: K of 33 points' (SIGTERM not handled?)"
kept=$(rows_of "$out-2.csv")
((kept == done_rows)) ||
  fail "task ${array}_2 finished $done_rows points but $out-2.csv keeps $kept rows"
((kept > 0 && kept < 33)) || fail "task ${array}_2 kept $kept of 33 rows: not half-way"
((kept > written)) ||
  fail "task ${array}_2 kept $kept rows, no more than the $written of its last periodic write"
# The kept rows are the one-machine rows.
difference=$(awk -F, 'NR == FNR { ref[$1] = $0; next }
                      FNR > 1 && ref[$1] != $0 { print "id " $1 }' \
  <(strip_timing "$reference") <(strip_timing "$out-2.csv") | head -n 5)
[[ -z $difference ]] || fail "rows kept by the cancelled task differ from the reference:" \
  "$difference"
say "the cancelled task kept all $kept rows it finished (of 33; $((kept - written)) written at" \
  "the SIGTERM)"

# The afterok merge cannot start; a merge with afterany names the ids that are missing.
# (The scheduler sets the reason on its next pass.)
until [[ $(job_field "$stuck_merge" Reason) == DependencyNeverSatisfied ]]; do
  [[ $(job_field "$stuck_merge" JobState) == PENDING ]] ||
    fail "merge $stuck_merge ran although task ${array}_2 was cancelled"
  ((SECONDS < deadline)) || fail "merge $stuck_merge: reason $(job_field "$stuck_merge" Reason)," \
    "expected DependencyNeverSatisfied"
  sleep 0.25
done
submit partial_merge --dependency=afterany:"$array" "$merge_sh" 2 "$out" 66 partial.csv
wait_jobs "$partial_merge"
expect_state "$partial_merge" FAILED
[[ $(job_field "$partial_merge" ExitCode) == 1:0 ]] ||
  fail "merge $partial_merge: exit code $(job_field "$partial_merge" ExitCode), expected 1:0"
missing=$(comm -23 <(seq 1 2 65 | sort) <(tail -n +2 "$out-2.csv" | cut -d, -f1 | sort) | sort -n)
count=$(grep -c . <<<"$missing")
listed=$(head -n 20 <<<"$missing" | tr '\n' ' ' | sed 's/ $//')
((count > 20)) && listed+=" ..."
log=logs/roboplace-merge-$partial_merge.log
grep -qF "merged $((33 + kept)) row(s) from 2 file(s); $count id(s) missing: $listed" "$log" ||
  fail "merge log does not name the $count missing ids '$listed': $(cat "$log")"
grep -qF "incomplete shard(s): 2" "$log" || fail "merge.sh did not name shard 2: $(cat "$log")"
say "merge $partial_merge failed naming the $count missing ids and shard 2:"
sed 's/^/    /' "$log"

# Re-submit the indices that did not complete (found as docs/sweeps.md says), then point the
# stuck merge at the re-run.
failed=$(sl scontrol show job -o "$array" | grep -v JobState=COMPLETED |
  grep -o 'ArrayTaskId=[0-9]*' | cut -d= -f2 | paste -sd,)
[[ $failed == 2 ]] || fail "the failed indices of $array are '$failed', expected 2"
submit rerun --array="$failed" --cpus-per-task=1 "$shard_sh" 2 "$out" "${command[@]}"
sl scontrol update JobId="$stuck_merge" Dependency=afterok:"$rerun" ||
  fail "scontrol update JobId=$stuck_merge Dependency=afterok:$rerun failed"
say "re-submitted index 2 as job $rerun; merge $stuck_merge now afterok:$rerun"
wait_jobs "$rerun" "$stuck_merge"
expect_state "$rerun" COMPLETED
expect_state "$stuck_merge" COMPLETED
log=logs/roboplace-${rerun}_2.log
grep -qF "resuming $out-2.csv: $kept row(s) already there, $((33 - kept)) of this share to run" \
  "$log" || fail "re-run did not resume: $(cat "$log")"
say "re-run $rerun resumed with $kept rows and ran $((33 - kept)), run time $(run_times "$rerun"):"
sed 's/^/    /' "$log"
compare_with_reference sweep2.csv "$reference" 66
echo "PASS: slurm_test sweep in $((SECONDS - started)) s"
