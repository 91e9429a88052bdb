#!/usr/bin/env bash
# scripts/parallel-sweep.sh HOSTS SCENARIO SEEDS OUT_DIR [--set KEY=VALUE]...
#
# A `cordon sweep` over the machines listed in HOSTS with GNU parallel over ssh
# (docs/cluster.md): one shard per host, `cordon sweep SCENARIO --seeds SEEDS --shard
# I/N` with N the number of hosts, then every host's shards copied back (rsync) into
# OUT_DIR/shard-I/ and merged into OUT_DIR/merged/ {seeds.csv, aggregate.json,
# table.md}: the same bytes as one unsharded `cordon sweep SCENARIO --seeds SEEDS`.
#
#   scripts/parallel-sweep.sh hosts scenarios/paper.toml 1..50 runs/paper-50 \
#       --set run.stop_on_detection=false
#
# HOSTS is a GNU parallel --sshloginfile, one login a line: `[user@]host` (passwordless
# ssh), or `:` for this machine; blank lines and `#` comments are skipped. Every host
# needs the cordon binary and the scenario at the same paths as here ($CORDON, default:
# `cordon` on PATH, else target/release/cordon beside this script; the scenario as
# given, relative to the home directory on a remote host), and rsync. The merge refuses
# shards flown from different scenario files (their resolved scenarios are compared).
# Each host writes under ~/cordon-sweep-<date>-<pid>/ and that directory is removed
# once copied back.
set -euo pipefail

usage="usage: scripts/parallel-sweep.sh HOSTS SCENARIO SEEDS OUT_DIR [--set KEY=VALUE]..."
[ $# -ge 4 ] || { echo "$usage" >&2; exit 2; }
hosts=$1 scenario=$2 seeds=$3 out=$4
shift 4
command -v parallel >/dev/null || { echo "error: GNU parallel is not installed (apt-get install parallel)" >&2; exit 2; }
here=$(cd "$(dirname "$0")/.." && pwd)
cordon=${CORDON:-$(command -v cordon || echo "$here/target/release/cordon")}

# The logins, as GNU parallel reads them (an optional `N/` core count in front dropped).
mapfile -t logins < <(sed -e 's/#.*//' -e 's/^[[:space:]]*//' -e 's/[[:space:]]*$//' -e '/^$/d' -e 's|^[0-9]*/||' "$hosts")
n=${#logins[@]}
[ "$n" -ge 1 ] || { echo "error: $hosts: no logins" >&2; exit 2; }

# Bad input is refused here, exit 2, before any host is asked: the scenario and the
# --set options by `cordon check` (it flies nothing).
"$cordon" check "$scenario" "$@" >/dev/null

remote=cordon-sweep-$(date +%Y%m%d-%H%M%S)-$$
mkdir -p "$out"
# The command each host runs, quoted here once (printf %q) so that --set values keep
# their quotes; {} is the shard number, and \$HOME is expanded on the host.
cmd=$(printf '%q ' "$cordon" sweep "$scenario" --seeds "$seeds" "$@")
cmd+="--shard {}/$n --out \"\$HOME/$remote/shard-{}\""

# One job at a time per host and as many jobs as hosts: every host flies one shard.
# --tag prefixes each line with its shard; the job log says which host ran which.
parallel --sshloginfile "$hosts" --jobs 1 --tag --line-buffer --joblog "$out/joblog" \
  "$cmd" ::: $(seq 1 "$n")

# Copy back whatever shards each host holds (which host ran which shard is GNU
# parallel's choice: a host that fell out may hold none), then remove the host's
# directory. A shard that came back from nowhere is named by the merge below.
for login in "${logins[@]}"; do
  if [ "$login" = ":" ]; then
    if [ -d "$HOME/$remote" ]; then
      cp -R "$HOME/$remote/." "$out/"
      rm -rf "${HOME:?}/$remote"
    fi
  else
    rsync -a "$login:$remote/" "$out/" || echo "warning: $login: no shard copied back" >&2
    ssh "$login" rm -rf "$remote" || true
  fi
done

dirs=()
for i in $(seq 1 "$n"); do dirs+=("$out/shard-$i"); done
# The table goes to stdout; it is written only when the merge succeeded (a refused
# merge, exit 2, says which shard directory is wrong).
table=$("$cordon" sweep merge "${dirs[@]}" --out "$out/merged")
printf '%s\n' "$table" >"$out/merged/table.md"
printf '%s\n' "$table"
