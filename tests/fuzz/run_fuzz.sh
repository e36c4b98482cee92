#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time: run_fuzz.sh TARGET SECONDS WORKDIR SEEDDIR...
# New inputs go to WORKDIR/corpus (the seed folders are only read); a crashing, leaking or
# hanging input is written to WORKDIR/ (crash-*, leak-*, timeout-*, oom-*) and the test fails.
# Prints libFuzzer's final statistics (number of executions, peak memory).
# Reproduce a finding: TARGET WORKDIR/crash-<hash>
set -uo pipefail
target="$1" seconds="$2" work="$3"
shift 3
rm -rf "$work"
mkdir -p "$work/corpus"
echo "fuzzing $(basename "$target") for $seconds s from: $*"
"$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
  -artifact_prefix="$work/" "$work/corpus" "$@" > "$work/log.txt" 2>&1
status=$?
grep -E "INFO: seed corpus|INITED|DONE|ERROR|SUMMARY|==[0-9]+==|stat::|Done [0-9]+ runs|Test unit written|runtime error" "$work/log.txt" | tail -60
if [ $status -ne 0 ] || ls "$work"/crash-* "$work"/leak-* "$work"/timeout-* "$work"/oom-* > /dev/null 2>&1; then
  echo "FAIL: exit status $status; the input is kept in $work (full log: $work/log.txt):"
  ls "$work"
  tail -80 "$work/log.txt"
  exit 1
fi
echo "corpus: $(ls "$work/corpus" | wc -l) new inputs"
