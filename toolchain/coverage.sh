#!/usr/bin/env bash
# make coverage: line and branch coverage of the flight code (components/, platform/) by the host
# unit tests (label unit, the suite the asan preset runs; the integration and UML tests are not
# instrumented), with gcov (gcc --coverage, Debug, preset `coverage`) and gcovr. Writes
# out/coverage/: folders.md and folders.json (per folder of components/ and platform/),
# summary.json (per file), index.html (annotated sources).
#   toolchain/coverage.sh [OUT_DIR]   (COVERAGE_JOBS, default 2; COVERAGE_LABELS, default unit)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/coverage}
jobs=${COVERAGE_JOBS:-2}
labels=${COVERAGE_LABELS:-unit}
command -v gcovr >/dev/null || { echo "coverage: gcovr missing (toolchain/install-deps.sh installs it)"; exit 1; }
# gcov records each source path as the compiler saw it; ccache's base_dir rewrites them relative
# to the object's folder, which gcovr then cannot resolve (every file unreadable, 0 lines), so the
# instrumented build does not use it.
export CCACHE_BASEDIR=
cmake --preset coverage >/dev/null
cmake --build --preset coverage -j "$jobs"
find build/coverage -name '*.gcda' -delete
# Test failures do not stop the report (it says how many failed); the exit status does.
set +e
ctest --preset coverage -L "$labels" -j "$jobs" >build/coverage/ctest.log 2>&1
test_rc=$?
set -e
tail -3 build/coverage/ctest.log
mkdir -p "$out"
gcovr -r . --object-directory build/coverage -j "$jobs" \
  --filter 'components/' --filter 'platform/' \
  --exclude '.*/test_[^/]*' --exclude '.*_probe\.cpp' --exclude '.*/fuzz_[^/]*' --exclude '.*/bench_[^/]*' \
  --exclude '.*TestScene\.hpp' --exclude '.*TestRig\.hpp' --exclude 'platform/testing/.*' --exclude '.*/test/.*' \
  --exclude-unreachable-branches --exclude-throw-branches \
  --json-summary "$out/summary.json" --json-summary-pretty --html-details "$out/index.html" >/dev/null
/usr/bin/python3 - "$out" "$labels" <<'PY'
import json, sys, collections
out, labels = sys.argv[1], sys.argv[2]
files = json.load(open(out + "/summary.json"))["files"]
agg = collections.OrderedDict()
for f in sorted(files, key=lambda f: f["filename"]):
    parts = f["filename"].split("/")
    key = "/".join(parts[:2])
    a = agg.setdefault(key, [0, 0, 0, 0])
    a[0] += f["line_covered"]; a[1] += f["line_total"]; a[2] += f["branch_covered"]; a[3] += f["branch_total"]
pct = lambda c, t: round(100.0 * c / t, 1) if t else None
rows = [{"folder": k, "lines": v[1], "lines_covered": v[0], "line_pct": pct(v[0], v[1]),
         "branches": v[3], "branches_covered": v[2], "branch_pct": pct(v[2], v[3])} for k, v in agg.items()]
tot = [sum(v[i] for v in agg.values()) for i in range(4)]
json.dump({"labels": labels, "folders": rows, "total": {"line_pct": pct(tot[0], tot[1]), "branch_pct": pct(tot[2], tot[3])}},
          open(out + "/folders.json", "w"), indent=1)
with open(out + "/folders.md", "w") as md:
    md.write("| folder | lines | line % | branches | branch % |\n|---|---:|---:|---:|---:|\n")
    for r in rows:
        md.write("| %s | %d | %s | %d | %s |\n" % (r["folder"], r["lines"], r["line_pct"], r["branches"], r["branch_pct"]))
    md.write("| **all** | %d | %s | %d | %s |\n" % (tot[1], pct(tot[0], tot[1]), tot[3], pct(tot[2], tot[3])))
print(open(out + "/folders.md").read())
PY
echo "coverage: $out/folders.md, $out/index.html (ctest -L $labels exit $test_rc)"
exit $test_rc
