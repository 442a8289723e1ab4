#!/usr/bin/env bash
# Runs the libFuzzer targets of a GEOTRACE_FUZZ=ON build from their seed corpora and regressions.
#
#   tests/fuzz/run.sh BUILD_DIR SECONDS_PER_TARGET [TARGET...]    targets: obj ply off trace (default: all)
#
# New corpus entries go to $GEOTRACE_FUZZ_WORK/<target> (default: a temporary folder, dropped at
# the end), crash inputs to BUILD_DIR/fuzz/artifacts/<target>/, each run's log to
# BUILD_DIR/fuzz/<target>.log. $GEOTRACE_FUZZ_FLAGS adds libFuzzer flags (e.g. "-fork=2
# -ignore_crashes=1" to keep going after a crash). Exits non-zero when a target fails.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$1
seconds=$2
shift 2
targets=("$@")
((${#targets[@]})) || targets=(obj ply off trace)
work=${GEOTRACE_FUZZ_WORK:-}
if [ -z "$work" ]; then
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi
for t in "${targets[@]}"; do
  mkdir -p "$work/$t" "$build/fuzz/artifacts/$t"
  seeds=("$here/corpus/$t")
  [ -d "$here/regressions/$t" ] && seeds+=("$here/regressions/$t")
  dict=()
  [ -f "$here/$t.dict" ] && dict=(-dict="$here/$t.dict")
  max_len=4096
  [ "$t" = trace ] && max_len=512  # the decoder reads at most ~250 bytes
  # A reader's unit runs in milliseconds; one that takes seconds is a hang. A trace unit traces
  # its path and the path continued from its end state, and checks both (the check may trace
  # each again, as the parametric twin), under ASan, UBSan and coverage, about 30 times slower
  # than a Release build: the slowest kept inputs (regressions/trace/slow_*) take 3.3 s there,
  # 0.1 s in Release. 10 s keeps three times that margin.
  timeout=5
  [ "$t" = trace ] && timeout=10
  # shellcheck disable=SC2086  # GEOTRACE_FUZZ_FLAGS is a list of flags
  if ! "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -max_len=$max_len -timeout=$timeout "${dict[@]}" \
      -artifact_prefix="$build/fuzz/artifacts/$t/" ${GEOTRACE_FUZZ_FLAGS:-} "$work/$t" "${seeds[@]}" \
      >"$build/fuzz/$t.log" 2>&1; then
    tail -n 40 "$build/fuzz/$t.log"
    echo "fuzz_$t failed: replay with $build/fuzz/fuzz_$t FILE; keep the input in tests/fuzz/regressions/$t/" >&2
    exit 1
  fi
  echo "fuzz_$t: $(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$build/fuzz/$t.log" | tail -n 1 || echo ok)s, corpus $(ls "$work/$t" | wc -l) new"
done
