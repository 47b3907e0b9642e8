// SPDX-License-Identifier: MIT
// Real-time hygiene, counted: a global operator new that counts calls. After warm-up frames,
// a frame of the whole Pipeline (perception and control) allocates nothing; a control cycle
// allocates nothing at all, from its first call.
#include <asee/control/command_shaper.hpp>
#include <asee/parallel/parallel_pipeline.hpp>
#include <asee/perception/contact_rim.hpp>
#include <asee/pipeline/pipeline.hpp>
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "support/counting_new.hpp"
#include "support/rig_scenes.hpp"



namespace {
using Counting = asee_test::CountingAllocations;

// Frames of a plane whose tilt changes every frame, both cameras, 848x480 D405 noise.
std::vector<std::pair<asee::OrganizedCloud, asee::OrganizedCloud>> frames(int n) {
  std::vector<std::pair<asee::OrganizedCloud, asee::OrganizedCloud>> f(n);
  for (int i = 0; i < n; ++i) {
    asee::sim::Scene scene;
    asee::test::add_plane_under_tip(scene, asee::test::tilted_normal_probe(5.0 + 3.0 * i, {1, 0.3 * i, 0}));
    asee::test::render_pair(scene, f[i].first, f[i].second, 500 + i);
  }
  return f;
}
}  // namespace

TEST(Allocations, PipelineFrameAllocatesNothingInSteadyState) {
  const auto f = frames(6);
  for (int c = 0; c < 3; ++c) {  // tip fit, paper average, tip fit with the ROI pre-crop
    const asee::NormalMethod m = c == 1 ? asee::NormalMethod::kPaper : asee::NormalMethod::kTipSurface;
    asee::Pipeline<> pipe;
    pipe.perception.estimator.settings.method = m;
    pipe.perception.roi_precrop.enabled = c == 2;
    asee::FrameInput in;
    in.q = pipe.workflow.settings.q_home;
    in.force_z = 3.5;
    in.request.start = true;
    double t = 0.0;
    auto step = [&](int i) {
      t += 1.0 / 30.0;
      in.now = in.cam1_stamp = in.cam2_stamp = in.force_stamp = t;
      const asee::FrameOutput& out = pipe.step(f[i].first, f[i].second, in);
      in.request.start = false;
      return out.perception->estimate.status;
    };
    for (int w = 0; w < 2; ++w)  // warm-up: the buffers grow to the largest frame once
      for (int i = 0; i < 6; ++i) step(i);
    long allocs = 0;
    asee::Status last = asee::Status::kNotInitialized;
    {
      Counting c;
      for (int rep = 0; rep < 3; ++rep)
        for (int i = 0; i < 6; ++i) last = step(i);
      allocs = c.count();
    }
    EXPECT_EQ(last, asee::Status::kOk) << asee::to_string(last);
    // The control half ran too: the plane through the tip ends landing at once.
    EXPECT_EQ(pipe.state(), asee::WorkflowState::kScanning) << asee::to_string(pipe.state());
    EXPECT_EQ(allocs, 0) << "allocations in 18 steady-state frames, estimator " << asee::to_string(m)
                         << (c == 2 ? ", ROI pre-crop" : "");
  }
}

TEST(Allocations, TwoThreadPerceptionAllocatesNothingInSteadyState) {
  // The opt-in ParallelPerceptionPipeline: its helper thread starts on the first frame; after
  // that, handing work to it and waiting for it allocates nothing either.
  const auto f = frames(6);
  asee::ParallelPerceptionPipeline p;
  for (int w = 0; w < 2; ++w)
    for (const auto& fr : f) p.process(fr.first, fr.second);
  long allocs = 0;
  asee::Status last = asee::Status::kNotInitialized;
  {
    Counting c;
    for (int rep = 0; rep < 3; ++rep)
      for (const auto& fr : f) last = p.process(fr.first, fr.second).estimate.status;
    allocs = c.count();
  }
  EXPECT_EQ(last, asee::Status::kOk) << asee::to_string(last);
  EXPECT_EQ(allocs, 0) << "allocations in 18 steady-state two-thread frames";
}

// The contact rim on the pipeline's filtered clouds: once its band buffers have held the largest
// band, a frame allocates nothing.
TEST(Allocations, ContactRimAllocatesNothingInSteadyState) {
  const auto f = frames(6);
  asee::PerceptionPipeline<> p;
  asee::ContactRim rim;
  std::vector<std::vector<Eigen::Vector3f>> clouds;
  for (const auto& fr : f) {
    p.process(fr.first, fr.second);
    clouds.push_back(p.filtered_cloud());
  }
  for (const auto& c : clouds) rim.apply(c, p.rig().cam1_T_probe);  // warm-up
  long allocs = 0;
  asee::Status last = asee::Status::kNotInitialized;
  {
    Counting c;
    for (int rep = 0; rep < 3; ++rep)
      for (const auto& cl : clouds) last = rim.apply(cl, p.rig().cam1_T_probe).status;
    allocs = c.count();
  }
  EXPECT_EQ(last, asee::Status::kOk);
  EXPECT_EQ(allocs, 0) << "allocations in 18 steady-state contact-rim calls";
}

TEST(Allocations, ControlCycleAllocatesNothingAtAll) {
  asee::ProbeController<double> ctl;
  asee::CartesianCommandShaper<double> shaper;
  asee::ControlInput<double> in;
  asee::ControlOutput<double> out;
  Eigen::Matrix<double, 6, 1> cmd;
  in.q << 0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785;
  long allocs = 0;
  {
    Counting c;
    for (int k = 0; k < 300; ++k) {
      in.now = k / 30.0;
      in.dt = 1.0 / 30.0;
      in.normal_valid = true;
      in.normal_time = in.now;
      in.normal_probe = Eigen::Vector3d(0.2 * std::sin(k * 0.1), 0.1, 1.0).normalized();
      in.force_z = 3.0 + 0.01 * k;
      in.force_time = in.now;
      in.near_dz = 0.17;
      in.joystick.x = 0.5;
      ctl.update(in, out);
      shaper.set_target(out.tip_twist_base);
      for (int i = 0; i < 33; ++i) shaper.step(cmd);
    }
    allocs = c.count();
  }
  EXPECT_TRUE(out.qdot.allFinite());
  EXPECT_EQ(allocs, 0);
}

// The counters themselves: each sees an allocation it should, the per-thread one only its own
// thread's (the franka callback's count relies on it).
TEST(Allocations, TheCountersAreLive) {
  // Through a volatile pointer: a new/delete pair may be elided otherwise.
  const auto allocate = [] {
    int* volatile p = new int(1);
    delete p;
  };
  {
    Counting c;
    allocate();
    EXPECT_EQ(c.count(), 1);
  }
  // Another thread allocates while this one counts, then this one allocates once.
  std::atomic<int> phase{0};
  std::thread other([&] {
    while (phase.load() != 1) std::this_thread::yield();
    allocate();
    phase = 2;
  });
  long seen_other = -1, seen_own = -1;
  asee_test::g_thread_allocations = 0;
  {
    asee_test::CountingThisThread here;
    phase = 1;
    while (phase.load() != 2) std::this_thread::yield();
    seen_other = asee_test::g_thread_allocations.load();
    allocate();
    seen_own = asee_test::g_thread_allocations.load();
  }
  other.join();
  EXPECT_EQ(seen_other, 0) << "another thread's allocation was counted";
  EXPECT_EQ(seen_own, 1);
}
