#!/usr/bin/env python3
"""Worst-case stack of the firmware entry points, from GCC's call-graph files.

Build the device code with `-fcallgraph-info=su` (GCC >= 10 writes one VCG file, *.ci, per
object, with each function's own frame from -fstack-usage and its direct calls), then:

    stack_bound.py BUILD_DIR [--root NAME ...] [--external-bytes N] [--limit BYTES]

For every root (default: the C task API and the image's main) it prints the deepest call
chain and its bytes: the sum of the frames along the chain. The bound holds when

- no function has a dynamic frame (alloca, VLAs) unless GCC says it is bounded;
- the graph has no cycle (recursion) reachable from the root;
- indirect calls are the caller's callbacks only (the CAN send and datagram poll, reached
  through the C shim's adapters): each counts --external-bytes, and a callback that needs
  more adds the difference (listed);
- functions without a call-graph file (libgcc helpers, newlib's memcpy/memset) are leaves
  of at most --external-bytes each (default 64; they are listed so that the reader can
  check them against the toolchain's -fstack-usage of those libraries).

Exits 1 if a root has an unbounded path (recursion, dynamic frame), is missing, or needs
more than --limit bytes.
"""
import argparse
import pathlib
import re
import sys

NODE = re.compile(r'node: \{ title: "([^"]+)" label: "([^"]*)"')
EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')
FRAME = re.compile(r"\\n(\d+) bytes \(([a-z,]+)\)")

# The C task API: what firmware calls. An image's main is not a default root, since every
# image in a build has its own.
DEFAULT_ROOTS = [
    "lidarwx_task_init",
    "lidarwx_task_feed",
    "lidarwx_task_step",
    "lidarwx_task_status",
    "lidarwx_task_read_counters",
]
INDIRECT = "__indirect_call"


def demangled(label):
    return label.split("\\n", 1)[0]


def load(build_dir):
    frames = {}  # title -> (bytes, kind, label)
    labels = {}
    calls = {}
    for ci in sorted(pathlib.Path(build_dir).rglob("*.ci")):
        if "CompilerId" in str(ci):
            continue
        for line in ci.read_text(errors="replace").splitlines():
            m = NODE.search(line)
            if m:
                title, label = m.groups()
                labels.setdefault(title, demangled(label))
                f = FRAME.search(label)
                if f:
                    frames[title] = (int(f.group(1)), f.group(2), demangled(label))
                continue
            m = EDGE.search(line)
            if m:
                calls.setdefault(m.group(1), set()).add(m.group(2))
    return frames, labels, calls




def worst(root, frames, labels, calls, external_bytes):
    """Deepest chain from root: (bytes, chain, problems, externals, indirect callers)."""
    memo = {}
    problems = []
    externals = set()
    indirect = set()

    def visit(node, stack):
        if node in stack:
            problems.append("recursion: " + " -> ".join(labels.get(n, n) for n in stack + [node]))
            return 0, [node]
        if node in memo:
            return memo[node]
        if node == INDIRECT:
            # The C shim's adapter (PacketSource, CanSink) and the caller's callback.
            indirect.add(labels.get(stack[-1], stack[-1]))
            return external_bytes, [node]
        if node not in frames and node.replace("C1E", "C2E") in frames:
            node = node.replace("C1E", "C2E")
        if node not in frames:
            externals.add(labels.get(node, node))
            memo[node] = (external_bytes, [node])
            return memo[node]
        own, kind, _ = frames[node]
        if "dynamic" in kind and "bounded" not in kind:
            problems.append(f"dynamic frame: {labels.get(node, node)}")
        best = (0, [])
        for callee in sorted(calls.get(node, ())):
            b = visit(callee, stack + [node])
            if b[0] > best[0]:
                best = b
        memo[node] = (own + best[0], [node] + best[1])
        return memo[node]

    total, chain = visit(root, [])
    return total, chain, problems, sorted(externals), sorted(indirect)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("build_dir")
    ap.add_argument("--root", action="append", help="entry point (symbol); repeatable")
    ap.add_argument("--external-bytes", type=int, default=64)
    ap.add_argument("--limit", type=int, help="fail if a root needs more bytes than this")
    args = ap.parse_args()
    frames, labels, calls = load(args.build_dir)
    if not frames:
        print(f"stack_bound: no *.ci files with frames under {args.build_dir}", file=sys.stderr)
        return 1
    failed = False
    for root in args.root or DEFAULT_ROOTS:
        if root not in frames:
            print(f"{root}: not found in the call graph")
            failed = True
            continue
        total, chain, problems, externals, indirect = worst(
            root, frames, labels, calls, args.external_bytes)
        print(f"{root}: worst-case stack {total} bytes")
        for node in chain:
            own = frames[node][0] if node in frames else args.external_bytes
            name = labels.get(node, node)
            print(f"  {own:5d}  {name[:110]}{'' if node in frames else '  (external, assumed)'}")
        if indirect:
            print(f"  indirect calls (counted {args.external_bytes} B; a callback needing more adds"
                  " the rest), from: " + "; ".join(indirect))
        if externals:
            print(f"  externals assumed {args.external_bytes} B each: " + ", ".join(externals))
        for p in problems:
            print("  UNBOUNDED: " + p)
            failed = True
        if args.limit is not None and total > args.limit:
            print(f"  OVER THE LIMIT of {args.limit} bytes")
            failed = True
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
