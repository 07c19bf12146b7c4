# Shared by run.sh, serve.sh and test.sh: configure and build one CMake tree with two jobs.
# Usage: build_tree DIR [cmake args...]
build_tree() {
  local dir=$1
  shift
  # Unity builds (8 sources per compiler run) halve the build on 2 cores: the gRPC, protobuf
  # and Abseil headers are parsed once per batch instead of once per file.
  # The configure log stays inside the (ignored) build tree: the work tree stays clean.
  mkdir -p "$dir"
  cmake -S "$ROOT" -B "$dir" -DCMAKE_UNITY_BUILD=ON "$@" > "$dir/configure.log" 2>&1 || {
    cat "$dir/configure.log"
    return 1
  }
  cmake --build "$dir" -j "${ELLA_JOBS:-2}"
}

# The release tree every script shares: missing packages installed, then build/ built.
build_release() {
  bash "$ROOT/scripts/setup-deps.sh"
  build_tree "$ROOT/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG"
}
