#!/bin/bash
# Build the other LAMMPS that tests/test_compat.py checks the plugin against: Debian's
# source package lammps 20220106 (LAMMPS 29 Sep 2021 - Update 2) with the system's
# Open MPI, as a shared library with the PLUGIN and MOLECULE packages, into the cache
#
#   ${VISCOCRACK_COMPAT_CACHE:-$HOME/.cache/viscocrack/compat}/lammps-20220106/
#     bin/lmp, lib/liblammps.so*       the LAMMPS (run it with LD_LIBRARY_PATH=.../lib)
#     src/*.h, src/fmt/                its headers: cmake -DLAMMPS_SOURCE_DIR=.../src
#     BUILD_INFO                       what was built, from where, how long it took
#
#   tests/compat/build_lammps.sh [--static] [--source TREE | --dsc FILE.dsc]
#
# The source: --source TREE (an unpacked lammps source), --dsc (dpkg-source -x of a
# downloaded Debian source package), or else `apt-get source lammps` (needs deb-src in
# the apt sources).  --static also builds lammps-20220106-static/: no PLUGIN, the
# viscocrack styles of this checkout compiled in (lammps_plugin/package/).
# Needs cmake, mpicxx and mpirun (Debian: apt-get install libopenmpi-dev openmpi-bin).
# Takes 6 min (quiet) to 17 min (loaded) per build on 2 cores; uses -j${JOBS:-2}.
set -euo pipefail
VERSION=20220106.git7586adbb6a+ds1-2
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
cache=${VISCOCRACK_COMPAT_CACHE:-$HOME/.cache/viscocrack/compat}
jobs=${JOBS:-2}
static=0 source="" dsc=""
while [ $# -gt 0 ]; do
  case $1 in
    --static) static=1 ;;
    --source) source=$(cd "$2" && pwd); shift ;;
    --dsc) dsc=$(readlink -f "$2"); shift ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "build_lammps.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
  shift
done
for tool in cmake mpicxx mpicc mpirun; do
  command -v $tool >/dev/null || { echo "build_lammps.sh: $tool not found (Debian: apt-get install cmake libopenmpi-dev openmpi-bin)" >&2; exit 2; }
done

work=$(mktemp -d "${TMPDIR:-/tmp}/viscocrack-lammps.XXXXXX")
trap 'rm -rf "$work"' EXIT
if [ -z "$source" ]; then
  cd "$work"
  if [ -n "$dsc" ]; then
    dpkg-source -x "$dsc" src >/dev/null
  else
    apt-get source "lammps=$VERSION" >/dev/null || {
      echo "build_lammps.sh: apt-get source lammps failed: add deb-src to the apt sources" \
           "(Types: deb deb-src) and apt-get update, or pass --source TREE / --dsc FILE" >&2; exit 2; }
    mv lammps-20220106* src 2>/dev/null || true
    [ -d src ] || mv "$(find . -maxdepth 1 -type d -name 'lammps-*' | head -1)" src
  fi
  source=$work/src
fi
[ -f "$source/src/version.h" ] && [ -f "$source/cmake/CMakeLists.txt" ] || {
  echo "build_lammps.sh: $source is not a LAMMPS source tree" >&2; exit 2; }
lammps_version=$(sed -n 's/^#define LAMMPS_VERSION "\(.*\)"/\1/p' "$source/src/version.h")

build() {    # prefix tree cmake-args...
  local prefix=$1 tree=$2; shift 2
  local b=$work/build-$(basename "$prefix") t0 t1
  t0=$(date +%s)
  rm -rf "$prefix.new"
  cmake -S "$tree/cmake" -B "$b" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix.new" \
    -DBUILD_MPI=on -DCMAKE_CXX_COMPILER=mpicxx -DCMAKE_C_COMPILER=mpicc -DLAMMPS_EXCEPTIONS=on \
    -DPKG_MOLECULE=on "$@" > "$work/cmake.log"
  cmake --build "$b" -j"$jobs" > "$work/build.log" 2>&1 || { tail -30 "$work/build.log" >&2; exit 1; }
  cmake --install "$b" > /dev/null
  t1=$(date +%s)
  {
    echo "LAMMPS $lammps_version (Debian lammps $VERSION), $(mpirun --version 2>&1 | head -1)"
    echo "source $tree; cmake $*"
    echo "built $(date -u +%Y-%m-%dT%H:%M:%SZ) in $((t1 - t0)) s on $(nproc) cores"
  } > "$prefix.new/BUILD_INFO"
}

mkdir -p "$cache"
prefix=$cache/lammps-20220106
build "$prefix" "$source" -DBUILD_SHARED_LIBS=on -DPKG_PLUGIN=on
mkdir -p "$prefix.new/src/fmt"
cp "$source"/src/*.h "$prefix.new/src/"
cp "$source"/src/fmt/*.h "$prefix.new/src/fmt/"
rm -rf "$prefix" && mv "$prefix.new" "$prefix"
echo "built $prefix: $(head -1 "$prefix/BUILD_INFO")"

if [ $static = 1 ]; then
  cp -a "$source" "$work/tree-static"
  "$repo/lammps_plugin/package/install_package.sh" "$work/tree-static"
  prefix=$cache/lammps-20220106-static
  build "$prefix" "$work/tree-static" -DBUILD_SHARED_LIBS=off -DPKG_PLUGIN=off -DPKG_VISCOCRACK=on
  rm -rf "$prefix" && mv "$prefix.new" "$prefix"
  echo "built $prefix (styles compiled in, from $repo)"
fi
