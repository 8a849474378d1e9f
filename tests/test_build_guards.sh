#!/bin/sh
# The build refuses floating-point modes under which the ray tests' error bounds do
# not hold (common/vec.h): -ffast-math, and float arithmetic carried in a wider
# format (x87, FLT_EVAL_METHOD 2). Each case compiles a file that includes vec.h with
# the compiler of the build ($CC, which may hold words such as "ccache gcc") and
# checks that it is accepted or refused, and why. The Makefile's answer to x87 (SSE2
# arithmetic asked for) is checked by the first case when $CC is such a compiler.
# Run by `make test`; exits 1 on a failure.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
cc=${CC:-cc}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
cases=0
printf '#include "common/vec.h"\nint main(void) { return v3(1.0f, 2.0f, 3.0f).y > 0.0f ? 0 : 1; }\n' > "$tmp/use.c"

# compile FLAGS...: compiles use.c; its messages are in $tmp/err.
compile() { $cc -std=c99 -I"$root" "$@" -c "$tmp/use.c" -o "$tmp/use.o" 2> "$tmp/err"; }

accepted() { # NAME FLAGS...
    name=$1; shift
    cases=$((cases + 1))
    if ! compile "$@"; then
        echo "FAIL $name: refused:"; cat "$tmp/err"; failures=$((failures + 1))
    fi
}
refused() { # NAME MESSAGE FLAGS...
    name=$1; message=$2; shift 2
    cases=$((cases + 1))
    if compile "$@"; then
        echo "FAIL $name: accepted"; failures=$((failures + 1))
    elif ! grep -qF -- "$message" "$tmp/err"; then
        echo "FAIL $name: refused without '$message':"; cat "$tmp/err"; failures=$((failures + 1))
    fi
}

# FPFLAGS and CFLAGS: the Makefile's, in the order its compiles give them (FPFLAGS
# with -msse2 -mfpmath=sse where $CC and CFLAGS keep floats in x87 registers);
# -ffp-contract=off and -O2 when run by hand.
accepted "the build's own flags" ${FPFLAGS:--ffp-contract=off} ${CFLAGS:--O2}
refused "-ffast-math" "-ffast-math (or" -O2 -ffast-math
refused "-ffinite-math-only" "breaks the NaN handling" -O2 -ffinite-math-only
# These two are refused through macros that gcc defines for them (clang 14 defines
# none): asked only of a compiler that names them.
for opt in -funsafe-math-optimizations:__ASSOCIATIVE_MATH__ -fno-signed-zeros:__NO_SIGNED_ZEROS__; do
    if echo | $cc -dM -E "${opt%%:*}" - 2>/dev/null | grep -q "${opt#*:}"; then
        refused "${opt%%:*}" "breaks the NaN handling" -O2 "${opt%%:*}"
    else
        echo "test_build_guards: $cc names no macro for ${opt%%:*}: not asked"
    fi
done
# A wider evaluation told to the compiler's own macro: gcc and clang alike, on any
# processor (float.h defines FLT_EVAL_METHOD from it).
refused "FLT_EVAL_METHOD 2, by its macro" "FLT_EVAL_METHOD 0" -O2 -U__FLT_EVAL_METHOD__ -D__FLT_EVAL_METHOD__=2
accepted "FLT_EVAL_METHOD 16 (float evaluated as float)" -O2 -U__FLT_EVAL_METHOD__ -D__FLT_EVAL_METHOD__=16
# Only x86 compilers know -mfpmath; elsewhere these cases cannot be asked.
if $cc -mfpmath=387 -x c -c /dev/null -o "$tmp/probe.o" 2>/dev/null; then
    refused "x87 arithmetic" "FLT_EVAL_METHOD 0" -O2 -mfpmath=387
    accepted "SSE arithmetic, as the message advises" -O2 -msse2 -mfpmath=sse
else
    echo "test_build_guards: $cc does not take -mfpmath=387 here: the x87 cases are skipped"
fi

echo "test_build_guards: $cases checks, $failures failures"
[ "$failures" -eq 0 ]
