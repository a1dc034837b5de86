#include "sensor/internal/normal_stream.h"

#include <cmath>
#include <numbers>
#include <system_error>

namespace csfa::internal {

double boxMuller(std::mt19937_64& rng, bool& haveSpare, double& spare) {
  if (haveSpare) {
    haveSpare = false;
    return spare;
  }
  constexpr double kScale = 1.0 / 9007199254740992.0;  // 2^-53
  double u1 = 0.0;
  while (u1 <= 0.0) u1 = static_cast<double>(rng() >> 11) * kScale;
  const double u2 = static_cast<double>(rng() >> 11) * kScale;
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  spare = radius * std::sin(angle);
  haveSpare = true;
  return radius * std::cos(angle);
}

void NormalStream::Generator::fill(std::vector<double>& out) {
  out.resize(kBlock);
  for (double& v : out) v = boxMuller(rng, haveSpare, spare);
}

NormalStream::NormalStream(std::uint64_t seed) : blockStart_{std::mt19937_64(seed)}, gen_{blockStart_} {}

NormalStream::NormalStream(NormalStream&& other) noexcept {
  other.stopMaker();
  block_ = std::move(other.block_);
  at_ = other.at_;
  blockStart_ = other.blockStart_;
  inlineBlocks_ = other.inlineBlocks_;
  gen_ = other.gen_;
  ahead_ = std::move(other.ahead_);
  aheadStart_ = other.aheadStart_;
  aheadReady_ = other.aheadReady_;
  makerRefused_ = other.makerRefused_;
  other.block_.clear();  // the source reads nothing more without making it first
  other.at_ = 0;
  other.aheadReady_ = false;
}

NormalStream::~NormalStream() { stopMaker(); }

void NormalStream::stopMaker() {
  if (!maker_.joinable()) return;
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  maker_.join();
  stop_ = false;  // a block the maker finished stays in ahead_ (aheadReady_), gen_ after it
}

void NormalStream::make() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return stop_ || !aheadReady_; });
    if (stop_) return;
    lock.unlock();  // the reader does not touch ahead_ or gen_ while aheadReady_ is false
    aheadStart_ = gen_;
    gen_.fill(ahead_);
    lock.lock();
    aheadReady_ = true;
    changed_.notify_all();
  }
}

void NormalStream::take() {
  block_.swap(ahead_);
  blockStart_ = aheadStart_;
  at_ = 0;
  aheadReady_ = false;
}

void NormalStream::refill() {
  if (!maker_.joinable()) {
    if (aheadReady_) return take();  // made before a move stopped the maker
    if (inlineBlocks_ >= kInlineBlocks && !makerRefused_) {
      try {
        maker_ = std::thread([this] { make(); });
      } catch (const std::system_error&) {
        makerRefused_ = true;  // no thread to be had: every block is made here, as the first ones
      }
    }
    if (!maker_.joinable()) {
      ++inlineBlocks_;
      blockStart_ = gen_;
      gen_.fill(block_);
      at_ = 0;
      return;
    }
  }
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return aheadReady_; });
  take();
  lock.unlock();
  changed_.notify_all();
}

void NormalStream::save(StateWriter& w) const {
  Generator g = blockStart_;
  for (std::size_t i = 0; i < at_; ++i) boxMuller(g.rng, g.haveSpare, g.spare);
  w.rng(g.rng);
  w.u64(g.haveSpare ? 1 : 0);
  w.f64(g.spare);
}

void NormalStream::restore(StateReader& r) {
  stopMaker();
  aheadReady_ = false;
  r.rng(gen_.rng);
  gen_.haveSpare = r.u64() != 0;
  gen_.spare = r.f64();
  blockStart_ = gen_;
  block_.clear();
  at_ = 0;
  inlineBlocks_ = 0;
}

}  // namespace csfa::internal
