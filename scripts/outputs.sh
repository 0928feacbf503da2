#!/usr/bin/env bash
# Writes every headless output of the CLI (exports, tables, figures) into DIR, so that a
# refactoring can be checked byte for byte: run it before and after, then `diff -r OLD NEW`.
# Usage: scripts/outputs.sh DIR [AUVLAB_BINARY]   (default: builds the headless release CLI)
# Sized for 2 cores: small batch studies, about a minute in all.
set -euo pipefail

# shellcheck source=scripts/env.sh
. "$(dirname "$0")/env.sh"
out=${1:?usage: scripts/outputs.sh DIR [AUVLAB_BINARY]}
cli=${2:-}
if [ -z "$cli" ]; then
  (cd "$AUVLAB_ROOT" && cargo build --quiet --release --no-default-features --target-dir target/headless)
  cli="$AUVLAB_ROOT/target/headless/release/auvlab"
fi
mkdir -p "$out"
cd "$out"

for preset in comb hexagon; do
  "$cli" config --preset "$preset" >"config-$preset.json"
  "$cli" run --config "config-$preset.json" --format json >"run-$preset.json"
  "$cli" run --config "config-$preset.json" --format csv --out "run-$preset.csv"
  "$cli" stability --config "config-$preset.json" --format json >"stability-$preset.json"
  "$cli" stability --preset "$preset" --format text >"stability-$preset.txt"
done
"$cli" reproduce --format text >reproduce.txt
"$cli" reproduce --format json >reproduce.json
"$cli" reproduce --format json --runs 4 --seed 3 >reproduce-runs.json
"$cli" ablation --runs 2 --seed 1 --format md >ablation.md
"$cli" ablation --runs 2 --seed 1 --format json >ablation.json
"$cli" family --runs 4 --seed 1 --format md >family.md
"$cli" family --runs 4 --seed 1 --format json >family.json
"$cli" params --format json >params.json
"$cli" params --format text >params.txt
"$cli" params --format md >params.md
"$cli" lessons --format json >lessons.json
"$cli" lessons --format text >lessons.txt
"$cli" sweep --config config-comb.json --x delay=0:2:3 --y lambda=0.1:3:3 --out sweep.csv
"$cli" sweep --preset hexagon --x current_speed=0:0.3:2 --y mu=0.5:2:2 --format json >sweep.json
"$cli" montecarlo --config config-comb.json --runs 6 --seed 2 --format csv >montecarlo.csv
"$cli" montecarlo --preset hexagon --runs 4 --seed 2 --current-speed 0:0.2 --delay-jitter 0.1 --format json >montecarlo.json
"$cli" figures --out figures >/dev/null
echo "wrote $(find . -type f | wc -l) files to $out"
