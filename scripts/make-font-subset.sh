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
# egui's own text fonts (Ubuntu Light, Hack; from the epaint_default_fonts crate, licences
# in assets/fonts/LICENSE-*.txt), cut to Latin, Greek, punctuation, arrows and mathematical
# operators: the app embeds these instead of egui's full default fonts (web build size).
egui_fonts=$(ls -d ~/.cargo/registry/src/*/epaint_default_fonts-0.37.0/fonts | head -1)
text_ranges="U+0020-007E,U+00A0-017F,U+0300-036F,U+0370-03FF,U+2000-206F,U+2070-209F,U+20AC,U+2100-214F,U+2190-21FF,U+2200-22FF,U+25A0-25FF,U+FFFD"
pyftsubset "$egui_fonts/Ubuntu-Light.ttf" --unicodes="$text_ranges" --layout-features='*' --output-file=assets/fonts/Ubuntu-Light-subset.ttf
pyftsubset "$egui_fonts/Hack-Regular.ttf" --unicodes="$text_ranges" --layout-features='*' --output-file=assets/fonts/Hack-Regular-subset.ttf
cp "$egui_fonts/egui-icons.ttf" assets/fonts/egui-icons.ttf
ls -l assets/fonts/*.ttf
