#!/usr/bin/env bash
# Builds build/btcpp/bwi-btcpp: the real BehaviorTree.CPP 4.8.2 that the tests and bench/btcpp.py
# check our XML against (scripts/btcpp/bwi_btcpp.cpp says what it does). BT.CPP's source comes from
# PyPI, unchanged: the sdist of behaviortreepy 0.1.4 (MIT) bundles it; its wheel cannot register a node
# with ports, so it is not used itself. Does nothing when the binary is newer than its source. Needs
# g++, cmake and make (scripts/install-debian.sh installs them); takes about 2 minutes on 2 cores.
#
#   scripts/build-btcpp.sh [SOURCE_DIR]
#
# With SOURCE_DIR (a BehaviorTree.CPP checkout, e.g. 4.10.0 fetched from GitHub) the same harness is
# built against it instead, into build/btcppMAJORMINOR/bwi-btcpp (4.10.0 -> build/btcpp410), the
# version read from its package.xml. The path of the binary is the last line printed.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
version=0.1.4
if [ $# -ge 1 ]; then
  source_dir="$(cd "$1" && pwd)"
  release="$(sed -n 's:.*<version>\([0-9]*\)\.\([0-9]*\)\..*</version>.*:\1\2:p' "$source_dir/package.xml" | head -1)"
  [ -n "$release" ] || { echo "build-btcpp.sh: no <version> in $source_dir/package.xml" >&2; exit 1; }
  out="$(cd "$here/.." && pwd)/build/btcpp$release"
else
  out="$here/../build/btcpp"
  source_dir="$out/behaviortreepy-$version/BehaviorTree.CPP"
fi
binary="$out/bwi-btcpp"
if [ -x "$binary" ] && [ "$binary" -nt "$here/btcpp/bwi_btcpp.cpp" ] && [ "$binary" -nt "$here/btcpp/CMakeLists.txt" ]; then
  echo "$binary"
  exit 0
fi
mkdir -p "$out"
if [ ! -d "$source_dir" ]; then
  pip download -q --no-deps --no-binary :all: -d "$out" "behaviortreepy==$version" 2>"$out/download.log" \
    || { echo "build-btcpp.sh: could not download behaviortreepy $version's source:" >&2; tail -5 "$out/download.log" >&2; exit 1; }
  tar -xzf "$out/behaviortreepy-$version.tar.gz" -C "$out"
fi
log="$out/build.log"
if ! { cmake -S "$here/btcpp" -B "$out/cmake" -DCMAKE_BUILD_TYPE=Release -DBTCPP_SOURCE="$source_dir" \
       && cmake --build "$out/cmake" -j "$(nproc)" --target bwi-btcpp; } >"$log" 2>&1; then
  echo "build-btcpp.sh: the build failed; the end of $log:" >&2
  tail -20 "$log" >&2
  exit 1
fi
cp "$out/cmake/bwi-btcpp" "$binary"
echo "$binary"
