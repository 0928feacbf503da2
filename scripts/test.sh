#!/usr/bin/env bash
# The whole check, as CI runs it (.ci/run): formatting, clippy (native and wasm32), the
# headless-core guard, the native tests, the release web build with its size budget, and the
# headless-Chromium smoke test of that build against the native CLI. Stages run one after the
# other (CI machines have 2 cores) and print their times; the first failure stops the run.
# Also clippy and the tests without the `gui` feature, and the docs with warnings denied.
# It starts with scripts/setup.sh, which installs what is missing (a no-op, ~2 s, when all is
# there), so that it works on a fresh machine.
set -euo pipefail

# shellcheck source=scripts/env.sh
. "$(dirname "$0")/env.sh"
cd "$AUVLAB_ROOT"

# gzip'd wasm budget (bytes): 3.0 MB since the script controllers' engine (issue 29, which
# allows it with a measurement: 2.45 MB before, 2.78 MB with Rhai and the LMI solver; README,
# Development).
WASM_GZIP_MAX=$((3000 * 1000))
OUT=tests/browser/out
mkdir -p "$OUT"

timings=()
current=""
run_start=$SECONDS

on_exit() {
  local rc=$?
  echo
  echo "==== stage times ===="
  local t
  for t in "${timings[@]}"; do echo "  $t"; done
  if [ "$rc" -ne 0 ] && [ -n "$current" ]; then
    echo "  $current: FAILED after $((SECONDS - stage_start)) s"
    echo "==== scripts/test.sh FAILED in stage '$current' (exit $rc), total $((SECONDS - run_start)) s ===="
  elif [ "$rc" -eq 0 ]; then
    echo "==== scripts/test.sh passed, total $((SECONDS - run_start)) s ===="
  fi
}
trap on_exit EXIT

# stage NAME COMMAND...: runs the command, records its time.
stage() {
  current=$1
  shift
  echo
  echo "==== $current ===="
  stage_start=$SECONDS
  "$@"
  timings+=("$(printf '%-28s %5d s' "$current:" $((SECONDS - stage_start)))")
  current=""
}

# The headless core (crates/auvlab-core/, its own crate, whose Cargo.toml lists no GUI or web crates)
# must also stay free of clocks and threads, so that it runs the same natively, in wasm and in
# tests.
core_guard() {
  local pattern='use egui|use eframe|egui_plot|\begui::|\beframe::|web_sys|js_sys|wasm_bindgen|Instant::now|SystemTime::now|std::thread'
  if grep -rnE "$pattern" crates/auvlab-core/; then
    echo "crates/auvlab-core/ must not use GUI/web crates, clocks or threads (the lines above match: $pattern)" >&2
    return 1
  fi
  echo "crates/auvlab-core/ is free of GUI/web crates, clocks and threads"
}

# limit MINUTES COMMAND...: runs the command, failing it (with a message) if it takes longer,
# so that a hung stage reports itself instead of running into CI's 90-minute kill. The limits
# are several times what a cold run takes on 2 cores.
limit() {
  local minutes=$1
  shift
  local rc=0
  timeout --kill-after=30s "${minutes}m" "$@" || rc=$?
  if [ "$rc" -eq 124 ] || [ "$rc" -eq 137 ]; then
    echo "timed out after $minutes min (hung?): $*" >&2
  fi
  return "$rc"
}

# The native tests, on a virtual X display so that GUI snapshot tests (egui_kittest on wgpu,
# software Vulkan/GL from Mesa) can open one.
native_tests() {
  # A private runtime dir: without one the Vulkan/Wayland client code logs
  # "XDG_RUNTIME_DIR is invalid or not set" (harmless, but noise).
  local runtime_dir
  runtime_dir=$(mktemp -d)
  XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$runtime_dir}" limit 50 xvfb-run -a -s '-screen 0 1280x800x24' cargo test
  rm -rf "$runtime_dir"
}

# The headless CLI (no GUI dependencies; own target dir so that the GUI release build in
# target/release stays) and its metrics of the comb scenario, for the browser cross-check.
native_metrics() {
  cargo build --release --no-default-features --target-dir target/headless
  local cli=target/headless/release/auvlab
  "$cli" config --preset comb >"$OUT/native-comb-config.json"
  "$cli" run --config "$OUT/native-comb-config.json" --format json >"$OUT/native-comb-metrics.json"
  # The browser test's 1,000-run worker sweep, timed natively on all cores for comparison.
  local start end
  start=$(date +%s.%N)
  "$cli" sweep --config "$OUT/native-comb-config.json" --x delay=0:2:40 --y lambda=0.1:3:25 \
    --out "$OUT/native-sweep.csv"
  end=$(date +%s.%N)
  awk -v s="$start" -v e="$end" -v t="$(nproc)" \
    'BEGIN { printf "{\"runs\": 1000, \"seconds\": %.3f, \"threads\": %d}\n", e - s, t }' >"$OUT/native-sweep.json"
  echo "wrote $OUT/native-comb-config.json, $OUT/native-comb-metrics.json and $OUT/native-sweep.json: $(cat "$OUT/native-sweep.json")"
  # Theorem 2's observer design for both presets with the LMI gains, natively, for the
  # browser's wasm design to equal (issue 27).
  local preset
  for preset in comb hexagon; do
    "$cli" config --preset "$preset" |
      python3 -c 'import json, sys; c = json.load(sys.stdin); c["observer"]["gains"] = "lmi"; json.dump(c, sys.stdout, indent=2)' \
        >"$OUT/native-$preset-lmi-config.json"
    "$cli" stability --config "$OUT/native-$preset-lmi-config.json" --format json >"$OUT/native-$preset-lmi-stability.json"
  done
}

web_build() {
  if ! limit 40 trunk build --release; then
    # Trunk picks the wasm by target name; a cdylib lib named like the bin gives two.
    if cargo metadata --no-deps --format-version 1 2>/dev/null |
      grep -q '"kind":\["cdylib"'; then
      echo "hint: Cargo.toml's [lib] has crate-type cdylib and the lib and the bin are both named auvlab:" >&2
      echo "      Trunk then finds two auvlab.wasm artifacts. The bin is the web entry point; the lib" >&2
      echo "      needs only crate-type = [\"rlib\"]." >&2
    fi
    return 1
  fi
}

wasm_size() {
  local wasm
  wasm=$(ls dist/*_bg.wasm)
  local raw gz
  raw=$(wc -c <"$wasm")
  gz=$(gzip -9c "$wasm" | wc -c)
  awk -v f="$wasm" -v raw="$raw" -v gz="$gz" -v max="$WASM_GZIP_MAX" 'BEGIN {
    printf "wasm %s: %d bytes raw (%.2f MB), %d bytes gzip -9 (%.2f MB); budget %.1f MB gzip\n",
      f, raw, raw / 1e6, gz, gz / 1e6, max / 1e6 }'
  if [ "$gz" -gt "$WASM_GZIP_MAX" ]; then
    echo "the gzip'd wasm is over budget" >&2
    return 1
  fi
}

browser_test() {
  limit 10 node tests/browser/smoke.mjs --dist dist \
    --native-config "$OUT/native-comb-config.json" \
    --native-metrics "$OUT/native-comb-metrics.json" \
    --native-sweep "$OUT/native-sweep.json"
  limit 5 node tests/browser/observer_lmi.mjs --dist dist \
    "$OUT/native-comb-lmi-config.json" "$OUT/native-comb-lmi-stability.json" \
    "$OUT/native-hexagon-lmi-config.json" "$OUT/native-hexagon-lmi-stability.json"
  limit 10 node tests/browser/script_editor.mjs --dist dist
}

stage "setup" scripts/setup.sh
stage "cargo fmt --check" cargo fmt --check
stage "clippy (native)" cargo clippy --all-targets -- -D warnings
# wasm32: the library and the binary only. --all-targets would also build the tests, whose
# dev-dependencies do not compile for wasm32 (proptest's default fork feature pulls in
# wait-timeout, which has no wasm32 implementation).
stage "clippy (wasm32)" cargo clippy --lib --bins --target wasm32-unknown-unknown -- -D warnings
stage "clippy (headless)" cargo clippy --all-targets --no-default-features -- -D warnings
stage "core guard" core_guard
# No import loop among sibling modules, no function over 80 lines outside marked data
# tables, at most 5 cfg(target_arch) lines in src/app/ (issue 26; the script's docs say how).
stage "structure" python3 scripts/structure.py
stage "cargo doc" env RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet
stage "cargo test (native)" native_tests
# The headless build's tests: the core, the CLI and the figures without the `gui` feature
# (the GUI tests are compiled out there).
stage "cargo test (headless)" limit 30 cargo test --no-default-features --quiet
stage "native CLI metrics" native_metrics
stage "trunk build --release" web_build
stage "wasm size" wasm_size
stage "browser smoke test" browser_test
