#!/usr/bin/env bash
# CLI test of `hinflow freqresp`: the HDF5 layout and provenance, --omega/--method/--set,
# and one clear error (exit 2, no output file left behind) for each kind of bad input.
# $1 = path of the hinflow executable, $2 = source dir.
set -euo pipefail
HINFLOW="$1"
SRC="$2"
PY=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
small=(--set channel.chebyshev_order=12 --set channel.padding=30pi --set channel.data_end=30pi)

"$HINFLOW" -q freqresp "$SRC/examples/paper.toml" "${small[@]}" --omega 0.2,0.22 --method star --out "$tmp/a.h5" --json > "$tmp/a.json"
$PY - "$tmp/a.h5" "$tmp/a.json" <<'PYEOF'
import json, sys, h5py, numpy as np
f = h5py.File(sys.argv[1], "r")
assert list(f["omega"][()]) == [0.2, 0.22]
G = f["G_uz"][()]
assert G.shape == (2, f["x"].shape[0])
t = f["G_uz"].id.get_type()   # stored as the compound {r, i}
assert t.get_nmembers() == 2 and t.get_member_name(0) == b"r" and t.get_member_name(1) == b"i"
for a in ("configuration", "hinflow_version", "git_revision", "created_utc", "command"):
    assert a in f.attrs, a
cfg = f.attrs["configuration"]
cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
assert "chebyshev_order = 12" in cfg and ("method = 'star'" in cfg or 'method = "star"' in cfg), cfg
assert abs(f.attrs["x0"] - 9 * np.pi) < 1e-12
j = json.load(open(sys.argv[2]))
assert j["method"] == "star" and j["frequencies"] == 2
PYEOF

expect_error() {  # expect_error "<message part>" args...
  local want="$1"; shift
  set +e
  "$HINFLOW" -q freqresp "$@" --out "$tmp/bad.h5" > "$tmp/out.txt" 2> "$tmp/err.txt"
  local rc=$?
  set -e
  if [ $rc -ne 2 ]; then echo "expected exit 2, got $rc for: $*"; cat "$tmp/err.txt"; exit 1; fi
  if ! grep -qF -- "$want" "$tmp/err.txt"; then echo "expected '$want' in:"; cat "$tmp/err.txt"; exit 1; fi
  if [ "$(wc -l < "$tmp/err.txt")" -ne 1 ]; then echo "expected one line:"; cat "$tmp/err.txt"; exit 1; fi
  if ls "$tmp"/bad.h5 "$tmp"/.bad.h5* > /dev/null 2>&1; then echo "output file left behind"; exit 1; fi
}
cfg="$SRC/examples/paper.toml"
expect_error "unknown key 'channel.rey' (did you mean 'channel.re'?)" "$cfg" --set channel.rey=5000
expect_error "unknown section or key 'chanel'" "$cfg" --set chanel.re=5000
expect_error "channel.re: expected a number, got a string" "$cfg" --set 'channel.re="high"'
expect_error "channel.re: must be > 0, got 0" "$cfg" --set channel.re=0
expect_error "channel.chebyshev_order: must be in [4, 400], got 3" "$cfg" --set channel.chebyshev_order=3
expect_error "channel.chebyshev_order: expected an integer" "$cfg" --set channel.chebyshev_order=40.5
expect_error "channel.delta: must be > 0, got -0.1" "$cfg" --set channel.delta=-0.1
expect_error "channel.delta: cannot read" "$cfg" --set channel.delta=pi/zero
expect_error "freqresp.omega: the list is empty" "$cfg" --set 'freqresp.omega=[]'
expect_error "--omega: 'x' is not a number" "$cfg" --omega 0.1,x
expect_error "channel.x0: the panels [" "$cfg" --set channel.x0=500pi
expect_error "channel.data_end: must be greater than channel.data_begin" "$cfg" --set channel.data_end=-1
expect_error "channel.sample_every: the 5-point segments of the star method need 5" "$cfg" --set channel.sample_every=4
expect_error "freqresp.method: must be \"fast\", \"star\" or \"direct\", got \"quick\"" "$cfg" --method quick
expect_error "cannot read configuration file 'nonexistent.toml'" nonexistent.toml
printf 'this is = = not toml\n' > "$tmp/broken.toml"
expect_error "broken.toml:1:" "$tmp/broken.toml"
echo "freqresp CLI: all checks passed"
