#!/usr/bin/env python3
"""Runs a replay program and compares its output with the committed expected file.

Usage: compare_output.py EXPECTED [--update] [--timeout S] -- COMMAND...
Lines starting "measure:" (instruction counts, stack use: target-specific) are left out of
the comparison and printed. Any other difference fails with a unified diff; --update
rewrites EXPECTED from the output instead (the host build's target replay_golden_update).
"""
import difflib
import pathlib
import subprocess
import sys


def main() -> int:
    args = sys.argv[1:]
    if "--" not in args:
        print(__doc__, file=sys.stderr)
        return 2
    split = args.index("--")
    options, command = args[:split], args[split + 1:]
    update = "--update" in options
    timeout = 300.0
    if "--timeout" in options:
        timeout = float(options[options.index("--timeout") + 1])
    expected_path = pathlib.Path(options[0])
    try:
        run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        print(f"compare_output: {command[0]} did not finish in {timeout:.0f} s", file=sys.stderr)
        return 1
    text = run.stdout.decode("utf-8", errors="replace")
    lines = text.splitlines(keepends=True)
    measured = [l for l in lines if l.startswith("measure:")]
    kept = "".join(l for l in lines if not l.startswith("measure:"))
    sys.stdout.write("".join(measured))
    if run.returncode != 0:
        sys.stderr.write(run.stderr.decode("utf-8", errors="replace"))
        sys.stderr.write(text[-2000:])
        print(f"compare_output: {' '.join(command)} exited with {run.returncode}", file=sys.stderr)
        return 1
    if update:
        expected_path.write_text(kept, encoding="utf-8")
        print(f"compare_output: wrote {expected_path} ({len(kept)} bytes)")
        return 0
    expected = expected_path.read_bytes().decode("utf-8") if expected_path.exists() else ""
    if kept == expected:
        print(f"compare_output: identical to {expected_path} ({len(kept)} bytes)")
        return 0
    diff = difflib.unified_diff(expected.splitlines(keepends=True), kept.splitlines(keepends=True),
                                fromfile=str(expected_path), tofile="output", n=2)
    sys.stdout.writelines(list(diff)[:200])
    print(f"compare_output: output differs from {expected_path}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
