"""SIL tests use real LCM (UDP multicast) and the real firmware binary. `make test` runs pytest
inside a private network namespace (scripts/netns.sh) so no traffic leaves loopback."""
