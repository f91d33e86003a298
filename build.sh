#!/usr/bin/env bash
# Project entry point.
#   ./build.sh demo   set up from nothing, build the FMUs, run the main job (results folder printed)
#   ./build.sh test   set up from nothing, build the FMUs, run the whole test suite
#   ./build.sh fmus   build every FMU into build/fmu/
#   ./build.sh setup  only create/refresh the project virtualenv (.venv)
set -euo pipefail
cd "$(dirname "$0")"
VENV=.venv
PY=$VENV/bin/python

setup() {
    if [ ! -x "$PY" ]; then
        python3 -m venv "$VENV"
    fi
    # Re-install only when the dependency declaration changed.
    local stamp="$VENV/.tethersim-installed"
    local want
    want=$(sha256sum pyproject.toml | cut -d' ' -f1)
    if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
        "$PY" -m pip install --quiet --upgrade pip
        "$PY" -m pip install --quiet -e ".[test]"
        echo "$want" > "$stamp"
    fi
}

fmus() {
    "$PY" -m fmu_src.build --dest build/fmu
}

case "${1:-}" in
    setup) setup ;;
    fmus) setup; fmus ;;
    test) setup; fmus; shift; "$PY" -m pytest "$@" ;;
    demo) setup; fmus; "$VENV/bin/tethersim" run ;;
    *) echo "usage: $0 {demo|test|fmus|setup}" >&2; exit 2 ;;
esac
