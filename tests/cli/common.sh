# Shell helpers shared by the CLI tests (sourced; not a test itself).

wait_for_checkpoint() {  # wait_for_checkpoint DIR PID: until DIR/checkpoint.h5 exists (the run is under way)
  for _ in $(seq 1 600); do
    [ -s "$1/checkpoint.h5" ] && return 0
    kill -0 "$2" 2>/dev/null || { echo "run $2 ended before its first checkpoint"; return 1; }
    sleep 0.05
  done
  echo "no checkpoint after 30 s"; return 1
}

# The 2-rank launch of the study tests. As root OpenMPI needs --allow-run-as-root; --oversubscribe
# lets 2 ranks start on a 1-core box; the shared-memory transport without single-copy (CMA is often
# blocked in containers).
MPIRUN=(mpirun --allow-run-as-root --oversubscribe --mca btl self,vader --mca btl_vader_single_copy_mechanism none -n 2)
require_mpirun() {
  command -v mpirun > /dev/null || { echo "mpirun not found: install openmpi-bin (scripts/install-deps.sh)"; exit 1; }
}

# expect_one_line_error PATTERN CMD...: exit status 2 and PATTERN in the one-line message on stderr
# (the caller defines T, a scratch folder, and fail MESSAGE).
expect_one_line_error() {
  local pat="$1"; shift
  set +e; "$@" > "$T/out" 2> "$T/err"; local rc=$?; set -e
  [ "$rc" = 2 ] || fail "expected exit 2, got $rc for: $* ($(cat "$T/err"))"
  grep -qF -- "$pat" "$T/err" || fail "message does not name '$pat': $(cat "$T/err")"
  [ "$(wc -l < "$T/err")" = 1 ] || fail "more than one line: $(cat "$T/err")"
}
