#!/usr/bin/env bash
# End to end on a real Slurm: a one-node cluster on loopback (tools/farm/local-slurm.sh),
# a 12-frame job in chunks of 3 with `hamilton farm slurm --submit` into a folder whose
# name holds a space and both quotes, one running array
# task cancelled, the same command run again (it must submit only the chunk with
# missing frames), then every frame checked pixel-identical to a local batch render,
# the summary job's report read, and exactly the daemons this test started stopped.
#
#   bash tests/farm/slurm_cluster_test.sh HAMILTON_BIN SOURCE_DIR BUILD_DIR
# Exit 77 (skipped) only when a peer is missing: Slurm or munge is not installed, or
# root is unavailable to run slurmd. A missing idiff (tools/setup.sh installs it) or a
# hamilton that lacks what the job scripts call is a failure.
set -euo pipefail

hamilton=$(realpath "$1")
source_dir=$(realpath "$2")

for program in slurmctld slurmd munged sbatch squeue scancel; do
    if ! command -v "$program" >/dev/null; then
        echo "skipped: $program is not installed (tools/setup.sh installs slurmctld slurmd slurm-client munge)"
        exit 77
    fi
done
if ! command -v idiff >/dev/null; then
    echo "FAIL: idiff is not installed (tools/setup.sh installs openimageio-tools)"
    exit 1
fi
if [[ $(id -u) -ne 0 ]]; then
    # slurmd must run as root to start jobs; use passwordless sudo where there is one.
    if sudo -n true 2>/dev/null; then exec sudo -n bash "$0" "$@"; fi
    echo "skipped: needs root (or passwordless sudo) to run slurmd"
    exit 77
fi
# The array job's scripts call `hamilton render --resume`.
if ! "$hamilton" render --help 2>&1 | grep -q -- '--resume'; then
    echo "FAIL: hamilton render --help lists no --resume, which the job scripts call"
    exit 1
fi

cluster=$source_dir/tools/farm/local-slurm.sh
tmp=$(mktemp -d /tmp/hamilton-slurm-test.XXXXXX)
chmod 0755 "$tmp"
# The farm's folder holds a space and both quotes (issue 28): sbatch's #SBATCH parser
# and bash must both read the log and output paths back whole.
farm_dir="$tmp/farm out/it's \"q\""
started=0
cleanup() {
    local rc=$?
    if ((started)); then
        if ((rc != 0)); then
            echo "--- cluster logs (test failed) ---"
            tail -n 20 "$tmp"/slurm/log/slurmctld.log "$tmp"/slurm/log/slurmd.log 2>/dev/null || true
            for log in "$farm_dir"/logs/*.log; do
                [[ -f $log ]] && { echo "--- $log"; tail -n 20 "$log"; }
            done
        fi
        local pids
        pids=$(cat "$tmp"/slurm/pids/{munged,slurmctld,slurmd}.pid 2>/dev/null || true)
        "$cluster" stop "$tmp/slurm" || rc=1
        for pid in $pids; do
            if [[ -e /proc/$pid ]]; then echo "FAIL: daemon $pid still runs after stop"; rc=1; fi
        done
    fi
    rm -rf "$tmp"
    exit "$rc"
}
trap cleanup EXIT

fail() { echo "FAIL: $*"; exit 1; }

# Waits (polling, with a deadline) until "$@" succeeds.
wait_until() {
    local seconds=$1 what=$2
    shift 2
    local deadline=$((SECONDS + seconds))
    until "$@"; do
        ((SECONDS < deadline)) || fail "timed out after ${seconds}s waiting for $what"
        sleep 0.2
    done
}

scene=$source_dir/scenes/slice-sweep.toml
settings=(--set render.width=64 --set render.height=48)
request=(farm slurm "$scene" --frames 1-12 --output "$farm_dir/f.####.exr" "${settings[@]}")
farm=("${request[@]}" --chunk 3)

echo "== local reference render"
"$hamilton" render "$scene" --frames 1-12 --output "$tmp/local/f.####.exr" "${settings[@]}" --threads 2

echo "== cluster"
started=1
conf_line=$("$cluster" start "$tmp/slurm")
eval "$conf_line"
export SLURM_CONF
sinfo

echo "== requests that cannot run are refused before submitting"
cpus=$(sinfo -h -N -o %c | sort -n | tail -n 1)
expect_refusal() {
    local expected=$1
    shift
    local out rc=0
    out=$("$hamilton" "${request[@]}" "$@" --submit 2>&1) || rc=$?
    ((rc != 0)) || fail "accepted: $*"
    [[ $out == *"hamilton: $expected"* ]] || fail "for $*: expected 'hamilton: $expected', got: $out"
}
expect_refusal "--cpus-per-task $((cpus + 1)) exceeds every node of partition 'debug' (at most $cpus CPUs): \
Slurm would leave the job pending forever" --chunk 3 --cpus-per-task $((cpus + 1))
expect_refusal "unknown Slurm partition 'gpu' (partitions: debug)" --chunk 3 --partition gpu
expect_refusal "--chunk must be at least 1 (got 0)" --chunk 0
[[ -z $(squeue -h -t all) ]] || fail "a refused request reached the queue"

echo "== submit"
first=$("$hamilton" "${farm[@]}" --submit)
echo "$first"
job=$(sed -n 's/^array_job: //p' <<<"$first")
summary1=$(sed -n 's/^summary_job: //p' <<<"$first")
[[ $(sed -n 's/^array_tasks: //p' <<<"$first") == 0-3 ]] || fail "first submission is not tasks 0-3"
jobname=$(squeue -h -j "$job" -o %j | head -n 1)

running_task() { squeue -h -r -j "$job" -t running -o %K | head -n 1; }
has_running_task() { [[ -n $(running_task) ]]; }
wait_until 60 "a running array task" has_running_task
cancelled=$(running_task)
scancel "${job}_${cancelled}"
echo "cancelled task $cancelled"
task_state() { scontrol -o show job "${job}_${cancelled}" | sed -n 's/.*JobState=\([A-Z]*\).*/\1/p'; }
task_ended() { [[ $(task_state) =~ ^(CANCELLED|COMPLETED|FAILED)$ ]]; }
wait_until 30 "task $cancelled to end" task_ended
echo "task $cancelled: $(task_state)"

# What is missing now decides what the re-run must submit: the cancelled chunk if any
# of its frames is missing (the other chunks are done, or still queued or running).
status_rc=0
status=$("$hamilton" farm status "$scene" --frames 1-12 --output "$farm_dir/f.####.exr" "${settings[@]}") ||
    status_rc=$?
echo "$status"
chunk_frames=$(seq $((cancelled * 3 + 1)) $((cancelled * 3 + 3)))
chunk_done=1
for f in $chunk_frames; do
    [[ -f $(printf "%s/farm/f.%04d.exr" "$tmp" "$f") ]] || chunk_done=0
done

# A chunk that finished before the cancel reached it leaves nothing to resubmit, and
# the re-run's case (submit only that chunk) untried: a failure of the test's set-up,
# not a pass. Each frame builds a volume 512 voxels across (slice-sweep.toml), far
# more work than fits in the one poll (0.2 s) between the task's start and the cancel.
((!chunk_done)) ||
    fail "task $cancelled ($(task_state)) wrote all its frames before the cancel reached it: nothing to resubmit, the re-run untested"
((status_rc == 1)) || fail "farm status exited $status_rc with frames missing"
[[ $(task_state) == CANCELLED ]] || fail "task $cancelled is $(task_state), not CANCELLED"

echo "== re-run the same command"
second=$("$hamilton" "${farm[@]}" --submit)
echo "$second"
[[ $(sed -n 's/^array_tasks: //p' <<<"$second") == "$cancelled" ]] ||
    fail "re-run should submit only task $cancelled"

queue_empty() { [[ -z $(squeue -h -n "$jobname,$jobname-summary" -o %i) ]]; }
wait_until 150 "every job to finish" queue_empty

echo "== results"
"$hamilton" farm status "$scene" --frames 1-12 --output "$farm_dir/f.####.exr" "${settings[@]}" ||
    fail "farm status says the sequence is not complete"
for f in $(seq 1 12); do
    name=$(printf "f.%04d.exr" "$f")
    [[ -f $farm_dir/$name ]] || fail "frame $f missing"
    idiff -q -fail 0 -warn 0 "$tmp/local/$name" "$farm_dir/$name" >/dev/null ||
        fail "frame $f differs from the local render: $(idiff -fail 0 "$tmp/local/$name" "$farm_dir/$name" 2>&1 | tail -n 3)"
done
echo "12 frames pixel-identical to the local render"
for ((i = 0; i < 4; ++i)); do
    [[ -s $farm_dir/logs/${job}_$i.log ]] || fail "no log for task $i"
done
summary_file=$farm_dir/logs/$jobname.summary.txt
[[ -f $summary_file ]] || fail "the summary job wrote no $summary_file"
cat "$summary_file"
grep -qx 'complete: yes' "$summary_file" || fail "summary does not say complete"
grep -qx 'done: 12 (1-12)' "$summary_file" || fail "summary does not count 12 frames done"
grep -q '^time_per_frame: median ' "$summary_file" || fail "summary has no time per frame"
# The first summary depended on the array with the cancelled task (afterok and
# --kill-on-invalid-dep=yes): Slurm cancelled it instead of leaving it pending.
state=$(scontrol -o show job "$summary1" | sed -n 's/.*JobState=\([A-Z]*\).*/\1/p')
[[ $state == CANCELLED ]] || fail "first summary job is $state, not CANCELLED"

echo "== a third run finds nothing to do"
third=$("$hamilton" "${farm[@]}" --submit)
[[ -z $third ]] || fail "third run submitted: $third"
echo "PASS"
