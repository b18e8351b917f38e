"""`glider-sil`: the SIL bench command line (the plant and runner land with the SIL issue)."""
import sys


def main(argv=None) -> int:
    print("glider-sil: the SIL harness is not built yet (see the SIL issue); "
          "nothing was run.", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
