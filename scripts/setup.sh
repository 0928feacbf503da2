#!/usr/bin/env bash
# Installs what the web build, `scripts/serve.sh` and `scripts/test.sh` need, skipping what is
# already there (safe to rerun; a second run installs nothing):
#   * Debian packages: a C toolchain, headless Chromium, Xvfb, Mesa's Vulkan/GL software
#     renderers (lavapipe, llvmpipe), ImageMagick, a font (apt-get; sudo when not root);
#   * the Rust wasm32-unknown-unknown target and the rustfmt and clippy components (rustup);
#   * trunk 0.21.14 and wasm-bindgen-cli at the wasm-bindgen version of Cargo.lock (cargo
#     install, side by side and built cheaply: see below);
#   * npm's binaryen (wasm-opt) and playwright-core in tests/browser (npm ci).
# Needs rustup, cargo, Node.js >= 20 and npm already installed.
#
# `setup.sh --web` (what scripts/serve.sh runs) installs only what building and serving the
# web app needs: of the Debian packages just the C toolchain, so no root is needed when that
# is there.
set -euo pipefail

web_only=false
case "${1:-}" in
  --web) web_only=true ;;
  "") ;;
  *)
    echo "usage: scripts/setup.sh [--web]" >&2
    exit 2
    ;;
esac

# shellcheck source=scripts/env.sh
. "$(dirname "$0")/env.sh"
cd "$AUVLAB_ROOT"

say() { printf '[setup] %s\n' "$*"; }
die() {
  printf '[setup] ERROR: %s\n' "$*" >&2
  exit 1
}

# ---------------------------------------------------------------------------------------------
# Prerequisites this script does not install.

missing=()
for tool in rustup cargo node npm; do
  command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
if [ "${#missing[@]}" -gt 0 ]; then
  die "missing: ${missing[*]}.
  Rust: install rustup from https://rustup.rs (then open a new shell or run: . \"\$HOME/.cargo/env\").
  Node.js >= 20 with npm (Debian 12's own nodejs is 18, too old for playwright-core)."
fi
node_major=$(node -p 'process.versions.node.split(".")[0]')
[ "$node_major" -ge 20 ] || die "Node.js $(node --version) is too old: playwright-core 1.64 needs Node.js >= 20"

# ---------------------------------------------------------------------------------------------
# Debian packages.

apt_packages=(
  # Linker and C compiler for cargo (cc crate), pkg-config for -sys crates.
  build-essential pkg-config
)
if ! $web_only; then
  apt_packages+=(
    # Headless browser test: Chromium draws the app with WebGL2 on SwiftShader (driven by
    # playwright-core, no chromedriver).
    chromium
    # A virtual X display for the desktop app and the GUI tests, and the libraries winit
    # loads at run time for X11.
    xvfb xauth libxkbcommon-x11-0 libx11-xcb1 libxcursor1 libxrandr2 libxi6
    # wgpu's software renderers: Vulkan (lavapipe) and GL/EGL (llvmpipe).
    mesa-vulkan-drivers libvulkan1 libgl1-mesa-dri libegl1
    # Icon drawing (scripts/make-icon.sh) and a font for Chromium.
    imagemagick fonts-dejavu-core
  )
fi
if command -v dpkg-query >/dev/null 2>&1; then
  need=()
  for p in "${apt_packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
      need+=("$p")
    fi
  done
  if [ "${#need[@]}" -gt 0 ]; then
    if [ "$(id -u)" -eq 0 ]; then
      sudo=()
    elif command -v sudo >/dev/null 2>&1; then
      # Not -n: a person may type a password; in CI this runs as root.
      sudo=(sudo)
    else
      die "need root or sudo to install Debian packages: ${need[*]}"
    fi
    say "installing Debian packages: ${need[*]}"
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${need[@]}"
  else
    say "Debian packages: all present"
  fi
else
  say "WARNING: not a Debian system (no dpkg-query): install the equivalents of these yourself: ${apt_packages[*]}"
fi

# ---------------------------------------------------------------------------------------------
# Rust toolchain pieces.

if rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  say "rustup target wasm32-unknown-unknown: present"
else
  say "installing rustup target wasm32-unknown-unknown"
  rustup target add wasm32-unknown-unknown
fi
for component in rustfmt clippy; do
  if rustup component list --installed | grep -q "^$component"; then
    say "rustup component $component: present"
  else
    say "installing rustup component $component"
    rustup component add "$component"
  fi
done

# trunk and wasm-bindgen-cli, built side by side (with the web app's first build beside them
# for `--web`: it needs neither tool). Neither tool needs speed: trunk copies files and serves,
# and wasm-bindgen takes ~3 s a build at opt-level 1 against ~2 s at 3. So both are built
# cheaply: opt-level 1, no LTO, 16 codegen units, and without their default features (update
# check and TLS: Trunk runs offline here and downloads nothing). Trunk's own release profile
# (fat LTO, one codegen unit) made it the slowest step of a cold start (25 min; 11 min so, on a
# busy machine; issue 30, README).
cheap_install=(env CARGO_PROFILE_RELEASE_OPT_LEVEL=1 CARGO_PROFILE_RELEASE_LTO=false
  CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 CARGO_PROFILE_RELEASE_DEBUG=false)
log_dir=$AUVLAB_ROOT/target/setup-logs
jobs_names=()
jobs_pids=()
# background NAME COMMAND...: runs the command with its output in target/setup-logs/NAME.log.
background() {
  local name=$1
  shift
  mkdir -p "$log_dir"
  "$@" >"$log_dir/$name.log" 2>&1 &
  jobs_names+=("$name")
  jobs_pids+=("$!")
}

# trunk: 0.22 needs a newer rustc than ours; --locked builds with trunk's own lock file.
if [ "$(trunk --version 2>/dev/null || true)" = "trunk $AUVLAB_TRUNK_VERSION" ]; then
  say "trunk $AUVLAB_TRUNK_VERSION: present"
else
  say "installing trunk $AUVLAB_TRUNK_VERSION (found: $(trunk --version 2>/dev/null || echo none); log: target/setup-logs/trunk.log)"
  background trunk "${cheap_install[@]}" \
    cargo install trunk --version "$AUVLAB_TRUNK_VERSION" --locked --no-default-features
fi

# wasm-bindgen-cli must match the wasm-bindgen crate exactly (Trunk runs offline and checks).
# Not --locked: the CLI's own lock file of that release does not build with current rustc.
# Instead the resolver prefers dependency versions whose rust-version our rustc meets, so a
# newer dependency release on crates.io cannot break a fresh install.
wb_version=$(auvlab_wasm_bindgen_version)
[ -n "$wb_version" ] || die "could not read the wasm-bindgen version from Cargo.lock"
if [ "$(wasm-bindgen --version 2>/dev/null || true)" = "wasm-bindgen $wb_version" ]; then
  say "wasm-bindgen-cli $wb_version: present"
else
  say "installing wasm-bindgen-cli $wb_version (found: $(wasm-bindgen --version 2>/dev/null || echo none); log: target/setup-logs/wasm-bindgen.log)"
  background wasm-bindgen "${cheap_install[@]}" CARGO_RESOLVER_INCOMPATIBLE_RUST_VERSIONS=fallback \
    cargo install wasm-bindgen-cli --version "$wb_version" --no-default-features --force
fi

# The first `trunk serve` build is this cargo command (Trunk adds --offline and --manifest-path,
# which change nothing it builds), so Trunk then finds it done.
if $web_only && [ "${#jobs_pids[@]}" -gt 0 ]; then
  say "building the web app (debug) beside them (log: target/setup-logs/web-build.log)"
  background web-build cargo build --target wasm32-unknown-unknown --bin auvlab
fi

failed=()
for i in "${!jobs_pids[@]}"; do
  if ! wait "${jobs_pids[$i]}"; then
    failed+=("${jobs_names[$i]}")
    echo "---- target/setup-logs/${jobs_names[$i]}.log (last 30 lines) ----" >&2
    tail -n 30 "$log_dir/${jobs_names[$i]}.log" >&2
  fi
done
[ "${#failed[@]}" -eq 0 ] || die "failed: ${failed[*]} (logs above and in target/setup-logs/)"
[ "${#jobs_pids[@]}" -eq 0 ] || say "built: ${jobs_names[*]}"

# ---------------------------------------------------------------------------------------------
# npm: wasm-opt (binaryen) and playwright-core, at the versions of tests/browser/package-lock.json.

npm_ok() {
  local dir=tests/browser/node_modules
  [ -x "$dir/.bin/wasm-opt" ] || return 1
  local want
  for pkg in binaryen playwright-core; do
    want=$(node -p "require('./tests/browser/package-lock.json').packages['node_modules/$pkg'].version" 2>/dev/null) || return 1
    [ "$(node -p "require('./$dir/$pkg/package.json').version" 2>/dev/null)" = "$want" ] || return 1
  done
}
if npm_ok; then
  say "npm packages (binaryen, playwright-core): present"
else
  say "installing npm packages in tests/browser (npm ci)"
  (cd tests/browser && npm ci --no-audit --no-fund)
fi

say "versions: $(rustc --version); $(trunk --version); $(wasm-bindgen --version); wasm-opt $(wasm-opt --version | awk '{print $3}'); node $(node --version)"
say "done"
