#!/usr/bin/env bash
# README command 1: install, build, and run the main job on the bundled model.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh build
build/bin/coverit --verbose info data/meshes/bunny.obj --no-self-intersections
build/bin/coverit --verbose cover data/meshes/bunny.obj --size-mm 100 --up y --material felt --out out/bunny
echo "demo: results in out/bunny (report.json, layout.svg/pdf/dxf, print.3mf/stl, project.json)"
