#!/usr/bin/env bash
# Renders every sample model in ../shared/assets-ref with `yamidama render` into docs/gallery/
# and writes docs/gallery.md, our render beside the model's reference screenshot (which stays
# in ../shared and is linked, never copied). Run through `make gallery`.
set -euo pipefail
. "$(dirname "$0")/progress.sh"
bin=${1:?usage: tools/gallery.sh path/to/yamidama}
ref=${ASSETS_REF:-../shared/assets-ref}
mkdir -p docs/gallery
{
  echo "# Gallery: the glTF sample models"
  echo
  echo "Each model of \`../shared/assets-ref\` rendered headless by \`yamidama render --scene FILE"
  echo "--size 256x192\` (left), beside the reference screenshot shipped with the model (right, linked"
  echo "from \`../shared\`; it shows only where that folder sits beside the checkout). Compare by eye: they"
  echo "are lit differently (point lights are drawn once tiled lighting lands), and animated models"
  echo "are shown at the start of their first clip. Regenerate with \`make gallery\`."
  echo
  echo "| model | ours | reference |"
  echo "| --- | --- | --- |"
} > docs/gallery.md
# The models first, so that each line can say how far along it is.
models=()
for dir in "$ref"/*/; do
  name=$(basename "$dir")
  case "$name" in _*) continue ;; esac
  file=$(ls "$dir"glTF-Binary/*.glb 2>/dev/null | head -n1 || true)
  [ -n "$file" ] || file=$(ls "$dir"glTF/*.gltf 2>/dev/null | head -n1 || true)
  [ -n "$file" ] || continue
  models+=("$dir|$file")
done
k=0
for m in "${models[@]}"; do
  dir=${m%%|*} file=${m#*|}
  name=$(basename "$dir")
  k=$((k + 1))
  progress "$k" "${#models[@]}" "$name"
  if "$bin" render --scene "$file" --size 256x192 --out "docs/gallery/$name.png" > /dev/null 2> "/tmp/gallery-$name.log"; then
    ours="![](gallery/$name.png)"
  else
    ours="not rendered: $(tail -n1 "/tmp/gallery-$name.log")"
  fi
  shot=$(ls "$dir"screenshot/screenshot.* 2>/dev/null | head -n1 || true)
  refcell=""
  [ -n "$shot" ] && refcell="<img src=\"../../shared/assets-ref/$name/screenshot/$(basename "$shot")\" width=\"256\">"
  echo "| $name | $ours | $refcell |" >> docs/gallery.md
done
