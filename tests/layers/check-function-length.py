#!/usr/bin/env python3
"""The short-functions rule on flight code (docs/contributing.md): no function in components/ or
platform/ (tests, benchmarks, fuzz targets and test helpers excepted) longer than LIMIT lines of
body. A function here is what the project's formatting makes of one: a definition starting at
column 0 (its signature may continue on indented lines) whose body ends at the next '}' in column 0.
Inline member functions inside a class body are not measured (they are indented).
  check-function-length.py SOURCE_DIR [LIMIT=100]
Prints every function over the limit (lines, file:line, signature) and exits 1 if there is one."""
import os
import re
import sys

NOT_A_FUNCTION = re.compile(r"^(namespace|class|struct|enum|union|extern|template\s*<[^>]*>\s*(class|struct))\b")


def skipped(folder, name):
    return (not name.endswith((".cpp", ".hpp")) or name.startswith(("test_", "bench_", "fuzz_"))
            or "/test" in folder)


def long_functions(path, limit):
    lines = open(path, errors="replace").read().split("\n")
    found, start, i = [], None, 0
    while i < len(lines):
        line = lines[i]
        if line and not line[0].isspace() and not line.startswith(("}", "#", "//")):
            start = i
        if start is not None and line.rstrip().endswith("{") and (i == start or line.startswith(" ")):
            head = " ".join(x.strip() for x in lines[start:i + 1])
            if "(" in head and not NOT_A_FUNCTION.match(head) and "=" not in head.split("(")[0]:
                end = i + 1
                while end < len(lines) and not lines[end].startswith("}"):
                    end += 1
                if end - i - 1 > limit:
                    found.append((end - i - 1, start + 1, head[:100]))
                i, start = end, None
        i += 1
    return found


def main():
    src = sys.argv[1]
    limit = int(sys.argv[2]) if len(sys.argv) > 2 else 100
    bad, files = [], 0
    for root in ("components", "platform"):
        for folder, _, names in sorted(os.walk(os.path.join(src, root))):
            for name in sorted(names):
                if skipped(folder, name):
                    continue
                files += 1
                path = os.path.join(folder, name)
                bad += [(n, f"{os.path.relpath(path, src)}:{line}", head) for n, line, head in long_functions(path, limit)]
    for n, where, head in sorted(bad, reverse=True):
        print(f"{n} lines: {where}: {head}")
    print(f"{files} files, {len(bad)} function(s) over {limit} lines")
    return 1 if bad or files == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
