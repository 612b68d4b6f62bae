#!/usr/bin/env bash
# scripts/gpu-check-prepare.sh [BUNDLE]: builds, on this machine, everything
# scripts/gpu-check.sh runs on a GPU machine that has no Rust toolchain and
# no network (issue 18), and gathers it into the folder BUNDLE (default
# `.gpucheck` in the repository root, ignored by git) for the device tool
# to carry:
#
#   BUNDLE/bundle.tar.gz   bin/braidworm and tests/<name>: the release
#                          binary and the GPU test binaries of
#                          `cargo test --release --no-run`, stripped
#   BUNDLE/bundle.env      the commit, the build's CARGO_MANIFEST_DIR (the
#                          test binaries read tests/ and assets/ there and
#                          run target/release/braidworm under it), the date
#   BUNDLE/tests.txt       one line per test binary: its name, then the
#                          libtest filter it runs with (none: every test)
#   BUNDLE/gl/*.deb        the Vulkan loader and GL dispatch packages
#                          (amd64) that gpu-check.sh unpacks where
#                          `ldconfig -p` shows no libvulkan
#
# Run it from the checkout that the device tool sends (its README: the
# checkout the session was started in), after committing: the bundle
# records the commit it was built from. Heavy: it builds in release.
set -euo pipefail

root=$(git rev-parse --show-toplevel)
cd "$root"
bundle=${1:-.gpucheck}
case "$bundle" in
/*) ;;
*) bundle="$root/$bundle" ;;
esac

# The GPU test binaries: every tests/*.rs that opens the GPU through
# tests/support/gpu.rs. Those that are mostly CPU tests run only their GPU
# tests (exact names); the others run whole.
declare -A only=(
    [control]=closed_loop_robots_run_on_the_cpu_and_the_gpu_backend_refuses_them
    [drag]=the_drag_kernel_computes_the_cpu_numbers
    [pipe_route]=a_route_runs_on_the_cpu_reference_with_a_warning
)
mapfile -t names < <(grep -l 'support::gpu' tests/*.rs | sed 's#tests/##; s#\.rs$##' | sort)
if [ "${#names[@]}" -eq 0 ]; then
    echo "gpu-check-prepare: no GPU test in tests/*.rs" >&2
    exit 1
fi
echo "gpu-check-prepare: GPU test binaries: ${names[*]}"

args=()
for n in "${names[@]}"; do args+=(--test "$n"); done
nice -n 10 cargo build --release --bin braidworm
json=$(mktemp)
trap 'rm -f "$json"' EXIT
nice -n 10 cargo test --release --no-run --message-format=json "${args[@]}" >"$json"

stage=$(mktemp -d)
trap 'rm -f "$json"; rm -rf "$stage"' EXIT
mkdir -p "$stage/bin" "$stage/tests"
strip -o "$stage/bin/braidworm" target/release/braidworm
: >"$stage/tests.txt"
for n in "${names[@]}"; do
    exe=$(jq -r --arg n "$n" 'select(.reason == "compiler-artifact" and .target.name == $n
        and (.target.kind | index("test")) and .executable != null) | .executable' "$json" | tail -n 1)
    if [ -z "$exe" ] || [ ! -x "$exe" ]; then
        echo "gpu-check-prepare: no executable for tests/$n.rs" >&2
        exit 1
    fi
    strip -o "$stage/tests/$n" "$exe"
    printf '%s %s\n' "$n" "${only[$n]:-}" >>"$stage/tests.txt"
done

rm -rf "$bundle"
mkdir -p "$bundle/gl"
tar -czf "$bundle/bundle.tar.gz" -C "$stage" bin tests
cp "$stage/tests.txt" "$bundle/tests.txt"
commit=$(git rev-parse HEAD)
if ! git diff --quiet HEAD -- . ':!.gpucheck'; then
    commit="$commit-dirty"
fi
{
    echo "GPU_CHECK_COMMIT=$commit"
    echo "GPU_CHECK_MANIFEST_DIR=$root"
    echo "GPU_CHECK_BUILT=$(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "GPU_CHECK_VERSION=\"$(target/release/braidworm --version)\""
} >"$bundle/bundle.env"

# The Vulkan loader (and the GL dispatch libraries the device README lists)
# for amd64, downloaded with apt into a private list folder.
lists=$(mktemp -d)
o=(-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 "-oDir::State::Lists=$lists")
mkdir -p "$lists/partial"
apt-get "${o[@]}" update -qq
(cd "$bundle/gl" && apt-get "${o[@]}" download -qq \
    libvulkan1 libegl1 libglvnd0 libopengl0 libgl1 libglx0 libgles2 2>&1 |
    grep -v 'unsandboxed' || true)
rm -rf "$lists"
ls "$bundle"/gl/libvulkan1_*.deb >/dev/null

# The ignore rule, so the bundle never lands in a commit.
if ! git check-ignore -q "$bundle/bundle.env"; then
    echo "gpu-check-prepare: warning: $bundle is not ignored by git" >&2
fi
du -sh "$bundle"
echo "gpu-check-prepare: carry '${bundle#"$root"/}' and run: bash scripts/gpu-check.sh OUTDIR"
