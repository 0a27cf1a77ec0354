#!/usr/bin/env bash
# Every tracked C++ file is formatted as .clang-format says (Google style, 100 columns):
#   tests/format_test.sh SOURCE_DIR   (fix with: clang-format -i FILE)
set -euo pipefail
cd "$1"
files=$(git ls-files '*.cpp' '*.hpp' '*.h')
# --dry-run -Werror prints each change it would make and fails on the first file that needs one.
clang-format --dry-run -Werror $files
echo "format: $(echo "$files" | wc -w) files as .clang-format says"
