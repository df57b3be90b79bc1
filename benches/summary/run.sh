#!/usr/bin/env bash
# One sitting of the headline workloads of BENCHMARKS.md's summary table, into OUT (default
# bench-sitting-DATE): criterion at 1 and 2 threads (baselines t1 and t2), the Python peers at 1
# thread and at their default, the NLOS LetterN chain and ToF-CLIP's peak memory. Then
#   python3 benches/summary/summarize.py OUT --update BENCHMARKS.md
# rewrites the summary table from OUT. Needs ../shared (data and peers); about 25 minutes here.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=${1:-bench-sitting-$(date -u +%Y%m%dT%H%MZ)}
mkdir -p "$OUT"
SHARED=${CLIP_SHARED:-../shared}
PY=$(bash "$SHARED/peers/setup.sh" | tail -1)
date -u +%Y-%m-%dT%H:%M:%SZ > "$OUT/started"
nproc > "$OUT/cores"
QUICK=(--noplot --warm-up-time 1 --measurement-time 5 --sample-size 10)

cargo build --release --benches --bin clip >/dev/null
for t in 1 2; do
    export RAYON_NUM_THREADS=$t
    cargo bench --bench transforms -- "${QUICK[@]}" --save-baseline "t$t" \
        'conv2d_same_15x15/f64|wavelet_db4_l4/f64|fft2d/c(32|64)/512|gradient/f64|fft3d/c32'
    cargo bench --bench priors -- "${QUICK[@]}" --save-baseline "t$t" \
        'chambolle_200|bm3d/f64/256'
    cargo bench --bench embodiments -- "${QUICK[@]}" --save-baseline "t$t" 'radon7/.*/forward/footprint'
    cargo bench --bench tof_clip -- --noplot --save-baseline "t$t" 'adjoint_f32|iterative_f32'
done
unset RAYON_NUM_THREADS
# The 2-D Fft at 1 thread beside bare rustfft (the bench sizes its own pools).
cargo bench --bench fft -- "${QUICK[@]}" --save-baseline t1 'fft2d/1thr/c(32|64)/512x512'
# The sitting's criterion estimates, with the ids they belong to.
find target/criterion -path '*/t[12]/benchmark.json' -newer "$OUT/started" | while read -r f; do
    d=$(dirname "$f")
    dest="$OUT/criterion/$(echo "$d" | sed 's|target/criterion/||; s|/|__|g')"
    mkdir -p "$dest"
    cp "$d/benchmark.json" "$d/estimates.json" "$dest/"
done

peer() { (cd "$SHARED/peers" && "$PY" peers.py run "$@") ; }
for t in 1 default; do
    th=(); [ "$t" = 1 ] && th=(--threads 1)
    for w in convolve2d-fft wavelet-roundtrip tv200 bm3d256 radon7; do
        peer "$w" "${th[@]}" >> "$OUT/peers-$t.jsonl"
    done
    peer fft3d --fft scipy "${th[@]}" >> "$OUT/peers-$t.jsonl"
done
peer fft3d --fft scipy --threads 2 >> "$OUT/peers-2.jsonl"
"$PY" benches/peers_extra.py --only 2d > "$OUT/peers-extra.jsonl"

# The NLOS chain on LetterN: the wall cube, then the phasor field and the hybrid (2 threads).
DATA=${CLIP_DATA_DIR:-$SHARED/data}
rm -rf "$OUT/letter-n" "$OUT/nlos-phasor" "$OUT/nlos-hybrid"
./target/release/clip lift --input "$DATA/lift/nlos/raw_data_LetterN.mat" --out "$OUT/letter-n" --quiet
for m in phasor hybrid; do
    for run in 1 2 3; do
        rm -rf "$OUT/nlos-$m"
        ./target/release/clip nlos --input "$OUT/letter-n/wall_cube.json" --method $m \
            --out "$OUT/nlos-$m" --quiet >/dev/null
        python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" \
            "$OUT/nlos-$m/report.json" >> "$OUT/nlos-$m.seconds"
    done
done

# ToF-CLIP's peak resident memory at the prototype's size (boxes, 125 x 125 x 1016 x 7, f32).
rm -rf "$OUT/tof-snapshot" "$OUT/tof-reconstruction"
./target/release/clip tof simulate --scene boxes --out "$OUT/tof-snapshot" --quiet >/dev/null
/usr/bin/time -f %M -o "$OUT/tof-peak-kb" ./target/release/clip tof reconstruct \
    --input "$OUT/tof-snapshot" --out "$OUT/tof-reconstruction" --quiet >/dev/null
/usr/bin/time -f %M -o "$OUT/tof-adjoint-peak-kb" ./target/release/clip tof reconstruct \
    --method adjoint --input "$OUT/tof-snapshot" --out "$OUT/tof-reconstruction-adjoint" --quiet >/dev/null
date -u +%Y-%m-%dT%H:%M:%SZ > "$OUT/finished"
echo "$OUT"
