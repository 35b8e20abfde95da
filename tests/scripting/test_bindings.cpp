// The xg bindings seen from Lua: each script asserts in Lua and the test checks its exit code.
#include <gtest/gtest.h>

#include <filesystem>

#include "scripting/state.h"
#include "tests/test_util.h"

namespace xg::lua {

namespace {

int run(const std::string& code, StateOptions o = {}) {
  o.home = test::source_root();
  o.script_roots = {test::source_root() + "/scripts"};
  State state(o);
  return state.run_string(code, "=test");
}

}  // namespace

TEST(Bindings, GripperAndAtlasFromLua) {
  auto dir = test::temp_dir();
  setenv("XGRASP_CACHE", (dir / "cache").c_str(), 1);
  EXPECT_EQ(run(R"lua(
    local g = xg.gripper.load("2f-v1")
    assert(g:type() == "Gripper" and g:name() == "2f-v1" and g:kind() == "spec")
    assert(g:fingers() == 2)
    assert(math.abs(g:width_mm(11) - g:w_max_mm()) < 1e-9)
    assert(math.abs(g:width_mm(0) - g:w_min_mm()) < 1e-9)
    local a, hit = g:atlas()
    assert(hit == false)
    local b, hit2 = g:atlas()
    assert(hit2 == true, "second call comes from the cache")
    assert(a:size() % 2 == 1 and math.abs(a:mm_per_px() - 1.5) < 1e-12)
    for i = 0, 71, 9 do
      for j = 0, 11 do
        local m, p = a:count(i, j)
        assert(m > 0 and p >= m)
      end
      local m0, p0 = a:count(i, 0)
      assert(m0 == p0, "P(i, 0) = M(i, 0)")
    end
    local img = a:mask(0, 5)
    assert(img:width() == a:size() and img:channels() == 1)
    assert(img:count() == select(1, a:count(0, 5)))
    local sheet = a:sheet({ tile_px = 16, labels = false })
    assert(sheet:width() == 12 * 18 + 2)
    assert(not pcall(a.mask, a, 72, 0))
    assert(not pcall(a.mask, a, 0, -1))
    assert(not pcall(g.width_mm, g, 12))
    local ok, err = pcall(xg.gripper.load, "no-such")
    assert(not ok and err:find("unknown gripper 'no%-such'"), err)
    assert(a:release() == true and not pcall(a.size, a))
  )lua"),
            0);
}

TEST(Bindings, ImagesSaveAndLoadPng) {
  auto dir = test::temp_dir();
  std::string png = (dir / "mask.png").string();
  EXPECT_EQ(run("local a = xg.gripper.load('franka'):atlas({ cache = false })\n"
                "a:action_image(3, 7):save('" +
                png +
                "')\n"
                "local back = xg.image.load('" +
                png +
                "')\n"
                "assert(back:width() == a:size() and back:channels() == 3)\n"
                "assert(not pcall(back.save, back, '" +
                (dir / "x.unknownext").string() + "'))\n"),
            0);
  EXPECT_TRUE(std::filesystem::exists(png));
  EXPECT_FALSE(std::filesystem::exists(dir / "x.unknownext"));
}

TEST(Bindings, SandboxGatesTheBindingsToo) {
  auto dir = test::temp_dir();
  StateOptions o;
  o.sandbox_out = (dir / "out").string();
  std::string inside = (dir / "out" / "ok.png").string();
  std::string outside = (dir / "nope.png").string();
  EXPECT_EQ(run("local a = xg.gripper.load('2f-v1'):atlas({ cache = false })\n"
                "a:mask(0, 0):save('" +
                    inside +
                    "')\n"
                    "local ok, err = pcall(a.save, a, '" +
                    outside +
                    "')\n"
                    "assert(not ok and err:find('sandbox'), err)\n"
                    "local ok2, err2 = pcall(xg.fs.mkdir, '" +
                    (dir / "elsewhere").string() +
                    "')\n"
                    "assert(not ok2 and err2:find('sandbox'), err2)\n",
                o),
            0);
  EXPECT_TRUE(std::filesystem::exists(inside));
  EXPECT_FALSE(std::filesystem::exists(outside));
  EXPECT_FALSE(std::filesystem::exists(dir / "elsewhere"));
}

}  // namespace xg::lua
