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

TEST(Bindings, JsonRefusesDeepAndSelfContainingValues) {
  auto dir = test::temp_dir();
  const std::string deep_file = (dir / "deep.json").string();
  test::write_text(dir / "deep.json", std::string(100000, '[') + std::string(100000, ']'));
  EXPECT_EQ(run(R"lua(
    local function nested(n) return string.rep("[", n) .. "1" .. string.rep("]", n) end
    -- 60 levels: within the bound, both ways (each level makes room on the Lua stack).
    local v = xg.json.decode(nested(60))
    for _ = 1, 60 do v = v[1] end
    assert(v == 1)
    local t = {}
    local inner = t
    for _ = 1, 60 do inner[1] = {}; inner = inner[1] end
    assert(#xg.json.encode(t, -1) == 122)  -- 61 nested arrays
    -- Deeper: refused with a message, not a crash.
    for _, n in ipairs({ 65, 100000 }) do
      local ok, err = pcall(xg.json.decode, nested(n))
      assert(not ok and err:find("nested more than 64 deep"), err)
    end
    local ok, err = pcall(xg.json.read, ")lua" +
                deep_file + R"lua(")
    assert(not ok and err:find("deep.json") and err:find("nested more than 64 deep"), err)
    -- A table that contains itself, and a value JSON cannot hold.
    local loop = { name = "loop" }
    loop.self = loop
    ok, err = pcall(xg.json.encode, loop)
    assert(not ok and err:find("contains itself"), err)
    ok, err = pcall(xg.json.write, ")lua" +
                (dir / "out.json").string() + R"lua(", { f = print })
    assert(not ok and err:find("cannot encode a function"), err)
    ok, err = pcall(xg.json.encode, { [{}] = 1 })
    assert(not ok and err:find("keys must be strings or integers"), err)
    -- The state is usable afterwards.
    assert(xg.json.decode(xg.json.encode({ a = { 1, 2 } })).a[2] == 2)
  )lua"),
            0);
  EXPECT_FALSE(std::filesystem::exists(dir / "out.json"));
}

TEST(Bindings, CommonMethodsCheckTheirObject) {
  // The common methods and metamethods reached through a type's metatable refuse what is not an
  // xg object, and calling __gc by hand does not free the object twice.
  auto dir = test::temp_dir();
  setenv("XGRASP_CACHE", (dir / "cache").c_str(), 1);
  EXPECT_EQ(run(R"lua(
    local img = xg.gripper.load("2f-v1"):atlas():mask(0, 0)
    local mt = getmetatable(img)
    for _, call in ipairs({
      function() return mt.__index.type(1) end,
      function() return mt.__index.release("x") end,
      function() return mt.__tostring(io.stdout) end,
      function() return mt.__gc({}) end,
    }) do
      local ok, err = pcall(call)
      assert(not ok and err:find("expected an xg object"), err)
    end
    assert(img:type() == "Image" and tostring(img):find("^Image: "))
    mt.__gc(img)
    assert(tostring(img):find("released"))
    assert(not pcall(img.width, img))
    img = nil
    collectgarbage()
    collectgarbage()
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
