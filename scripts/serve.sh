#!/usr/bin/env bash
# The memory server alone: install what is missing, build, and serve Ella Memory on
# 127.0.0.1:50051 with its data under ./ella-data. Extra arguments go to ella-memory-server
# (see --help).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$ROOT/scripts/common.sh"

build_release
echo "built: $ROOT/build/server/ella-memory-server and $ROOT/build/tools/ellactl"
exec "$ROOT/build/server/ella-memory-server" --listen=127.0.0.1:50051 --data-dir=./ella-data "$@"
