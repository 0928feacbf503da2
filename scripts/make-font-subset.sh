#!/usr/bin/env bash
# Regenerates assets/fonts/*.ttf: small subsets of DejaVu Sans / Sans Mono (Debian package
# fonts-dejavu-core; DejaVu fonts licence, see assets/fonts/LICENSE-DejaVu.txt) with the
# mathematical symbols, sub/superscripts and combining accents the dashboard's labels use
# (Φ̂, ᵀ, ‖·‖, ⊘, β₁, …) and egui's bundled fonts lack. Needs: pip install fonttools.
set -euo pipefail
cd "$(dirname "$0")/.."
ranges="U+0300-036F,U+1D00-1DBF,U+2000-206F,U+2070-209F,U+2100-214F,U+2190-21FF,U+2200-22FF,U+2300-23FF,U+25A0-25FF"
src=/usr/share/fonts/truetype/dejavu
pyftsubset "$src/DejaVuSans.ttf" --unicodes="$ranges" --output-file=assets/fonts/DejaVuSans-math.ttf --no-hinting --desubroutinize
pyftsubset "$src/DejaVuSansMono.ttf" --unicodes="$ranges,U+0391-03C9" --output-file=assets/fonts/DejaVuSansMono-math.ttf --no-hinting --desubroutinize
ls -l assets/fonts/*.ttf
