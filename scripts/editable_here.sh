#!/usr/bin/env bash
# The venv's editable install of gliderguide, from this checkout: made here when it is missing (a
# fresh venv), and made again when it points elsewhere; always with --force (the venv's stamp rule:
# pyproject.toml changed, its entry points with it). A second checkout (a git
# worktree) whose .venv links to this one re-points it at itself when its own `make setup` runs (its
# freshly checked-out pyproject.toml is newer than the venv's stamp), and from then on Python run
# from here imports the other tree's glider_sil and glider_tools, and flies the other tree's
# firmware builds (glider_sil.targets finds them relative to the package). Re-point it here.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=.venv/bin/python
installed_here() {
    "$PY" - 2>/dev/null <<'PYEOF'
import pathlib, sys
import glider_sil, glider_tools
here = pathlib.Path.cwd().resolve()
sys.exit(0 if all(here in pathlib.Path(m.__file__).resolve().parents for m in (glider_sil, glider_tools)) else 1)
PYEOF
}
force=false; [[ "${1:-}" == --force ]] && force=true
if $force || ! installed_here; then
    $force || echo "gliderguide is not installed from this checkout: installing it (editable) from $PWD" >&2
    "$PY" -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e .
    rm -rf gliderguide.egg-info  # a stale one in the root would shadow the entry points
fi
