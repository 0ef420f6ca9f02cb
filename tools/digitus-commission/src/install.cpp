#include "digitus/commission/install.hpp"

#include <chrono>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include "digitus/common/error.hpp"
#include "digitus/finger/model_reload.hpp"

namespace digitus::commission {

InstallResult install_model(bus::Participant& p, const InstallRequest& r,
                            const std::atomic<bool>& stop) {
  using Clock = std::chrono::steady_clock;
  InstallResult out;
  {
    std::ifstream in(r.model_path, std::ios::binary);
    if (!in) throw FileError("--install: cannot read the model file '" + r.model_path + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    out.hash = finger::fnv1a64(ss.str());
  }
  bus::ModelCommand cmd;
  cmd.request_id = r.request_id;
  cmd.controller_id = r.node.empty() ? r.controller_id : 0;
  if (!cmd.node.assign(r.node))
    throw ConfigError("--install-node '" + r.node + "': at most 31 characters");
  if (!cmd.model_path.assign(r.model_path))
    throw ConfigError("model path '" + r.model_path + "' is longer than 255 characters");
  (void)cmd.source.assign("digitus-commission");

  std::mutex m;
  bus::NodeStatus answer{};
  bool have = false;
  bus::ReaderOptions<bus::NodeStatus> so;
  so.qos = bus::listen_qos(bus::TypeId::kNodeStatus);
  so.on_sample = [&](const bus::NodeStatus& s) {
    if (s.command_request_id != r.request_id) return;
    std::lock_guard<std::mutex> lock(m);
    answer = s;
    have = true;
  };
  bus::Reader<bus::NodeStatus> status(p, so);
  bus::Writer<bus::ModelCommand> writer(p);

  const Clock::time_point start = Clock::now();
  Clock::time_point next_send = start;
  std::uint64_t seq = 0;
  while (!stop.load()) {
    const Clock::time_point now = Clock::now();
    out.seconds = std::chrono::duration<double>(now - start).count();
    bus::NodeStatus a{};
    bool h = false;
    {
      std::lock_guard<std::mutex> lock(m);
      a = answer;
      h = have;
    }
    if (h) {
      out.answered = true;
      out.node = std::string(a.node.view());
      out.accepted = a.command_result == bus::NodeStatus::kCommandAccepted;
      out.reason = std::string(a.command_reason.view());
      if (!out.accepted) return out;  // refused: the old model keeps running
      if (a.model_hash == out.hash) {
        out.running = true;
        return out;
      }
    }
    if (out.seconds > r.timeout_s) {
      if (!out.answered)
        out.reason = "no answer within " + std::to_string(r.timeout_s) + " s";
      else
        out.reason = "accepted, but the node did not report the new model within the timeout";
      return out;
    }
    if (!h && now >= next_send) {  // volatile topic: repeat until the node has it
      cmd.seq = ++seq;
      cmd.stamp_ns = static_cast<std::uint64_t>(
          std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count());
      (void)writer.write(cmd);
      next_send = now + std::chrono::milliseconds(500);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  out.reason = "interrupted";
  return out;
}

}  // namespace digitus::commission
