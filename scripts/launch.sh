#!/usr/bin/env bash
# scripts/launch.sh SCENARIO [SEED]
#
# Starts every process of one multi-process run by hand, each with `&`, as a user
# would from a shell: 1 world, 1 coordinator, one agent per vehicle. Leaves the same
# run directory as `cordon run SCENARIO` (runs/<name>-s<seed>/, or $CORDON_OUT).
# Binaries come from $CORDON_BIN (default: target/release beside this script).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${CORDON_BIN:-$here/target/release}
scenario=${1:?usage: scripts/launch.sh SCENARIO [SEED]}
seed_args=()
[ $# -ge 2 ] && seed_args=(--seed "$2")
for b in cordon cordon-world cordon-coordinator cordon-agent; do
  [ -x "$bin/$b" ] || { echo "error: $bin/$b is missing: cargo build --release --workspace" >&2; exit 2; }
done

layout=$("$bin/cordon" check "$scenario" "${seed_args[@]}")
dir=${CORDON_OUT:-$(awk '/^  run dir/ {print $3}' <<<"$layout")}
n_ugv=$(awk '/^  UGVs/ {print $2}' <<<"$layout")
n_uav=$(awk '/^  UAVs/ {sub(",", "", $2); print $2}' <<<"$layout")
mkdir -p "$dir"
# Everyone reads the very same resolved scenario.
"$bin/cordon" check "$scenario" "${seed_args[@]}" --resolved "$dir/resolved.toml" >/dev/null
run_id="launch-$$"
common=(--run-id "$run_id" --scenario "$dir/resolved.toml" --strategy "${CORDON_STRATEGY:-futex}")

pids=()
cleanup() {
  # End whatever is still running by pid (never by name).
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
}
trap cleanup EXIT INT TERM

"$bin/cordon-world" "${common[@]}" --out "$dir" &
world=$!
pids+=("$world")
common+=(--world-pid "$world")
"$bin/cordon-coordinator" "${common[@]}" &
pids+=("$!")
for ((i = 0; i < n_ugv; i++)); do "$bin/cordon-agent" "${common[@]}" --kind ugv --id "$i" & pids+=("$!"); done
for ((i = 0; i < n_uav; i++)); do "$bin/cordon-agent" "${common[@]}" --kind uav --id "$i" & pids+=("$!"); done

status=0
wait "$world" || status=$?
# The others leave on the world's stop frame; wait for them.
for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
pids=()
if [ "$status" -eq 0 ]; then
  echo "launch.sh: $((2 + n_ugv + n_uav)) processes done; wrote $dir"
fi
exit "$status"
