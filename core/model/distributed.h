#pragma once
// Data-parallel training over LibTorch's own process groups (c10d): Gloo over TCP, with the
// rendezvous of torchrun (RANK, WORLD_SIZE, MASTER_ADDR, MASTER_PORT; core/common/launch_env.h).
// Rank 0 hosts the rendezvous store; every rank joins it, and gradients are all-reduced in
// buckets after each backward pass. No protocol of xgrasp's own goes over the wire.
//
// A rank that dies or stops answering makes the others fail instead of hanging: every collective
// has a timeout (`timeout_s`), and a failed one is turned into an xg::Error that names the ranks
// that stopped. Each rank beats a heartbeat into the store every 0.5 s; a rank whose beat stops
// for 3 s is named as gone, and a store that no longer answers means rank 0 (its host) is gone.
//
// Included only by the trainers' .cpp files (it uses torch tensors; c10d stays in the .cpp).
#include <torch/types.h>

#include <memory>
#include <string>
#include <vector>

#include "core/common/launch_env.h"

namespace xg {

struct DataParallelOptions {
  RankEnvironment ranks;
  double timeout_s = 30;          // per collective, and for every rank to join
  size_t bucket_bytes = 4 << 20;  // gradients are all-reduced in flat buckets of about this size
};

class DataParallel {
 public:
  // Joins the group (blocks until all ranks are there or the timeout passes: an error naming the
  // address and how many joined).
  explicit DataParallel(const DataParallelOptions& options);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const;
  int world_size() const;

  // Sums the tensors over all ranks, in place (float32 or float64, any shapes): packed into flat
  // buckets of about bucket_bytes, one all-reduce per bucket, all started before any is waited on.
  void all_reduce_sum(const std::vector<torch::Tensor>& tensors);
  // The same for plain numbers (loss sums, counts).
  void all_reduce_sum(std::vector<double>& values);
  // Rank 0's values of the tensors to every rank, in place (initial weights, a resumed state).
  void broadcast(const std::vector<torch::Tensor>& tensors);
  void barrier();

  // Seconds spent in all-reduce calls so far (waiting on the slowest rank included), and their
  // number: what the communication costs per step.
  double all_reduce_seconds() const;
  int64_t all_reduce_calls() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace xg
