#!/usr/bin/env bash
# The Debian package (`cpack -G DEB`): its dependencies are real Debian packages (from
# dpkg-shlibdeps over every binary, plugins included), its file list holds the executable,
# share/xgrasp, the CMake package and the Python module, and its contents run once unpacked.
#
#   tests/install/test_package.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
T=$(mktemp -d "${TMPDIR:-/tmp}/xgrasp-deb.XXXXXX")
trap 'rm -rf "$T"' EXIT
fail() { echo "test_package: FAIL: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB -B "$T/out" > "$T/cpack.log" 2>&1) || fail "cpack: $(tail -20 "$T/cpack.log")"
deb=$(ls "$T"/out/xgrasp_*.deb) || fail "cpack made no xgrasp_*.deb: $(ls "$T/out")"
echo "package: $(basename "$deb") ($(du -h "$deb" | cut -f1))"
info=$(dpkg-deb -I "$deb")
depends=$(sed -n 's/^ Depends: //p' <<< "$info")
echo "Depends: $depends"
for p in libtorch libopencv-imgcodecs libopencv-core libpcl-io libmujoco libosmesa6 liblua5.4 \
  libassimp libstdc++6 python3-numpy; do
  grep -q "$p" <<< "$depends" || fail "Depends lacks $p"
done
# Every dependency is a package this system knows.
for p in $(tr ',|' '\n\n' <<< "$depends" | sed 's/(.*)//; s/ //g' | grep -v '^$'); do
  apt-cache show "$p" > /dev/null 2>&1 || fail "Depends names '$p', which is no Debian package"
done
files=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/xgrasp ./usr/share/xgrasp/scripts/cli/predict.lua ./usr/share/xgrasp/assets/models/scene/ \
  ./usr/share/xgrasp/grippers-urdf/franka/model.urdf ./usr/lib/cmake/xgrasp/xgraspConfig.cmake \
  ./usr/lib/cmake/xgrasp/xgraspTargets.cmake ./usr/include/xgrasp/xgrasp.h ./usr/lib/libxgrasp.so \
  ./usr/lib/xgrasp/libxgrasp_lua_model.so; do
  grep -qx "$f" <<< "$files" || fail "the package lacks $f"
done
grep -q '^./usr/lib/python3/dist-packages/xgrasp\..*\.so$' <<< "$files" || fail "the package lacks the Python module"
# Unpacked anywhere, it runs (the binaries find their libraries relative to themselves).
dpkg-deb -x "$deb" "$T/root"
out=$(XGRASP_CACHE="$T/cache" "$T/root/usr/bin/xgrasp" --version --verbose) || fail "unpacked xgrasp --version"
grep -q "home: *$T/root/usr/share/xgrasp" <<< "$out" || fail "unpacked home: $out"
XGRASP_CACHE="$T/cache" "$T/root/usr/bin/xgrasp" atlas --gripper franka-urdf --out "$T/atlas" > "$T/atlas.log" ||
  fail "unpacked atlas: $(tail -5 "$T/atlas.log")"
echo "test_package: ok"
