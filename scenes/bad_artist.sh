#!/bin/sh
# bad_artist.sh - write scenes/bad_artist.tri, lesson 03's default scene (through
# scenes/bad_artist.scene, which adds a camera). The file is checked in; rerun this
# only to change the scene:   sh scenes/bad_artist.sh [OUTPUT [SPREAD]]
# SPREAD (default 0) moves the k-th copy of the poster SPREAD * k along z: with
# 0.0005, the variant termination.c measures (lessons/03_termination), written to
# another file: sh scenes/bad_artist.sh out/spread.tri 0.0005
#
# A scene as a careless artist might deliver it, y up, about [-1.5, 1.5]^3 around
# the objects (slide 13: SAH termination "solves the problem of the Bad Artist"):
#   - the floor is ONE huge triangle, 80 units wide, under everything else;
#   - 48 pebbles of 64 small triangles each lie on it (the well-behaved part);
#   - a poster on the back wall was pasted 40 times at the same spot: 40 exact
#     copies of one quad (2 triangles), the duplicate faces asset pipelines are
#     full of;
#   - 64 "wires" cross the whole scene: long slivers 3 units long and 0.004 wide.
# No cut separates the 80 poster triangles into children much smaller than their
# parent, so splitting them only adds boxes that every ray through the poster must
# test as well; a fixed leaf size of 4 must split them anyway. The wires overlap
# one another along their whole length in x in the same way.
# Everything is drawn from a seeded MINSTD generator (x = 48271 x mod 2^31 - 1,
# exact in awk's doubles), so the file is the same on every machine and every awk.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here/bad_artist.tri}
spread=${2:-0}
case ${spread#-} in
    ''|*[!0-9.]*|*.*.*|.) echo "bad_artist.sh: SPREAD must be a number such as 0.0005, not '$spread'" >&2; exit 2 ;;
esac

mkdir -p "$(dirname "$out")"
awk -v spread="$spread" 'function rnd() { seed = (seed * 48271) % 2147483647; return seed / 2147483647 }
function range(lo, hi) { return lo + (hi - lo) * rnd() }
function tri(ax, ay, az, bx, by, bz, cx, cy, cz) {
    printf "%.5f %.5f %.5f  %.5f %.5f %.5f  %.5f %.5f %.5f\n", ax, ay, az, bx, by, bz, cx, cy, cz
}
BEGIN {
    seed = 20200205
    print "# bad_artist.tri - written by scenes/bad_artist.sh; nine numbers per triangle"
    print "# (x y z of its three vertices). One huge floor triangle, 48 pebbles of 64"
    print "# small triangles, 40 copies of one poster quad, 64 long wires."

    # The floor: one triangle, far larger than the rest of the scene.
    tri(-40, -1, -25, 40, -1, -25, 0, -1, 40)

    # Pebbles on a jittered 8 x 6 grid over x in [-1, 1], z in [-0.9, 0.9].
    for (gz = 0; gz < 6; gz++) for (gx = 0; gx < 8; gx++) {
        px = -1 + (gx + range(0.25, 0.75)) * 2 / 8
        pz = -0.9 + (gz + range(0.25, 0.75)) * 1.8 / 6
        py = -1 + range(0.06, 0.3)
        for (k = 0; k < 64; k++) {
            # a small triangle around a point in the pebble (a cube of side 0.12)
            qx = px + range(-0.06, 0.06); qy = py + range(-0.06, 0.06); qz = pz + range(-0.06, 0.06)
            tri(qx + range(-0.02, 0.02), qy + range(-0.02, 0.02), qz + range(-0.02, 0.02),
                qx + range(-0.02, 0.02), qy + range(-0.02, 0.02), qz + range(-0.02, 0.02),
                qx + range(-0.02, 0.02), qy + range(-0.02, 0.02), qz + range(-0.02, 0.02))
        }
    }

    # The poster, pasted 40 times: x in [-1.2, 1.2], y in [-1, 0.8], z = -1.3.
    for (k = 0; k < 40; k++) {
        z = -1.3 + spread * k
        tri(-1.2, -1, z, 1.2, -1, z, 1.2, 0.8, z)
        tri(-1.2, -1, z, 1.2, 0.8, z, -1.2, 0.8, z)
    }

    # Wires from x = -1.5 to x = 1.5, at random heights and depths.
    for (k = 0; k < 64; k++) {
        y0 = range(-0.9, 0.7); z0 = range(-1.2, 1.2); y1 = range(-0.9, 0.7); z1 = range(-1.2, 1.2)
        tri(-1.5, y0, z0, 1.5, y1, z1, 1.5, y1 + 0.004, z1)
    }
}' > "$out"
echo "wrote $out"
