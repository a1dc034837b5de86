// The noise stream made ahead in blocks (sensor/internal/normal_stream.h) against boxMuller() drawn
// one value at a time: the same values, the same saved state, across the blocks the reading thread
// makes, those its maker thread makes, a save and restore, and a move.
#include "sensor/internal/normal_stream.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <random>
#include <thread>
#include <vector>

namespace csfa::internal {
namespace {

constexpr std::size_t kBlock = NormalStream::kBlock;

std::vector<double> reference(std::uint64_t seed, std::size_t n) {
  std::mt19937_64 rng(seed);
  bool haveSpare = false;
  double spare = 0.0;
  std::vector<double> out(n);
  for (double& v : out) v = boxMuller(rng, haveSpare, spare);
  return out;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The state a one-at-a-time generator saves after `n` draws.
std::string referenceState(std::uint64_t seed, std::size_t n) {
  std::mt19937_64 rng(seed);
  bool haveSpare = false;
  double spare = 0.0;
  for (std::size_t i = 0; i < n; ++i) boxMuller(rng, haveSpare, spare);
  StateWriter w;
  w.rng(rng);
  w.u64(haveSpare ? 1 : 0);
  w.f64(spare);
  return w.str();
}

TEST(NormalStream, DrawsBoxMullersValuesInOrderAcrossInlineAndMadeAheadBlocks) {
  const std::size_t n = (NormalStream::kInlineBlocks + 3) * kBlock + 17;
  const std::vector<double> want = reference(7, n);
  NormalStream stream(7);
  for (std::size_t i = 0; i < n; ++i) ASSERT_TRUE(sameBits(stream.next(), want[i])) << "draw " << i;
}

TEST(NormalStream, SavesTheStateAfterTheValuesReadAndRestoresIt) {
  // An odd count, so the saved state holds a spare; far enough in that the maker runs.
  for (const std::size_t read :
       {std::size_t{0}, std::size_t{5}, (NormalStream::kInlineBlocks + 1) * kBlock + 3}) {
    NormalStream stream(11);
    for (std::size_t i = 0; i < read; ++i) stream.next();
    StateWriter w;
    stream.save(w);
    EXPECT_EQ(w.str(), referenceState(11, read)) << read << " read";

    NormalStream restored(99);  // another seed, its own blocks made ahead
    for (std::size_t i = 0; i < 3 * kBlock; ++i) restored.next();
    StateReader r(w.str());
    restored.restore(r);
    const std::vector<double> want = reference(11, read + 2 * kBlock);
    for (std::size_t i = read; i < want.size(); ++i)
      ASSERT_TRUE(sameBits(restored.next(), want[i])) << read << " read, draw " << i;
  }
}

TEST(NormalStream, AMovedStreamGoesOnWhereItsSourceWas) {
  const std::size_t read = (NormalStream::kInlineBlocks + 2) * kBlock + 1;
  const std::vector<double> want = reference(3, read + 3 * kBlock);
  NormalStream source(3);
  for (std::size_t i = 0; i < read; ++i) source.next();
  // Time for the maker to finish the next block, so the move has a block made ahead to carry over.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  NormalStream moved(std::move(source));
  for (std::size_t i = read; i < want.size(); ++i)
    ASSERT_TRUE(sameBits(moved.next(), want[i])) << "draw " << i;
}

}  // namespace
}  // namespace csfa::internal
