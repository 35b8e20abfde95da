#pragma once
// The limits every Lua state of xgrasp runs under: a cap on the bytes its heap holds, enforced by
// the allocator, and a budget of instructions and wall-clock seconds, looked at by a count hook
// every kBudgetHookEvery instructions. The scripting state (scripting/state.h: --max-mem-mb,
// --timeout) and the gripper-file loader (gripper_loader.h: a fixed budget per file) both use
// them; what happens when a limit is reached (the error raised, the exit code) is theirs.
#include <chrono>
#include <cstddef>

namespace xg::lua {

// Instructions between two looks at a RunBudget (the count of the hook that checks it).
inline constexpr int kBudgetHookEvery = 10000;

// A cap on a Lua heap. Create the state with lua_newstate(capped_alloc, &cap).
struct MemoryCap {
  size_t limit = 0;           // bytes; 0 = no cap
  size_t headroom = 0;        // bytes allowed past `limit` while use_headroom (error reporting)
  bool use_headroom = false;  // whether `headroom` applies now
  size_t used = 0;            // bytes the state holds now
  size_t refused = 0;         // allocations refused so far (over the cap, or the system's)
};

// lua_Alloc over the MemoryCap* `ud`: an allocation that would take `used` past `limit` (plus
// `headroom` while use_headroom) fails, and Lua raises "not enough memory" once an emergency
// collection did not help. Shrinking and freeing always succeed.
void* capped_alloc(void* ud, void* ptr, size_t osize, size_t nsize);

// `mb` MiB in bytes, saturated at half the address space (the cap plus its headroom cannot wrap).
size_t mib_to_bytes(size_t mb);

// The instructions and the wall-clock time one run may take. Counting is the hook's job: it calls
// spend(kBudgetHookEvery) (for an instruction budget) and out_of_time() every kBudgetHookEvery
// instructions.
class RunBudget {
 public:
  using Clock = std::chrono::steady_clock;

  // Starts a run that may take `seconds` of wall clock (0: no time limit; at most about 30
  // years) and `instructions` instructions (0: no count limit).
  void start(double seconds, long long instructions = 0);
  // Ends the run: no limit applies until the next start.
  void stop();
  // Whether the run has a time limit.
  bool timed() const { return timed_; }
  // Whether the run has a time limit and it has passed.
  bool out_of_time() const { return timed_ && Clock::now() >= deadline_; }
  // Counts `n` more instructions; true when the instruction budget is spent.
  bool spend(long long n);

 private:
  bool timed_ = false;
  Clock::time_point deadline_;
  long long max_instructions_ = 0;
  long long instructions_ = 0;
};

}  // namespace xg::lua
