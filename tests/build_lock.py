"""The firmware builds the tests ask for, one at a time (tests/conftest.py puts this folder on
sys.path)."""
import fcntl
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def make(target: str) -> None:
    """`make -s target` (the firmware builds), one at a time: `make test` runs the tests in two
    pytest-xdist workers, and each worker's session fixtures ask for the builds (two cmake runs in
    one build tree at once would race)."""
    lock = REPO / "build" / ".make.lock"
    lock.parent.mkdir(exist_ok=True)
    with open(lock, "w") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        subprocess.run(["make", "-s", target], cwd=REPO, check=True, capture_output=True)
