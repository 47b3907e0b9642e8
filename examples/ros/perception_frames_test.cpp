// SPDX-License-Identifier: MIT
// asee_ros::FrameAssembler (a frame from asee/diagnostics + asee/normal_probe, in either order)
// and asee_ros::joint_positions: no roscore needed.
#include "asee_ros/joint_positions.hpp"
#include "asee_ros/perception_frames.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using asee_ros::FrameAssembler;
using asee_ros::FrameRecord;

FrameRecord record(double t, bool ok) {
  FrameRecord r;
  r.stamp = t;
  r.normal_ok = ok;
  r.cam1_in = 1000;
  r.cam2_in = 0;  // cam2 dropped
  r.near_dz = 0.18f;
  return r;
}

const Eigen::Vector3f kNormal = Eigen::Vector3f(0.1f, 0.2f, 1.0f).normalized();

TEST(FrameAssembler, NormalThenRecordPostsOneFrameWithBoth) {
  asee::PerceptionMailbox mb;
  FrameAssembler fa(mb);
  fa.on_normal(10.0, kNormal);
  asee::PerceptionSnapshot s;
  EXPECT_FALSE(mb.read(s));  // the normal alone is no frame
  fa.on_record(record(10.0, true));
  ASSERT_TRUE(mb.read(s));
  EXPECT_TRUE(s.result.estimate.valid());
  EXPECT_EQ(s.result.estimate.normal_probe, kNormal);
  EXPECT_EQ(s.cam1_stamp, 10.0);
  EXPECT_TRUE(std::isnan(s.cam2_stamp));  // no points from cam2: no stamp either
  EXPECT_EQ(s.result.counts.cam1_in, 1000u);
  EXPECT_FLOAT_EQ(s.result.near_dz, 0.18f);
  EXPECT_EQ(s.frame, 1u);
}

TEST(FrameAssembler, RecordThenNormalWaitsForTheNormal) {
  asee::PerceptionMailbox mb;
  FrameAssembler fa(mb);
  asee::PerceptionSnapshot s;
  fa.on_record(record(10.0, true));
  EXPECT_FALSE(mb.read(s));
  fa.on_normal(9.9, kNormal);  // another frame's: not this one's
  EXPECT_FALSE(mb.read(s));
  fa.on_normal(10.0, kNormal);
  ASSERT_TRUE(mb.read(s));
  EXPECT_TRUE(s.result.estimate.valid());
  EXPECT_EQ(s.cam1_stamp, 10.0);
}

TEST(FrameAssembler, FailedEstimatePostsWithoutANormal) {
  asee::PerceptionMailbox mb;
  FrameAssembler fa(mb);
  fa.on_normal(10.0, kNormal);       // an older normal of the same stamp must not be taken
  fa.on_record(record(11.0, false));  // status not ok
  asee::PerceptionSnapshot s;
  ASSERT_TRUE(mb.read(s));
  EXPECT_FALSE(s.result.estimate.valid());
  EXPECT_EQ(s.cam1_stamp, 11.0);
  EXPECT_FLOAT_EQ(s.result.near_dz, 0.18f);  // the distance still serves the landing
}

TEST(FrameAssembler, OkFrameWhoseNormalNeverCameIsPostedWithoutOneByTheNext) {
  asee::PerceptionMailbox mb;
  FrameAssembler fa(mb);
  asee::PerceptionSnapshot s;
  fa.on_record(record(10.0, true));
  fa.on_record(record(10.033, false));
  ASSERT_TRUE(mb.read(s));  // the newest of the two posted
  EXPECT_EQ(s.cam1_stamp, 10.033);
  EXPECT_EQ(s.frame, 2u);
  EXPECT_EQ(fa.posted(), 2u);
}

TEST(FrameAssembler, RefusesANormalThatIsNotUnit) {
  asee::PerceptionMailbox mb;
  FrameAssembler fa(mb);
  fa.on_normal(10.0, Eigen::Vector3f(0, 0, 2));
  fa.on_record(record(10.0, true));
  asee::PerceptionSnapshot s;
  ASSERT_TRUE(mb.read(s));
  EXPECT_FALSE(s.result.estimate.valid());
  fa.on_normal(11.0, Eigen::Vector3f(NAN, 0, 1));
  fa.on_record(record(11.0, true));
  ASSERT_TRUE(mb.read(s));
  EXPECT_FALSE(s.result.estimate.valid());
}

TEST(JointPositions, ByNameInAnyOrderElseInOrder) {
  const std::array<std::string, 7> names = {"j1", "j2", "j3", "j4", "j5", "j6", "j7"};
  sensor_msgs::JointState m;
  for (int i = 7; i >= 1; --i) {
    m.name.push_back("j" + std::to_string(i));
    m.position.push_back(0.1 * i);
  }
  m.name.push_back("gripper");
  m.position.push_back(5.0);
  Eigen::Matrix<double, 7, 1> q = Eigen::Matrix<double, 7, 1>::Zero();
  int found = 0;
  ASSERT_TRUE(asee_ros::joint_positions(m, names, q, found));
  for (int i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(q(i), 0.1 * (i + 1));
  m.name[0] = "other";  // j7 missing
  const Eigen::Matrix<double, 7, 1> before = q;
  EXPECT_FALSE(asee_ros::joint_positions(m, names, q, found));
  EXPECT_EQ(found, 6);
  EXPECT_EQ(q, before);  // untouched
  sensor_msgs::JointState unnamed;
  unnamed.position = {1, 2, 3, 4, 5, 6};
  EXPECT_FALSE(asee_ros::joint_positions(unnamed, names, q, found));
  unnamed.position.push_back(7);
  ASSERT_TRUE(asee_ros::joint_positions(unnamed, names, q, found));
  EXPECT_DOUBLE_EQ(q(6), 7.0);
}

}  // namespace
