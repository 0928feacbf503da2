#!/usr/bin/env bash
# Draws assets/icon-256.png (a stylised yellow AUV on dark blue) with ImageMagick's `convert`
# (apt package imagemagick). The PNG is committed; rerun this only to change the icon.
set -euo pipefail
cd "$(dirname "$0")/.."
out=assets/icon-256.png
convert -size 256x256 xc:none \
  -fill '#0b1f3a' -draw 'roundrectangle 0,0 255,255 40,40' \
  -fill '#16365f' -draw 'circle 200,60 208,60' -draw 'circle 222,88 227,88' -draw 'circle 186,40 190,40' \
  -fill '#1d4b80' -draw 'rectangle 16,196 240,200' \
  -fill '#8a97a8' -draw 'rectangle 20,110 30,146' \
  -fill '#d9a406' -draw 'polygon 58,106 44,74 60,74 84,106' -draw 'polygon 58,150 44,182 60,182 84,150' \
  -fill '#f5c518' -draw 'polygon 80,104 32,116 32,140 80,152' \
  -fill '#f5c518' -draw 'roundrectangle 70,100 226,156 28,28' \
  -fill '#0b1f3a' -draw 'rectangle 150,100 158,156' \
  -fill '#ffe680' -draw 'roundrectangle 84,108 200,116 4,4' \
  -fill '#0b1f3a' -draw 'circle 206,128 214,128' \
  -fill '#7fd3ff' -draw 'circle 206,128 210,128' \
  -strip -depth 8 "PNG32:$out"
identify "$out"
