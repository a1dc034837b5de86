#include "csfa/scan/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "csfa/error.h"

namespace csfa {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "csfa checkpoint 1";
constexpr const char* kLog = "readings.log";
constexpr const char* kState = "state.json";
constexpr std::uint64_t kFnvBasis = 0xcbf29ce484222325ULL;

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = kFnvBasis) {
  for (const unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string toHex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  out.reserve(2 * bytes.size());
  for (const unsigned char c : bytes) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

std::optional<std::string> fromHex(const std::string& text) {
  if (text.size() % 2 != 0) return std::nullopt;
  auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    return -1;
  };
  std::string out(text.size() / 2, '\0');
  for (std::size_t i = 0; i < out.size(); ++i) {
    const int hi = nibble(text[2 * i]), lo = nibble(text[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out[i] = static_cast<char>(hi * 16 + lo);
  }
  return out;
}

template <class T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}
void putVector(std::string& out, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) put(out, v(k));
}

// One readings.log record (checkpoint.h).
void encode(const ReadingRecord& r, std::string& out) {
  put(out, static_cast<std::uint8_t>(r.reading ? 1 : 0));
  putVector(out, r.pose.origin);
  putVector(out, r.pose.axis);
  if (r.reading) {
    putVector(out, r.reading->point);
    putVector(out, r.reading->normal);
  }
  put(out, static_cast<std::uint32_t>(r.visited.size()));
  for (const SensorPose& v : r.visited) {
    putVector(out, v.origin);
    putVector(out, v.axis);
  }
}

class LogReader {
 public:
  explicit LogReader(const std::string& bytes) : bytes_(bytes) {}
  bool done() const { return at_ == bytes_.size(); }
  // Nothing when the record is cut short or malformed.
  std::optional<ReadingRecord> next() {
    ReadingRecord r;
    std::uint8_t kind = 0;
    if (!get(kind) || kind > 1 || !vector(r.pose.origin) || !vector(r.pose.axis)) return std::nullopt;
    if (kind == 1) {
      Measurement m;
      if (!vector(m.point) || !vector(m.normal)) return std::nullopt;
      r.reading = m;
    }
    std::uint32_t n = 0;
    if (!get(n) || n > (bytes_.size() - at_) / 48) return std::nullopt;
    r.visited.resize(n);
    for (SensorPose& v : r.visited)
      if (!vector(v.origin) || !vector(v.axis)) return std::nullopt;
    return r;
  }

 private:
  template <class T>
  bool get(T& v) {
    if (bytes_.size() - at_ < sizeof v) return false;
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return true;
  }
  bool vector(Eigen::Vector3d& v) { return get(v(0)) && get(v(1)) && get(v(2)); }
  const std::string& bytes_;
  std::size_t at_ = 0;
};

[[noreturn]] void corrupt(const fs::path& file, const std::string& what) {
  throw InputError("checkpoint " + file.string() + ": " + what +
                   " (corrupt or truncated; delete the folder to start over)");
}

// The first `bytes` bytes of a file (fewer when it is shorter).
std::string readPrefix(const fs::path& p, std::size_t bytes) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError("checkpoint " + p.string() + ": cannot read");
  std::string out(bytes, '\0');
  in.read(out.data(), static_cast<std::streamsize>(bytes));
  out.resize(static_cast<std::size_t>(in.gcount()));
  return out;
}

void writeFd(int fd, const std::string& bytes, const fs::path& what) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw InputError("checkpoint " + what.string() + ": cannot write: " + std::strerror(errno));
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

bool hasCheckpoint(const fs::path& folder) {
  std::error_code ec;
  return fs::is_regular_file(folder / kState, ec);
}

Checkpoint readCheckpoint(const fs::path& folder) {
  const fs::path statePath = folder / kState, logPath = folder / kLog;
  if (!hasCheckpoint(folder)) throw InputError("checkpoint " + folder.string() + ": holds no checkpoint yet");
  nlohmann::json state;
  try {
    std::error_code ec;
    state =
        nlohmann::json::parse(readPrefix(statePath, static_cast<std::size_t>(fs::file_size(statePath, ec))));
  } catch (const nlohmann::json::exception&) {
    corrupt(statePath, "not JSON");
  }
  if (!state.is_object() || !state.contains("format") || !state["format"].is_string())
    corrupt(statePath, "no format");
  if (state["format"] != kFormat)
    throw InputError("checkpoint " + statePath.string() + ": format '" + state["format"].get<std::string>() +
                     "', this csfa reads '" + kFormat + "'");
  Checkpoint out;
  std::uint64_t readings = 0, logBytes = 0;
  std::string logHash, sensorHex, sensorHash;
  try {
    readings = state.at("readings").get<std::uint64_t>();
    logBytes = state.at("log_bytes").get<std::uint64_t>();
    logHash = state.at("log_fnv1a").get<std::string>();
    sensorHex = state.at("sensor_state").get<std::string>();
    sensorHash = state.at("sensor_state_fnv1a").get<std::string>();
    out.run = state.at("run").get<std::string>();
  } catch (const nlohmann::json::exception&) {
    corrupt(statePath, "a field is missing or of the wrong type");
  }
  const std::optional<std::string> sensor = fromHex(sensorHex);
  if (!sensor || hex64(fnv1a(*sensor)) != sensorHash)
    corrupt(statePath, "the sensor state does not match its hash");
  out.sensorState = *sensor;
  std::error_code ec;
  const auto size = fs::file_size(logPath, ec);
  if (ec || size < logBytes)
    corrupt(logPath,
            std::to_string(ec ? 0 : size) + " bytes, the checkpoint covers " + std::to_string(logBytes));
  const std::string log = readPrefix(logPath, static_cast<std::size_t>(logBytes));
  if (log.size() != logBytes || hex64(fnv1a(log)) != logHash)
    corrupt(logPath, "the readings do not match their hash");
  LogReader reader(log);
  while (!reader.done()) {
    std::optional<ReadingRecord> r = reader.next();
    if (!r) corrupt(logPath, "a malformed record after " + std::to_string(out.readings.size()) + " readings");
    out.readings.push_back(std::move(*r));
  }
  if (out.readings.size() != readings)
    corrupt(logPath, std::to_string(out.readings.size()) + " readings, the checkpoint counts " +
                         std::to_string(readings));
  return out;
}

// The sensor between the drive loop and the live one: replays, then reads live; logs and checkpoints.
struct ScanCheckpoint::Impl final : Sensor {
  fs::path folder;
  std::size_t every = 1;
  std::string run;
  Sensor* live = nullptr;
  std::optional<ReplaySensor> replay;
  std::string resumedState;
  std::size_t replayCount = 0;
  std::size_t readings = 0;   // measure() calls so far
  std::size_t persisted = 0;  // readings held by the latest checkpoint
  std::uint64_t logBytes = 0, logHash = kFnvBasis;
  std::string pending;  // encoded records not yet appended
  bool replaying() const { return readings < replayCount; }
  std::function<void(std::size_t)>* afterReading = nullptr;
  ScanCheckpoint* owner = nullptr;
  std::vector<SensorPose> visited;  // of the last reading
  bool lastReplayed = false;

  std::optional<Measurement> measure(const SensorPose& pose) override {
    ReadingRecord r{pose, std::nullopt, {}};
    lastReplayed = replaying();
    if (lastReplayed) {
      r.reading = replay->measure(pose);
      r.visited = replay->lastVisitedPoses();
    } else {
      r.reading = live->measure(pose);
      r.visited = live->lastVisitedPoses();
    }
    visited = r.visited;
    ++readings;
    if (readings > persisted) encode(r, pending);
    const std::size_t probes = readings - 1;
    if (*afterReading) (*afterReading)(probes);
    if (probes > 0 && probes % every == 0 && readings > persisted) owner->write();
    return r.reading;
  }
  double standoff() const override { return live->standoff(); }
  std::vector<SensorPose> lastVisitedPoses() const override { return visited; }
  double lastResidual() const override {
    return lastReplayed ? std::numeric_limits<double>::quiet_NaN() : live->lastResidual();
  }
  std::size_t rejectedReadings() const override { return live->rejectedReadings(); }
  std::size_t remeasuredReadings() const override { return live->remeasuredReadings(); }
  std::string saveState() const override { return live->saveState(); }
  void restoreState(const std::string& state) override { live->restoreState(state); }
};

ScanCheckpoint::ScanCheckpoint(fs::path folder, std::size_t every, std::string run,
                               std::optional<Checkpoint> resume)
    : impl_(std::make_unique<Impl>()) {
  if (every == 0) throw ParameterError("checkpoint_every", "must be a whole number of probes >= 1");
  impl_->folder = std::move(folder);
  impl_->every = every;
  impl_->run = std::move(run);
  impl_->afterReading = &afterReading;
  impl_->owner = this;
  const fs::path log = impl_->folder / kLog;
  if (resume) {
    for (const ReadingRecord& r : resume->readings) {
      std::string bytes;
      encode(r, bytes);
      impl_->logHash = fnv1a(bytes, impl_->logHash);
      impl_->logBytes += bytes.size();
    }
    impl_->replayCount = impl_->persisted = resume->readings.size();
    impl_->resumedState = std::move(resume->sensorState);
    // The replayed poses must be the logged ones bit for bit: same planner, same inputs.
    ReplayOptions strict;
    strict.originTolerance = strict.axisTolerance = std::numeric_limits<double>::denorm_min();
    impl_->replay.emplace(std::move(resume->readings), strict);
    // Drop what a kill during an append left past the checkpoint.
    std::error_code ec;
    fs::resize_file(log, impl_->logBytes, ec);
    if (ec) throw InputError("checkpoint " + log.string() + ": cannot truncate: " + ec.message());
  } else {
    std::error_code ec;
    fs::remove(log, ec);
  }
}

ScanCheckpoint::~ScanCheckpoint() = default;

Sensor& ScanCheckpoint::attach(Sensor& live) {
  impl_->live = &live;
  if (impl_->replay) live.restoreState(impl_->resumedState);
  return *impl_;
}

void ScanCheckpoint::write() {
  Impl& m = *impl_;
  if (!m.live || m.readings <= m.persisted || m.replaying()) return;
  const fs::path log = m.folder / kLog, state = m.folder / kState, temp = m.folder / "state.json.tmp";
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError("checkpoint " + log.string() + ": cannot open: " + std::strerror(errno));
  try {
    writeFd(fd, m.pending, log);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  const std::uint64_t bytes = m.logBytes + m.pending.size();
  const std::uint64_t hash = fnv1a(m.pending, m.logHash);
  const std::string sensor = m.live->saveState();
  const nlohmann::json j = {{"format", kFormat},
                            {"readings", m.readings},
                            {"probes", m.readings - 1},
                            {"log_bytes", bytes},
                            {"log_fnv1a", hex64(hash)},
                            {"sensor_state", toHex(sensor)},
                            {"sensor_state_fnv1a", hex64(fnv1a(sensor))},
                            {"run", m.run}};
  const int tfd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (tfd < 0) throw InputError("checkpoint " + temp.string() + ": cannot open: " + std::strerror(errno));
  try {
    writeFd(tfd, j.dump(1) + "\n", temp);
  } catch (...) {
    ::close(tfd);
    throw;
  }
  ::close(tfd);
  std::error_code ec;
  fs::rename(temp, state, ec);  // the commit point
  if (ec) throw InputError("checkpoint " + state.string() + ": cannot replace: " + ec.message());
  m.logBytes = bytes;
  m.logHash = hash;
  m.pending.clear();
  m.persisted = m.readings;
}

void ScanCheckpoint::detach() { impl_->live = nullptr; }

std::size_t ScanCheckpoint::checkpointedProbes() const {
  return impl_->persisted == 0 ? 0 : impl_->persisted - 1;
}

std::size_t ScanCheckpoint::replayedReadings() const { return impl_->replayCount; }

bool ScanCheckpoint::empty() const { return impl_->persisted == 0; }

}  // namespace csfa
