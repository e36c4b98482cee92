#!/usr/bin/env bash
# CLI checks for `hinflow synth`, `hinflow hinfnorm`, `hinflow reduce`, `hinflow tune` that need no
# input plant: help text, missing files and bad options exit 2 with one error line.
# The end-to-end runs with real plants (fixtures written by io::MatWriter, results
# checked against independent computations) are in tests/control/test_hinf_cli.cpp.
# Usage: test_synth.sh <hinflow executable> <source dir>
set -u
exe="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {  # check <expected status> <pattern in stderr> <args...>
  local want="$1" pat="$2"
  shift 2
  "$exe" "$@" >"$tmp/out" 2>"$tmp/err"
  local got=$?
  if [[ $got -ne $want ]]; then
    echo "FAIL: hinflow $* -> status $got, expected $want"; cat "$tmp/err"; fail=1; return
  fi
  if [[ -n "$pat" ]]; then
    if ! grep -q -- "$pat" "$tmp/err"; then echo "FAIL: hinflow $*: stderr lacks '$pat'"; cat "$tmp/err"; fail=1; fi
    if [[ $(wc -l <"$tmp/err") -ne 1 ]]; then echo "FAIL: hinflow $*: expected one error line"; cat "$tmp/err"; fail=1; fi
  fi
}
for c in synth hinfnorm reduce tune; do
  "$exe" "$c" --help >"$tmp/out" 2>&1 || { echo "FAIL: $c --help"; fail=1; }
done
grep -q -- "--gamma-tol" <("$exe" synth --help) || { echo "FAIL: synth --help lacks --gamma-tol"; fail=1; }
check 2 "missing.mat" synth --plant "$tmp/missing.mat" --nmeas 1 --ncon 1 --out "$tmp/K.mat"
check 2 "missing.mat" hinfnorm --model "$tmp/missing.mat"
check 2 "missing.mat" reduce --model "$tmp/missing.mat" --order 2 --out "$tmp/R.mat"
check 2 "--rounds" tune --plant "$tmp/missing.mat" --start "$tmp/missing.mat" --out "$tmp/K.mat" --rounds 0
check 2 "missing.mat" tune --plant "$tmp/missing.mat" --start "$tmp/missing.mat" --out "$tmp/K.mat"
check 2 "--method" reduce --model "$tmp/missing.mat" --order 2 --method foo --out "$tmp/R.mat"
check 2 "gamma-tol" synth --plant "$tmp/missing.mat" --nmeas 1 --ncon 1 --gamma-tol 2 --out "$tmp/K.mat"
[[ -e "$tmp/K.mat" || -e "$tmp/R.mat" ]] && { echo "FAIL: output written after an error"; fail=1; }
exit $fail
