// SPDX-License-Identifier: MIT
// The perception thread of the example. On a real rig this is where the integrator's RealSense
// driver delivers the two cameras' frames. HERE THE FRAMES ARE REPLAYED FROM CAPTURE FILES
// given on the command line (read with the library's readers, as examples/asee_normal.cpp
// does): the normal and min(d_z) the robot acts on are the recordings', not the scene's in
// front of the probe. Each frame runs through asee's PerceptionPipeline, and the result, stamped
// with the time the frame was taken from the sequence (on the control loop's clock), goes to
// the 1 kHz loop through the lock-free mailbox. The sequence is replayed in a loop at a fixed
// rate. Nothing here runs in the control callback.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "asee/io/cloud_file.hpp"
#include "asee/pipeline/perception_pipeline.hpp"
#include "asee/session/perception_mailbox.hpp"

namespace asee_franka {

class ReplayPerception {
 public:
  using Clock = double (*)();  ///< the control loop's clock [s]

  ReplayPerception(asee::PerceptionMailbox& mailbox, Clock clock) : mailbox_(mailbox), clock_(clock) {}
  ~ReplayPerception() { stop(); }
  ReplayPerception(const ReplayPerception&) = delete;
  ReplayPerception& operator=(const ReplayPerception&) = delete;

  /// Stage settings (the rig via pipeline.set_rig); change them before start().
  asee::PerceptionPipeline<> pipeline;

  /// Reads every capture now (cam2 empty or as many as cam1). False with a one-line error
  /// naming the file the readers rejected.
  bool load(const std::vector<std::string>& cam1, const std::vector<std::string>& cam2, std::string& error) {
    cam1_.assign(cam1.size(), {});
    cam2_.assign(cam2.size(), {});
    if (cam1.empty() || !(cam2.empty() || cam2.size() == cam1.size())) {
      error = "replay: need one or more cam1 captures and as many cam2 captures, or none";
      return false;
    }
    for (std::size_t i = 0; i < cam1.size(); ++i) {
      if (const asee::io::ReadResult r = asee::io::read_cloud_file(cam1[i], cam1_[i]); !r.ok) {
        error = r.error;  // it names the file
        return false;
      }
      if (i < cam2.size()) {
        if (const asee::io::ReadResult r = asee::io::read_cloud_file(cam2[i], cam2_[i]); !r.ok) {
          error = r.error;
          return false;
        }
      }
    }
    return true;
  }

  /// Starts replaying at rate_hz [Hz] on its own thread.
  void start(double rate_hz) {
    stop();
    running_ = true;
    thread_ = std::thread([this, rate_hz] { run(rate_hz); });
  }
  void stop() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }
  /// Frames published so far.
  std::uint64_t frames() const { return frames_.load(std::memory_order_relaxed); }
  /// The last frame's estimate status (for the operator's console).
  asee::Status last_status() const { return static_cast<asee::Status>(last_status_.load(std::memory_order_relaxed)); }

 private:
  void run(double rate_hz) {
    using steady = std::chrono::steady_clock;
    const auto period = std::chrono::duration_cast<steady::duration>(std::chrono::duration<double>(1.0 / rate_hz));
    auto next = steady::now();
    const std::vector<Eigen::Vector3f> none;
    for (std::size_t k = 0; running_; k = (k + 1) % cam1_.size()) {
      asee::PerceptionSnapshot s;
      const double taken = clock_();  // a live camera would stamp its exposure here
      const bool has2 = !cam2_.empty() && !cam2_[k].points.empty();
      const asee::PerceptionResult& r = pipeline.process(cam1_[k].points, has2 ? cam2_[k].points : none);
      s.result = r;
      s.cam1_stamp = cam1_[k].points.empty() ? std::numeric_limits<double>::quiet_NaN() : taken;
      s.cam2_stamp = has2 ? taken : std::numeric_limits<double>::quiet_NaN();
      s.frame = frames_.load(std::memory_order_relaxed) + 1;
      mailbox_.publish(s);
      frames_.store(s.frame, std::memory_order_relaxed);
      last_status_.store(static_cast<int>(r.estimate.status), std::memory_order_relaxed);
      next += period;
      std::this_thread::sleep_until(next);
    }
  }

  asee::PerceptionMailbox& mailbox_;
  Clock clock_;
  std::vector<asee::io::CloudData> cam1_, cam2_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<int> last_status_{0};
};

}  // namespace asee_franka
