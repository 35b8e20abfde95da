// The limits of a Lua state: the heap cap (with its headroom) and the run budget.
#include "loader/lua_limits.h"

#include <gtest/gtest.h>

#include <lua.hpp>

#include <limits>
#include <string>
#include <thread>

namespace xg::lua {

namespace {

// Runs `code` in a state whose heap is capped by `cap`; the error message, or "" on success.
std::string run_capped(MemoryCap& cap, const char* code) {
  lua_State* L = lua_newstate(capped_alloc, &cap);
  EXPECT_NE(L, nullptr);
  luaL_openlibs(L);
  std::string error;
  if (luaL_dostring(L, code) != LUA_OK) error = lua_tostring(L, -1) ? lua_tostring(L, -1) : "?";
  lua_close(L);
  return error;
}

}  // namespace

TEST(LuaLimits, CapRefusesAllocationsPastTheLimit) {
  MemoryCap cap;
  cap.limit = mib_to_bytes(4);
  EXPECT_EQ(run_capped(cap, "local s = string.rep('x', 1 << 20)"), "");
  EXPECT_EQ(cap.refused, 0u);
  std::string error = run_capped(cap, "local s = string.rep('x', 8 << 20)");
  EXPECT_NE(error.find("not enough memory"), std::string::npos) << error;
  EXPECT_GT(cap.refused, 0u);
  EXPECT_EQ(cap.used, 0u);  // a closed state gave everything back
}

TEST(LuaLimits, HeadroomAppliesOnlyWhenAskedFor) {
  MemoryCap cap;
  cap.limit = 1000;
  cap.headroom = 1000;
  void* p = capped_alloc(&cap, nullptr, 0, 1500);
  EXPECT_EQ(p, nullptr);
  EXPECT_EQ(cap.refused, 1u);
  cap.use_headroom = true;
  p = capped_alloc(&cap, nullptr, 0, 1500);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(cap.used, 1500u);
  cap.use_headroom = false;
  p = capped_alloc(&cap, p, 1500, 100);  // shrinking past the cap always works
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(cap.used, 100u);
  EXPECT_EQ(capped_alloc(&cap, p, 100, 0), nullptr);
  EXPECT_EQ(cap.used, 0u);
}

TEST(LuaLimits, NoLimitMeansNoCap) {
  MemoryCap cap;
  EXPECT_EQ(run_capped(cap, "local s = string.rep('x', 8 << 20)"), "");
  EXPECT_EQ(cap.refused, 0u);
}

TEST(LuaLimits, MebibytesSaturate) {
  EXPECT_EQ(mib_to_bytes(0), 0u);
  EXPECT_EQ(mib_to_bytes(3), size_t(3) << 20);
  const size_t huge = mib_to_bytes(std::numeric_limits<size_t>::max());
  EXPECT_LE(huge, std::numeric_limits<size_t>::max() / 2);
  EXPECT_GT(huge + huge, huge);  // the cap plus a headroom as large does not wrap
}

TEST(LuaLimits, BudgetCountsInstructions) {
  RunBudget budget;
  budget.start(0, 3 * kBudgetHookEvery);
  EXPECT_FALSE(budget.timed());
  EXPECT_FALSE(budget.spend(kBudgetHookEvery));
  EXPECT_FALSE(budget.spend(kBudgetHookEvery));
  EXPECT_TRUE(budget.spend(kBudgetHookEvery));
  budget.stop();
  EXPECT_FALSE(budget.spend(100 * kBudgetHookEvery));  // no limit between runs
}

TEST(LuaLimits, BudgetRunsOutOfTime) {
  RunBudget budget;
  budget.start(0.01);
  EXPECT_TRUE(budget.timed());
  EXPECT_FALSE(budget.spend(1000000000));  // no instruction limit
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_TRUE(budget.out_of_time());
  budget.start(1e300);  // clamped, no overflow
  EXPECT_FALSE(budget.out_of_time());
  budget.stop();
  EXPECT_FALSE(budget.timed());
  EXPECT_FALSE(budget.out_of_time());
}

}  // namespace xg::lua
