# Shared by run.sh and test.sh: configure and build one CMake tree with two jobs.
# Usage: build_tree DIR [cmake args...]
build_tree() {
  local dir=$1
  shift
  cmake -S "$ROOT" -B "$dir" "$@" > "$dir.configure.log" 2>&1 || {
    cat "$dir.configure.log"
    return 1
  }
  cmake --build "$dir" -j "${ELLA_JOBS:-2}"
}
