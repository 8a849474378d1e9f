#!/bin/sh
# The two scripts that choose the benches' peer, run against stand-ins:
#   .ci/embree-flags  which Embree the benches link (build/config.mk's lines);
#   .ci/bench-peers   what `make bench` brings first, and when it drops a stale
#                     build/config.mk.
# pkg-config, the compiler, dpkg-query, .ci/deps and scenes/fetch_meshes.sh are small
# scripts in a scratch directory that answer as each case says, so the cases do not
# depend on what this machine has installed. Run by `make test`; exits 1 on a failure.
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
cases=0

# --- Stand-ins -----------------------------------------------------------------
mkdir -p "$tmp/bin" "$tmp/inc"
# pkg-config knows the modules in $PC_MODULES.
cat > "$tmp/bin/pkg-config" <<'EOF'
#!/bin/sh
op=$1; mod=$2
case " ${PC_MODULES:-} " in *" $mod "*) ;; *) exit 1 ;; esac
case $op in
    --exists) ;;
    --cflags) echo "-I/pc/$mod" ;;
    --libs) echo "-l$mod" ;;
esac
EOF
# The compiler links only against the libraries in $CC_LIBS, writes its -o file, and
# notes where it wrote it in $CC_NOTE.
cat > "$tmp/bin/cc-stub" <<'EOF'
#!/bin/sh
out=""; ok=1
while [ $# -gt 0 ]; do
    case $1 in
        -o) out=$2; shift ;;
        -l*) case " ${CC_LIBS:-} " in *" ${1#-l} "*) ;; *) ok=0 ;; esac ;;
    esac
    shift
done
cat >/dev/null
[ -n "${CC_NOTE:-}" ] && echo "$out" >> "$CC_NOTE"
[ "$ok" = 1 ] && [ -n "$out" ] && : > "$out"
[ "$ok" = 1 ]
EOF
# dpkg-query reports the packages in $DPKG_INSTALLED as installed.
cat > "$tmp/bin/dpkg-query" <<'EOF'
#!/bin/sh
for pkg; do :; done
case " ${DPKG_INSTALLED:-} " in *" $pkg "*) printf 'install ok installed' ;; *) exit 1 ;; esac
EOF
chmod +x "$tmp/bin/"*
PATH="$tmp/bin:$PATH"
export PATH

# expect NAME PATTERN OUTPUT: OUTPUT has a line equal to PATTERN (grep -x).
expect() {
    cases=$((cases + 1))
    if ! printf '%s\n' "$3" | grep -qx -- "$2"; then
        echo "FAIL $1: no line '$2' in:"
        printf '%s\n' "$3" | sed 's/^/    /'
        failures=$((failures + 1))
    fi
}
# refuse NAME PATTERN OUTPUT: no line of OUTPUT matches PATTERN (grep).
refuse() {
    cases=$((cases + 1))
    if printf '%s\n' "$3" | grep -q -- "$2"; then
        echo "FAIL $1: a line matches '$2' in:"
        printf '%s\n' "$3" | sed 's/^/    /'
        failures=$((failures + 1))
    fi
}

# flags PC_MODULES CC_LIBS: embree-flags' output with the headers in $tmp/inc, its
# probe in $tmp/probe, run from $tmp/cwd.
mkdir -p "$tmp/probe" "$tmp/cwd"
flags() {
    (cd "$tmp/cwd" && PC_MODULES=$1 CC_LIBS=$2 CC_NOTE="$tmp/cc-note" EMBREE_INCLUDE_DIR="$tmp/inc" \
        sh "$root/.ci/embree-flags" cc-stub "$tmp/probe")
}
# no_file NAME PATH: PATH does not exist; a_file NAME PATH: it does.
no_file() {
    cases=$((cases + 1))
    if [ -e "$2" ]; then
        echo "FAIL $1: $2 exists"
        failures=$((failures + 1))
    fi
}
a_file() {
    cases=$((cases + 1))
    if [ ! -e "$2" ]; then
        echo "FAIL $1: no $2"
        failures=$((failures + 1))
    fi
}

# --- .ci/embree-flags ------------------------------------------------------------
out=$(flags "embree3" "")
expect "pkg-config's Embree 3" "EMBREE_CFLAGS := -DHAVE_EMBREE=3 -I/pc/embree3" "$out"
expect "pkg-config's Embree 3 libs" "EMBREE_LIBS := -lembree3" "$out"

out=$(flags "embree3 embree4" "")
expect "Embree 3 before 4" "EMBREE_CFLAGS := -DHAVE_EMBREE=3 -I/pc/embree3" "$out"
refuse "Embree 3 before 4, one choice" "HAVE_EMBREE=4" "$out"

out=$(flags "embree4" "")
expect "pkg-config's Embree 4" "EMBREE_CFLAGS := -DHAVE_EMBREE=4 -I/pc/embree4" "$out"
expect "pkg-config's Embree 4 libs" "EMBREE_LIBS := -lembree4" "$out"

rm -f "$tmp/cc-note"
out=$(flags "" "embree4")
expect "Embree 4 by the probe" "EMBREE_CFLAGS := -DHAVE_EMBREE=4" "$out"
expect "Embree 4 by the probe, libs" "EMBREE_LIBS := -lembree4" "$out"
expect "the probe is compiled into DIR" "$tmp/probe/embree-probe" "$(cat "$tmp/cc-note" 2>/dev/null)"
no_file "the probe removed" "$tmp/probe/embree-probe"
no_file "nothing written where it runs" "$tmp/cwd/embree-probe"

out=$(flags "" "embree3 embree4")
expect "Embree 3 by the probe first" "EMBREE_CFLAGS := -DHAVE_EMBREE=3" "$out"
refuse "Embree 3 by the probe, one choice" "HAVE_EMBREE=4" "$out"

out=$(flags "" "")
refuse "no Embree: no flags" "^EMBREE_" "$out"
expect "no Embree: the header line" "# embree header: absent" "$out"

mkdir -p "$tmp/inc/embree4"
: > "$tmp/inc/embree4/rtcore.h"
out=$(PC_MODULES="" EMBREE_INCLUDE_DIR="$tmp/inc" sh "$root/.ci/embree-flags" header)
rc=$?
expect "the Embree 4 header" "embree4" "$out"
expect "embree-flags header's exit status" "0" "$rc"
mkdir -p "$tmp/inc/embree3"
: > "$tmp/inc/embree3/rtcore.h"
out=$(PC_MODULES="" EMBREE_INCLUDE_DIR="$tmp/inc" sh "$root/.ci/embree-flags" header)
expect "both headers: Embree 3" "embree3" "$out"
rm -rf "$tmp/inc/embree3" "$tmp/inc/embree4"

# --- .ci/bench-peers ---------------------------------------------------------------
# A scratch checkout: the real bench-peers and embree-flags, stand-in deps and fetch
# scripts that exit with $DEPS_RC and $FETCH_RC and leave a mark that they ran.
repo="$tmp/repo"
mkdir -p "$repo/.ci" "$repo/scenes" "$repo/out"
cp "$root/.ci/bench-peers" "$root/.ci/embree-flags" "$repo/.ci/"
printf '#!/bin/sh\necho "$@" > "%s/deps-ran"\nexit ${DEPS_RC:-0}\n' "$tmp" > "$repo/.ci/deps"
printf '#!/bin/sh\n: > "%s/fetch-ran"\nexit ${FETCH_RC:-0}\n' "$tmp" > "$repo/scenes/fetch_meshes.sh"

# peers DPKG_INSTALLED PC_MODULES: bench-peers' output, run in the scratch checkout.
peers() {
    rm -f "$tmp/deps-ran" "$tmp/fetch-ran"
    (cd "$repo" && DPKG_INSTALLED=$1 PC_MODULES=$2 EMBREE_INCLUDE_DIR="$tmp/inc" sh .ci/bench-peers out 2>&1)
}
cfg="$repo/out/config.mk"

printf 'EMBREE_CFLAGS := -DHAVE_EMBREE=3\n# embree header: absent\n' > "$cfg"
out=$(peers "libembree-dev" "embree3")
no_file "a config.mk written before Embree 3 was installed, dropped" "$cfg"

printf '# embree header: embree3\n' > "$cfg"
out=$(peers "libembree-dev" "embree3")
refuse "Embree 3 found: no warning" "neither Embree 3 nor 4" "$out"
a_file "a config.mk written for the Embree that is there, kept" "$cfg"
no_file "libembree-dev installed: not installed again" "$tmp/deps-ran"
a_file "the meshes fetched" "$tmp/fetch-ran"

printf '# embree header: embree3\n' > "$cfg"
out=$(peers "" "")
no_file "Embree removed: the old config.mk dropped" "$cfg"
expect "Embree removed: .ci/deps asked for it" "libembree-dev" "$(cat "$tmp/deps-ran" 2>/dev/null)"
refuse "Embree installed by .ci/deps" "could not be installed" "$out"
refuse "no Embree, none installed: no version warning" "neither Embree 3 nor 4" "$out"

out=$(export DEPS_RC=1 FETCH_RC=1; peers "" "")
rc=$?
expect "no Embree to install" "bench: libembree-dev could not be installed: the benches run without Embree" "$out"
expect "no meshes to fetch" "bench: the real meshes could not be fetched: the benches run without them" "$out"
expect "no peers to be had: exit status 0 (the benches run without them)" "0" "$rc"

out=$(peers "libembree-dev" "")
expect "an Embree of another version" "bench: the installed libembree-dev is neither Embree 3 nor 4 (no embree3/ or embree4/rtcore.h): the benches run without it" "$out"

echo "test_ci_scripts: $cases checks, $failures failures"
[ "$failures" -eq 0 ]
