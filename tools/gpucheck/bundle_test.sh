#!/usr/bin/env bash
# CTest gpu_bundle_small: builds the bundle from the built binary, runs it at the small size
# and checks what it wrote: every GL pass has agreement rows, all within tolerance, and the
# timing rows of every pass and the tracker are there.
set -euo pipefail
ROOT="$1" BIN="$2" WORK="$3"
rm -rf "$WORK"
"$ROOT/scripts/gpu-bundle" --binary "$BIN" "$WORK/bundle"
"$WORK/bundle/run" "$WORK/out" --small --series-budget-s 15 --projections 40 | tee "$WORK/run.log"
csv="$WORK/out/gpucheck.csv"
grep -q "^GL renderer: ." "$WORK/run.log" || { echo "FAIL: no GL renderer printed"; exit 1; }
grep -q "^- GL renderer: ." "$WORK/out/gpucheck.md" || { echo "FAIL: no GL renderer in gpucheck.md"; exit 1; }
fail=0
for pass in "drr exact" "drr ray march" "drr two-directional slices" "ncc direct (constrained" "ncc tiled (constrained" "ncc blend (constrained" "ncc blend (whole image" "ncc fft (constrained" "ncc fft (whole image" \
            "ncc direct (whole image" "ncc tiled (whole image"; do
  grep -F "agreement,$pass" "$csv" >/dev/null || { echo "FAIL: no agreement row for $pass"; fail=1; }
  grep -F "timing,$pass" "$csv" >/dev/null || { echo "FAIL: no timing row for $pass"; fail=1; }
done
grep -F "timing,tracker (GL backend) per projection" "$csv" >/dev/null || { echo "FAIL: no tracker timing"; fail=1; }
for b in "sat serial" "sat parallel scan"; do grep -F "agreement,$b" "$csv" >/dev/null || { echo "FAIL: no agreement row for $b"; fail=1; }; done
if grep "^agreement," "$csv" | grep -v ",true$"; then echo "FAIL: agreement rows out of tolerance (above)"; fail=1; fi
exit $fail
