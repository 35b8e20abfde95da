#include "loader/lua_limits.h"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace xg::lua {

void* capped_alloc(void* ud, void* ptr, size_t osize, size_t nsize) {
  auto* cap = static_cast<MemoryCap*>(ud);
  size_t old = ptr ? osize : 0;
  if (nsize == 0) {
    std::free(ptr);
    cap->used -= old;
    return nullptr;
  }
  if (cap->limit && nsize > old) {
    size_t most = cap->limit + (cap->use_headroom ? cap->headroom : 0);
    size_t grow = nsize - old;
    if (grow > most || cap->used > most - grow) {
      ++cap->refused;
      return nullptr;
    }
  }
  void* p = std::realloc(ptr, nsize);
  if (!p) {
    ++cap->refused;
    return nullptr;
  }
  cap->used = cap->used - old + nsize;
  return p;
}

size_t mib_to_bytes(size_t mb) {
  constexpr size_t kMaxMb = std::numeric_limits<size_t>::max() / 2 / (1u << 20);
  return std::min(mb, kMaxMb) << 20;
}

void RunBudget::start(double seconds, long long instructions) {
  timed_ = seconds > 0;
  if (timed_) {
    double secs = std::min(seconds, 1e9);  // ~30 years: no overflow
    deadline_ = Clock::now() +
                std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(secs));
  }
  max_instructions_ = instructions;
  instructions_ = 0;
}

void RunBudget::stop() {
  timed_ = false;
  max_instructions_ = 0;
  instructions_ = 0;
}

bool RunBudget::spend(long long n) {
  instructions_ += n;
  return max_instructions_ > 0 && instructions_ >= max_instructions_;
}

}  // namespace xg::lua
