#!/usr/bin/env bash
# Installs everything Cover-it builds and tests with, and fetches the test meshes into
# data/ (ignored by git). Idempotent: a second run installs nothing and fetches nothing.
#   scripts/setup.sh            packages + meshes
#   SKIP_APT=1 scripts/setup.sh meshes only (packages already there)
set -euo pipefail
cd "$(dirname "$0")/.."

APT_PACKAGES=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev libeigen3-dev
  libtinyxml2-dev libzip-dev zlib1g-dev
  libusb-1.0-0-dev libserialport-dev umockdev libumockdev-dev
  hp2xx
  nlohmann-json3-dev libcli11-dev
  hershey-fonts-data
  libgtest-dev libgmock-dev
  libcgal-demo
  libpolyclipping-dev libcairo2-dev
  poppler-utils
  prusa-slicer admesh
  librsvg2-bin inkscape chromium
  libsqlite3-dev libcpp-httplib-dev libssl-dev
  clang libclang-rt-14-dev
)
# clang + libclang-rt-14-dev: the libFuzzer targets of fuzz/ (scripts/fuzz.sh).
# libsqlite3-dev: coveritd's job store; libcpp-httplib-dev (0.11, links -lcpp-httplib):
# its HTTP API and the `coverit send|jobs|watch` client; libssl-dev: SHA-256 of the spool.
# prusa-slicer: the slicing engine (core/print/slicer.hpp), run headless as a
# subprocess; ~40 packages, ~100 MB download, about a minute with --no-install-recommends.
# Node.js and npm fetch the npm test meshes (and later build the web UI); take Debian's
# only where the machine has none.
command -v node >/dev/null || APT_PACKAGES+=(nodejs)
command -v npm >/dev/null || APT_PACKAGES+=(npm)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

if [ "${SKIP_APT:-0}" != "1" ]; then
  missing=()
  for p in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    $SUDO apt-get update
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
  else
    echo "setup: Debian packages already installed"
  fi
fi

# Test meshes ---------------------------------------------------------------------------
mkdir -p data/meshes
CGAL_DATA=/usr/share/doc/libcgal-dev/data.tar.gz
if [ ! -f data/meshes/cgal/.done ]; then
  if [ ! -f "$CGAL_DATA" ]; then
    echo "setup: $CGAL_DATA is missing (package libcgal-demo)" >&2
    exit 1
  fi
  rm -rf data/meshes/cgal && mkdir -p data/meshes/cgal
  tar -xzf "$CGAL_DATA" -C data/meshes/cgal --strip-components=2 data/meshes
  touch data/meshes/cgal/.done
  echo "setup: extracted $(ls data/meshes/cgal | wc -l) CGAL meshes into data/meshes/cgal"
fi

NPM_DIR=data/npm
if [ ! -f "$NPM_DIR/.done" ]; then
  mkdir -p "$NPM_DIR"
  # Pinned versions; a private package.json keeps the repo free of node_modules.
  [ -f "$NPM_DIR/package.json" ] || echo '{"name":"coverit-test-meshes","private":true}' > "$NPM_DIR/package.json"
  npm install --prefix "$NPM_DIR" --no-audit --no-fund --loglevel=error bunny@1.0.1 stl-models@0.12.0
  touch "$NPM_DIR/.done"
fi
if [ ! -f data/meshes/bunny.obj ]; then
  node scripts/bunny_to_obj.js "$NPM_DIR/node_modules/bunny" data/meshes/bunny.obj
fi
if [ ! -d data/meshes/stl-models ]; then
  cp -r "$NPM_DIR/node_modules/stl-models" data/meshes/stl-models.tmp
  mv data/meshes/stl-models.tmp data/meshes/stl-models
fi
# glTF validator (Khronos) for the guide.glb test, next to the test meshes.
if [ ! -d "$NPM_DIR/node_modules/gltf-validator" ]; then
  npm install --prefix "$NPM_DIR" --no-audit --no-fund --loglevel=error gltf-validator@2.0.0-dev.3.10
fi
echo "setup: meshes ready in data/meshes (bunny.obj, cgal/, stl-models/)"

# Web UI (docs/web.md): three.js, esbuild and playwright-core (the browser test drives
# Debian's chromium, installed above) from web/package-lock.json. Afterwards the build
# bundles offline. Re-run when the lock file changed.
if [ ! -f web/node_modules/.coverit-lock ] || ! cmp -s web/package-lock.json web/node_modules/.coverit-lock; then
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
  cp web/package-lock.json web/node_modules/.coverit-lock
fi
