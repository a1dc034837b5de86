#include "csfa/planner/planner.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include "csfa/error.h"
#include "csfa/geometry/unit_vector.h"
#include "io/internal/positioned_io.h"
#include "memory/internal/address_space.h"

namespace csfa {

SensorPose poseFor(const Hypothesis& h, double standoff) {
  const Eigen::Vector3d n = unitVector(h.normal);
  return {h.point + standoff * n, -n, h.roll};
}

namespace internal {

// An unnamed file: created with a unique name and unlinked at once, so only the descriptor refers to it.
// The last block spilled is written by a thread of its own while the scan goes on, and stays readable
// from `pending` until the next spill, which first waits for that write (settle()).
struct ProbeSpill {
  int fd = -1;
  std::string where;                  // the folder, for messages
  std::vector<CompactProbe> pending;  // records [pendingFirst, pendingFirst + pending.size())
  std::size_t pendingFirst = 0;
  std::thread writer;
  std::exception_ptr error;  // the writer's, rethrown by settle()

  // Waits for the pending block's write; rethrows its error.
  void settle() {
    if (writer.joinable()) writer.join();
    if (error) std::rethrow_exception(std::exchange(error, nullptr));
  }
  ~ProbeSpill() {
    // A write still under way finishes first; an error in it changes nothing read (the block is
    // also in `pending`), so it is not reported from here.
    if (writer.joinable()) writer.join();
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace internal

namespace {

std::shared_ptr<internal::ProbeSpill> openSpill(const std::string& folder) {
  static std::atomic<std::uint64_t> counter{0};
  std::error_code ec;
  const std::filesystem::path dir =
      folder.empty() ? std::filesystem::temp_directory_path(ec) : std::filesystem::path(folder);
  if (ec) throw ParameterError("stream_folder", "no temporary folder: " + ec.message());
  auto spill = std::make_shared<internal::ProbeSpill>();
  spill->where = dir.string();
  const std::filesystem::path file =
      dir / (".csfa-probes." + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".tmp");
  spill->fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (spill->fd < 0)
    throw ParameterError("stream_folder",
                         dir.string() + ": cannot create the probe file (" + std::strerror(errno) + ")");
  ::unlink(file.c_str());
  return spill;
}

bool sameBits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

// The stand-off of a pose derived from target t along unit n: the distance read back, rounded to 1e-9
// mm when that reproduces the pose (a stand-off such as 30 mm then comes back exactly), else as read.
double standoffOf(const Eigen::Vector3d& t, const Eigen::Vector3d& n, const SensorPose& pose) {
  const double s = (pose.origin - t).dot(n);
  const double rounded = std::round(s * 1e9) / 1e9;
  return sameBits(t + rounded * n, pose.origin) ? rounded : s;
}

}  // namespace

ProbeList::ProbeList() : standoff_(std::numeric_limits<double>::quiet_NaN()) {}
ProbeList::~ProbeList() = default;
ProbeList::ProbeList(const ProbeList&) = default;
ProbeList& ProbeList::operator=(const ProbeList&) = default;
ProbeList::ProbeList(ProbeList&&) noexcept = default;
ProbeList& ProbeList::operator=(ProbeList&&) noexcept = default;

void ProbeList::stream(const ProbeStreamOptions& o) {
  if (!empty()) throw std::logic_error("ProbeList::stream after records were added");
  limit_ = o.memoryLimit;
  spill_.reset();
  if (limit_ != 0) spill_ = openSpill(o.folder);
}

void ProbeList::reserveAddressSpace(std::size_t count) {
  internal::reserveAddressSpace(tail_, limit_ != 0 ? std::min(count, limit_) : count);
}

void ProbeList::push(const ProbeRecord& r, std::int64_t parent, std::size_t point,
                     const std::vector<Eigen::Vector3d>& normals) {
  CompactProbe c;
  std::memcpy(c.target, r.target.data(), sizeof c.target);
  if (r.outcome == ProbeOutcome::Surface) {
    if (point > std::numeric_limits<std::uint32_t>::max())
      throw std::length_error("ProbeList: more than 2^32 points");
    c.flags |= CompactProbe::kSurface;
    c.point = static_cast<std::uint32_t>(point);
  }
  bool derived = false;
  if (parent >= 0 && static_cast<std::size_t>(parent) < normals.size() &&
      static_cast<std::uint64_t>(parent) <= std::numeric_limits<std::uint32_t>::max()) {
    if (std::isnan(standoff_)) {
      const Eigen::Vector3d n = unitVector(normals[static_cast<std::size_t>(parent)]);
      const double s = standoffOf(r.target, n, r.pose);
      if (std::isfinite(s) && s > 0.0 &&
          sameBits(poseFor({r.target, normals[static_cast<std::size_t>(parent)], parent}, s).origin,
                   r.pose.origin))
        standoff_ = s;
    }
    if (!std::isnan(standoff_)) {
      const SensorPose p = poseFor({r.target, normals[static_cast<std::size_t>(parent)], parent}, standoff_);
      derived = sameBits(p.origin, r.pose.origin) && sameBits(p.axis, r.pose.axis) && r.pose.roll == 0.0;
    }
  }
  if (derived) {
    c.pose = static_cast<std::uint32_t>(parent);
  } else {
    if (poses_.size() > std::numeric_limits<std::uint32_t>::max())
      throw std::length_error("ProbeList: more than 2^32 explicit poses");
    c.flags |= CompactProbe::kExplicitPose;
    c.pose = static_cast<std::uint32_t>(poses_.size());
    poses_.push_back(r.pose);
  }
  tail_.push_back(c);
  maxTail_ = std::max(maxTail_, tail_.size());
  if (limit_ != 0 && tail_.size() >= limit_) spill();
}

void ProbeList::spill() {
  if (spill_.use_count() > 1)
    throw std::logic_error("ProbeList: a streamed list shared by copies cannot grow");
  internal::ProbeSpill& file = *spill_;
  file.settle();
  std::swap(tail_, file.pending);
  tail_.clear();
  tail_.reserve(limit_);
  file.pendingFirst = spilled_;
  spilled_ += file.pending.size();
  file.writer = std::thread([&file] {
    try {
      internal::writeAllAt(file.fd, file.pending.data(), file.pending.size() * sizeof(CompactProbe),
                           static_cast<off_t>(file.pendingFirst * sizeof(CompactProbe)),
                           file.where + ": writing the probe records");
    } catch (...) {
      file.error = std::current_exception();
    }
  });
}

void ProbeList::read(std::size_t first, std::size_t count, CompactProbe* out) const {
  if (first + count > size()) throw std::out_of_range("ProbeList::read beyond the end");
  if (first < spilled_) {
    // Older blocks from the file (written and waited for), the pending block from memory.
    const std::size_t pendingFirst = spill_->pendingFirst;
    const std::size_t fromFile = first < pendingFirst ? std::min(count, pendingFirst - first) : 0;
    if (fromFile > 0)
      internal::readAllAt(spill_->fd, out, fromFile * sizeof(CompactProbe),
                          static_cast<off_t>(first * sizeof(CompactProbe)),
                          spill_->where + ": reading the probe records back");
    out += fromFile;
    count -= fromFile;
    first += fromFile;
    const std::size_t fromPending = std::min(count, spilled_ - first);
    if (fromPending > 0)
      std::memcpy(out, spill_->pending.data() + (first - pendingFirst), fromPending * sizeof(CompactProbe));
    out += fromPending;
    count -= fromPending;
    first += fromPending;
  }
  if (count > 0) std::memcpy(out, tail_.data() + (first - spilled_), count * sizeof(CompactProbe));
}

CompactProbe ProbeList::at(std::size_t i) const {
  if (i >= spilled_ && i < size()) return tail_[i - spilled_];
  CompactProbe c;
  read(i, 1, &c);
  return c;
}

ProbeRecord ScanResult::expand(const CompactProbe& c) const {
  ProbeRecord r;
  r.target = Eigen::Vector3d(c.target[0], c.target[1], c.target[2]);
  if (c.flags & CompactProbe::kExplicitPose)
    r.pose = probeList.explicitPose(c.pose);
  else
    r.pose = poseFor({r.target, normals.at(c.pose), std::int64_t(c.pose)}, probeList.standoff());
  if (c.flags & CompactProbe::kSurface) {
    r.outcome = ProbeOutcome::Surface;
    r.measured = points.at(c.point);
  }
  return r;
}

ProbeRecord ScanResult::probe(std::size_t i) const { return expand(probeList.at(i)); }

ProbeRecord ScanResult::ProbeRange::get(std::size_t i) const {
  if (i < first_ || i >= first_ + block_.size()) {
    const std::size_t n = std::min(kBlock, scan_->probeCount() - i);
    block_.resize(n);
    scan_->probeList.read(i, n, block_.data());
    first_ = i;
  }
  return scan_->expand(block_[i - first_]);
}

}  // namespace csfa
