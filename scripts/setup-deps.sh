#!/usr/bin/env bash
# Installs the Debian 12 packages that building and testing Ella Memory needs, and nothing else.
# Idempotent: packages already present are left alone and apt is not touched at all when nothing
# is missing, so run.sh and test.sh can call it every time.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config
  # RPC and serialisation
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc
  # storage
  librocksdb-dev
  # image decoding and the built-in image descriptor
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  # perception geometry and spectral clustering of regions
  libeigen3-dev
  # vector-search library ella-bench compares against, with an optimised BLAS for its k-means
  libfaiss-dev libopenblas0-openmp
  # common libraries
  libabsl-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libssl-dev openssl zlib1g-dev
  # the gRPC proxy of the sharding test (tests/deploy)
  nginx-light
  # the allocator of the memory server, the agents and the simulator
  libjemalloc-dev
  # the agent's foundation-model client (OpenAI-compatible HTTP) and its loopback test server
  libcpp-httplib-dev
  # tests, and the fuzz targets (libFuzzer with clang)
  libgtest-dev libgmock-dev clang-14 libfuzzer-14-dev
  # cross-language API test: a Python client generated from the unchanged proto
  python3 python3-grpcio python3-protobuf
  # the check and lint of the deployment files (docker/compose.yaml, docker/k8s)
  python3-yaml yamllint
)

missing=()
for pkg in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$pkg" 2>/dev/null || true)
  [ "$status" = "installed" ] || missing+=("$pkg")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
