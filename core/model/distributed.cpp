#include "core/model/distributed.h"

#include <torch/torch.h>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <thread>

#include "core/common/error.h"

namespace xg {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kBeat = std::chrono::milliseconds(500);
constexpr auto kSilence = std::chrono::milliseconds(3000);  // a rank quiet this long is gone

std::string first_line(const char* what) {
  std::string s = what ? what : "";
  const size_t nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

std::chrono::milliseconds millis(double seconds) {
  return std::chrono::milliseconds(int64_t(seconds * 1000));
}

std::vector<uint8_t> bytes_of(int64_t v) {
  const std::string s = std::to_string(v);
  return {s.begin(), s.end()};
}

bool loopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1";
}

}  // namespace

struct DataParallel::Impl {
  DataParallelOptions o;
  c10::intrusive_ptr<c10d::TCPStore> store;       // collectives' rendezvous, and diagnosis
  c10::intrusive_ptr<c10d::TCPStore> beat_store;  // the heartbeat thread's own connection
  c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
  std::thread beat;
  std::mutex beat_mutex;
  std::condition_variable beat_wake;
  bool stopping = false;
  std::atomic<bool> store_lost{false};
  double all_reduce_seconds = 0;
  int64_t all_reduce_calls = 0;

  std::string where() const {
    return o.ranks.master_addr + ":" + std::to_string(o.ranks.master_port);
  }

  c10::intrusive_ptr<c10d::TCPStore> connect(bool server, bool count_worker) {
    c10d::TCPStoreOptions so;
    so.port = uint16_t(o.ranks.master_port);
    so.isServer = server;
    so.waitWorkers = count_worker;
    if (count_worker) so.numWorkers = size_t(o.ranks.world_size);
    so.timeout = millis(o.timeout_s);
    return c10::make_intrusive<c10d::TCPStore>(o.ranks.master_addr, so);
  }

  void run_heartbeat() {
    int64_t n = 0;
    const std::string key = "xgrasp/heartbeat/" + std::to_string(o.ranks.rank);
    std::unique_lock<std::mutex> lock(beat_mutex);
    while (!stopping) {
      try {
        beat_store->set(key, bytes_of(++n));
      } catch (const std::exception&) {
        store_lost = true;  // rank 0 (the store's host) is gone, or the network
        return;
      }
      beat_wake.wait_for(lock, kBeat, [&] { return stopping; });
    }
  }

  // Which ranks stopped: those whose heartbeat did not move for kSilence, or rank 0 when its
  // store no longer answers.
  std::string who_stopped() {
    const std::string store_gone =
        "rank 0 (the host of the rendezvous store at " + where() + ") is gone";
    if (store_lost && o.ranks.rank != 0) return store_gone;
    std::vector<int> others;
    for (int r = 0; r < o.ranks.world_size; ++r)
      if (r != o.ranks.rank) others.push_back(r);
    auto read_all = [&](std::vector<std::string>& out) {
      out.clear();
      for (int r : others) {
        const std::string key = "xgrasp/heartbeat/" + std::to_string(r);
        if (!store->check({key})) {
          out.push_back("");
          continue;
        }
        const auto v = store->get(key);
        out.emplace_back(v.begin(), v.end());
      }
    };
    std::vector<std::string> before, after;
    try {
      read_all(before);
      std::this_thread::sleep_for(kSilence);
      read_all(after);
    } catch (const std::exception&) {
      return o.ranks.rank == 0 ? "the rendezvous store stopped answering" : store_gone;
    }
    std::ostringstream gone;
    int count = 0;
    for (size_t k = 0; k < others.size(); ++k)
      if (before[k] == after[k]) gone << (count++ ? ", " : "") << others[k];
    if (count == 0) return "every rank still beats (a network problem or a timeout)";
    return (count == 1 ? "rank " : "ranks ") + gone.str() + (count == 1 ? " is" : " are") +
           " gone (no heartbeat for " + std::to_string(kSilence.count() / 1000) + " s)";
  }

  [[noreturn]] void failed(const char* what, const std::exception& e) {
    fail("train: rank ", o.ranks.rank, " of ", o.ranks.world_size, ": ", what,
         " failed: ", who_stopped(), " [", first_line(e.what()), "]");
  }

  void wait(const c10::intrusive_ptr<c10d::Work>& work, const char* what) {
    try {
      work->wait();
    } catch (const std::exception& e) {
      failed(what, e);
    }
  }
};

DataParallel::DataParallel(const DataParallelOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.o = options;
  const RankEnvironment& r = options.ranks;
  if (r.world_size < 1 || r.rank < 0 || r.rank >= r.world_size)
    fail("DataParallel: rank ", r.rank, " of ", r.world_size, " is not a rank");
  if (!(options.timeout_s >= 1 && options.timeout_s <= 3600))
    fail("DataParallel: timeout ", options.timeout_s, " s must be in [1, 3600]");
  try {
    m.store = m.connect(r.rank == 0, true);
    m.beat_store = m.connect(false, false);
  } catch (const std::exception& e) {
    fail("train: rank ", r.rank, " of ", r.world_size, " could not join the rendezvous at ",
         m.where(), " within ", options.timeout_s, " s (MASTER_ADDR, MASTER_PORT; are all ",
         r.world_size, " ranks started?) [", first_line(e.what()), "]");
  }
  m.beat = std::thread([&m] { m.run_heartbeat(); });
  try {
    auto go = c10d::ProcessGroupGloo::Options::create(millis(options.timeout_s));
    // Gloo's convention for the interface (GLOO_SOCKET_IFNAME); loopback for a one-machine run.
    if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname)
      go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForInterface(ifname));
    else if (loopback(r.master_addr))
      go->devices.push_back(c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1"));
    else
      go->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
    go->threads = 2;
    m.group = c10::make_intrusive<c10d::ProcessGroupGloo>(m.store, r.rank, r.world_size, go);
  } catch (const std::exception& e) {
    {
      std::lock_guard<std::mutex> lock(m.beat_mutex);
      m.stopping = true;
    }
    m.beat_wake.notify_all();
    m.beat.join();
    fail("train: rank ", r.rank, " of ", r.world_size, " could not connect to the other ranks (",
         m.where(), ") [", first_line(e.what()), "]");
  }
}

DataParallel::~DataParallel() {
  {
    std::lock_guard<std::mutex> lock(impl_->beat_mutex);
    impl_->stopping = true;
  }
  impl_->beat_wake.notify_all();
  if (impl_->beat.joinable()) impl_->beat.join();
  impl_->group.reset();
  impl_->beat_store.reset();
  impl_->store.reset();
}

int DataParallel::rank() const {
  return impl_->o.ranks.rank;
}
int DataParallel::world_size() const {
  return impl_->o.ranks.world_size;
}
double DataParallel::all_reduce_seconds() const {
  return impl_->all_reduce_seconds;
}
int64_t DataParallel::all_reduce_calls() const {
  return impl_->all_reduce_calls;
}

namespace {

// Consecutive tensors of one dtype packed up to `bucket_bytes` (at least one tensor each).
std::vector<std::vector<torch::Tensor>> buckets(const std::vector<torch::Tensor>& tensors,
                                                size_t bucket_bytes) {
  std::vector<std::vector<torch::Tensor>> out;
  size_t bytes = 0;
  for (const auto& t : tensors) {
    if (!t.defined()) fail("DataParallel: an undefined tensor cannot be reduced");
    if (t.scalar_type() != torch::kFloat32 && t.scalar_type() != torch::kFloat64)
      fail("DataParallel: only float32 and float64 tensors are reduced, got ", t.scalar_type());
    const size_t b = size_t(t.numel()) * t.element_size();
    if (out.empty() || bytes + b > bucket_bytes ||
        out.back().front().scalar_type() != t.scalar_type()) {
      out.emplace_back();
      bytes = 0;
    }
    out.back().push_back(t);
    bytes += b;
  }
  return out;
}

torch::Tensor flat(const std::vector<torch::Tensor>& bucket) {
  std::vector<torch::Tensor> parts;
  for (const auto& t : bucket) parts.push_back(t.detach().reshape({-1}));
  return torch::cat(parts);
}

void unflatten(const torch::Tensor& f, const std::vector<torch::Tensor>& bucket) {
  torch::NoGradGuard no_grad;
  int64_t at = 0;
  for (const auto& t : bucket) {
    t.copy_(f.narrow(0, at, t.numel()).view(t.sizes()));
    at += t.numel();
  }
}

}  // namespace

void DataParallel::all_reduce_sum(const std::vector<torch::Tensor>& tensors) {
  const auto t0 = Clock::now();
  auto groups = buckets(tensors, impl_->o.bucket_bytes);
  std::vector<torch::Tensor> flats;
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  try {
    for (const auto& g : groups) {
      flats.push_back(flat(g));
      std::vector<at::Tensor> one{flats.back()};
      works.push_back(impl_->group->allreduce(one));
    }
  } catch (const std::exception& e) {
    impl_->failed("an all-reduce", e);
  }
  for (size_t k = 0; k < works.size(); ++k) {
    impl_->wait(works[k], "an all-reduce");
    unflatten(flats[k], groups[k]);
  }
  impl_->all_reduce_seconds += std::chrono::duration<double>(Clock::now() - t0).count();
  ++impl_->all_reduce_calls;
}

void DataParallel::all_reduce_sum(std::vector<double>& values) {
  if (values.empty()) return;
  auto t = torch::from_blob(values.data(), {int64_t(values.size())}, torch::kFloat64).clone();
  std::vector<at::Tensor> one{t};
  c10::intrusive_ptr<c10d::Work> work;
  try {
    work = impl_->group->allreduce(one);
  } catch (const std::exception& e) {
    impl_->failed("an all-reduce", e);
  }
  impl_->wait(work, "an all-reduce");
  std::memcpy(values.data(), t.data_ptr<double>(), values.size() * sizeof(double));
}

void DataParallel::broadcast(const std::vector<torch::Tensor>& tensors) {
  auto groups = buckets(tensors, impl_->o.bucket_bytes);
  for (const auto& g : groups) {
    auto f = flat(g);
    std::vector<at::Tensor> one{f};
    c10d::BroadcastOptions bo;
    bo.rootRank = 0;
    c10::intrusive_ptr<c10d::Work> work;
    try {
      work = impl_->group->broadcast(one, bo);
    } catch (const std::exception& e) {
      impl_->failed("a broadcast", e);
    }
    impl_->wait(work, "a broadcast");
    unflatten(f, g);
  }
}

void DataParallel::barrier() {
  c10::intrusive_ptr<c10d::Work> work;
  try {
    work = impl_->group->barrier();
  } catch (const std::exception& e) {
    impl_->failed("a barrier", e);
  }
  impl_->wait(work, "a barrier");
}

}  // namespace xg
