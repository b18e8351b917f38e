#!/usr/bin/env bash
# The venv's editable install of gliderguide must point at this checkout. A second checkout (a git
# worktree) whose .venv links to this one re-points it at itself when its own `make setup` runs (its
# freshly checked-out pyproject.toml is newer than the venv's stamp), and from then on Python run
# from here imports the other tree's glider_sil and glider_tools, and flies the other tree's
# firmware builds (glider_sil.targets finds them relative to the package). Re-point it here.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
if ! "$PY" - 2>/dev/null <<'PYEOF'
import pathlib, sys
import glider_sil, glider_tools
here = pathlib.Path.cwd().resolve()
sys.exit(0 if all(here in pathlib.Path(m.__file__).resolve().parents for m in (glider_sil, glider_tools)) else 1)
PYEOF
then
    echo "the editable install of gliderguide points at another tree: installing it from $PWD" >&2
    "$PY" -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
    rm -rf gliderguide.egg-info  # a stale one in the root would shadow the entry points
fi
