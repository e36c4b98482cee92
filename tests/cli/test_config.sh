#!/usr/bin/env bash
# CLI test of the configuration schema: `hinflow config defaults` is the shipped
# examples/defaults.toml and validates; every examples/*.toml but the study files passes
# `hinflow config check`; examples/paper.toml holds the defaults it claims to hold; every
# command validates the whole file (a typo in a section it does not read still fails it, exit 2,
# one line naming the key); --help lists the keys from the schema.
# $1 = path of the hinflow executable, $2 = source dir.
set -euo pipefail
HINFLOW="$1"
SRC="$2"
PY=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$HINFLOW" config defaults > "$tmp/defaults.toml"
if ! diff -u "$SRC/examples/defaults.toml" "$tmp/defaults.toml"; then
  echo "FAIL: examples/defaults.toml is not what the schema writes; regenerate it with"
  echo "      build/hinflow config defaults --out examples/defaults.toml"
  exit 1
fi
"$HINFLOW" config defaults --out "$tmp/d2.toml"
cmp "$tmp/defaults.toml" "$tmp/d2.toml"
"$HINFLOW" config check "$tmp/defaults.toml" > "$tmp/out"
grep -q "valid" "$tmp/out"

for f in "$SRC"/examples/*.toml; do
  case "$(basename "$f")" in study_*) continue ;; esac  # study files: [study] + a base, checked by `hinflow study`
  "$HINFLOW" config check "$f" > "$tmp/out" || { echo "FAIL: $f does not validate"; exit 1; }
done
"$HINFLOW" config check "$SRC/examples/paper.toml" --json > "$tmp/check.json"
$PY - "$tmp/check.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
assert j["valid"] is True and j["sections"] == ["channel", "design", "freqresp"], j
PYEOF

# paper.toml: "every key below is the default" -- each key equals the schema's default, and
# every key of [channel], [freqresp] and [design] the schema has a default for is in it.
$PY - "$SRC/examples/paper.toml" "$tmp/defaults.toml" <<'PYEOF'
import math, re, sys, tomllib
paper = tomllib.load(open(sys.argv[1], "rb"))
dflt = tomllib.load(open(sys.argv[2], "rb"))
def length(v):  # "9pi", "pi/50", "2.3*pi" as a number; anything else as it is
    m = re.fullmatch(r"\s*([-+]?[0-9.eE+-]*)\s*\*?\s*pi\s*(?:/\s*([0-9.eE+-]+))?\s*", v) if isinstance(v, str) else None
    if m:
        a = float(m.group(1)) if m.group(1) not in ("", "-", "+") else (-1.0 if m.group(1) == "-" else 1.0)
        return a * math.pi / (float(m.group(2)) if m.group(2) else 1.0)
    return v
def flat(t, prefix=""):
    for k, v in t.items():
        if isinstance(v, dict):
            yield from flat(v, prefix + k + ".")
        else:
            yield prefix + k, v
pk, dk = dict(flat(paper)), dict(flat(dflt))
for sec in ("channel", "freqresp", "design"):
    for k, v in dk.items():
        if k.startswith(sec + "."):
            assert k in pk, f"examples/paper.toml lacks {k} (default {v!r})"
for k, v in pk.items():
    assert k in dk, f"{k} in paper.toml has no default in the schema"
    a, b = length(v), length(dk[k])
    same = math.isclose(a, b, rel_tol=1e-15, abs_tol=0) if isinstance(a, float) or isinstance(b, float) else a == b
    if isinstance(a, list):
        same = len(a) == len(b) and all(math.isclose(x, y, rel_tol=1e-15) if isinstance(x, (int, float)) else x == y
                                        for x, y in zip(a, b))
    assert same, f"{k}: paper.toml has {v!r}, the default is {dk[k]!r}"
print(f"paper.toml: {len(pk)} keys, all equal to the schema defaults")
PYEOF

expect_error() {  # expect_error "<exact message>" command args...
  local want="$1"; shift
  set +e
  "$HINFLOW" -q "$@" > "$tmp/out.txt" 2> "$tmp/err.txt"
  local rc=$?
  set -e
  if [ $rc -ne 2 ]; then echo "FAIL: exit $rc (want 2) for: $*"; cat "$tmp/err.txt"; exit 1; fi
  if [ "$(wc -l < "$tmp/err.txt")" -ne 1 ]; then echo "FAIL: expected one line for: $*"; cat "$tmp/err.txt"; exit 1; fi
  if [ "$(cat "$tmp/err.txt")" != "hinflow: error: $want" ]; then
    echo "FAIL: for: $*"; echo "  want: hinflow: error: $want"; echo "  got:  $(cat "$tmp/err.txt")"; exit 1
  fi
}
cfg="$SRC/examples/paper.toml"
typo="$cfg: unknown key 'design.analysis.omega_hii' (did you mean 'design.analysis.omega_hi'?)"
# a misspelt key in [design.analysis] fails every command that reads the file
expect_error "$typo" config check "$cfg" --set design.analysis.omega_hii=0.3
expect_error "$typo" freqresp "$cfg" --set design.analysis.omega_hii=0.3 --omega 0.2 --out "$tmp/x.h5"
expect_error "$typo" design "$cfg" --set design.analysis.omega_hii=0.3 --out "$tmp/d"
expect_error "$typo" os --config "$cfg" --set design.analysis.omega_hii=0.3 --alpha 1
expect_error "$typo" simulate "$cfg" --set design.analysis.omega_hii=0.3 --out "$tmp/s"
test ! -e "$tmp/x.h5" && test ! -e "$tmp/d" && test ! -e "$tmp/s"
# ... and so does one in [cfd], for commands that never read it
expect_error "$cfg: unknown key 'cfd.grid.nxx' (did you mean 'cfd.grid.nx'?)" freqresp "$cfg" --set cfd.grid.nxx=8 --out "$tmp/x.h5"
expect_error "cfd.grid.ny: must be in [9, 513], got 4" os --config "$cfg" --set cfd.grid.ny=4 --alpha 1
expect_error "cfd.grid.nx: must be even, got 97" config check "$cfg" --set cfd.grid.nx=97
expect_error "cfd.sensors.x: sensors must lie in [0, cfd.length)" config check "$SRC/examples/cfd_short.toml" --set 'cfd.sensors.x=[1e6]'
expect_error "design.sensors: must be in [1, 16], got 0" freqresp "$cfg" --set design.sensors=0 --out "$tmp/x.h5"
expect_error "$cfg: unknown key 'channel.omega' (did you mean 'freqresp.omega'?)" config check "$cfg" --set 'channel.omega=[0.2]'
expect_error "$cfg: unknown section or key 'report'" config check "$cfg" --set report.x=1
expect_error "stability.n: must be in [20, 1000], got 10" config check "$cfg" --set stability.n=10
expect_error "channel.actuator: must be \"pair\" or \"single\", got \"triple\"" config check "$cfg" --set channel.actuator=triple
expect_error "cannot read configuration file 'missing.toml'" config check missing.toml
# [study] is a section of the schema like the others (hinflow study reads it; every command checks it)
expect_error "$cfg: unknown key 'study.chain_lenght' (did you mean 'study.chain_length'?)" config check "$cfg" --set study.chain_lenght=2
expect_error "study.warm_start: expected a boolean (true/false), got an integer" config check "$cfg" --set study.warm_start=3
"$HINFLOW" config check "$cfg" --set 'study.grid.channel.re=[8000.0, 9000.0]' > "$tmp/out"  # [study.grid]: any axes
expect_error "--set 'channel.re': expected key=value" config check "$cfg" --set channel.re

# --help lists the keys of the sections the command reads, from the schema
"$HINFLOW" freqresp --help > "$tmp/help.txt"
grep -q "channel.re = 10000.0  \[number > 0\]  Reynolds number" "$tmp/help.txt"
grep -q "freqresp.method = \"fast\"" "$tmp/help.txt"
"$HINFLOW" simulate --help > "$tmp/help.txt"
grep -q "cfd.divergence.max_shear = 2.0" "$tmp/help.txt"
"$HINFLOW" os --help > "$tmp/help.txt"
grep -q "stability.n = 100  \[integer in \[20, 1000\]\]" "$tmp/help.txt"
"$HINFLOW" design --help > "$tmp/help.txt"
grep -q "\[design\]" "$tmp/help.txt"
"$HINFLOW" config --help > "$tmp/help.txt"
grep -q "check" "$tmp/help.txt"
grep -q "study.chain_length = 0  \[integer >= 0\]" "$tmp/help.txt"
"$HINFLOW" study --help > "$tmp/help.txt"
grep -q "study.check.enabled = false  \[true/false\]" "$tmp/help.txt"
echo "test_config: all checks passed"
