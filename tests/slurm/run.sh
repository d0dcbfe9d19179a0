#!/usr/bin/env bash
# The campaign on a one-node Slurm cluster: plans a small campaign twice, runs one copy
# unsharded, submits the other as the job array and dependent merge that
# `centrode campaign slurm` writes, waits for both, and checks that the two merges are the
# same bytes (all but timing.md, the wall times) and so are the results.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo="$PWD"
bin="$repo/target/release/centrode"
[ -x "$bin" ] || cargo build --release --locked

bash tests/slurm/cluster.sh start
trap 'bash tests/slurm/cluster.sh stop' EXIT

work="$repo/target/slurm-campaign"
rm -rf "$work"
mkdir -p "$work"
cat > "$work/campaign.toml" <<CAMPAIGN
problems = ["$repo/problems/path_case*.toml"]
optimizers = ["lm", "de"]
seeds = { from = 1, to = 3 }
budgets = [300, 1000]
threads = 1

[slurm]
shards = 3
limit = 2
time = "00:10:00"
memory = "1G"
CAMPAIGN

"$bin" campaign plan "$work/campaign.toml" --out "$work/whole"
"$bin" campaign plan "$work/campaign.toml" --out "$work/array" >/dev/null
"$bin" campaign run "$work/whole" --quiet
"$bin" campaign merge "$work/whole"

"$bin" campaign slurm "$work/array"
submitted="$(bash "$work/array/submit.sh")"
echo "$submitted"
array_job="$(sed -n 's/.*array job \([0-9]*\).*/\1/p' <<<"$submitted")"
merge_job="$(sed -n 's/.*merge job \([0-9]*\).*/\1/p' <<<"$submitted")"
[ -n "$array_job" ] && [ -n "$merge_job" ]

for _ in $(seq 1 600); do
    if [ -z "$(squeue -h -j "$array_job,$merge_job" 2>/dev/null)" ]; then break; fi
    sleep 1
done
if [ -n "$(squeue -h -j "$array_job,$merge_job" 2>/dev/null)" ]; then
    echo "slurm: the jobs did not finish in 10 minutes" >&2
    squeue >&2
    exit 1
fi
state="$(scontrol show job "$merge_job" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')"
echo "slurm: merge job $merge_job $state"
cat "$work/array/logs/"merge-*.out
if [ "$state" != "COMPLETED" ]; then
    echo "slurm: the merge job did not complete; the shards' logs:" >&2
    tail -n 5 "$work/array/logs/"shard-*.out >&2 || true
    exit 1
fi
shards="$(ls "$work/array/logs/"shard-*.out | wc -l)"
echo "slurm: $shards array tasks ran"
[ "$shards" = 3 ]

diff -r "$work/whole/results" "$work/array/results"
diff -r -x timing.md -x manifest.json -x .lock "$work/whole/merged" "$work/array/merged"
echo "slurm: the array's merge is the unsharded one, byte for byte ($(ls "$work/array/results" | wc -l) results)"
