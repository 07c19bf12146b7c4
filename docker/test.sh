#!/usr/bin/env bash
# Builds the image, starts it on a fresh volume, runs the README's ellactl walk-through against
# it, stops it (SIGTERM), starts a new container on the same volume and checks the data is there;
# then, where docker-compose is installed, runs the community of docker/compose.yaml.
# Too slow for CI (it compiles everything again). Needs a running Docker daemon; where no
# registry is reachable it builds the debian:12 base first (docker/make-base-image.sh).
#   docker/test.sh [PORT]   (default 50091; the containers use the host's network)
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
port="${1:-50091}"
image=ella-memory:test
name=ella-test-$$
volume=ella-test-$$
cleanup() {
  docker rm -f "$name" "$name-2" > /dev/null 2>&1 || true
  docker volume rm "$volume" > /dev/null 2>&1 || true
}
trap cleanup EXIT

docker image inspect debian:12 > /dev/null 2>&1 || bash "$ROOT/docker/make-base-image.sh"
t=$(date +%s)
docker build -q --network host -f "$ROOT/docker/Dockerfile" -t "$image" "$ROOT" > /dev/null
build_s=$(( $(date +%s) - t ))
size=$(docker image inspect -f '{{.Size}}' "$image")
echo "docker/test.sh: image built in ${build_s} s, $(( size / 1000000 )) MB"

start() {  # NAME: a server on the volume, waited for until its health check passes
  docker run -d --network host --name "$1" -v "$volume:/var/lib/ella" \
    -e ELLA_HEALTH_SERVER="127.0.0.1:$port" "$image" --listen "0.0.0.0:$port" \
    --data_dir /var/lib/ella/data --auth --admin_token_file /var/lib/ella/admin-token > /dev/null
  for _ in $(seq 1 120); do
    [ "$(docker inspect -f '{{.State.Health.Status}}' "$1")" = healthy ] && return 0
    sleep 1
  done
  docker logs "$1" >&2
  echo "docker/test.sh: $1 never became healthy" >&2
  return 1
}
ctl() {  # ellactl inside the container, with the admin token from the volume
  local token
  token=$(docker exec "$name" cat /var/lib/ella/admin-token)
  docker exec -i -e ELLA_TOKEN="$token" "$1" ellactl --server "127.0.0.1:$port" "${@:2}"
}

start "$name"
user=$(docker exec "$name" id -un)
[ "$user" = ella ] || { echo "docker/test.sh: runs as $user, not ella" >&2; exit 1; }

# The README's walk-through, as written there, with ellactl pointed at the container.
walk=$(/usr/bin/env python3 - "$ROOT/README.md" <<'PY'
import sys
s = open(sys.argv[1]).read()
i = s.index("## Walk-through with ellactl")
b = s.index("```sh", i) + 6
print(s[b:s.index("```", b)])
PY
)
token=$(docker exec "$name" cat /var/lib/ella/admin-token)
printf '%s\n' "E='ellactl --server 127.0.0.1:$port'" "set -e" \
  "$(printf '%s\n' "$walk" | grep -v '^E=')" |
  docker exec -i -e ELLA_TOKEN="$token" -w /tmp "$name" bash -s > /tmp/$name-walk.log 2>&1 ||
  { cat /tmp/$name-walk.log >&2; echo "docker/test.sh: the walk-through failed" >&2; exit 1; }
echo "docker/test.sh: walk-through passed ($(wc -l < /tmp/$name-walk.log) lines of output)"

# Durable across containers: write, stop with SIGTERM, start another on the same volume.
ctl "$name" agents create dana > /dev/null
ctl "$name" events add dana --time "2025-05-01 09:00" --location 1,2 \
  --description "Dana planted tulips" > /dev/null
t=$(date +%s)
docker stop -t 30 "$name" > /dev/null
stop_s=$(( $(date +%s) - t ))
[ "$(docker inspect -f '{{.State.ExitCode}}' "$name")" = 0 ] ||
  { docker logs "$name" >&2; echo "docker/test.sh: the server did not exit 0" >&2; exit 1; }
name_first=$name
name=$name-2
start "$name"
ctl "$name" events list dana | grep -q "Dana planted tulips" ||
  { echo "docker/test.sh: dana's event is gone after the restart" >&2; exit 1; }
docker rm -f "$name_first" > /dev/null
echo "docker/test.sh: stopped in ${stop_s} s (SIGTERM, exit 0); data kept across containers"

# The community as compose services: every agent lives ELLA_STEPS simulated seconds and exits 0,
# and the memory server then holds each agent's memory.
# With the vfs storage driver (machines like this one) every container holds two whole copies
# of the image (its init layer and its own): the 17 services need that much free space.
need_kb=$(( 17 * 2 * size / 1000 + 2000000 ))
free_kb=$(df -k --output=avail "$(docker info -f '{{.DockerRootDir}}')" | tail -1)
if ! command -v docker-compose > /dev/null; then
  echo "docker/test.sh: compose community skipped: docker-compose is not installed"
elif [ "$(docker info -f '{{.Driver}}')" = vfs ] && [ "$free_kb" -lt "$need_kb" ]; then
  echo "docker/test.sh: compose community skipped: vfs needs $(( need_kb / 1000000 )) GB free" \
    "for 17 containers, $(( free_kb / 1000000 )) GB are"
else
  project=ella-test-$$
  compose=(docker-compose -p "$project" -f "$ROOT/docker/compose.yaml" --profile community)
  export ELLA_IMAGE=$image ELLA_STEPS=120 ELLA_PORT=$(( port + 1 ))
  trap 'cleanup; "${compose[@]}" down -v > /dev/null 2>&1 || true' EXIT
  t=$(date +%s)
  "${compose[@]}" up -d --no-build > /tmp/$project-up.log 2>&1 ||
    { cat /tmp/$project-up.log >&2; echo "docker/test.sh: compose up failed" >&2; exit 1; }
  agents=()
  for i in $(seq 0 14); do agents+=("$("${compose[@]}" ps -q "agent-$i")"); done
  codes=$(timeout 600 docker wait "${agents[@]}" | sort -u | tr '\n' ' ')
  [ "$codes" = "0 " ] ||
    { "${compose[@]}" logs --tail 20 >&2; echo "docker/test.sh: agents exited $codes" >&2; exit 1; }
  memory=$("${compose[@]}" ps -q memory)
  listed=$(docker exec "$memory" sh -c \
    'ELLA_TOKEN=$(cat /var/lib/ella/admin-token) ellactl --json agents list' | grep -c agentId)
  [ "$listed" = 15 ] || { echo "docker/test.sh: $listed agents in memory, not 15" >&2; exit 1; }
  echo "docker/test.sh: compose community: 15 agents lived $ELLA_STEPS s and exited 0 in" \
    "$(( $(date +%s) - t )) s; the memory server holds all 15"
fi
echo "docker/test.sh: PASS"
