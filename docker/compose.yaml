# Ella Memory with Docker Compose (Debian's docker-compose 1.29, or Compose v2's `docker compose`).
# Run from this directory, after building the image (or let `--build` build it):
#
#   docker-compose --profile community up     # memory server, simulator and 15 agents
#   docker-compose --profile memory up -d     # the memory server alone, on port 50051
#
# The memory server runs with --auth; its first start writes the admin token into the volume
# (docker-compose exec memory cat /var/lib/ella/admin-token). The agents read that token from
# the same volume, mounted read-only, once the server reports healthy (grpc.health.v1).
# ELLA_STEPS (default 3600) is how many simulated seconds the agents live; ELLA_PRESET and
# ELLA_SEED pick the generated town (old_town, dense_grid or sprawl); ELLA_IMAGE the image
# (ella-memory) and ELLA_PORT the host port of the memory server (50051).

x-ella-image: &ella-image
  image: ${ELLA_IMAGE:-ella-memory}
  build:
    context: ..
    dockerfile: docker/Dockerfile

x-agent: &agent
  <<: *ella-image
  profiles: [community]
  entrypoint: ["ella-agent"]
  depends_on:
    memory:
      condition: service_healthy
    sim:
      condition: service_started
  volumes:
    - ella-data:/var/lib/ella:ro
  healthcheck:
    disable: true
  restart: "no"

services:
  memory:
    <<: *ella-image
    profiles: [memory, community]
    ports:
      - "${ELLA_PORT:-50051}:50051"
    volumes:
      - ella-data:/var/lib/ella
    stop_grace_period: 30s

  sim:
    <<: *ella-image
    profiles: [community]
    entrypoint: ["ella-sim"]
    command: ["serve", "--preset", "${ELLA_PRESET:-old_town}", "--seed", "${ELLA_SEED:-1}",
              "--agents", "15", "--listen", "0.0.0.0:50061"]
    healthcheck:
      disable: true
  agent-0:
    <<: *agent
    command: ["--character", "0", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-1:
    <<: *agent
    command: ["--character", "1", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-2:
    <<: *agent
    command: ["--character", "2", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-3:
    <<: *agent
    command: ["--character", "3", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-4:
    <<: *agent
    command: ["--character", "4", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-5:
    <<: *agent
    command: ["--character", "5", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-6:
    <<: *agent
    command: ["--character", "6", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-7:
    <<: *agent
    command: ["--character", "7", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-8:
    <<: *agent
    command: ["--character", "8", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-9:
    <<: *agent
    command: ["--character", "9", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-10:
    <<: *agent
    command: ["--character", "10", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-11:
    <<: *agent
    command: ["--character", "11", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-12:
    <<: *agent
    command: ["--character", "12", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-13:
    <<: *agent
    command: ["--character", "13", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]
  agent-14:
    <<: *agent
    command: ["--character", "14", "--sim", "sim:50061", "--memory", "memory:50051",
              "--token-file", "/var/lib/ella/admin-token", "--steps", "${ELLA_STEPS:-3600}"]


volumes:
  ella-data:
