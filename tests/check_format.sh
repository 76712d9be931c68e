#!/usr/bin/env bash
# Fails when a tracked C++ file (.cpp, .h) differs from what clang-format-14 makes of it with the repository's
# .clang-format; lists the files. Exit 77 (a skip) without clang-format-14 or outside a git checkout.
# Fix: clang-format-14 -i FILE...
set -u
root=${1:-.}
cd "$root" || { echo "format: cannot enter $root"; exit 2; }
command -v clang-format-14 >/dev/null || { echo "format: clang-format-14 not installed (skipped)"; exit 77; }
files=$(git ls-files '*.cpp' '*.h' 2>/dev/null) || { echo "format: not a git checkout (skipped)"; exit 77; }
[[ -n $files ]] || { echo "format: no C++ files listed by git (skipped)"; exit 77; }
bad=()
while IFS= read -r f; do
  clang-format-14 --style=file "$f" | cmp -s - "$f" || bad+=("$f")
done <<<"$files"
if ((${#bad[@]})); then
  echo "format: ${#bad[@]} files differ from .clang-format (clang-format-14 -i them):"
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
echo "format: ok ($(wc -l <<<"$files") files)"
