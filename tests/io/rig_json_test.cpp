// SPDX-License-Identifier: MIT
// read_rig_json: valid documents, every rejection (malformed JSON, duplicate keys, deep nesting,
// wrong shapes, non-rigid transforms), and that a refused file leaves the config untouched.
#include <asee/core/asee2_rig.hpp>
#include <asee/io/rig_json.hpp>

#include "io/io_test_util.hpp"

namespace asee::io::test::rig_json {  // one namespace a file: the test binary is one unity TU
namespace {

/// A valid rig around `extra` (members put after the two required transforms).
std::string rig_with(const std::string& extra) {
  const std::string I = "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
  return "{\"cam1_T_cam2\": " + I + ", \"cam1_T_probe\": " + I + extra + "}";
}

TEST(RigJson, IgnoredMembersMayHoldAnyJson) {
  RigConfig cfg;
  const ReadResult r = read_rig_json(
      rig_with(", \"other\": {\"a\": [1, -2.5e-3, 0, 1E+2], \"b\": {\"c\": true, \"d\": false, \"e\": null}, "
               "\"s\": \"q\\\"\\\\\\/\\b\\f\\n\\r\\t\\u00e9\\ud83d\\ude00\"}, \"x\": {\"a\": 1}, \"y\": {\"a\": 2}"),
      cfg);
  ASSERT_TRUE(r.ok) << r.error;  // the same key in two different objects is fine
}

TEST(RigJson, RejectsMalformedJson) {
  const std::vector<std::string> bad = {
      "", "   ", "{", "[", "{\"a\": 1", "[1, 2", "{\"a\" 1}", "{\"a\": 1,}", "[1, 2,]", "{a: 1}", "'x'", "\"abc",
      "\"a\nb\"", "\"\\x\"", "\"\\u12\"", "\"\\ud800\"", "\"\\udc00\"", "01", "1.", ".5", "-", "+1", "1e",
      "NaN", "Infinity", "tru", "nul", "[1] [2]", "// c\n1", "[1 2]", "\x01", "\"\xff\"",
      rig_with(", \"x\": NaN"), rig_with(", \"x\": 1e400"), rig_with(" /* comment */"), rig_with(","),
  };
  for (const std::string& s : bad) {
    RigConfig cfg;
    const ReadResult r = read_rig_json(s, cfg);
    expect_one_line_error(r, s);
    EXPECT_EQ(r.error.rfind("rig_json: ", 0), 0u) << s << ": " << r.error;
  }
  // Errors say where.
  RigConfig cfg;
  const ReadResult r = read_rig_json("{\n  \"a\" 1}", cfg);
  EXPECT_NE(r.error.find("line 2, column 7"), std::string::npos) << r.error;
  EXPECT_EQ(r.error.find("[json.exception"), std::string::npos) << r.error;
  // A number beyond double's range is refused, not read as infinity.
  const ReadResult big = read_rig_json(rig_with(", \"x\": -1e400"), cfg);
  EXPECT_NE(big.error.find("1e400"), std::string::npos) << big.error;
}

TEST(RigJson, DuplicateKeysAreRefused) {
  // Which cam1_T_probe would count? Neither: the file is refused, at any depth.
  RigConfig cfg;
  ReadResult r = read_rig_json(rig_with(", \"cam1_T_probe\": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1]]"), cfg);
  expect_one_line_error(r, "duplicate cam1_T_probe");
  EXPECT_EQ(r.error, "rig_json: duplicate key 'cam1_T_probe'");
  r = read_rig_json(rig_with(", \"other\": [{\"a\": 1, \"b\": {\"c\": 1, \"c\": 2}}]"), cfg);
  EXPECT_EQ(r.error, "rig_json: duplicate key 'c'");
  // Many keys: found quickly (one hash set per object).
  std::string many;
  for (int i = 0; i < 200000; ++i) many += ", \"k" + std::to_string(i) + "\": 0";
  r = read_rig_json(rig_with(many + ", \"end\": 1"), cfg);
  ASSERT_TRUE(r.ok) << r.error;
  r = read_rig_json(rig_with(many + ", \"k123\": 1"), cfg);
  EXPECT_EQ(r.error, "rig_json: duplicate key 'k123'");
}

TEST(RigJson, DepthLimit) {
  // The top-level object is level 1: kRigJsonMaxDepth - 1 levels of arrays below it are accepted.
  auto nested = [](int levels) { return std::string(levels, '[') + std::string(levels, ']'); };
  RigConfig cfg;
  EXPECT_TRUE(read_rig_json(rig_with(", \"x\": " + nested(kRigJsonMaxDepth - 1)), cfg).ok);
  ReadResult r = read_rig_json(rig_with(", \"x\": " + nested(kRigJsonMaxDepth)), cfg);
  EXPECT_EQ(r.error, "rig_json: nesting deeper than 64");
  r = read_rig_json(std::string(1000000, '['), cfg);  // stops at level 65, never builds a million
  EXPECT_EQ(r.error, "rig_json: nesting deeper than 64");
  std::string objs;
  for (int i = 0; i < 100; ++i) objs += "{\"k\":";
  EXPECT_EQ(read_rig_json(objs, cfg).error, "rig_json: nesting deeper than 64");
}

const char* kRig = R"({
  "cam1_T_cam2": [[1, 0, 0, 0], [0, 1, 0, 0.12544], [0, 0, 1, 0], [0, 0, 0, 1]],
  "cam1_T_probe": [[-0.9997596514674911, 0.01895868516356237, -0.011009430251793509, 0.003494285383665675],
                   [-0.019020413904005103, -0.9998038049115955, 0.005529515278539474, 0.04646526225586623],
                   [-0.010902437916377784, 0.005737590187891416, 0.9999241055731759, 0.17898964143239388],
                   [0, 0, 0, 1]],
  "other": {"ignored": [1, 2, "x"]})";

TEST(RigJson, ReadsTransformsAndReorthonormalizes) {
  RigConfig cfg;
  ReadResult r = read_rig_json(std::string(kRig) + "}", cfg);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(cfg.cam1_T_cam2.isApprox(asee2::cam1_T_cam2<float>(), 1e-6f));
  EXPECT_TRUE(cfg.cam1_T_probe.isApprox(asee2::cam1_T_probe<float>(), 1e-6f));
  const Eigen::Matrix3f R = cfg.cam1_T_probe.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_NEAR(R.determinant(), 1.0f, 1e-6f);
  EXPECT_FALSE(cfg.probe_box_min.has_value());
  EXPECT_FALSE(cfg.flange_T_probe.has_value());
  r = read_rig_json(std::string(kRig) +
                        R"(, "probe_box_min": [-0.02, -0.03, -0.1], "probe_box_max": [0.02, 0.03, 0.0],
                           "flange_T_probe": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.224], [0, 0, 0, 1]]})",
                    cfg);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_TRUE(cfg.probe_box_min && cfg.probe_box_max && cfg.flange_T_probe);
  EXPECT_EQ(*cfg.probe_box_min, Eigen::Vector3f(-0.02f, -0.03f, -0.1f));
  EXPECT_FLOAT_EQ(cfg.flange_T_probe->translation().z(), 0.224f);
}

TEST(RigJson, SmallNonOrthonormalityIsRepaired) {
  // Rotation about z by 30 degrees with 5e-5 noise: accepted, output orthonormal.
  const std::string m =
      "[[0.86607, -0.5, 0, 0.1], [0.5, 0.866025, 0, 0.2], [0, 0, 1.00004, 0.3], [0, 0, 0, 1]]";
  RigConfig cfg;
  const ReadResult r = read_rig_json("{\"cam1_T_cam2\": " + m + ", \"cam1_T_probe\": " + m + "}", cfg);
  ASSERT_TRUE(r.ok) << r.error;
  const Eigen::Matrix3f R = cfg.cam1_T_cam2.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3f::Identity()).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_EQ(cfg.cam1_T_cam2.translation(), Eigen::Vector3f(0.1f, 0.2f, 0.3f));
}

const std::string kZero3 = "[[0, 0, 0], [0, 0, 0], [0, 0, 0]]";

// The mount's payload, as franka::Robot::setLoad takes it.
TEST(RigJson, ReadsTheMountsLoad) {
  RigConfig cfg;
  ASSERT_TRUE(read_rig_json(rig_with(""), cfg).ok);
  EXPECT_FALSE(cfg.load.has_value());
  const ReadResult r = read_rig_json(
      rig_with(", \"load\": {\"mass\": 0.62, \"center_of_mass\": [0.001, -0.002, 0.085], "
               "\"inertia\": [[1.2e-3, 1e-5, 0], [1e-5, 1.1e-3, 0], [0, 0, 4e-4]]}"),
      cfg);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_TRUE(cfg.load.has_value());
  EXPECT_EQ(cfg.load->mass, 0.62);
  EXPECT_EQ(cfg.load->flange_c_load, Eigen::Vector3d(0.001f, -0.002f, 0.085f));  // read as floats
  EXPECT_EQ(cfg.load->inertia(0, 1), 1e-5);
  EXPECT_EQ(cfg.load->inertia(2, 2), 4e-4);
}

TEST(RigJson, RejectsInvalidConfigs) {
  const std::string I = "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]";
  auto doc = [&](const std::string& a, const std::string& b, const std::string& extra = "") {
    return "{\"cam1_T_cam2\": " + a + ", \"cam1_T_probe\": " + b + extra + "}";
  };
  const std::vector<std::string> bad = {
      "{\"cam1_T_cam2\": " + I + "}",                                                     // missing probe
      "[1, 2]",                                                                           // not an object
      doc(I, "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]"),                               // 3 rows
      doc(I, "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0]]"),                    // short row
      doc(I, "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]"),                 // last row
      doc(I, "[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 2]]"),
      doc(I, "[[1.01, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"),              // not orthonormal
      doc(I, "[[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"),                // reflection
      doc(I, "[[1, 0, 0, \"0\"], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"),             // string entry
      doc(I, "[[1, 0, 0, 1e300], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]"),             // beyond float
      doc(I, I, ", \"probe_box_min\": [0, 0, 0]"),                                        // min without max
      doc(I, I, ", \"probe_box_min\": [0, 0, 0], \"probe_box_max\": [1, -1, 1]"),         // min > max
      doc(I, I, ", \"probe_box_min\": [0, 0], \"probe_box_max\": [1, 1, 1]"),             // 2-vector
      doc(I, I, ", \"load\": 1"),                                                         // load not an object
      doc(I, I, ", \"load\": {\"mass\": 0, \"center_of_mass\": [0, 0, 0.1], \"inertia\": " + kZero3 + "}"),
      doc(I, I, ", \"load\": {\"mass\": 3.5, \"center_of_mass\": [0, 0, 0.1], \"inertia\": " + kZero3 + "}"),
      doc(I, I, ", \"load\": {\"mass\": 1, \"center_of_mass\": [0, 0, 0.6], \"inertia\": " + kZero3 + "}"),
      doc(I, I, ", \"load\": {\"mass\": 1, \"center_of_mass\": [0, 0, 0.1]}"),                 // no inertia
      doc(I, I, ", \"load\": {\"mass\": 1, \"inertia\": " + kZero3 + "}"),                      // no centre
      doc(I, I, ", \"load\": {\"mass\": 1, \"center_of_mass\": [0, 0, 0.1], \"inertia\": " + kZero3 +
                    ", \"masss\": 1}"),                                                      // a misspelt key
      doc(I, I, ", \"load\": {\"mass\": 1, \"center_of_mass\": [0, 0, 0.1], \"inertia\": "
                "[[1e-3, 1e-4, 0], [0, 1e-3, 0], [0, 0, 1e-3]]}"),                             // not symmetric
      doc(I, I, ", \"load\": {\"mass\": 1, \"center_of_mass\": [0, 0, 0.1], \"inertia\": "
                "[[1e-3, 0, 0], [0, -1e-3, 0], [0, 0, 1e-3]]}"),                               // indefinite
      doc(I, I, ", \"flange_T_probe\": 5"),                                               // bad optional
      doc(I, I, ", \"flange_T_probe\": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]"),  // unterminated
      "{\"cam1_T_cam2\": " + I,
  };
  for (const std::string& s : bad) {
    RigConfig cfg;
    cfg.cam1_T_cam2.translation() = Eigen::Vector3f(7, 7, 7);
    const ReadResult r = read_rig_json(s, cfg);
    expect_one_line_error(r, s);
    EXPECT_EQ(cfg.cam1_T_cam2.translation(), Eigen::Vector3f(7, 7, 7)) << "written on failure: " << s;
  }
}

}  // namespace
}  // namespace asee::io::test::rig_json
