#!/usr/bin/env bash
# Applies the project's format (.clang-format, clang-format 14 from Debian's
# clang-format package) to every tracked C++ source and header, or checks it.
#   tools/format.sh            reformat in place
#   tools/format.sh --check    list unformatted files and exit 1 (the ctest
#                              `format.check` runs this; nothing is changed)
set -euo pipefail
cd "$(dirname "$0")/.."
cf=${CLANG_FORMAT:-clang-format}
if ! command -v "$cf" >/dev/null; then
  echo "format.sh: $cf not found (Debian package clang-format; tools/install-deps.sh installs it)" >&2
  exit 2
fi
mapfile -t files < <(git ls-files '*.cc' '*.cpp' '*.hpp' '*.h')
if [ "${1:-}" = --check ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! "$cf" --dry-run --Werror "$f" >/dev/null 2>&1; then
      echo "unformatted: $f (tools/format.sh formats it)"; bad=1
    fi
  done
  [ "$bad" -eq 0 ] && echo "ok   ${#files[@]} files formatted"
  exit "$bad"
fi
"$cf" -i "${files[@]}"
