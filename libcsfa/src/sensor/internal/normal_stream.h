#pragma once
// Standard normal draws for the sensors' range noise: Box-Muller on the raw 64-bit stream of a seeded
// std::mt19937_64, the second value of each pair kept for the next draw, so the sequence is identical
// across standard libraries and depends on the seed alone.
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "sensor/internal/sensor_state.h"

namespace csfa::internal {

// One standard normal draw: Box-Muller on the raw 64-bit stream, the second value of each pair kept in
// `spare` (haveSpare) for the next call.
double boxMuller(std::mt19937_64& rng, bool& haveSpare, double& spare);

// The draws of boxMuller() in order, made ahead in blocks. A long scan draws three per reading, and
// their logarithms and sines cost about a twentieth of a step: past the first kInlineBlocks blocks a
// thread of its own makes the next block while this one is read, so the reading thread only copies a
// value. The values, and save()'s state, are the same as drawing them one at a time. Moving a stream
// stops its maker first (the new one starts its own when it needs one); not copyable.
class NormalStream {
 public:
  static constexpr std::size_t kBlock = 4096;      // values per block
  static constexpr std::size_t kInlineBlocks = 2;  // made by the reading thread before the maker starts

  explicit NormalStream(std::uint64_t seed);
  ~NormalStream();
  NormalStream(NormalStream&& other) noexcept;
  NormalStream& operator=(NormalStream&&) = delete;

  double next() {
    if (at_ == block_.size()) refill();
    return block_[at_++];
  }
  // The generator's state after the values read so far (the values made ahead are not counted).
  void save(StateWriter& w) const;
  // Puts the stream where save() was taken; the values made ahead are dropped.
  void restore(StateReader& r);

 private:
  struct Generator {
    std::mt19937_64 rng;
    bool haveSpare = false;
    double spare = 0.0;
    void fill(std::vector<double>& out);  // kBlock draws
  };
  void refill();
  void take();  // ahead_ becomes the block read
  void stopMaker();
  void make();  // the maker thread's loop

  // The reading thread's.
  std::vector<double> block_;  // being read: block_[at_] is the next value
  std::size_t at_ = 0;
  Generator blockStart_;  // the generator as it was before block_[0] was drawn
  std::size_t inlineBlocks_ = 0;
  bool makerRefused_ = false;  // the system gave no thread: blocks are made here
  // Shared with the maker, under mutex_; gen_ is the maker's alone once it runs (the reading thread's
  // before). The maker fills ahead_ only while aheadReady_ is false, the reader takes it only while true.
  Generator gen_;  // after the last value made
  std::vector<double> ahead_;
  Generator aheadStart_;
  bool aheadReady_ = false, stop_ = false;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::thread maker_;
};

}  // namespace csfa::internal
