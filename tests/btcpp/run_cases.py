#!/usr/bin/env python3
"""Runs check_tree.py on every hand-made plan of tests/btcpp/cases/.

    python tests/btcpp/run_cases.py [--model MODEL.xml]

`NAME_ok.xml` must pass (exit 0, a line `ok: ...`); every other `NAME.xml` must fail (exit 1)
with each non-empty line of `NAME.expect-error` appearing in its output. `NAME.expect.json`,
when present, is passed as `--expect`. Each check runs in its own process (BehaviorTree.CPP
can crash the process). Also checks that check_tree.py exits 2 when behaviortreepy cannot be
imported (runs it with `python -S`, without site-packages).
"""

import argparse
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
CHECK = HERE / "check_tree.py"
CASES = HERE / "cases"


def run(args, flags=()):
    done = subprocess.run(
        [sys.executable, *flags, str(CHECK), *args],
        capture_output=True, text=True, timeout=120,
    )
    return done.returncode, done.stdout + done.stderr


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--model", help="passed to check_tree.py for every case")
    parser.add_argument("-v", "--verbose", action="store_true", help="show every output")
    args = parser.parse_args()

    failures = 0
    cases = sorted(CASES.glob("*.xml"))
    for plan in cases:
        name = plan.stem
        command = [str(plan)]
        expect = plan.with_suffix(".expect.json")
        if expect.exists():
            command += ["--expect", str(expect)]
        if args.model:
            command += ["--model", args.model]
        code, output = run(command)
        if name.endswith("_ok"):
            good = code == 0 and output.startswith("ok:")
            why = "" if good else f"expected exit 0 and ok, got exit {code}"
        else:
            error_file = plan.with_suffix(".expect-error")
            if not error_file.exists():
                good, why = False, f"{error_file.name} is missing"
            else:
                fragments = [l.strip() for l in error_file.read_text().splitlines() if l.strip()]
                missing = [f for f in fragments if f not in output]
                good = code == 1 and not missing
                why = "" if good else (f"expected exit 1, got {code}" if code != 1
                                       else f"missing: {missing}")
        failures += not good
        print(f"{'PASS' if good else 'FAIL'} {name}" + (f": {why}" if why else ""))
        if args.verbose or not good:
            for line in output.splitlines():
                print(f"    {line}")

    # Without site-packages behaviortreepy is not importable: exit 2 and name the package.
    code, output = run([str(cases[0])], flags=("-S",))
    good = code == 2 and "behaviortreepy" in output
    failures += not good
    print(f"{'PASS' if good else 'FAIL'} no_behaviortreepy" + ("" if good else f": exit {code}"))
    if args.verbose or not good:
        for line in output.splitlines():
            print(f"    {line}")

    print(f"{len(cases) + 1 - failures} passed, {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
