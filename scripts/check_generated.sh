#!/usr/bin/env bash
# Regenerate firmware/generated/ into a temporary folder and fail on any difference.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
.venv/bin/glider-tools tables --out "$tmp" >/dev/null
status=0
for f in "$tmp"/*; do
  name=$(basename "$f")
  if ! diff -q "$f" "firmware/generated/$name" >/dev/null 2>&1; then
    echo "check-generated: firmware/generated/$name differs from a fresh generation (run 'make generate')" >&2
    diff -u "firmware/generated/$name" "$f" | head -20 >&2 || true
    status=1
  fi
done
[ $status -eq 0 ] && echo "check-generated: firmware/generated/ is up to date"
exit $status
