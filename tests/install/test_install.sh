#!/usr/bin/env bash
# Installs granwave into a temporary prefix and uses it as a user would (ctest: install.*):
#   tests/install/test_install.sh BUILD_DIR SOURCE_DIR PYTHON
# 1. cmake --install BUILD_DIR --prefix P: the binary, libgranwave.a, headers, the CMake package,
#    the Python package and the figure scripts land under P;
# 2. a ten-line consumer (tests/install/consumer) builds with find_package(granwave) and prints
#    the theory speed of a case, which must equal the Python module's;
# 3. `import granwave` from P (not the build tree) relaxes a tiny case;
# 4. the installed binary finds its figure scripts under P/share/granwave/python.
set -euo pipefail
build=$1 source=$2 python=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
P=$tmp/prefix
for f in bin/granwave lib/libgranwave.a include/granwave/io/config.hpp include/granwave/core/version.hpp \
         lib/cmake/granwave/granwaveConfig.cmake lib/cmake/granwave/granwaveTargets.cmake \
         share/granwave/python/figures.py share/granwave/python/granwave_h5.py; do
  [[ -f $P/$f ]] || fail "$f not installed"
done
site=$(ls -d "$P"/lib/python3*/dist-packages 2>/dev/null | head -1)
[[ -n $site && -f $site/granwave/__init__.py ]] || fail "the Python package is not under $P/lib/python3*/dist-packages"
ls "$site"/granwave/_granwave*.so > /dev/null || fail "the extension module is not installed"

cat > "$tmp/tiny.toml" <<'CASE'
name = "installed"
[packing]
layers = 12
[wave]
duration = 1e-4
CASE

cmake -S "$source/tests/install/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$P" -DCMAKE_BUILD_TYPE=Release \
  > "$tmp/consumer.log" 2>&1 || { cat "$tmp/consumer.log"; fail "find_package(granwave) in a consumer"; }
cmake --build "$tmp/consumer" > "$tmp/consumer-build.log" 2>&1 || { cat "$tmp/consumer-build.log"; fail "building the consumer"; }
consumer=$("$tmp/consumer/consumer" "$tmp/tiny.toml")

# the module from the prefix (PYTHONPATH replaced, run outside the build and source trees)
module=$(cd "$tmp" && env PYTHONPATH="$site" "$python" -c "
import granwave, os, sys
assert os.path.realpath(granwave.__file__).startswith(os.path.realpath('$P')), granwave.__file__
p = granwave.relax('tiny.toml')
assert p.info['relaxed'] and p.positions.shape == (16 * 14, 3), p.positions.shape
c = granwave._granwave.load_config('tiny.toml')
print(granwave.__version__, c.name, repr(c.theory_speed_monodisperse()))
")
read -r cv cn cs <<< "$consumer"
read -r mv mn ms <<< "$module"
[[ $cv == "$mv" && $cn == "$mn" ]] || fail "consumer says '$consumer', module says '$module'"
"$python" -c "import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(0 if a == b else 1)" "$cs" "$ms" \
  || fail "theory speed: consumer $cs, module $ms"

help=$("$P/bin/granwave" paper --help)
grep -qF "$P/share/granwave/python/figures.py" <<< "$help" \
  || fail "the installed binary does not take its figure script from $P/share/granwave/python: $(grep -i figure <<< "$help")"
echo "install: binary, library, headers, CMake package, Python module and figure scripts work from $P"
