#pragma once
// `csfa serve`: the planner as a process that a robot controller talks to, in JSON Lines (one UTF-8
// JSON object a line). The session is the sensor (and, with a robot, the arm) behind the drive loop's
// seams: each measure() sends a target and waits for the controller's answer.
//   server -> client  {"type":"target","id":N,"origin":[x,y,z],"direction":[dx,dy,dz]}
//                     with a robot also "joints":[q1..q6] (rad) and, after a safe-point retract,
//                     "via":[[q1..q6]] (the configurations to pass through first)
//                     {"type":"error","message":"..."}   (the planner's state is unchanged: answer again)
//                     {"type":"done", ...summary}          (the output folder is complete)
//   client -> server  {"type":"reading","id":N,"point":[x,y,z],"normal":[nx,ny,nz]}
//                     {"type":"no_data","id":N}
// Target 0 is the operator's start placement. The end of input before "done" is an InputError, so
// nothing is published.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "csfa/robot/robot.h"
#include "csfa/sensor/sensor.h"

namespace csfa {

// Where the session's lines come from and go to (stdin/stdout, a TCP connection, a test's queue).
class LineChannel {
 public:
  virtual ~LineChannel() = default;
  virtual std::optional<std::string> readLine() = 0;  // nothing at the end of input
  virtual void writeLine(const std::string& line) = 0;
};

class ServeSession : public Sensor {
 public:
  ServeSession(LineChannel& channel, double standoff);
  std::optional<Measurement> measure(const SensorPose& pose) override;
  double standoff() const override { return standoff_; }
  // Moves told to the arm are sent with the next target (ServeRobot).
  void queueMove(const RobotMove& move) { pending_.push_back(move); }
  void sendDone(const std::string& summaryJson);  // summaryJson: a JSON object's members
  std::size_t errorsSent() const { return errors_; }

  // Parses one client line for target `id`: the reading, or an error message naming the field.
  struct Answer {
    bool ok = false;
    std::optional<Measurement> reading;
    std::string error;
  };
  static Answer parseAnswer(const std::string& line, std::int64_t id);

 private:
  LineChannel& channel_;
  double standoff_;
  std::int64_t next_ = 0;
  std::size_t errors_ = 0;
  std::vector<RobotMove> pending_;
};

// A simulated UR10e whose moves also go to the controller, with the next target.
class ServeRobot : public SimulatedUr10e {
 public:
  ServeRobot(const Ur10eOptions& options, const JointVector& home, ServeSession& session)
      : SimulatedUr10e(options, home), session_(session) {}
  void execute(const RobotMove& move) override {
    SimulatedUr10e::execute(move);
    session_.queueMove(move);
  }

 private:
  ServeSession& session_;
};

// A LineChannel over a connected socket or pipe pair (file descriptors; not closed here).
std::unique_ptr<LineChannel> makeFdChannel(int readFd, int writeFd);
// Listens on "HOST:PORT" (port 0: any free one), calls `listening(port)` once bound, accepts one
// connection and returns a channel over it. Throws ParameterError("listen", ...) for a bad address.
std::unique_ptr<LineChannel> acceptTcp(const std::string& hostPort,
                                       const std::function<void(int)>& listening);

}  // namespace csfa
