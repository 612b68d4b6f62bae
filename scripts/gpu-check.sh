#!/usr/bin/env bash
# scripts/gpu-check.sh [--smoke] OUTDIR [RETURN_DIR]: the GPU check of
# issue 18, run on a GPU machine from the repository root, with the bundle
# that scripts/gpu-check-prepare.sh built here (default `.gpucheck`; the
# machine needs no Rust toolchain and no network). Each step has a time
# limit and the whole check ends within GPU_CHECK_BUDGET seconds (default
# 470, inside 8 minutes); a step that fails or runs out of time is noted
# and the next one runs. Steps, each logged under OUTDIR/logs:
#
#   1. `braidworm info` (OUTDIR/info.txt; nvidia-smi's view too, if any)
#   2. the GPU test binaries with BRAIDWORM_REQUIRE_GPU=1, twice (the two
#      passes' verdicts are compared: repeatability)
#   3. `braidworm bench --variants V --backend gpu,cpu --displacements
#      workgroup,nodes --json` for each V of 1,64,256,1024,4096,16384 (a GPU
#      row with the substep's displacements in workgroup memory where a
#      robot fits and one with them in device memory, GPU_CHECK_DISPLACEMENTS),
#      one size per process so that a size that
#      runs out of time loses only itself (OUTDIR/bench.json: all sizes),
#      then `bench --control` at 1 and 256 robots (the cost of closed-loop
#      control, GPU_CHECK_CONTROL_VARIANTS)
#   4. a 10 s render at 30 fps (1280x720) on the GPU backend: its frame rate,
#      one PNG (OUTDIR/frame.png) and an MP4 (OUTDIR/worm.mp4: through
#      ffmpeg, else OpenCV's writer from the frames, else none)
#   5. `braidworm reproduce --quick --backend gpu` (OUTDIR/reproduce)
#
# OUTDIR/summary.txt is the short table; OUTDIR/gpu-check.tar.gz holds
# everything else but the MP4. With RETURN_DIR (the device tool's $OUT,
# which brings back at most 8 files), summary.txt, info.txt, bench.json,
# frame.png, worm.mp4 and gpu-check.tar.gz are copied there.
#
# --smoke: the same steps, shrunk to prove the script on a software
# adapter (lavapipe): bench sizes 1,4 of one frame, a 1 s render, the test
# binaries named in GPU_CHECK_TESTS only. Every setting can be overridden:
# GPU_CHECK_VARIANTS, GPU_CHECK_BENCH_ARGS, GPU_CHECK_DISPLACEMENTS, GPU_CHECK_RENDER_SECONDS,
# GPU_CHECK_TESTS (names from the bundle's tests.txt), GPU_CHECK_BUDGET,
# GPU_CHECK_T_INFO, _T_TESTS (each pass), _T_BENCH, _T_RENDER,
# _T_REPRODUCE (seconds), GPU_CHECK_BUNDLE.
set -uo pipefail

smoke=0
if [ "${1:-}" = --smoke ]; then
    smoke=1
    shift
fi
if [ $# -lt 1 ] || [ $# -gt 2 ]; then
    echo "usage: scripts/gpu-check.sh [--smoke] OUTDIR [RETURN_DIR]" >&2
    exit 2
fi
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root" || exit 1
mkdir -p "$1" || exit 1
out=$(cd "$1" && pwd)
ret=${2:-}
bundle=${GPU_CHECK_BUNDLE:-$root/.gpucheck}

if [ $smoke = 1 ]; then
    : "${GPU_CHECK_VARIANTS:=1,4}"
    : "${GPU_CHECK_BENCH_ARGS:=--frames 1 --repeats 1}"
    : "${GPU_CHECK_CONTROL_VARIANTS:=1}"
    : "${GPU_CHECK_RENDER_SECONDS:=1}"
    : "${GPU_CHECK_TESTS:=drag control pipe_route}"
    : "${GPU_CHECK_BUDGET:=1800}"
    : "${GPU_CHECK_T_TESTS:=600}"
    : "${GPU_CHECK_T_RENDER:=600}"
    : "${GPU_CHECK_T_REPRODUCE:=900}"
fi
variants=${GPU_CHECK_VARIANTS:-1,64,256,1024,4096,16384}
bench_args=${GPU_CHECK_BENCH_ARGS:-}
displacements=${GPU_CHECK_DISPLACEMENTS:-workgroup,nodes}
control_variants=${GPU_CHECK_CONTROL_VARIANTS:-1,256}
render_seconds=${GPU_CHECK_RENDER_SECONDS:-10}
budget=${GPU_CHECK_BUDGET:-470}
# The step limits add up to the budget: info 15 s, tests 2 x 80 s, bench
# 190 s (estimated from this project's 2-core figures, not yet measured
# there: 16384 prototypes take tens of seconds to build on one core and
# about a minute for the CPU backend's 7 frames on 16 cores; the sizes run
# smallest first, so a size that runs out of time loses only itself and
# the larger ones), render 45 s, reproduce 60 s.
t_info=${GPU_CHECK_T_INFO:-15}
t_tests=${GPU_CHECK_T_TESTS:-80}
t_bench=${GPU_CHECK_T_BENCH:-190}
t_render=${GPU_CHECK_T_RENDER:-45}
t_reproduce=${GPU_CHECK_T_REPRODUCE:-60}

started=$(date +%s)
mkdir -p "$out/logs" "$out/bench"
summary=$out/summary.txt
: >"$summary"
failures=0

note() { echo "$*" | tee -a "$summary"; }
elapsed() { echo $(($(date +%s) - started)); }
# The smaller of a step's own limit and what is left of the budget.
limit_of() {
    local left=$((budget - $(elapsed)))
    if [ "$1" -lt "$left" ]; then echo "$1"; else echo "$left"; fi
}
# step NAME LIMIT CMD...: CMD under `timeout`, its output in logs/NAME.log;
# one summary line with its outcome and seconds. Returns CMD's status.
step() {
    local name=$1 limit=$2 t0 rc what
    shift 2
    if [ "$limit" -le 0 ]; then
        note "$(printf '%-30s %-24s' "$name" "SKIPPED (budget spent)")"
        failures=$((failures + 1))
        return 125
    fi
    t0=$(date +%s)
    timeout -k 5 "$limit" "$@" >"$out/logs/$name.log" 2>&1
    rc=$?
    case $rc in
    0) what=ok ;;
    124 | 137) what="TIMEOUT (${limit} s)" ;;
    *) what="FAILED (exit $rc)" ;;
    esac
    [ $rc = 0 ] || failures=$((failures + 1))
    note "$(printf '%-30s %-24s %5d s' "$name" "$what" $(($(date +%s) - t0)))"
    return $rc
}

if [ ! -f "$bundle/bundle.tar.gz" ] || [ ! -f "$bundle/bundle.env" ]; then
    echo "gpu-check: no bundle in $bundle (run scripts/gpu-check-prepare.sh first)" >&2
    exit 1
fi
# shellcheck source=/dev/null
. "$bundle/bundle.env"
work=$(mktemp -d "${TMPDIR:-/tmp}/braidworm-gpu-check.XXXXXX")
tar -xzf "$bundle/bundle.tar.gz" -C "$work" || exit 1
bw=$work/bin/braidworm

note "braidworm GPU check ($([ $smoke = 1 ] && echo smoke || echo full)), $(date -u +%Y-%m-%dT%H:%M:%SZ)"
note "bundle: $GPU_CHECK_VERSION, commit $GPU_CHECK_COMMIT, built $GPU_CHECK_BUILT"
note "host: $(uname -srm), $(nproc) cores"

# The Vulkan loader, where the machine has none (device README).
if ! ldconfig -p | grep -q 'libvulkan\.so\.1'; then
    for f in "$bundle"/gl/*.deb; do dpkg -x "$f" /; done
    ldconfig
    note "vulkan: unpacked the loader from $(basename "$bundle")/gl"
fi
# NVIDIA's ICD where the loader's own folders do not list it.
nvidia_icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
if [ -z "${VK_DRIVER_FILES:-}" ] && [ -f "$nvidia_icd" ] &&
    ! grep -qls nvidia /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json 2>/dev/null; then
    export VK_DRIVER_FILES=$nvidia_icd
    export __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
    note "vulkan: VK_DRIVER_FILES=$VK_DRIVER_FILES"
fi
# The test binaries read tests/ and assets/ under the folder they were
# built in and run target/release/braidworm there: that folder is this
# checkout (a link where the paths differ).
manifest=$GPU_CHECK_MANIFEST_DIR
if [ "$manifest" != "$root" ]; then
    if [ ! -e "$manifest" ]; then
        mkdir -p "$(dirname "$manifest")" && ln -s "$root" "$manifest"
        note "tests: linked $manifest -> $root"
    elif [ "$(cd "$manifest" && pwd -P)" != "$(pwd -P)" ]; then
        note "tests: WARNING: $manifest exists and is not this checkout; tests read it"
    fi
fi
if [ ! -x "$manifest/target/release/braidworm" ]; then
    mkdir -p "$manifest/target/release" && cp "$bw" "$manifest/target/release/braidworm"
fi
note ""

# 1. The adapters.
step info "$(limit_of "$t_info")" "$bw" info
cp "$out/logs/info.log" "$out/info.txt"
if command -v nvidia-smi >/dev/null; then
    nvidia-smi >>"$out/info.txt" 2>&1
fi
grep -iE 'name|device type|backend|driver' "$out/info.txt" | head -n 8 | sed 's/^/    /' | tee -a "$summary"

# 2. The GPU tests, twice.
tests=${GPU_CHECK_TESTS:-$(cut -d' ' -f1 "$bundle/tests.txt" | tr '\n' ' ')}
export BRAIDWORM_REQUIRE_GPU=1
# tests/gpu_control.rs: the whole 256-robot batch of issue 15 on hardware
if [ $smoke = 0 ]; then
    export BRAIDWORM_GPU_CONTROL_ROBOTS=${BRAIDWORM_GPU_CONTROL_ROBOTS:-256}
fi
for pass in 1 2; do
    pass_end=$(($(elapsed) + $(limit_of "$t_tests")))
    while read -r name filter; do
        case " $tests " in *" $name "*) ;; *) continue ;; esac
        args=()
        [ -n "$filter" ] && args=(--exact "$filter")
        step "tests$pass-$name" "$(limit_of $((pass_end - $(elapsed))))" \
            "$work/tests/$name" "${args[@]}"
        grep -h '^test result:' "$out/logs/tests$pass-$name.log" | sed 's/^/    /' >>"$summary"
    done <"$bundle/tests.txt"
done
unset BRAIDWORM_REQUIRE_GPU
# Repeatability: the same verdict for every test in both passes.
verdicts() { grep -h -E '^test .* \.\.\. ' "$out"/logs/tests"$1"-*.log 2>/dev/null | sort; }
if [ "$(verdicts 1)" = "$(verdicts 2)" ]; then
    note "tests: both passes gave the same verdicts ($(verdicts 1 | grep -c ' ok$') ok, $(verdicts 1 | grep -vc ' ok$') not ok)"
else
    note "tests: the two passes DIFFER:"
    diff <(verdicts 1) <(verdicts 2) | sed 's/^/    /' | tee -a "$summary"
    failures=$((failures + 1))
fi
note ""

# 3. The bench, one batch size per process.
bench_end=$(($(elapsed) + $(limit_of "$t_bench")))
IFS=',' read -r -a sizes <<<"$variants"
for v in "${sizes[@]}"; do
    # shellcheck disable=SC2086
    step "bench-$v" "$(limit_of $((bench_end - $(elapsed))))" \
        "$bw" bench --variants "$v" --backend gpu,cpu --displacements "$displacements" \
        $bench_args --json "$out/bench/bench-$v.json"
done
# The cost of closed-loop control (the cam, the cam on 2-sector hoops, the
# heading controller: one frame per submission and the sensor report read
# back), in what is left of the bench's time.
# shellcheck disable=SC2086
step "bench-control" "$(limit_of $((bench_end - $(elapsed))))" \
    "$bw" bench --variants "$control_variants" --backend gpu --control $bench_args \
    --json "$out/bench/bench-control.json"
grep -h -E '^  (gpu|cpu) ' "$out"/logs/bench-*.log | sort -k2,2n -k1,1 | sed 's/^/    /' | tee -a "$summary"
python3 - "$out/bench.json" "$out"/bench/bench-*.json <<'EOF' || note "bench: could not merge the JSON files"
import json, sys
docs = [json.load(open(p)) for p in sys.argv[2:]]
merged = {k: v for d in docs for k, v in d.items() if k != "cases"}
merged["cases"] = sorted((c for d in docs for c in d["cases"]), key=lambda c: (c["variants"], c["backend"]))
json.dump(merged, open(sys.argv[1], "w"), indent=2)
EOF
note ""

# 4. A render on the GPU backend.
frames=$((render_seconds * 30))
video=()
if command -v ffmpeg >/dev/null; then video=(--video "$out/render/worm.mp4"); fi
render_t0=$(date +%s.%N)
if step render "$(limit_of "$t_render")" "$bw" render --backend gpu --duration "$render_seconds" \
    --fps 30 --width 1280 --height 720 --out "$out/render" "${video[@]}"; then
    note "$(awk -v f="$frames" -v t0="$render_t0" -v t1="$(date +%s.%N)" 'BEGIN {
        printf "    %d frames of 1280x720 in %.1f s: %.1f frames/s (simulation and encoding included)",
            f, t1 - t0, f / (t1 - t0) }')"
fi
mapfile -t pngs < <(find "$out/render" -name 'frame_*.png' 2>/dev/null | sort)
if [ "${#pngs[@]}" -gt 0 ]; then
    cp "${pngs[$((${#pngs[@]} / 2))]}" "$out/frame.png"
    if [ ! -f "$out/render/worm.mp4" ]; then
        python3 - "$out/render/worm.mp4" "${pngs[@]}" >>"$out/logs/render.log" 2>&1 <<'EOF'
import sys
import cv2
first = cv2.imread(sys.argv[2])
h, w = first.shape[:2]
writer = cv2.VideoWriter(sys.argv[1], cv2.VideoWriter_fourcc(*"mp4v"), 30, (w, h))
for path in sys.argv[2:]:
    writer.write(cv2.imread(path))
writer.release()
EOF
        if [ -s "$out/render/worm.mp4" ]; then
            note "    worm.mp4: written by OpenCV from the frames (no ffmpeg here)"
        else
            note "    no MP4: neither ffmpeg nor python3's cv2 here"
        fi
    fi
    [ -f "$out/render/worm.mp4" ] && mv "$out/render/worm.mp4" "$out/worm.mp4"
    # one frame is kept (frame.png); the others would swell the archive
    rm -f "${pngs[@]}"
fi
note ""

# 5. The paper's claims on the GPU backend.
step reproduce "$(limit_of "$t_reproduce")" "$bw" reproduce --quick --backend gpu --out "$out/reproduce"
if [ -f "$out/reproduce/report.md" ]; then
    grep -E '^\| ' "$out/reproduce/report.md" | head -n 14 | sed 's/^/    /' >>"$summary"
fi
note ""

note "$(printf 'done in %d s; %d step(s) failed, timed out or were skipped' "$(elapsed)" "$failures")"
tar -czf "$work/gpu-check.tar.gz" -C "$out" --exclude=worm.mp4 . && mv "$work/gpu-check.tar.gz" "$out/"
if [ -n "$ret" ]; then
    mkdir -p "$ret"
    for f in summary.txt info.txt bench.json frame.png worm.mp4 gpu-check.tar.gz; do
        [ -f "$out/$f" ] && cp "$out/$f" "$ret/"
    done
fi
rm -rf "$work"
[ $failures = 0 ]
