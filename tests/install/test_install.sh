#!/usr/bin/env bash
# The install works on its own (issue: install, link, import). Installs the build into a temporary
# prefix, copies that prefix elsewhere (a relocated install), then, with the source tree, the
# build tree and ../shared hidden behind empty folders (a private mount namespace: unshare -m),
# runs there: --help, --version --verbose, predict --synthetic, atlas of robotiq_3f and of a user's
# own URDF sidecar, a gripper found through XGRASP_PATH, the C++ example built out of tree with
# -DCMAKE_PREFIX_PATH and the Python example on an RGB-D capture.
#
#   tests/install/test_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
source=$(cd "$2" && pwd)
T=$(mktemp -d "${TMPDIR:-/tmp}/xgrasp-install.XXXXXX")
trap 'rm -rf "$T"' EXIT
fail() { echo "test_install: FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$T/staged" > "$T/install.log" || fail "cmake --install: $(tail -5 "$T/install.log")"
for f in bin/xgrasp lib/libxgrasp_core.so lib/libxgrasp.so lib/libxgrasp_gripper_loader.so \
  lib/xgrasp/libxgrasp_lua_model.so \
  lib/cmake/xgrasp/xgraspConfig.cmake include/xgrasp/xgrasp.h share/xgrasp/scripts/cli/predict.lua \
  share/xgrasp/assets/models/scene share/xgrasp/grippers-urdf/franka/model.urdf; do
  [[ -e "$T/staged/$f" ]] || fail "the install lacks $f"
done
ls "$T"/staged/lib/python3/dist-packages/xgrasp*.so > /dev/null || fail "the install lacks the Python module"
grep -q '"../../../grippers-urdf/franka/model.urdf"' "$T/staged/share/xgrasp/assets/grippers/urdf/franka-urdf.lua" ||
  fail "the installed sidecar does not point at share/xgrasp/grippers-urdf"
# Relocated: the prefix moves after installing.
cp -a "$T/staged" "$T/prefix"
rm -rf "$T/staged"
P="$T/prefix"
# What the hidden trees would otherwise provide: the examples, copied out first.
cp -a "$source/examples" "$T/examples"
mkdir -p "$T/user/models" "$T/path/grippers" "$T/work"
cp -a "$P/share/xgrasp/grippers-urdf/franka" "$T/user/models/franka"
cat > "$T/user/my_franka.lua" <<'LUA'
return {
  name = "my_franka",
  source = "a user's URDF: the Franka Hand's model copied beside this sidecar",
  urdf = "models/franka/model.urdf",
  joints = { panda_finger_joint1 = { open = 0.04, closed = 0.0 } },
  approach = { 0, 0, 1 },
  closing_axis = { 0, 1, 0 },
  w_min_mm = 2.5, w_max_mm = 80, band_mm = 10,
}
LUA
sed 's/name = "wsg50"/name = "lab_wsg"/' "$P/share/xgrasp/assets/grippers/wsg50.lua" > "$T/path/grippers/lab_wsg.lua"

cat > "$T/inside.sh" <<INSIDE
set -euo pipefail
fail() { echo "test_install: FAIL: \$*" >&2; exit 1; }
cd "$T/work"
export PATH="$P/bin:/usr/bin:/bin" XGRASP_CACHE="$T/cache" HOME="$T/home"
unset XGRASP_HOME XGRASP_PATH XGRASP_PLUGIN_DIR PYTHONPATH
[[ ! -e "$source/CMakeLists.txt" ]] || echo "test_install: note: the source tree is not hidden (no mount namespace)"
out=\$(xgrasp --help) || fail "xgrasp --help"
grep -q "predict" <<< "\$out" || fail "--help lists no predict: \$out"
out=\$(xgrasp --version --verbose) || fail "--version --verbose"
grep -q "home: *$P/share/xgrasp (the install's share/xgrasp)" <<< "\$out" || fail "home is not the install's: \$out"
grep -q "plugins: *$P/lib/xgrasp" <<< "\$out" || fail "plugins not from the install: \$out"
echo "\$out"
xgrasp predict --synthetic --synthetic-seed 3 --gripper robotiq_2f_85-urdf --out pred > pred.log || fail "predict: \$(tail -5 pred.log)"
grep -q '"feasible"' pred/grasp.json || fail "predict wrote no grasp.json"
[[ -s pred/overlay.png ]] || fail "predict wrote no overlay.png"
xgrasp atlas --gripper robotiq_3f --out atlas3f > atlas.log || fail "atlas robotiq_3f: \$(tail -5 atlas.log)"
xgrasp atlas --gripper franka-urdf --out atlas-franka > atlas-urdf.log || fail "atlas franka-urdf: \$(tail -5 atlas-urdf.log)"
xgrasp atlas --gripper "$T/user/my_franka.lua" --out atlas-user > atlas-user.log || fail "atlas of a user's sidecar: \$(tail -5 atlas-user.log)"
XGRASP_PATH="$T/path" xgrasp atlas --gripper lab_wsg --out atlas-path > atlas-path.log || fail "XGRASP_PATH: \$(tail -5 atlas-path.log)"
XGRASP_PATH="$T/path" xgrasp --version --verbose | grep -q "XGRASP_PATH *$T/path" || fail "--version --verbose does not show XGRASP_PATH"
# The C++ example, out of tree against the installed package.
cmake -S "$T/examples/cpp" -B ex -DCMAKE_PREFIX_PATH="$P" > ex-configure.log 2>&1 || fail "example configure: \$(tail -20 ex-configure.log)"
cmake --build ex > ex-build.log 2>&1 || fail "example build: \$(tail -20 ex-build.log)"
out=\$(./ex/predict_grasp robotiq_2f_85-urdf) || fail "predict_grasp: \$out"
echo "\$out"
grep -q "^grasp: pixel" <<< "\$out" || fail "the C++ example printed no grasp"
# The Python example on an RGB-D capture (a dataset scene's camera files).
xgrasp dataset --out ds --scenes 1 --grippers 2f-v1 --seed 4 > ds.log || fail "dataset: \$(tail -5 ds.log)"
d=ds/scenes/scene-000000
PYTHONPATH="$P/lib/python3/dist-packages" /usr/bin/python3 "$T/examples/python/predict_rgbd.py" \
  --rgb \$d/camera-rgb.png --depth \$d/camera-depth.tiff --camera \$d/camera.json --out py-overlay.png > py.log 2>&1 ||
  fail "the Python example: \$(tail -20 py.log)"
cat py.log
[[ "\$(head -c 8 py-overlay.png | od -An -tx1 | tr -d ' \n')" == 89504e470d0a1a0a ]] || fail "py-overlay.png is not a PNG"
echo "test_install: ok"
INSIDE
if unshare -m --propagation private true 2> /dev/null; then
  # Empty folders over the trees the install must not need.
  unshare -m --propagation private bash -c "mount -t tmpfs none '$source' && \
    { [[ ! -d '$source/../shared' ]] || mount -t tmpfs none '$source/../shared'; } && \
    { [[ '$build' == '$source'/* ]] || mount -t tmpfs none '$build'; } && bash '$T/inside.sh'"
else
  echo "test_install: no mount namespace here: the trees stay visible, the install is relocated only"
  bash "$T/inside.sh"
fi
