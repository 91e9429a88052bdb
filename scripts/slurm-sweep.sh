#!/usr/bin/env bash
# scripts/slurm-sweep.sh SCENARIO SEEDS SHARDS OUT_DIR [--set KEY=VALUE]...
#
# A `cordon sweep` over a Slurm cluster (docs/cluster.md): a job array of SHARDS tasks,
# task I flying `cordon sweep SCENARIO --seeds SEEDS --shard I/SHARDS` into
# OUT_DIR/shard-I/, then a merge job, started only once every task has succeeded
# (afterok), writing OUT_DIR/merged/ {seeds.csv, aggregate.json, table.md}: the same
# bytes as one unsharded `cordon sweep SCENARIO --seeds SEEDS` on one machine.
#
#   scripts/slurm-sweep.sh scenarios/paper.toml 1..50 10 /shared/sweeps/paper \
#       --set run.stop_on_detection=false
#
# Run it on a login node: it submits itself twice (sbatch) and prints the job ids.
# OUT_DIR, SCENARIO and the cordon binary ($CORDON, default: `cordon` on PATH, else
# target/release/cordon beside this script) must be on a file system every node sees.
# Edit the #SBATCH lines below for your site (partition, account, time); the merge job
# overrides them with one core and ten minutes.
#
# A failed task (say 7) can be run again alone, then the merge by hand:
#   sbatch --array=7 scripts/slurm-sweep.sh task CORDON SCENARIO SEEDS SHARDS OUT_DIR [--set KEY=VALUE]...
#   cordon sweep merge OUT_DIR/shard-{1..SHARDS} --out OUT_DIR/merged
#
#SBATCH --job-name=cordon-sweep
#SBATCH --cpus-per-task=8
#SBATCH --mem-per-cpu=1G
#SBATCH --time=02:00:00
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail

usage="usage: scripts/slurm-sweep.sh SCENARIO SEEDS SHARDS OUT_DIR [--set KEY=VALUE]..."

# Inside a job, the first argument says which part this is ("task" of the array, or
# "merge"), then the cordon binary and the sweep; on the login node there is none.
case "${1:-}" in
  task)
    shift
    cordon=$1 scenario=$2 seeds=$3 shards=$4 out=$5
    shift 5
    # SHARDS is passed, not read from SLURM_ARRAY_TASK_COUNT: a task run again alone
    # (--array=7) is an array of one, and still shard 7 of SHARDS.
    i=${SLURM_ARRAY_TASK_ID:?not in a Slurm array task}
    exec "$cordon" sweep "$scenario" --seeds "$seeds" --shard "$i/$shards" \
      --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$out/shard-$i" "$@"
    ;;
  merge)
    shift
    cordon=$1 shards=$2 out=$3
    dirs=()
    for i in $(seq 1 "$shards"); do dirs+=("$out/shard-$i"); done
    # The table goes to stdout; it is written only when the merge succeeded (a refused
    # merge, exit 2, says which shard directory is wrong).
    table=$("$cordon" sweep merge "${dirs[@]}" --out "$out/merged")
    printf '%s\n' "$table" >"$out/merged/table.md"
    printf '%s\n' "$table"
    exit 0
    ;;
esac

# On the login node: check the arguments, then submit the array and the merge.
[ $# -ge 4 ] || { echo "$usage" >&2; exit 2; }
scenario=$(realpath "$1") seeds=$2 shards=$3 out=$4
shift 4
[[ $shards =~ ^[1-9][0-9]*$ ]] || { echo "error: SHARDS $shards: expected a whole number >= 1" >&2; exit 2; }
here=$(cd "$(dirname "$0")/.." && pwd)
cordon=${CORDON:-$(command -v cordon || echo "$here/target/release/cordon")}
cordon=$(realpath "$cordon")
[ -x "$cordon" ] || { echo "error: $cordon is missing: cargo build --release -p cordon" >&2; exit 2; }
# Bad input is refused here, exit 2, before anything is queued: the scenario and the
# --set options by `cordon check` (it flies nothing), SEEDS and SHARDS below.
"$cordon" check "$scenario" "$@" >/dev/null
[[ $seeds =~ ^([0-9]+)(\.\.([0-9]+))?$ ]] || { echo "error: SEEDS $seeds: expected A..B" >&2; exit 2; }
count=$((10#${BASH_REMATCH[3]:-${BASH_REMATCH[1]}} - 10#${BASH_REMATCH[1]} + 1))
((count >= 1 && shards <= count)) || { echo "error: SHARDS $shards: allowed 1 to $count (the seeds)" >&2; exit 2; }
mkdir -p "$out"
out=$(realpath "$out")

self=$(realpath "$0")
array=$(sbatch --parsable --array="1-$shards" "$self" task "$cordon" "$scenario" "$seeds" "$shards" "$out" "$@")
array=${array%%;*} # --parsable prints JOBID or JOBID;CLUSTER
merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=cordon-merge \
  --cpus-per-task=1 --time=00:10:00 --output="$out/merge-%j.out" "$self" merge "$cordon" "$shards" "$out")
echo "submitted: array $array ($shards shards of seeds $seeds), merge ${merge%%;*} after it; results in $out/merged/"
