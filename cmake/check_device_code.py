#!/usr/bin/env python3
"""Fails when device code (lib/, include/, firmware_shim/) allocates, throws or reads a clock.

Usage: check_device_code.py ROOT [DIR ...]
A line may opt out with the marker "device-code-ok:" and a reason.
"""
import pathlib
import re
import sys

BANNED_CALLS = r"malloc|calloc|realloc|free|aligned_alloc|time|clock|clock_gettime|gettimeofday|printf|fprintf|puts|abort|exit"
RULES = [
    (re.compile(r"(?<![\w.>:])new\b(?!\s*\()|(?<![\w.>:])new\s*\("), "operator new"),
    (re.compile(r"(?<![\w.>:=\s])\s*delete\b|(?<![=\s])\s+delete\b|^\s*delete\b"), "operator delete"),
    (re.compile(r"\b(throw|try|catch|typeid|dynamic_cast)\b"), "exceptions or RTTI"),
    (re.compile(r"(?<![\w.>:])(" + BANNED_CALLS + r")\s*\("), "heap, clock or stdio call"),
    (re.compile(r"#\s*include\s*<(vector|string|map|unordered_map|set|unordered_set|list|deque|"
                r"memory|functional|iostream|sstream|fstream|stdexcept|exception|thread|mutex|"
                r"chrono|ctime|cstdio|typeinfo|any|regex)>"), "banned header"),
    (re.compile(r"std::(vector|string|map|unordered_map|set|list|deque|function|shared_ptr|"
                r"unique_ptr|make_unique|make_shared)\b"), "dynamic container"),
]


def code_only(line: str) -> str:
    line = re.sub(r'"(?:\\.|[^"\\])*"', '""', line)
    line = re.sub(r"'(?:\\.|[^'\\])'", "''", line)
    line = re.sub(r"//.*$", "", line)
    line = re.sub(r"=\s*delete\s*;", "= removed;", line)  # deleted function, not the operator
    return line


def scan(path: pathlib.Path):
    in_block = False
    for number, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        line = raw
        if in_block:
            if "*/" not in line:
                continue
            line = line.split("*/", 1)[1]
            in_block = False
        while "/*" in line:
            head, rest = line.split("/*", 1)
            if "*/" in rest:
                line = head + " " + rest.split("*/", 1)[1]
            else:
                line = head
                in_block = True
        if "device-code-ok:" in raw:
            continue
        code = code_only(line)
        for pattern, what in RULES:
            if pattern.search(code):
                yield f"{path}:{number}: {what}: {raw.strip()}"


def main() -> int:
    root = pathlib.Path(sys.argv[1])
    dirs = sys.argv[2:] or ["lib", "include", "firmware_shim"]
    problems = []
    for d in dirs:
        for path in sorted((root / d).rglob("*")):
            if path.suffix in {".h", ".hpp", ".c", ".cc", ".cpp"}:
                problems.extend(scan(path))
    for p in problems:
        print(p)
    if problems:
        print(f"device code check: {len(problems)} violation(s): device code must not "
              "allocate, throw, use RTTI or read clocks", file=sys.stderr)
        return 1
    print("device code check: clean")
    return 0


if __name__ == "__main__":
    sys.exit(main())
