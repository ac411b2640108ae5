#!/usr/bin/env bash
# The whole test suite, in the project's virtual environment (made on first use).
source "$(dirname "$0")/scripts/venv.sh"
cd "$ROOT"
exec "$PY" -m pytest -n 2 --dist loadfile "$@"
