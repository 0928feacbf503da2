#!/usr/bin/env bash
# Serves the web app with live reload: installs what is missing (scripts/setup.sh --web: the
# web build's tools only, not the test suite's browser and display packages), then runs
# `trunk serve` (a dev build, no wasm-opt) on http://127.0.0.1:8080. Extra arguments go to
# trunk, e.g. `scripts/serve.sh --release` or `scripts/serve.sh --port 8081`.
set -euo pipefail

# shellcheck source=scripts/env.sh
. "$(dirname "$0")/env.sh"
cd "$AUVLAB_ROOT"

scripts/setup.sh --web

cat <<'MSG'

  auvlab web app: http://127.0.0.1:8080 (once Trunk says "server listening"; the first build
  takes a few minutes). Ctrl-C stops the server.
  The desktop app instead: cargo run --release

MSG
exec trunk serve "$@"
