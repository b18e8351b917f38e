"""The flight code is cppcheck-clean (warning, performance, portability checks); the compiler
side (-Wall -Wextra -Wconversion -Wshadow -Werror) is enforced by the build itself."""
import shutil
import subprocess

from conftest import REPO


def test_cppcheck_clean():
    assert shutil.which("cppcheck"), "cppcheck is missing: `make setup` installs it"
    fw = REPO / "firmware"
    p = subprocess.run(["cppcheck", "--enable=warning,performance,portability", "--std=c++17", "--error-exitcode=1",
                        "--quiet", "--suppress=missingIncludeSystem", "--inline-suppr",
                        f"-I{fw / 'core'}", f"-I{fw / 'generated'}", f"-I{fw / 'bus'}",
                        str(fw / "core"), str(fw / "bus"), str(fw / "platform")],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
