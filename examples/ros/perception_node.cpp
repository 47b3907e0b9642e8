// SPDX-License-Identifier: MIT
// asee_perception_node: the paper's perception half (Sec. II-C) on ROS. Two approximately
// synchronized sensor_msgs/PointCloud2 (cam1/points, cam2/points, each in its own camera frame)
// -> PerceptionPipeline -> the probe normal (asee/normal_probe, Vector3Stamped in the probe
// frame), its status (asee/normal_status), min(d_z) (asee/near_dz [m]) and per-stage counts and
// timings (asee/diagnostics). Clouds are read in place through asee_ros::PointCloud2View.
// An invalid estimate publishes its status and diagnostics but no normal (never a NaN normal).
// Its ~params are its pipeline's settings as they describe themselves (visit_perception_settings),
// so a pipeline with stages of your own in `Perception` below reads their parameters too.
#include "asee_ros/params.hpp"
#include "asee_ros/perception_frames.hpp"
#include "asee_ros/point_cloud2_view.hpp"

#include <asee/pipeline/perception_pipeline.hpp>
#include <asee/pipeline/perception_settings.hpp>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>

#include <boost/bind/bind.hpp>

#include <cmath>
#include <sstream>
#include <string>

namespace {

using Perception = asee::PerceptionPipeline<>;  // the paper's stages; any slot may be your own

using asee_ros::read_bool;
using asee_ros::read_count;
using asee_ros::read_real;
using asee_ros::read_string;
using asee_ros::read_transform;

/// Node-level parameters (not library settings).
struct NodeParams {
  std::string probe_frame = "probe";
  int sync_queue_size = 5;     ///< ApproximateTime queue [messages]
  double sync_max_interval = 0.02;  ///< largest stamp gap of a pair [s]; <= 0: no bound
};

/// Library settings from ~params, named as their description names them (docs/settings.md).
bool load(const ros::NodeHandle& p, Perception& pl, NodeParams& np) {
  bool ok = true;
  Eigen::Isometry3f cam1_T_cam2 = pl.rig().cam1_T_cam2, cam1_T_probe = pl.rig().cam1_T_probe;
  ok &= read_transform(p, "cam1_T_cam2", cam1_T_cam2);
  ok &= read_transform(p, "cam1_T_probe", cam1_T_probe);
  if (ok && pl.set_rig(cam1_T_cam2, cam1_T_probe) != asee::Status::kOk) {
    ROS_ERROR("params ~cam1_T_cam2, ~cam1_T_probe: not rigid motions");
    ok = false;
  }
  asee::visit_perception_settings(pl, [&](const asee::SettingInfo& info, auto&& field) {
    ok &= asee_ros::read_setting(p, info, field);
  });
  if (ok) {
    if (const std::string why = asee::validate_perception(pl); !why.empty()) {
      ROS_ERROR("params: %s", why.c_str());
      ok = false;
    }
  }
  ok &= read_string(p, "probe_frame", np.probe_frame);
  ok &= read_count(p, "sync/queue_size", np.sync_queue_size, 1);
  ok &= read_real(p, "sync/max_interval", np.sync_max_interval);
  return ok;
}

class PerceptionNode {
 public:
  explicit PerceptionNode(ros::NodeHandle& nh) {
    pub_normal_ = nh.advertise<geometry_msgs::Vector3Stamped>("asee/normal_probe", 5);
    pub_status_ = nh.advertise<std_msgs::String>("asee/normal_status", 5);
    pub_near_dz_ = nh.advertise<std_msgs::Float64>("asee/near_dz", 5);
    pub_diag_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("asee/diagnostics", 5);
  }

  Perception& pipeline() { return pipeline_; }
  NodeParams& params() { return np_; }

  void on_pair(const sensor_msgs::PointCloud2ConstPtr& c1, const sensor_msgs::PointCloud2ConstPtr& c2) {
    asee_ros::PointCloud2View v1, v2;
    std::string why;
    // A malformed cloud counts as a dropped camera; the pipeline reports if both are.
    if (!asee_ros::make_view(*c1, v1, &why)) ROS_WARN_THROTTLE(5.0, "cam1/points: %s; frame ignored", why.c_str());
    if (!asee_ros::make_view(*c2, v2, &why)) ROS_WARN_THROTTLE(5.0, "cam2/points: %s; frame ignored", why.c_str());
    const asee::PerceptionResult& r = pipeline_.process(v1, v2);
    const ros::Time stamp = std::max(c1->header.stamp, c2->header.stamp);
    const asee::NormalEstimate& e = r.estimate;
    if (e.valid() && e.normal_probe.allFinite()) {
      geometry_msgs::Vector3Stamped n;
      n.header.stamp = stamp;
      n.header.frame_id = np_.probe_frame;
      n.vector.x = e.normal_probe.x();
      n.vector.y = e.normal_probe.y();
      n.vector.z = e.normal_probe.z();
      pub_normal_.publish(n);
    }
    std_msgs::String s;
    s.data = asee::to_string(e.status);
    pub_status_.publish(s);
    if (std::isfinite(r.near_dz)) {
      std_msgs::Float64 d;
      d.data = r.near_dz;
      pub_near_dz_.publish(d);
    }
    publish_diagnostics(r, stamp);
  }

 private:
  void publish_diagnostics(const asee::PerceptionResult& r, const ros::Time& stamp) {
    diagnostic_msgs::DiagnosticArray a;
    a.header.stamp = stamp;
    diagnostic_msgs::DiagnosticStatus d;
    d.name = "asee_perception: normal";
    d.hardware_id = "asee";
    d.level = r.estimate.valid() ? diagnostic_msgs::DiagnosticStatus::OK : diagnostic_msgs::DiagnosticStatus::WARN;
    d.message = asee::to_string(r.estimate.status);
    auto kv = [&d](const std::string& k, double v) {
      diagnostic_msgs::KeyValue x;
      x.key = k;
      std::ostringstream os;
      os << v;
      x.value = os.str();
      d.values.push_back(x);
    };
    // The control node reads cam1_in, cam2_in and near_dz back by these keys (perception_frames.hpp).
    asee::visit_counts(r.counts, [&kv](const char* name, std::size_t n) { kv(asee_ros::count_key(name), n); });
    kv("points_in_roi [points]", r.estimate.points_in_roi);
    kv("points_used [points]", r.estimate.points_used);
    kv("spread_deg [deg]", r.estimate.spread_deg);
    kv(asee_ros::kNearDzKey, r.near_dz);
    kv(asee_ros::kSigmaKey, r.estimate.sigma_deg);
    asee::visit_timings(r.timings, [&kv](const char* name, double sec) { kv(std::string(name) + " [s]", sec); });
    a.status.push_back(d);
    pub_diag_.publish(a);
  }

  NodeParams np_;
  Perception pipeline_;
  ros::Publisher pub_normal_, pub_status_, pub_near_dz_, pub_diag_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "asee_perception_node");
  ros::NodeHandle nh, pnh("~");
  PerceptionNode node(nh);
  NodeParams& np = node.params();
  if (!load(pnh, node.pipeline(), np)) {
    ROS_FATAL("asee_perception_node: invalid parameters (see above)");
    return 1;
  }

  using Cloud = sensor_msgs::PointCloud2;
  using Policy = message_filters::sync_policies::ApproximateTime<Cloud, Cloud>;
  message_filters::Subscriber<Cloud> sub1(nh, "cam1/points", 2), sub2(nh, "cam2/points", 2);
  message_filters::Synchronizer<Policy> sync(Policy(static_cast<std::uint32_t>(np.sync_queue_size)), sub1, sub2);
  if (np.sync_max_interval > 0.0) sync.getPolicy()->setMaxIntervalDuration(ros::Duration(np.sync_max_interval));
  using boost::placeholders::_1;
  using boost::placeholders::_2;
  sync.registerCallback(boost::bind(&PerceptionNode::on_pair, &node, _1, _2));
  std::string method = "-";  // the estimator/method setting's name, when the estimator has one
  asee::with_setting([&node](auto&& f) { asee::visit_perception_settings(node.pipeline(), f); }, "estimator/method",
                     [&method](auto&& field) {
                       if constexpr (asee::is_choice<decltype(field)>) method = field.name(field.value);
                     });
  ROS_INFO("asee_perception_node: estimator '%s', waiting for %s and %s", method.c_str(), sub1.getTopic().c_str(),
           sub2.getTopic().c_str());
  ros::spin();
  return 0;
}
