#!/usr/bin/env bash
# scripts/launch.sh SCENARIO [SEED]
#
# Starts every process of one multi-process run by hand, each with `&`, as a user
# would from a shell: 1 world, 1 coordinator, one agent per vehicle. Leaves the same
# run directory as `cordon run SCENARIO` (runs/<name>-s<seed>/, or $CORDON_OUT; an
# earlier run there is kept unless CORDON_FORCE=1). Binaries come from $CORDON_BIN
# (default: target/release beside this script). The layout is read from
# `cordon check --json`; the deadlines are the same as `cordon run`'s
# (bus/src/deadlines.rs).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${CORDON_BIN:-$here/target/release}
scenario=${1:?usage: scripts/launch.sh SCENARIO [SEED]}
seed_args=()
[ $# -ge 2 ] && seed_args=(--seed "$2")
for b in cordon cordon-world cordon-coordinator cordon-agent; do
  [ -x "$bin/$b" ] || { echo "error: $bin/$b is missing: cargo build --release --workspace" >&2; exit 2; }
done

# Everyone reads the very same resolved scenario; the world writes its own copy into
# the run directory.
resolved=$(mktemp --suffix=.toml)
layout=$("$bin/cordon" check "$scenario" "${seed_args[@]}" --json --resolved "$resolved")
field() { sed -n "s/.*\"$1\":\([0-9]*\).*/\1/p" <<<"$layout"; }
dir=${CORDON_OUT:-$(sed -n 's/.*"run_dir":"\([^"]*\)".*/\1/p' <<<"$layout")}
n_ugv=$(field ugv_count)
n_uav=$(field uav_count)
run_id="launch-$$"
common=(--run-id "$run_id" --scenario "$resolved" --strategy "${CORDON_STRATEGY:-futex}")
force=()
[ "${CORDON_FORCE:-0}" = 1 ] && force=(--force)

pids=()
cleanup() {
  # End whatever is still running by pid (never by name).
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -f "$resolved"
}
trap cleanup EXIT INT TERM

"$bin/cordon-world" "${common[@]}" --out "$dir" "${force[@]}" &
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
