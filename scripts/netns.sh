#!/usr/bin/env bash
# Run a command in a private network namespace with multicast routed on loopback, so LCM's UDP
# multicast never leaves the machine (LCM's default transport is udpm://239.255.76.67:7667).
#   scripts/netns.sh COMMAND [ARGS...]
set -euo pipefail
if [ "${GG_IN_NETNS:-}" = 1 ]; then exec "$@"; fi
exec unshare -rn env GG_IN_NETNS=1 bash -c '
  ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo || {
    echo "netns: could not set up multicast on loopback" >&2; exit 1; }
  exec "$@"' netns "$@"
