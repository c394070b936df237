#!/usr/bin/env bash
# The WebGL2 port's tests (web/test/): `npm test` in web/ against this build's impostor and ES shaders, or
# one test file of it (ctest runs each file as its own test, so they share the machine with the others).
#   bash tests/web/run.sh IMPOSTOR_EXE ES_SHADER_DIR MODELS_DIR [FILE.test.mjs]
set -euo pipefail
cd "$(dirname "$0")/../../web"
if [[ ! -d node_modules ]]; then
  echo "web: no web/node_modules: run 'npm ci' in web/ (.ci/setup does)" >&2
  exit 1
fi
export IMPOSTOR="$1" IMPOSTOR_SHADERS="$2" IMPOSTOR_MODELS="$3"
if [[ $# -ge 4 ]]; then exec node --test "test/$4"; fi
exec npm test --silent
