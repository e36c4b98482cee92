#!/usr/bin/env bash
# CLI test of `hinflow os`: JSON contents (against REFERENCES.md values) and error exits.
# $1 = path of the hinflow executable, $2 = source dir.
set -euo pipefail
HINFLOW="$1"
PY=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# spatial TS mode at Re = 1e4, omega = 0.22 against REFERENCES.md (the paper): growth about 1.08
# per 2 pi and a phase change of about 9240 degrees over x = 170 (both given to 3-4 digits, so
# the tolerance is the reference's rounding); the same alpha must then be an eigenvalue of the
# independent spatial companion formulation (--spectrum) and, fed to the temporal solver as a
# complex wavenumber, give omega = 0.22 back.
"$HINFLOW" os --re 10000 --omega 0.22 --json > "$tmp/sp.json"
$PY -c '
import json, math, sys
j = json.load(open(sys.argv[1]))
for k in ("alpha", "growth_per_2pi", "omega", "re", "n"):
    assert k in j, k
assert j["re"] == 10000 and j["n"] == 100, j
a = j["alpha"]
assert abs(j["growth_per_2pi"] - 1.08) < 0.005, j["growth_per_2pi"]  # measured 1.080157
phase = a[0] * 170 * 180 / math.pi
assert abs(phase - 9240) < 5, phase                                  # measured 9240.75
assert abs(math.exp(-2 * math.pi * a[1]) - j["growth_per_2pi"]) < 1e-14
assert j["omega"] == [0.22, 0.0], j["omega"]
assert "git_revision" in j and "configuration" in j
' "$tmp/sp.json"
"$HINFLOW" os --re 10000 --omega 0.22 --spectrum --json > "$tmp/sp_spec.json"
read -r sar sai < <($PY -c 'import json,sys; j=json.load(open(sys.argv[1])); print("%.17g %.17g" % tuple(j["alpha"]))' "$tmp/sp.json")
"$HINFLOW" os --re 10000 --alpha "$sar" --alpha-imag "$sai" --json > "$tmp/sp_back.json"
$PY -c '
import json, sys
a = complex(*json.load(open(sys.argv[1]))["alpha"])
spec = [complex(*z) for z in json.load(open(sys.argv[2]))["spatial_spectrum"]]
d = min(abs(z - a) for z in spec)
assert d < 2e-12, d                      # companion eigenvalue vs Newton root, measured 2.1e-13
w = json.load(open(sys.argv[3]))["omega"]
assert abs(w[0] - 0.22) < 2e-13 and abs(w[1]) < 2e-13, w   # measured 1.2e-14, 2.2e-14
' "$tmp/sp.json" "$tmp/sp_spec.json" "$tmp/sp_back.json"

# temporal mode at alpha = 1: Orszag (1971) c = 0.23752649 + 0.00373967i
"$HINFLOW" os --re 10000 --alpha 1 --json > "$tmp/t.json"
$PY -c '
import json, sys
j = json.load(open(sys.argv[1]))
c = j["c"]
# Orszag gives 8 decimals (rounding 5e-9); measured differences 1.2e-9 and 6.2e-10
assert abs(c[0] - 0.23752649) < 1e-8 and abs(c[1] - 0.00373967) < 1e-8, c
assert "omega" in j
' "$tmp/t.json"

# complex frequency: omega(alpha = 1) fed back returns alpha = 1 (round trip)
read -r wr wi < <($PY -c 'import json,sys; j=json.load(open(sys.argv[1])); print("%.17g %.17g" % tuple(j["omega"]))' "$tmp/t.json")
"$HINFLOW" os --re 10000 --omega "$wr" --omega-imag "$wi" --json > "$tmp/rt.json"
$PY -c '
import json, sys
a = json.load(open(sys.argv[1]))["alpha"]
assert abs(a[0] - 1) < 1e-13 and abs(a[1]) < 1e-13, a  # measured: exact (0) to double precision
' "$tmp/rt.json"

# neutral frequencies near 0.17 and 0.27 at Re = 1e4
"$HINFLOW" os --re 10000 --neutral --json > "$tmp/nf.json"
$PY -c '
import json, sys
nf = json.load(open(sys.argv[1]))["neutral_frequencies"]
# the paper gives two digits (rounding 0.005); measured 0.169619 and 0.269876
assert len(nf) == 2 and abs(nf[0] - 0.17) < 0.005 and abs(nf[1] - 0.27) < 0.005, nf
' "$tmp/nf.json"

# inlet mode with Re alpha = 1 (eq. (31)): real omega, and the spatial spectrum contains alpha
"$HINFLOW" os --re 10000 --alpha-r 1 --json > "$tmp/ar.json"
$PY -c '
import json, sys
j = json.load(open(sys.argv[1]))
assert abs(j["alpha"][0] - 1) < 5e-13 and j["omega"][1] == 0 and 0.2 < j["omega"][0] < 0.3, j  # measured 5.1e-14
' "$tmp/ar.json"
"$HINFLOW" os --re 10000 --n 60 --omega 0.22 --spectrum --json > "$tmp/ss.json"
$PY -c '
import json, sys
j = json.load(open(sys.argv[1]))
a = j["alpha"]
assert min(abs(complex(*z) - complex(*a)) for z in j["spatial_spectrum"]) < 5e-12  # measured 4.9e-13
assert len(j["spatial_spectrum"]) == 4 * 59
' "$tmp/ss.json"

# spectrum, --n, config file with [stability] and --set
cat > "$tmp/os.toml" <<'EOF'
[stability]
re = 7000
n = 60
EOF
"$HINFLOW" os --config "$tmp/os.toml" --set stability.n=80 --alpha 1 --spectrum --json > "$tmp/cfg.json"
$PY -c '
import json, sys
j = json.load(open(sys.argv[1]))
assert j["re"] == 7000 and j["n"] == 80, (j["re"], j["n"])
w = j["omega"]  # Nek5000 os7000, given to 11 decimals (rounding 5e-12); measured 1.1e-12 and 2.7e-12 at n = 80
assert abs(w[0] - 0.25292936546) < 1e-11 and abs(w[1] - 0.00171539180) < 1e-11, w
s = j["temporal_spectrum"]
assert len(s) == 79 and abs(s[0][1] - w[1]) < 2e-13, len(s)  # least stable of the spectrum = the mode; measured 2.2e-14
' "$tmp/cfg.json"
"$HINFLOW" os --config "$tmp/os.toml" --re 10000 --n 40 --alpha 1 --json > "$tmp/ovr.json"
$PY -c '
import json, sys
j = json.load(open(sys.argv[1]))
assert j["re"] == 10000 and j["n"] == 40, (j["re"], j["n"])
' "$tmp/ovr.json"

# human-readable output
"$HINFLOW" os --re 10000 --omega 0.22 > "$tmp/table.txt"
grep -q "growth per 2 pi" "$tmp/table.txt"
grep -q "alpha" "$tmp/table.txt"

# every user error: exit status 2 and one line on stderr naming the culprit
cat > "$tmp/bad.toml" <<'EOF'
[stability]
re = 10000
nn = 60
EOF
expect_error() {
  local pattern="$1"
  shift
  set +e
  "$HINFLOW" "$@" > "$tmp/out" 2> "$tmp/err"
  local rc=$?
  set -e
  if [[ $rc -ne 2 ]]; then
    echo "FAIL: 'hinflow $*' exited $rc (want 2)"; cat "$tmp/err"; exit 1
  fi
  if [[ $(wc -l < "$tmp/err") -ne 1 ]] || ! grep -qF -- "$pattern" "$tmp/err"; then
    echo "FAIL: 'hinflow $*' stderr does not name '$pattern':"; cat "$tmp/err"; exit 1
  fi
}
expect_error "stability.re: must be > 0, got 0" os --re 0 --omega 0.22
expect_error "stability.re: must be > 0, got -100" os --re -100 --alpha 1
expect_error "--re: must be finite, got 'nan'" os --re nan --omega 0.22
expect_error "--re: expected a number, got 'abc'" os --re abc --omega 0.22
expect_error "--re: needs a number" os --re --omega 0.22
expect_error "stability.n: must be in [20, 1000], got 10" os --n 10 --omega 0.22
expect_error "--n: expected an integer, got '50.5'" os --n 50.5 --omega 0.22
expect_error "--omega: must be finite, got 'nan'" os --omega nan
expect_error "omega: the frequency must have a positive real part" os --omega -0.2
expect_error "exactly one of --omega, --alpha, --alpha-r, --neutral" os --re 10000
expect_error "exactly one of --omega, --alpha, --alpha-r, --neutral" os --omega 0.2 --alpha 1
expect_error "--omega-imag: needs --omega" os --alpha 1 --omega-imag 0.1
expect_error "--spectrum: only with --omega or --alpha" os --neutral --spectrum
expect_error "omega_min, omega_max: need 0 < omega_min < omega_max" os --neutral --omega-min 0.3 --omega-max 0.2
expect_error "--alpha: must be nonzero" os --alpha 0
expect_error "unknown key 'stability.nn' (did you mean 'stability.n'?)" os --config "$tmp/bad.toml" --omega 0.22
expect_error "cannot read configuration file '$tmp/missing.toml'" os --config "$tmp/missing.toml" --omega 0.22
expect_error "stability.re: expected a number, got a string" os --set stability.re=abc --omega 0.22
expect_error "os: unknown argument '--bogus'" os --omega 0.22 --bogus
echo "test_os: all checks passed"
