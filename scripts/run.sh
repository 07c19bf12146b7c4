#!/usr/bin/env bash
# The main job: install what is missing, build, and run a short community — a memory server, the
# simulator and one Ella agent per character through a first stage and an Influence Battle —
# leaving the report, plots and maps in a printed directory. Extra arguments go to
# ella-community (see --help), e.g. --hours 9 for the paper's first stage. `scripts/serve.sh`
# runs the memory server alone.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$ROOT/scripts/common.sh"

build_release
OUT="$ROOT/community-$(date +%Y%m%d-%H%M%S)"
echo "built: $ROOT/build; running a short community into $OUT"
"$ROOT/build/tools/ella-community" --out "$OUT" --preset dense_grid --seed 1 --agents 6 \
  --groups 3 --size 300 --hours 0.5 --evaluation influence_battle --evaluation-hours 0.5 "$@"
echo "results: $OUT/summary.md, $OUT/report.json, plots $OUT/news.png and $OUT/memory.png, maps $OUT/maps/"
