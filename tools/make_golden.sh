#!/usr/bin/env bash
# Makes the golden records of tests/data/golden again from a build of the current tree:
# the default hand model built first, then each scenario's campaign (and, for the recover
# scenarios, its recovery) written to the folder the golden test reads. Run it only when a
# change is meant to change results, and say in tests/data/golden/README.md which change and
# by how much (tools/golden_diff.py OLD NEW gives the largest differences per field).
#   tools/make_golden.sh [BUILD_DIR]   (default: build)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
bench="$build/tools/twinbench"
golden="$root/tests/data/golden"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$root"
"$bench" build-model scenarios/default.yaml --out "$work/model" >/dev/null
campaign() {  # name, out folder, extra options
  local name=$1 out=$2
  shift 2
  "$bench" campaign "scenarios/$name.yaml" --model "$work/model" --out "$out" "$@" >/dev/null
}
keep() {  # from, to, files...
  local from=$1 to=$2
  shift 2
  mkdir -p "$to"
  for f in "$@"; do cp "$from/$f" "$to/$f"; done
}
for name in default ci_regression recover_all_offsets recover_stiffness recover_docking_extrinsics; do
  echo "golden: $name"
  campaign "$name" "$work/$name"
  keep "$work/$name" "$golden/$name" poses.jsonl summary.json campaign.json
done
for name in recover_all_offsets recover_stiffness recover_docking_extrinsics; do
  echo "golden: $name recovery"
  "$bench" recover "scenarios/$name.yaml" --campaign "$work/$name" --out "$work/$name/recover" \
    >/dev/null
  keep "$work/$name/recover" "$golden/$name" recover.json attribution.csv
done
echo "golden records written to $golden"
