#!/usr/bin/env bash
# Prints the Debian packages that hold the shared libraries the given binaries load: what the
# image's runtime stage installs, so it carries no compiler, header or static library.
set -euo pipefail
ldd "$@" | awk '/=> \// { print $3 }' | sort -u | while read -r lib; do
  # Debian 12 merges /lib into /usr/lib; dpkg knows each file under one of the two names.
  owner=$(dpkg -S "$lib" 2>/dev/null || dpkg -S "/usr$lib" 2>/dev/null ||
          dpkg -S "${lib#/usr}" 2>/dev/null || true)
  [ -n "$owner" ] && echo "${owner%%:*}"
done | sort -u
