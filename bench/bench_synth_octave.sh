#!/usr/bin/env bash
# bench_synth_octave — hinflow's gamma-optimal synthesis against Octave's hinfsyn (octave-control,
# SLICOT SB10AD gamma iteration inside) on the same plant, timed in the same run.
# Usage: bench/bench_synth_octave.sh HINFLOW PLANT.mat [tolerance=1e-4]
#   PLANT.mat: a generalised plant as hinflow design writes it (A, B, C, D, nmeas, ncon), e.g.
#   results/design/plant.mat (the paper's, order 142).
# Prints: wall and CPU seconds and gamma of each, the ratio Octave / hinflow.
set -euo pipefail
HF=$1
PLANT=$2
TOL=${3:-1e-4}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
# hinflow: bracketed bisection, every accepted gamma verified (control::hinf_synthesis)
/usr/bin/time -f "%e %U %S" -o "$T/hf.time" "$HF" -q synth --plant "$PLANT" --out "$T/K.mat" --gamma-tol "$TOL" --json > "$T/hf.json"
read -r hw hu hs < "$T/hf.time"
hg=$(/usr/bin/python3 -c "import json; print(json.load(open('$T/hf.json'))['gamma'])")
# Octave: hinfsyn(P, nmeas, ncon) with the same relative tolerance on gamma
cat > "$T/run.m" <<OCT
pkg load control
S = load('$PLANT');
P = ss(S.A, S.B, S.C, S.D);
t0 = tic; c0 = cputime;
[K, N, gam] = hinfsyn(P, double(S.nmeas), double(S.ncon), 'tolgam', $TOL);
printf('%.6f %.6f %.10f\n', toc(t0), cputime - c0, gam);
OCT
read -r ow oc og < <(octave-cli -q --no-window-system "$T/run.m" | tail -1)
printf "hinflow synth:   gamma %.8f, wall %6.2f s, cpu %6.2f s\n" "$hg" "$hw" "$(echo "$hu + $hs" | bc -l)"
printf "octave hinfsyn:  gamma %.8f, wall %6.2f s, cpu %6.2f s\n" "$og" "$ow" "$oc"
printf "ratio octave / hinflow (wall): %.2f\n" "$(echo "$ow / $hw" | bc -l)"
