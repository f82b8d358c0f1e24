#!/usr/bin/env python3
"""Worst-case stack of the firmware entry points, from GCC's call-graph files.

Build the device code with `-fcallgraph-info=su` (GCC >= 10 writes one VCG file, *.ci, per
object, with each function's own frame from -fstack-usage and its direct calls), then:

    stack_bound.py BUILD_DIR|CI_FILE... [--root NAME ...] [--external-bytes N] [--limit BYTES]

For every root (default: the C task API and the image's main) it prints the deepest call
chain and its bytes: the sum of the frames along the chain. The bound holds when

- no function has a dynamic frame (alloca, VLAs) unless GCC says it is bounded;
- the graph has no cycle (recursion) reachable from the root;
- the library's indirect calls reach only the C shim's adapters (--indirect-target), whose
  own indirect call is the firmware's callback (CAN send, datagram poll, frame observer):
  that counts --external-bytes, and a callback that needs more adds the difference;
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
# The only targets of the library's indirect calls (PacketSource::poll, CanSink::send and the
# frame observer hook): the C shim's adapters in firmware_shim/lidarwx_task.cpp.
DEFAULT_INDIRECT_TARGETS = (r"CallbackSource::poll|CallbackSink::send|"
                            r"\{anonymous\}::observe_frame")


def demangled(label):
    return label.split("\\n", 1)[0]


def load(paths):
    frames = {}  # title -> (bytes, kind, label)
    labels = {}
    calls = {}
    files = []
    for path in map(pathlib.Path, paths):
        files += [path] if path.is_file() else sorted(path.rglob("*.ci"))
    for ci in files:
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


def worst(root, frames, labels, calls, external_bytes, targets):
    """Deepest chain from root: (bytes, chain, problems, externals, indirect callers)."""
    memo = {}
    problems = []
    externals = set()
    indirect = set()

    def visit(node, stack):
        if node == INDIRECT:
            caller = stack[-1]
            indirect.add(labels.get(caller, caller))
            if caller in targets or not targets:
                # From an adapter: the firmware's own callback.
                return external_bytes, [node]
            # The library's virtual calls and its observer hook reach the C shim's adapters,
            # each of which then calls the firmware's callback.
            best = (external_bytes, [node])
            for t in sorted(targets):
                b = visit(t, stack + [node])
                best = max(best, b, key=lambda x: x[0])
            return best
        if node in stack:
            problems.append("recursion: " + " -> ".join(labels.get(n, n) for n in stack + [node]))
            return 0, [node]
        if node in memo:
            return memo[node]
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
    ap.add_argument("paths", nargs="+",
                    help="build directories or .ci files (one image's objects for its main)")
    ap.add_argument("--root", action="append", help="entry point (symbol); repeatable")
    ap.add_argument("--external-bytes", type=int, default=64)
    ap.add_argument("--limit", type=int, help="fail if a root needs more bytes than this")
    ap.add_argument("--indirect-target", default=DEFAULT_INDIRECT_TARGETS,
                    help="regex: the functions an indirect call in the library can reach")
    args = ap.parse_args()
    frames, labels, calls = load(args.paths)
    if not frames:
        print(f"stack_bound: no *.ci files with frames under {' '.join(args.paths)}",
              file=sys.stderr)
        return 1
    pattern = re.compile(args.indirect_target)
    targets = {t for t in frames if pattern.search(labels.get(t, t))}
    failed = False
    for root in args.root or DEFAULT_ROOTS:
        if root not in frames:
            print(f"{root}: not found in the call graph")
            failed = True
            continue
        total, chain, problems, externals, indirect = worst(
            root, frames, labels, calls, args.external_bytes, targets)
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
