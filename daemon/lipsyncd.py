"""`lipsyncd`: the real-time lip-sync daemon (issue #4)."""

import argparse
import sys


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="lipsyncd", description=__doc__)
    parser.parse_args(argv)
    print("lipsyncd: error: not built yet (issue #4)", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
