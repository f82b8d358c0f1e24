#!/usr/bin/env python3
"""clang-tidy or cppcheck over the device code (lib/, firmware_shim/; include/ through them).

Usage: run_static_analysis.py clang-tidy|cppcheck BUILD_DIR SOURCE_DIR [FILE...]

The device sources and their flags come from BUILD_DIR/compile_commands.json; the checks from
SOURCE_DIR/.clang-tidy and the cppcheck options below. Given FILEs (the self-test fixture) are
analysed with plain C++17 flags instead. Exit 1 with "TOOL: N finding(s)" on any finding.
"""
import concurrent.futures
import json
import os
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

DEVICE_DIRS = ("lib", "firmware_shim")
# warning: portability and performance findings; style is left to review. Errors always on.
CPPCHECK_ARGS = ["--enable=warning,performance,portability", "--inline-suppr",
                 "--error-exitcode=1", "--std=c++17", "--quiet",
                 "--template={file}:{line}:{column}: {severity}: {message} [{id}]"]
FINDING = re.compile(r"^\S+:\d+:\d+: (warning|error|style|performance|portability): ")


def device_entries(build_dir, source_dir):
    db = json.loads((build_dir / "compile_commands.json").read_text())
    roots = [str(source_dir / d) + os.sep for d in DEVICE_DIRS]
    return [e for e in db if any(e["file"].startswith(r) for r in roots)
            and e["file"].endswith(".cpp")]


def run_clang_tidy(tool, build_dir, source_dir, files):
    def one(path):
        cmd = [tool, "--quiet", "--extra-arg=-Wno-unknown-warning-option", path]
        cmd += (["--", "-std=c++17", f"-I{source_dir / 'include'}"] if files
                else ["-p", str(build_dir)])
        r = subprocess.run(cmd, capture_output=True, text=True)
        return r.returncode, r.stdout + r.stderr
    paths = files or sorted({e["file"] for e in device_entries(build_dir, source_dir)})
    findings, failed = [], False
    with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
        for rc, out in pool.map(one, paths):
            lines = [ln for ln in out.splitlines() if FINDING.match(ln)]
            findings += lines
            failed = failed or rc != 0
            if lines or rc != 0:
                print(out)
    # A header's finding is reported once per source that includes it.
    return len(set(findings)), failed, len(paths)


def run_cppcheck(tool, build_dir, source_dir, files):
    with tempfile.TemporaryDirectory() as tmp:
        if files:
            target = [f"-I{source_dir / 'include'}"] + files
            count = len(files)
        else:
            entries = device_entries(build_dir, source_dir)
            db = pathlib.Path(tmp, "compile_commands.json")
            db.write_text(json.dumps(entries))
            target = [f"--project={db}", f"-j{os.cpu_count() or 2}"]
            count = len(entries)
        r = subprocess.run([tool] + CPPCHECK_ARGS + target, capture_output=True, text=True)
    out = r.stdout + r.stderr
    findings = [ln for ln in out.splitlines() if FINDING.match(ln)]
    if out.strip():
        print(out)
    return len(set(findings)), r.returncode != 0, count


def main():
    if len(sys.argv) < 4 or sys.argv[1] not in ("clang-tidy", "cppcheck"):
        sys.exit(__doc__)
    name = sys.argv[1]
    build_dir, source_dir = pathlib.Path(sys.argv[2]), pathlib.Path(sys.argv[3]).resolve()
    files = [str(pathlib.Path(f).resolve()) for f in sys.argv[4:]]
    tool = shutil.which(name)
    if tool is None:
        sys.exit(f"{name}: not installed (tools/scripts/install-deps.sh installs it)")
    run = run_clang_tidy if name == "clang-tidy" else run_cppcheck
    findings, failed, count = run(tool, build_dir, source_dir, files)
    if findings or failed:
        print(f"{name}: {findings} finding(s) in {count} file(s)")
        return 1
    print(f"{name}: no finding in {count} file(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
