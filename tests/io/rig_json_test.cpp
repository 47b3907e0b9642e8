// SPDX-License-Identifier: MIT
// The strict JSON parser and read_rig_json: valid documents, escapes, every rejection, deep nesting.
#include <asee/core/asee2_rig.hpp>
#include <asee/io/json.hpp>
#include <asee/io/rig_json.hpp>

#include "io/io_test_util.hpp"

namespace asee::io::test {
namespace {

TEST(Json, ParsesAllValueKinds) {
  JsonValue v;
  const ReadResult r = parse_json(
      " {\"a\": [1, -2.5e-3, 0, 1E+2], \"b\": {\"c\": true, \"d\": false, \"e\": null}, "
      "\"s\": \"q\\\"\\\\\\/\\b\\f\\n\\r\\t\\u00e9\\ud83d\\ude00\"} \n",
      v);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(v.type, JsonValue::Type::kObject);
  const JsonValue* a = v.find("a");
  ASSERT_NE(a, nullptr);
  ASSERT_EQ(a->items.size(), 4u);
  EXPECT_DOUBLE_EQ(a->items[1].number, -2.5e-3);
  EXPECT_DOUBLE_EQ(a->items[3].number, 100.0);
  EXPECT_TRUE(v.find("b")->find("c")->boolean);
  EXPECT_EQ(v.find("b")->find("e")->type, JsonValue::Type::kNull);
  EXPECT_EQ(v.find("s")->string, "q\"\\/\b\f\n\r\t\xc3\xa9\xf0\x9f\x98\x80");
  EXPECT_EQ(v.find("zz"), nullptr);
}

TEST(Json, RejectsMalformed) {
  const std::vector<std::string> bad = {
      "", "   ", "{", "[", "{\"a\": 1", "[1, 2", "{\"a\" 1}", "{\"a\": 1,}", "[1, 2,]", "{a: 1}", "'x'", "\"abc",
      "\"a\nb\"", "\"\\x\"", "\"\\u12\"", "\"\\ud800\"", "\"\\udc00\"", "01", "1.", ".5", "-", "+1", "1e", "1e400",
      "NaN", "Infinity", "tru", "nul", "[1] [2]", "{\"a\": 1, \"a\": 2}", "// c\n1", "[1 2]", "\x01",
  };
  for (const std::string& s : bad) {
    JsonValue v;
    expect_one_line_error(parse_json(s, v), s);
  }
  JsonValue v;
  const ReadResult r = parse_json("{\n  \"a\" 1}", v);
  EXPECT_EQ(r.error, "json: expected ':' at line 2 column 7");
}

TEST(Json, DepthLimit) {
  JsonValue v;
  std::string ok = std::string(kJsonMaxDepth, '[') + std::string(kJsonMaxDepth, ']');
  EXPECT_TRUE(parse_json(ok, v).ok);
  const std::string deep = std::string(kJsonMaxDepth + 1, '[') + std::string(kJsonMaxDepth + 1, ']');
  expect_one_line_error(parse_json(deep, v), "65 deep");
  const std::string very_deep(1000000, '[');  // must not recurse a million times
  const ReadResult r = parse_json(very_deep, v);
  expect_one_line_error(r, "1e6 deep");
  EXPECT_NE(r.error.find("nesting"), std::string::npos) << r.error;
  std::string objs;
  for (int i = 0; i < 100; ++i) objs += "{\"k\":";
  expect_one_line_error(parse_json(objs, v), "objects");
}

TEST(Json, ManyKeysStayFastAndDuplicatesAreFound) {
  std::string s = "{";
  for (int i = 0; i < 200000; ++i) s += "\"k" + std::to_string(i) + "\": 0, ";
  JsonValue v;
  ReadResult r = parse_json(s + "\"end\": 1}", v);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(v.keys.size(), 200001u);
  r = parse_json(s + "\"k123\": 1}", v);
  expect_one_line_error(r, "duplicate");
  EXPECT_NE(r.error.find("duplicate key 'k123'"), std::string::npos) << r.error;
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
}  // namespace asee::io::test
