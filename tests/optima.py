"""The offline and achievable optima the SIL tests judge their runs against, solved once per test
session: the same scenario's optimum is needed by several files (the default mission by
test_closed_loop, test_mismatch and test_cli_sweep; C_D0 +25 % by test_mismatch and
test_priors_carry_over) and the achievable one takes about 20 s. The cache is glider_sil's own
(optimum_cache: keyed on the vehicle, current, start and the host tools' source; flock'd, so the
xdist workers take turns and the second reads what the first solved). conftest points CACHE_DIR
at the session's base temp folder, which the workers share."""
from pathlib import Path

from glider_sil import report
from glider_sil.optimum_cache import cached

CACHE_DIR: Path | None = None  # None: solve every time (a test run outside conftest's session)


def offline(sc, v):
    return cached("offline", report.offline_optimum, sc, v, CACHE_DIR)


def achievable(sc, v):
    return cached("achievable", report.achievable_optimum, sc, v, CACHE_DIR)
