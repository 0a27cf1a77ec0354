#!/usr/bin/env bash
# Instructions per operation of the plant kernels, independent of the machine's load:
# callgrind's instruction count of `twip_count KERNEL 2N` minus that of `twip_count KERNEL N`,
# divided by N (start-up and set-up cancel).
#   bench/count_instructions.sh [path/to/twip_count] [N]
set -euo pipefail
exe=${1:-build/bench/twip_count}
n=${2:-20000}
command -v valgrind >/dev/null || { echo "count_instructions: needs valgrind (apt-get install valgrind)" >&2; exit 2; }
count() {  # kernel, iterations -> collected instructions
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$exe" "$1" "$2" 2>&1 >/dev/null |
    sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
printf '%-8s %14s\n' kernel "instr/op"
for k in rhs rk4 dopri5 lanes; do
  a=$(count "$k" "$n")
  b=$(count "$k" $((2 * n)))
  printf '%-8s %14.1f\n' "$k" "$(echo "($b - $a) / $n" | bc -l)"
done
