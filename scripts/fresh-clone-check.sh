#!/usr/bin/env bash
# scripts/fresh-clone-check.sh [--warm TARGET_DIR] [--keep] [CLONE_DIR]
#
# The README's commands in the order a new user types them, from a fresh clone under /tmp:
# clones this checkout's committed HEAD into CLONE_DIR (default: a new directory
# "/tmp/cordon fresh.XXXXXX/cordon", a path with a space in it), then runs there
#   1. the README's first command (the first ```sh block of README.md: the build and
#      `cordon run scenarios/paper.toml`, which fills runs/paper-s1),
#   2. the README's test command (its second ```sh block; as root, the third: the same
#      with `-- --include-ignored`, as .ci/run runs it, with the Python venv made from
#      python/requirements.txt), so that the tests that need root, unshare, openssl and
#      the venv run too,
#   3. the same test command a second time (runs/ and target/e2e now full),
# and prints the wall time of each. Exit code 0 only if all three pass. The clone builds
# its own target/ (CARGO_TARGET_DIR is not passed on); --warm copies TARGET_DIR there
# first, so that only the workspace crates are rebuilt. The clone is removed at the end
# when everything passed, unless --keep. Logs: CLONE_DIR/../check-N.log.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
warm=
keep=0
while [ $# -ge 1 ]; do
  case $1 in
    --warm) warm=${2:?--warm TARGET_DIR}; shift 2 ;;
    --keep) keep=1; shift ;;
    -*) echo "usage: scripts/fresh-clone-check.sh [--warm TARGET_DIR] [--keep] [CLONE_DIR]" >&2; exit 2 ;;
    *) break ;;
  esac
done
if [ $# -ge 1 ]; then
  clone=$1
  [ ! -e "$clone" ] || { echo "error: $clone exists" >&2; exit 2; }
  mkdir -p "$(dirname "$clone")"
else
  clone="$(mktemp -d "/tmp/cordon fresh.XXXXXX")/cordon"
fi
logs=$(cd "$(dirname "$clone")" && pwd)
unset CARGO_TARGET_DIR CORDON_BIN CORDON_PYTHON

git clone --quiet --no-hardlinks "$here" "$clone"
git -C "$clone" checkout --quiet "$(git -C "$here" rev-parse HEAD)"
echo "fresh-clone-check: $(git -C "$clone" log -1 --format='%h %s') in $clone"
if [ -n "$warm" ]; then
  cp -a "$warm" "$clone/target"
  # the workspace's own binaries are rebuilt, never taken from the copy
  rm -f "$clone"/target/release/cordon*
fi

# the first two ```sh blocks of the README: its two commands
block() { awk -v n="$1" '/^```sh$/ { k++; on = (k == n); next } /^```/ { on = 0 } on' "$clone/README.md"; }
first=$(block 1)
tests=$(block 2)
[ -n "$first" ] && [ -n "$tests" ] || { echo "error: README.md: no two \`\`\`sh blocks" >&2; exit 2; }
root=0
if [ "$(id -u)" = 0 ]; then
  root=1
  tests=$(block 3)
  case $tests in "$(block 2) -- --include-ignored") ;; *) echo "error: README.md: the third \`\`\`sh block is not the test command with -- --include-ignored" >&2; exit 2 ;; esac
fi

step=0
failed=0
timed() {
  local what=$1 cmd=$2 start rc=0 log
  step=$((step + 1))
  log="$logs/check-$step.log"
  start=$(date +%s)
  (cd "$clone" && bash -c "$cmd") >"$log" 2>&1 || rc=$?
  local took=$(($(date +%s) - start))
  if [ "$rc" = 0 ]; then
    echo "fresh-clone-check: $step. $what: ok in ${took} s ($cmd)"
  else
    failed=1
    echo "fresh-clone-check: $step. $what: FAILED (exit $rc) after ${took} s ($cmd); log: $log"
    grep -E '^test .* FAILED|^error|panicked|failures:' "$log" | head -20 || true
  fi
  if grep -q '^test result' "$log"; then
    awk '/^test result/ { p += $4; f += $6; i += $8 } END { printf "fresh-clone-check:    %d passed, %d failed, %d ignored\n", p, f, i }' \
      "$log" | tr -d ';'
  fi
}

timed "the README's first command" "$first"
if [ "$root" = 1 ]; then
  # as .ci/run: the venv the Python agent's tests use
  (cd "$clone" && python3 -m venv .venv && .venv/bin/pip install --quiet -r python/requirements.txt) >"$logs/venv.log" 2>&1 ||
    { echo "fresh-clone-check: the venv failed: $logs/venv.log" >&2; failed=1; }
fi
timed "the README's test command" "$tests"
timed "the README's test command again" "$tests"
if [ "$failed" = 0 ] && [ "$keep" = 0 ]; then
  rm -rf "$clone"
fi
exit "$failed"
