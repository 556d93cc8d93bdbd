#!/usr/bin/env bash
# Fails when a C++ source of the tree differs from what clang-format makes of it with the
# tree's own .clang-format; lists each file and how many places differ.
# Usage: check_format.sh SOURCE_DIR [CLANG_FORMAT]
set -euo pipefail
src=${1:?usage: check_format.sh SOURCE_DIR [CLANG_FORMAT]}
clang_format=${2:-clang-format}
cd "$src"
# The tracked sources when this is a git checkout; otherwise every source outside build trees.
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' '*.h')
else
  mapfile -t files < <(find common components idl tests -name '*.cpp' -o -name '*.hpp' -o -name '*.h' | sort)
fi
[ ${#files[@]} -gt 0 ] || { echo "check_format: no C++ sources found under $src" >&2; exit 1; }
# One clang-format run over every file; each difference is a "file:line:col: warning:" line.
report=$("$clang_format" --style=file --dry-run "${files[@]}" 2>&1 || true)
bad=$(grep ': warning: ' <<<"$report" | cut -d: -f1 | sort | uniq -c || true)
if [ -n "$bad" ]; then
  while read -r n f; do echo "$f: $n differences from clang-format (fix: clang-format -i $f)"; done <<<"$bad"
  echo "check_format: $(wc -l <<<"$bad") of ${#files[@]} files are not formatted" >&2
  exit 1
fi
if grep -qE '(^|: )error' <<<"$report"; then
  echo "$report" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files formatted"
