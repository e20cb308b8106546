#!/usr/bin/env bash
# The layer rules of slipnav (README "Layers"), checked on every source file's #include lines and on
# the CMake targets platform/ links:
#   platform/   includes nothing from components/ or sim_io/ (its tests neither);
#   components/ includes platform/ and components/, never sim_io/ (its tests may);
#   a quoted include names a file of this tree by its full path (platform/..., components/...,
#   sim_io/..., tests/...) and that file exists;
#   no CMakeLists.txt under platform/ links a target defined under components/ or sim_io/;
#   no member includes the terrain index (MapCellIndex) itself: it uses the index's ports, and only
#   the topology (components/flight/FlightSystem) connects them.
# Test code (test_*, bench_*, fuzz_*, *timing_probe*, anything in a test/ folder) may include
# anything, except that tests of platform/ still include nothing above platform/.
# Usage: check-include-rules.sh <source dir>. Exit 0 when clean, 1 with one line per violation.
set -u
root=${1:?usage: check-include-rules.sh <source dir>}
cd "$root" || exit 2
violations=0
report() { echo "include rule: $*"; violations=$((violations + 1)); }

files=$(find platform components sim_io tests -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) | sort)
[ -n "$files" ] || { echo "include rule: no sources found under $root"; exit 1; }
checked=$(printf '%s\n' "$files" | wc -l)
# One pass over every include line: "file:line: message" for each broken rule.
while IFS= read -r msg; do
  report "$msg"
done < <(printf '%s\n' "$files" | xargs awk '
  function is_test(f,   base) {
    if (f ~ /\/test\//) return 1
    base = f; sub(/.*\//, "", base)
    return base ~ /^(test_|bench_|fuzz_)/ || base ~ /timing_probe/
  }
  /^[ \t]*#[ \t]*include[ \t]*"/ {
    inc = $0; sub(/^[^"]*"/, "", inc); sub(/".*/, "", inc)
    where = FILENAME ":" FNR ": "
    if (inc !~ /^(platform|components|sim_io|tests)\//) {
      print where "\"" inc "\" is not a path from the source root"; next
    }
    if ((getline dummy < inc) < 0) print where "\"" inc "\" does not exist"
    else close(inc)
    if (FILENAME ~ /^platform\// && inc ~ /^(components|sim_io)\//)
      print where "platform/ includes \"" inc "\" (platform includes nothing above it)"
    if (FILENAME ~ /^components\// && !is_test(FILENAME) && inc ~ /^sim_io\//)
      print where "components/ includes \"" inc "\" (flight code never includes sim_io/)"
    if (FILENAME ~ /^components\// && FILENAME !~ /^components\/(patch_index|flight\/FlightSystem)/ &&
        !is_test(FILENAME) && inc == "components/patch_index/MapCellIndex.hpp")
      print where "includes the terrain index itself (members use its ports, components/interfaces/TerrainIndex.hpp; only the topology connects it)"
  }')

# CMake: platform targets link nothing defined above platform/.
upper_targets=$(grep -rhoE 'add_library\(slipnav_[A-Za-z0-9_]+' components sim_io --include=CMakeLists.txt |
  sed 's/add_library(//' | sort -u)
pattern="(^|[[:space:](])($(printf '%s\n' $upper_targets | paste -sd'|'))([[:space:])]|\$)"
while IFS= read -r hit; do
  report "${hit%%:*}: platform/ links a target of components/ or sim_io/: ${hit#*:}"
done < <(find platform -name CMakeLists.txt | sort | xargs grep -HE "$pattern" | grep -v '^[^:]*:[[:space:]]*#')

if [ "$violations" -ne 0 ]; then
  echo "include rules: $violations violation(s) in $checked files"
  exit 1
fi
echo "include rules: $checked files clean"
