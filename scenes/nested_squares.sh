#!/bin/sh
# nested_squares.sh - write N triangles (default 2000) whose bounding boxes are squares
# nested around the origin, in the plane z = 0, as a .tri file (default
# out/nested_squares.tri in the repository):   sh scenes/nested_squares.sh [OUTPUT [N]]
#
# Every triangle has the same box centre, so no centroid plane separates any two of
# them; lesson 04 then bins the boxes' lower corners (binning.h). Triangle i spans
# [-s, s] in x and y, with s = 1 + (7919 i mod N): the sizes 1..N in a shuffled order
# (7919 is prime, so N must not be a multiple of it), pointing up for odd i and down
# for even i. The same triangles as make_nested_squares in tests/test_04_binning.c.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here/../out/nested_squares.tri}
n=${2:-2000}
case $n in
    ''|*[!0-9]*|0) echo "nested_squares.sh: N must be a positive whole number, not '$n'" >&2; exit 2 ;;
esac
if [ $((n % 7919)) -eq 0 ]; then
    echo "nested_squares.sh: N must not be a multiple of 7919 (the sizes would repeat): $n" >&2; exit 2
fi
mkdir -p "$(dirname "$out")"
awk -v n="$n" 'BEGIN {
    print "# nested_squares.tri - written by scenes/nested_squares.sh: " n " triangles, one box centre"
    for (i = 0; i < n; i++) {
        s = 1 + (i * 7919) % n; up = i % 2 ? s : -s
        printf "%d %d 0  %d %d 0  0 %d 0\n", -s, -up, s, -up, up
    }
}' > "$out"
echo "wrote $out ($n triangles)"
