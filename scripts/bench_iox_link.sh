#!/usr/bin/env bash
# scripts/bench_iox_link.sh [ROUNDS] [N]
#
# iceoryx2's own Zenoh link (iceoryx2-link-tunnel over the Zenoh carrier, 0.10) against a
# relay on the zenoh crate shaped like cordon-gateway's, on the same two-process round
# trip (bench/iox-link/src/main.rs): a 4.4 kB "frame" one way, a 2.1 kB "controls" sample
# back, between two iceoryx2 domains that share nothing but a Zenoh TCP session on
# 127.0.0.1. ROUNDS (default 3) pairs, the order alternating; N (default 2000) round trips
# each. Builds the bench on first use (its own target dir, not part of the workspace).
# Results: docs/hosts.md "Why the zenoh crate and not iceoryx2's own Zenoh link".
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
rounds=${1:-3}
n=${2:-2000}
export CARGO_TARGET_DIR="$here/target/iox-link"
cargo build --release --quiet --manifest-path "$here/bench/iox-link/Cargo.toml"
bin="$CARGO_TARGET_DIR/release/cordon-iox-link-bench"
out=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  rm -rf "$out"
}
trap cleanup EXIT
one() {
  local via=$1 port
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "$bin" --role ping --via "$via" --endpoint "tcp/127.0.0.1:$port" --n "$n" >"$out/ping" 2>"$out/ping.err" &
  local ping=$!
  pids=("$ping")
  sleep 0.3
  "$bin" --role pong --via "$via" --endpoint "tcp/127.0.0.1:$port" 2>"$out/pong.err" &
  local pong=$!
  pids=("$ping" "$pong")
  local rc=0
  wait "$ping" || rc=$?
  wait "$pong" || rc=$?
  # iceoryx2 leaves each domain's 16-byte global_mgmt file (prefix cordonlink<pid>a|b.)
  rm -f /dev/shm/cordonlink"$ping"a.* /dev/shm/cordonlink"$pong"b.*
  pids=()
  if [ "$rc" != 0 ]; then
    echo "error: the $via round failed (rc $rc):" >&2
    cat "$out/ping.err" "$out/pong.err" >&2
    exit 1
  fi
  sed -n 's/.*"rtt_p50_us":\([0-9.]*\),"rtt_p99_us":\([0-9.]*\).*/\1 \2/p' "$out/ping"
}
echo "| round | relay (zenoh crate) p50 us | p99 us | iceoryx2 link p50 us | p99 us | link / relay p50 |"
echo "| --- | --- | --- | --- | --- | --- |"
for r in $(seq 1 "$rounds"); do
  if [ $((r % 2)) = 1 ]; then a=$(one relay); b=$(one tunnel); else b=$(one tunnel); a=$(one relay); fi
  read -r a50 a99 <<<"$a"
  read -r b50 b99 <<<"$b"
  echo "| $r | $a50 | $a99 | $b50 | $b99 | $(python3 -c "print(f'{$b50/$a50:.2f}')") |"
done
