#!/bin/sh
# What lesson 04's bench prints about the cases no real mesh shows: an empty mesh
# (no SAH ratio and no bytes per triangle, left out of the SAH tally), a run in
# which no scene loads (a file with a NaN coordinate: named with its line, exit 2),
# and the list of each traced row's rounds below its bar, which must name exactly
# the rows whose ratio is below it. Each run traces the bench's 2M rays on a tiny
# scene, about a second. The bench is built with Embree or without it; the cases
# expect what each build prints. Speed is never asserted: only what the bench says
# of the speeds it measured. Run by `make test` (not under the sanitizers: the bench
# links Embree); exits 1 on a failure.
set -u
bench=${1:-build/bench_04_binning}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
cases=0

check() { # NAME EXPECTED ACTUAL
    cases=$((cases + 1))
    if [ "$2" != "$3" ]; then
        echo "FAIL $1: expected '$2', got '$3'"; failures=$((failures + 1))
    fi
}
# tally OUTPUT TARGET: the verdict printed after the target's name in the tally.
tally() { printf '%s\n' "$1" | sed -n "s/^  $2 *//p" | head -n 1; }
# field OUTPUT SCENE N: field N of the scene's build row (16 fields).
field() { printf '%s\n' "$1" | awk -v s="$2" -v n="$3" '$1 == s && NF == 16 { print $n; exit }'; }

run() { out=$("$bench" "$@" 2>&1); rc=$?; }

# --- An empty mesh ---------------------------------------------------------------
run empty
check "empty: exit status" 0 "$rc"
embree=no
printf '%s\n' "$out" | grep -q '^Embree [0-9][0-9.]*: device' && embree=yes
check "empty: no SAH ratio" "-" "$(field "$out" empty 11)"
check "empty: no bytes per triangle" "-" "$(field "$out" empty 15)"
check "empty: the two-thread tree is the one-thread tree" "yes" "$(field "$out" empty 14)"
sah_target='SAH within 2% of Embree.s binary tree (SAH o\/e <= 1.02)'
if [ "$embree" = yes ]; then
    check "empty: the SAH tally says why it has no scene" "- (only empty meshes: no SAH to compare)" "$(tally "$out" "$sah_target")"
else
    check "empty, no Embree: the SAH tally says so" "- (no Embree to compare with)" "$(tally "$out" "$sah_target")"
fi
check "empty: no wrong answer" "0" "$(tally "$out" 'wrong answers of ours (wt; must be 0)')"
check "empty: both kinds of ray traced" "2" "$(printf '%s\n' "$out" | grep -c '^empty  *\(primary\|random\)  ')"

# --- The rounds of the rows below their bar ----------------------------------------
# Every traced row whose printed ratio (field 9) is below its bar (0.6 for primary
# rays, 0.4 for random) has its rounds listed, five a kind; no other row has. A
# ratio printed as the bar itself may have been rounded up to it: not judged.
run empty single
check "empty and single: exit status" 0 "$rc"
if [ "$embree" = yes ]; then
    check "empty and single: the empty mesh left out of the SAH tally" "1 of 1" "$(tally "$out" "$sah_target")"
    printf '%s\n' "$out" | awk '
        /^rows below their bar/ { notes = 1; next }
        /^the issue.s targets/ { notes = 0 }
        notes && NF > 0 { print "noted " $1 " " $2 " " NF }
        !notes && NF >= 17 && ($2 == "primary" || $2 == "random") && $9 ~ /^[0-9.]+$/ {
            bar = $2 == "primary" ? 0.6 : 0.4
            if ($9 + 0 < bar) print "below " $1 " " $2
            else if ($9 + 0 > bar) print "above " $1 " " $2
        }' > "$tmp/rows"
    below=$(grep -c '^below' "$tmp/rows")
    if [ "$below" -eq 0 ]; then
        echo "test_bench_04: no traced row fell below its bar in this run: the rounds list is checked only for rows above it"
    fi
    while read -r kind scene what rest; do
        case $kind in
            below) want=1 ;;
            above) want=0 ;;
            *) continue ;;
        esac
        got=$(grep -c "^noted $scene $what " "$tmp/rows")
        check "the rounds list names $scene $what only if it is below its bar" "$want" "$got"
        # A note: scene, kind, then "wt" and 5 rounds, "mt" and 5, "embree" and 5.
        [ "$got" = 1 ] && check "$scene $what: five rounds of each kind" "20" \
            "$(sed -n "s/^noted $scene $what //p" "$tmp/rows")"
    done < "$tmp/rows"
else
    check "empty and single, no Embree: no rounds listed" "0" "$(printf '%s\n' "$out" | grep -c '^rows below their bar')"
fi

# --- No scene loads ----------------------------------------------------------------
printf 'v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n' > "$tmp/nan.obj"
run "$tmp/nan.obj"
check "a NaN coordinate: exit status 2" 2 "$rc"
check "a NaN coordinate: named with its file and line" 1 \
    "$(printf '%s\n' "$out" | grep -cF "$tmp/nan.obj:3: coordinate 'nan' is not a finite float")"
check "no scene measured: every speed and SAH verdict says so" 4 \
    "$(printf '%s\n' "$out" | grep -c ' - (no scene measured)$')"

echo "test_bench_04: $cases checks, $failures failures"
[ "$failures" -eq 0 ]
