#include "csfa/scan/serve_session.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>

#include "csfa/error.h"

namespace csfa {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json joints(const JointVector& q) { return json(std::vector<double>(q.data(), q.data() + 6)); }

// A field that must be three finite numbers; empty error when it is.
std::string readVec3(const json& j, const char* field, Eigen::Vector3d& v) {
  if (!j.contains(field)) return std::string("missing field '") + field + "'";
  const json& a = j[field];
  if (!a.is_array() || a.size() != 3)
    return std::string("field '") + field + "' must be an array of 3 numbers";
  for (int i = 0; i < 3; ++i) {
    if (!a[i].is_number()) return std::string("field '") + field + "' must be an array of 3 numbers";
    v[i] = a[i].get<double>();
    if (!std::isfinite(v[i])) return std::string("field '") + field + "' must be finite";
  }
  return {};
}

class FdChannel : public LineChannel {
 public:
  FdChannel(int in, int out) : in_(in), out_(out) {}
  std::optional<std::string> readLine() override {
    for (;;) {
      const std::size_t nl = buffer_.find('\n');
      if (nl != std::string::npos) {
        std::string line = buffer_.substr(0, nl);
        buffer_.erase(0, nl + 1);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        return line;
      }
      char chunk[65536];
      const ssize_t n = ::read(in_, chunk, sizeof chunk);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        if (buffer_.empty()) return std::nullopt;
        std::string line;
        line.swap(buffer_);
        return line;
      }
      buffer_.append(chunk, static_cast<std::size_t>(n));
    }
  }
  void writeLine(const std::string& line) override {
    std::string s = line + "\n";
    std::size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = ::write(out_, s.data() + done, s.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        throw InputError("serve: the client is gone (write failed: " + std::string(std::strerror(errno)) +
                         ")");
      done += static_cast<std::size_t>(n);
    }
  }

 private:
  int in_, out_;
  std::string buffer_;
};

class SocketChannel : public FdChannel {
 public:
  explicit SocketChannel(int fd) : FdChannel(fd, fd), fd_(fd) {}
  ~SocketChannel() override { ::close(fd_); }

 private:
  int fd_;
};

}  // namespace

ServeSession::ServeSession(LineChannel& channel, double standoff) : channel_(channel), standoff_(standoff) {
  if (!(standoff > 0.0)) throw ParameterError("standoff", "must be > 0 mm");
}

ServeSession::Answer ServeSession::parseAnswer(const std::string& line, std::int64_t id) {
  Answer a;
  const json j = json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    a.error = "not a JSON object (one object a line, UTF-8)";
    return a;
  }
  if (!j.contains("type") || !j["type"].is_string()) {
    a.error = "missing field 'type' (reading or no_data)";
    return a;
  }
  const std::string type = j["type"].get<std::string>();
  if (type != "reading" && type != "no_data") {
    a.error = "field 'type': '" + type + "' is neither reading nor no_data";
    return a;
  }
  if (!j.contains("id") || !j["id"].is_number_integer()) {
    a.error = "missing or non-integer field 'id'";
    return a;
  }
  if (j["id"].get<std::int64_t>() != id) {
    a.error = "field 'id': out of order, expected " + std::to_string(id) + ", got " + j["id"].dump();
    return a;
  }
  if (type == "reading") {
    Measurement m;
    a.error = readVec3(j, "point", m.point);
    if (a.error.empty()) a.error = readVec3(j, "normal", m.normal);
    if (a.error.empty() && !(m.normal.norm() > 0.0)) a.error = "field 'normal' is zero";
    if (!a.error.empty()) return a;
    if (std::abs(m.normal.norm() - 1.0) > 1e-9) m.normal.normalize();
    a.reading = m;
  }
  a.ok = true;
  return a;
}

std::optional<Measurement> ServeSession::measure(const SensorPose& pose) {
  const std::int64_t id = next_++;
  json target = {{"type", "target"}, {"id", id}, {"origin", vec(pose.origin)}, {"direction", vec(pose.axis)}};
  if (!pending_.empty()) {
    json via = json::array();
    for (std::size_t i = 0; i + 1 < pending_.size(); ++i) via.push_back(joints(pending_[i].q));
    target["joints"] = joints(pending_.back().q);
    if (!via.empty()) target["via"] = via;
    pending_.clear();
  }
  channel_.writeLine(target.dump());
  for (;;) {
    const std::optional<std::string> line = channel_.readLine();
    if (!line)
      throw InputError("serve: the input ended before the scan was done (waiting for the answer to target " +
                       std::to_string(id) + "); nothing was written");
    if (line->empty()) continue;
    const Answer a = parseAnswer(*line, id);
    if (a.ok) return a.reading;
    ++errors_;
    channel_.writeLine(
        json{{"type", "error"}, {"message", a.error}}.dump(-1, ' ', false, json::error_handler_t::replace));
  }
}

void ServeSession::sendDone(const std::string& summaryJson) {
  json done = json::parse(summaryJson);
  done["type"] = "done";
  channel_.writeLine(done.dump());
}

std::unique_ptr<LineChannel> makeFdChannel(int readFd, int writeFd) {
  return std::make_unique<FdChannel>(readFd, writeFd);
}

std::unique_ptr<LineChannel> acceptTcp(const std::string& hostPort,
                                       const std::function<void(int)>& listening) {
  const std::size_t colon = hostPort.rfind(':');
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  int port = -1;
  if (colon != std::string::npos) {
    try {
      std::size_t used = 0;
      port = std::stoi(hostPort.substr(colon + 1), &used);
      if (used != hostPort.size() - colon - 1) port = -1;
    } catch (const std::exception&) {
      port = -1;
    }
  }
  if (colon == std::string::npos || port < 0 || port > 65535 ||
      ::inet_pton(AF_INET, hostPort.substr(0, colon).c_str(), &addr.sin_addr) != 1)
    throw ParameterError("listen",
                         "'" + hostPort + "' is not HOST:PORT with an IPv4 host (e.g. 127.0.0.1:5000)");
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  const int server = ::socket(AF_INET, SOCK_STREAM, 0);
  if (server < 0) throw InputError("serve: cannot create a socket: " + std::string(std::strerror(errno)));
  const int yes = 1;
  ::setsockopt(server, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  if (::bind(server, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(server, 1) != 0) {
    const std::string why = std::strerror(errno);
    ::close(server);
    throw ParameterError("listen", "cannot listen on " + hostPort + ": " + why);
  }
  socklen_t len = sizeof addr;
  ::getsockname(server, reinterpret_cast<sockaddr*>(&addr), &len);
  listening(ntohs(addr.sin_port));
  int client = -1;
  do client = ::accept(server, nullptr, nullptr);
  while (client < 0 && errno == EINTR);
  ::close(server);
  if (client < 0) throw InputError("serve: accept failed: " + std::string(std::strerror(errno)));
  return std::make_unique<SocketChannel>(client);
}

}  // namespace csfa
