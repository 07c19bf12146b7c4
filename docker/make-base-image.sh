#!/usr/bin/env bash
# Builds a local `debian:12` base image from Debian's own packages (debootstrap + docker import),
# for machines that reach Debian's mirror but no image registry. Elsewhere `docker build` pulls
# debian:12 as usual and this script is not needed.
#   docker/make-base-image.sh [TAG]        (default debian:12; needs root, debootstrap, docker)
set -euo pipefail

tag="${1:-debian:12}"
mirror="${DEBIAN_MIRROR:-http://deb.debian.org/debian}"
if docker image inspect "$tag" > /dev/null 2>&1; then
  echo "make-base-image: $tag exists"
  exit 0
fi
command -v debootstrap > /dev/null || { echo "make-base-image: install debootstrap" >&2; exit 1; }
root=$(mktemp -d /tmp/ella-debian-XXXXXX)
trap 'rm -rf "$root"' EXIT
chmod 755 "$root"  # it becomes the image's "/": mktemp's 0700 would lock out non-root users
echo "make-base-image: debootstrap bookworm into $root"
debootstrap --variant=minbase bookworm "$root" "$mirror" > "$root.log" 2>&1 ||
  { tail -20 "$root.log" >&2; exit 1; }
rm -f "$root.log"
# What the official image also drops: package caches and lists.
rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/lib/apt/lists/*
tar -C "$root" -c . | docker import --change 'CMD ["bash"]' \
  --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' - "$tag" \
  > /dev/null
echo "make-base-image: $tag built ($(docker image inspect -f '{{.Size}}' "$tag") bytes)"
