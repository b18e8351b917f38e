"""The shape issue 15 asks for: no function in firmware/core longer than about 60 lines (the
loop's step() reads as its outline, one handler per mode), and the SIL runner split by job into
modules of a few hundred lines at most."""
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
MAX_FUNCTION_LINES = 60
MAX_MODULE_LINES = 300


def _strip(text: str) -> str:
    """C++ without comments and string literals (newlines kept, so line numbers hold)."""
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m[0].count("\n"), text, flags=re.S)
    return re.sub(r'"(\\.|[^"\\])*"', '""', text)


def function_lengths(text: str) -> list[tuple[str, int]]:
    """(signature, lines) of every outermost function body: a brace that follows a parameter list."""
    text = _strip(text)
    out, stack = [], []  # stack of (is_function, start offset, signature)
    for m in re.finditer(r"[{}]", text):
        if m[0] == "{":
            head = text[max(0, m.start() - 300):m.start()]
            is_fn = bool(re.search(r"\)\s*(const|noexcept|override|final|\s)*(->\s*[\w:<>]+\s*)?$", head)) and \
                not re.search(r"\b(if|for|while|switch|catch)\s*\([^;{}]*\)\s*$", head)
            inside_fn = any(f for f, _, _ in stack)
            sig = head.strip().splitlines()[-1].strip() if head.strip() else ""
            stack.append((is_fn and not inside_fn, m.start(), sig))
        elif stack:
            is_fn, start, sig = stack.pop()
            if is_fn:
                out.append((sig, text.count("\n", start, m.start()) + 1))
    return out


def test_the_scanner_measures_functions():
    src = "namespace a {\nint f(int x) {\n  if (x) {\n    return 1;\n  }\n  return 0;\n}\nstruct S { int g() const { return 1; } };\n}\n"
    assert function_lengths(src) == [("int f(int x)", 6), ("struct S { int g() const", 1)]


def test_no_function_in_firmware_core_is_longer_than_60_lines():
    files = sorted((REPO / "firmware" / "core").glob("*.[ch]pp"))
    assert len(files) > 10
    long = [(f.name, sig, n) for f in files for sig, n in function_lengths(f.read_text()) if n > MAX_FUNCTION_LINES]
    assert long == []


def test_the_sil_harness_modules_stay_small():
    files = sorted((REPO / "sil_harness" / "glider_sil").rglob("*.py"))
    sizes = {str(f.relative_to(REPO)): len(f.read_text().splitlines()) for f in files}
    assert {k: n for k, n in sizes.items() if n > MAX_MODULE_LINES} == {}
