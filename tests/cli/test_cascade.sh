#!/usr/bin/env bash
# CLI test of `hinflow cascade` (N control blocks along the channel, docs/design.md "Cascaded blocks"):
#   - bad input: a misspelt [cascade] key (exit 2, "did you mean"), overlapping blocks, a
#     controller with the wrong channel counts, x_end before the last block: exit 2, one message
#     naming the block, nothing written in --out;
#   - a run with two blocks 40 pi apart (a hand-made static controller with the right counts, a
#     coarse frequency grid): cascade.h5, cascade.json and cascade.png written, --json prints cascade.json's
#     numbers, the stored fields give the numbers cascade.json reports.
# $1 = path of the hinflow executable, $2 = source dir.
set -euo pipefail
HINFLOW="$1"
SRC="$2"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cfg="$SRC/examples/paper.toml"

expect_error() {  # expect_error "<exact message>" command args...
  local want="$1"; shift
  set +e
  "$HINFLOW" -q "$@" > "$tmp/out.txt" 2> "$tmp/err.txt"
  local rc=$?
  set -e
  if [ $rc -ne 2 ]; then echo "FAIL: exit $rc (want 2) for: $*"; cat "$tmp/err.txt"; exit 1; fi
  if [ "$(cat "$tmp/err.txt")" != "hinflow: error: $want" ]; then
    echo "FAIL: for: $*"; echo "  want: hinflow: error: $want"; echo "  got:  $(cat "$tmp/err.txt")"; exit 1
  fi
}

expect_error "$cfg: unknown key 'cascade.shift' (did you mean 'cascade.shifts'?)" \
  cascade "$cfg" --set 'cascade.shift=["0", "40pi"]' --out "$tmp/typo"
test ! -e "$tmp/typo"
expect_error "cascade.shifts: block 2 (shift 10pi) overlaps block 1: it spans [8.3pi, 18.3pi], block 1 [-1.7pi, 8.3pi] \
(x - x0 of the design's pair 1; a block spans its upstream sensor or first panel to its last sensor or last panel, 10pi): \
shift it by more than that" cascade "$cfg" --set 'cascade.shifts=["0", "10pi"]' --out "$tmp/overlap"
test ! -e "$tmp/overlap"
# every command validates the whole file, [cascade] included
set +e
"$HINFLOW" -q config check "$cfg" --set 'cascade.shifts=["0", "10pi"]' > /dev/null 2> "$tmp/err.txt"
rc=$?
set -e
[ $rc -eq 2 ] && grep -q "block 2 (shift 10pi) overlaps block 1" "$tmp/err.txt"
expect_error "cascade.x_end: 20pi is not past the last block: block 2 (shift 12pi) ends at x - x0 = 20.3pi" \
  cascade "$cfg" --set 'cascade.x_end="20pi"' --set 'cascade.shifts=["0", "12pi"]' --out "$tmp/end"
test ! -e "$tmp/end"

# controllers: a static gain with the paper's counts (5 inputs [upstream, 1..4], 4 pumps) and one with 4 inputs
/usr/bin/python3 - "$tmp" <<'PYEOF'
import sys, numpy as np, scipy.io as sio
d = sys.argv[1]
rng = np.random.default_rng(7)
for name, ny in (("good", 5), ("bad", 4)):
    D = 1e-4 * rng.standard_normal((4, ny))
    B, C = 1e-4 * rng.standard_normal((1, ny)), rng.standard_normal((4, 1))
    sio.savemat(f"{d}/{name}.mat", {"A": -np.ones((1, 1)), "B": B, "C": C, "D": D})
PYEOF
expect_error "cascade.controllers: block 2 (shift 40pi), controller '$tmp/bad.mat': 4 inputs and 4 outputs, the design's block \
needs k + 1 = 5 inputs ([upstream, sensors 1..k]) and m = 4 outputs (the pumps)" \
  cascade "$cfg" --set 'cascade.shifts=["0", "40pi"]' --set "cascade.controllers=[\"$tmp/good.mat\", \"$tmp/bad.mat\"]" \
  --out "$tmp/counts"
test ! -e "$tmp/counts"

# a run: 2 blocks, a coarse grid (the growth band from 61 frequencies, 11 analysis frequencies)
omega=$(/usr/bin/python3 -c "import numpy as np; print('[' + ', '.join(f'{w:.4f}' for w in np.linspace(0.1, 0.4, 61)) + ']')")
"$HINFLOW" -q cascade "$cfg" --set 'cascade.shifts=["0", "40pi"]' --set "cascade.controllers=[\"$tmp/good.mat\"]" \
  --set "freqresp.omega=$omega" --set design.analysis.points=11 --out "$tmp/run" --json > "$tmp/run.json"
test -s "$tmp/run/cascade.h5" && test -s "$tmp/run/cascade.json" && test -s "$tmp/run/cascade.png"
/usr/bin/python3 - "$tmp/run" "$tmp/run.json" <<'PYEOF'
import json, sys, h5py, numpy as np
d, printed = sys.argv[1], json.load(open(sys.argv[2]))
J = json.load(open(d + "/cascade.json"))
assert J["total"] == printed["total"] and J["coupling"] == printed["coupling"], (J["total"], printed["total"])
assert "configuration" in J and "git_revision" in J
f = h5py.File(d + "/cascade.h5", "r")
c = lambda a: a["r"] + 1j * a["i"] if a.dtype.names else a
om, x = f["omega"][()], f["x"][()]
zu, zc, pre, alone = (c(f[n][()]) for n in ("Z_uncontrolled", "Z_controlled", "Z_controlled_prefix", "Z_alone_x_end"))
assert pre.shape == (2, len(om), len(x)) and np.array_equal(pre[1], zc) and alone.shape == (len(om), 2)
assert "configuration" in f.attrs and np.allclose(f["shifts"][()], [0, 40 * np.pi])
q = int(np.argmin(abs(om - 0.22)))
r = abs(zu[q, -1]) / abs(zc[q, -1])
assert abs(r / J["total"]["at_0.22"] - 1) < 1e-12, (r, J["total"]["at_0.22"])
ratio = r / np.prod(abs(zu[q, -1]) / abs(alone[q]))
assert abs(ratio / J["coupling"]["at_0.22"] - 1) < 1e-12, (ratio, J["coupling"]["at_0.22"])
assert abs(x[-1] - J["x_end"]) < 1e-12 and abs(J["x_end"] - (40 + 8.3 + 20) * np.pi) < 1e-9, J["x_end"]
assert [b["controller"] for b in J["blocks"]] == [d.rsplit("/", 1)[0] + "/good.mat"] * 2
print("cascade run:", J["total"], J["coupling"])
PYEOF
echo "test_cascade: all checks passed"
