# Sourced by setup.sh, serve.sh and test.sh: the repository root and the PATH they use.
# shellcheck shell=bash

AUVLAB_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export AUVLAB_ROOT

# rustup's cargo (a fresh login shell may not have ~/.cargo/bin on PATH yet).
if ! command -v cargo >/dev/null 2>&1 && [ -f "$HOME/.cargo/env" ]; then
  # shellcheck disable=SC1091
  . "$HOME/.cargo/env"
fi
case ":$PATH:" in
  *":${CARGO_HOME:-$HOME/.cargo}/bin:"*) ;;
  *) [ -d "${CARGO_HOME:-$HOME/.cargo}/bin" ] && PATH="${CARGO_HOME:-$HOME/.cargo}/bin:$PATH" ;;
esac

# wasm-opt from npm's binaryen (Debian's binaryen 108 breaks the build): first on PATH, so
# that Trunk (offline mode) finds it.
PATH="$AUVLAB_ROOT/tests/browser/node_modules/.bin:$PATH"
export PATH

# The wasm-bindgen version in Cargo.lock; Trunk needs wasm-bindgen-cli at exactly this version.
auvlab_wasm_bindgen_version() {
  awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' \
    "$AUVLAB_ROOT/Cargo.lock"
}

# trunk 0.22 needs a newer rustc than 1.95.
export AUVLAB_TRUNK_VERSION=0.21.14
