#!/usr/bin/env bash
# The layers of src/ (docs/architecture.md): each folder may include only the folders listed
# for it here, so the include graph has no arrow back up. Exit 1 naming each include that
# crosses a layer it may not.
set -euo pipefail
src="$1/src"
declare -A allowed=(
  [util]=""
  [sim]=""
  [plot]=""
  [record]=""
  [render]="plot"
  [scene]="sim render util"
  [io]="sim util"
  [analysis]="sim"
  [experiment]="sim plot"
  [pipeline]="sim scene io render record analysis util"
  [serve]="pipeline sim scene render record util"
  [app]="pipeline serve experiment sim scene io render record analysis plot util"
  [python]="app pipeline sim scene io render record util"
)
status=0
for dir in "$src"/*/; do
  layer=$(basename "$dir")
  if [[ -z ${allowed[$layer]+set} ]]; then
    echo "layers: src/$layer is not a known layer (add it to tests/layers/layers_test.sh and docs/architecture.md)"
    status=1
    continue
  fi
  while IFS= read -r hit; do
    file=${hit%%:*}
    target=$(sed -E 's/.*#include "([a-z_]+)\/.*/\1/' <<<"$hit")
    [[ $target == "$layer" ]] && continue
    if [[ " ${allowed[$layer]} " != *" $target "* ]]; then
      echo "layers: ${file#"$1"/} includes $target/, which $layer/ may not (allowed: ${allowed[$layer]:-none})"
      status=1
    fi
  done < <(grep -HE '^#include "[a-z_]+/' "$dir"* || true)
done
((status == 0)) && echo "layers: PASS"
exit $status
