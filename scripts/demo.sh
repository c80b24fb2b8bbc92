#!/usr/bin/env bash
# README command 1: install, build, and run the main job on the bundled model.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
build/bin/coverit --verbose info data/meshes/bunny.obj
