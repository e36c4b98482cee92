# Shell helpers shared by the CLI tests (sourced; not a test itself).

wait_for_checkpoint() {  # wait_for_checkpoint DIR PID: until DIR/checkpoint.h5 exists (the run is under way)
  for _ in $(seq 1 600); do
    [ -s "$1/checkpoint.h5" ] && return 0
    kill -0 "$2" 2>/dev/null || { echo "run $2 ended before its first checkpoint"; return 1; }
    sleep 0.05
  done
  echo "no checkpoint after 30 s"; return 1
}
