"""One line per figure, the same format in every benchmark."""


def report(what: str, value: float, unit: str, goal: str = "", extra: str = "") -> None:
    tail = "  ".join(x for x in (f"(goal {goal})" if goal else "", extra) if x)
    print(f"{what:<62} {value:>12.4g} {unit:<4} {tail}")
