// SPDX-License-Identifier: MIT
// asee_reference_app: the whole A-SEE 2.0 workflow on the simulated rig (two D405s, a Panda, a
// tissue contact model), reproducing the paper's experiments and printing each next to the
// paper's figure: A1 flat-plane tracking, A2 torso normal estimation, A3 surface reconstruction,
// force control during a teleoperated forearm scan, and the estimator comparison on narrow
// anatomy. Writes CSV logs, PNG figures (python3-matplotlib) and an optional JSON summary.
#include "app/experiment_a1.hpp"
#include "app/experiment_force.hpp"
#include "app/experiment_static.hpp"
#include "app/report.hpp"
#include "app/soak.hpp"

#include <asee/version.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace {

const char* kUsage =
    "usage: asee_reference_app [options]\n"
    "  --out DIR          where CSV logs and PNG figures go (default: asee_results)\n"
    "  --json FILE        also write the summary as JSON to FILE\n"
    "  --width PX         depth image width [px] (default 848; height follows 848x480)\n"
    "  --repeats N        A1: repetitions of the 4 tilt phases (default 4 = 16 planes)\n"
    "  --phase S          A1: duration of one phase [s] (default 4)\n"
    "  --scan S           force experiment: duration of the teleoperated scan [s] (default 20)\n"
    "  --estimator NAME   normal estimator in the closed loop: tip (default) or paper\n"
    "  --seed N           noise seed (default 1)\n"
    "  --robot NAME       the simulated arm and its limits: panda (default) or fr3\n"
    "  --path NAME        the robot interface the 1 kHz stream feeds: cartesian (default) or joint\n"
    "  --soak S           instead of the experiments: a teleoperated forearm scan for S simulated\n"
    "                     seconds with seeded random faults, every 1 ms command checked; 64x36\n"
    "                     images and a light perception profile unless --width is given; writes\n"
    "                     {\"soak\": {...}} to --json; exit 0 only if no violation and force <= cap\n"
    "  --no-figures       do not run the plotting script\n"
    "  --quiet            no progress lines\n"
    "  --help             this text\n";

[[noreturn]] void bad(const std::string& what) {
  std::fprintf(stderr, "asee_reference_app: %s (see --help)\n", what.c_str());
  std::exit(1);
}

double number_arg(int& i, int argc, char** argv, double lo, double hi) {
  if (i + 1 >= argc) bad(std::string(argv[i]) + " needs a value");
  const char* s = argv[++i];
  char* end = nullptr;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= lo && v <= hi))
    bad(std::string(argv[i - 1]) + " must be a number in [" + asee::app::fmt(lo, 0) + ", " + asee::app::fmt(hi, 0) +
        "], got '" + s + "'");
  return v;
}

// --soak: run, print, write {"soak": {...}}; 0 only if the goals are met.
int run_soak_cli(double seconds, const asee::sim::RigSettings& rs, bool width_given, const std::string& json_path,
                 const asee::app::Progress& progress) {
  using namespace asee;
  app::SoakSettings so;
  so.duration_s = seconds;
  so.seed = rs.seed;
  if (width_given) {
    so.width = rs.width;
    so.height = rs.height;
  }
  const app::SoakResult r = app::run_soak(so, progress);
  const app::SafetyCounts& c = r.counts;
  std::printf("soak: %.0f s simulated in %.1f s wall (%.1fx real time), %d fault episodes, %s\n", r.sim_s, r.wall_s,
              r.sim_s / r.wall_s, r.faults, c.summary().c_str());
  if (!json_path.empty()) {
    app::JsonWriter j;
    j.begin("soak");
    j.integer("commands", c.commands);
    j.integer("faults", r.faults);
    j.integer("limit_violations", c.limit_violations());
    j.integer("nan_outputs", c.nan_outputs);
    j.number("max_force_n", c.max_true_force);
    j.integer("force_cap_violations", c.force_cap_violations);
    j.integer("orientation_violations", c.orientation_violations);
    j.integer("frames", c.frames);
    j.number("sim_s", r.sim_s);
    j.number("wall_s", r.wall_s);
    j.end();
    std::ofstream f(json_path);
    f << j.str() << '\n';
    if (!f) bad("cannot write '" + json_path + "'");
  }
  if (!r.goals_met()) {
    std::fprintf(stderr, "asee_reference_app: soak goals not met: %s (cap %.1f N)\n", c.summary().c_str(), r.force_cap);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace asee;
  std::string out_dir = "asee_results", json_path;
  sim::RigSettings rs;
  app::A1Settings a1s;
  app::ForceSettings fs;
  NormalMethod method = NormalMethod::kTipSurface;
  bool figures = true, width_given = false;
  double soak_s = 0.0;
  app::Progress progress;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--out") {
      if (i + 1 >= argc) bad("--out needs a directory");
      out_dir = argv[++i];
    } else if (a == "--json") {
      if (i + 1 >= argc) bad("--json needs a file");
      json_path = argv[++i];
    } else if (a == "--width") {
      rs.width = static_cast<int>(number_arg(i, argc, argv, 64, 1920));
      rs.height = rs.width * 480 / 848;
      width_given = true;
    } else if (a == "--soak") {
      soak_s = number_arg(i, argc, argv, 1, 1e6);
    } else if (a == "--repeats") {
      a1s.repeats = static_cast<int>(number_arg(i, argc, argv, 1, 20));
    } else if (a == "--phase") {
      a1s.phase_s = number_arg(i, argc, argv, 2, 30);
    } else if (a == "--scan") {
      fs.scan_s = number_arg(i, argc, argv, 5, 600);
    } else if (a == "--seed") {
      rs.seed = static_cast<std::uint64_t>(number_arg(i, argc, argv, 0, 1e9));
    } else if (a == "--estimator") {
      if (i + 1 >= argc || !parse_normal_method(argv[i + 1], method)) bad("--estimator must be 'tip' or 'paper'");
      ++i;
    } else if (a == "--robot") {
      if (i + 1 >= argc || !parse_robot_kind(argv[i + 1], rs.robot)) bad("--robot must be 'panda' or 'fr3'");
      ++i;
    } else if (a == "--path") {
      const std::string p = i + 1 < argc ? argv[i + 1] : "";
      if (p == "cartesian") rs.shaper.path = CommandPath::kCartesianVelocity;
      else if (p == "joint") rs.shaper.path = CommandPath::kJointVelocity;
      else bad("--path must be 'cartesian' or 'joint'");
      ++i;
    } else if (a == "--no-figures") {
      figures = false;
    } else if (a == "--quiet") {
      progress.quiet = true;
    } else {
      bad("unknown option '" + a + "'");
    }
  }
  if (soak_s > 0.0) return run_soak_cli(soak_s, rs, width_given, json_path, progress);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) bad("cannot create '" + out_dir + "': " + ec.message());
  const app::PipelineSetup setup = [method](Pipeline<>& p) { p.perception.estimator.settings.method = method; };
  std::printf("asee %s reference app: simulated A-SEE 2.0 (two D405 at %dx%d, 30 Hz frames one frame old; %s at "
              "1 kHz, %s; skin %.1f N/mm; force noise %.2f N), estimator '%s'\n",
              ASEE_VERSION_STRING, rs.width, rs.height, to_string(rs.robot), to_string(rs.shaper.path),
              rs.tissue_stiffness * 1e-3, rs.force_noise, to_string(method));

  const app::A1Result a1 = app::run_a1(rs, a1s, setup, progress, out_dir + "/a1_normal_error.csv");
  const app::A2Result a2 = app::run_a2(rs, setup, progress, out_dir + "/a2_targets.csv");
  const app::A3Result a3 = app::run_a3(rs, setup, progress);
  const app::ForearmComparison est = app::run_forearm_estimators(rs, setup, progress, out_dir + "/estimators_forearm.csv");
  const app::ForceResult force = app::run_force(rs, fs, setup, progress, out_dir + "/force_profile.csv");

  // ---- the table --------------------------------------------------------------------------
  auto ms = [](const MeanStd& m, int d) { return m.status == Status::kOk ? format_mean_std(m, d) : std::string("n/a"); };
  std::vector<app::Row> rows;
  rows.push_back({"A1 residual error [deg]", "2.47 ± 1.25", ms(a1.residual_deg, 2), "mean <= 0.5",
                  a1.ok && a1.residual_deg.mean <= 0.5});
  rows.push_back({"A1 response time [s]", "3.34 ± 0.56", ms(a1.response_s, 2), "mean <= 1.0",
                  a1.ok && a1.response_s.mean <= 1.0});
  const MeanStd& a2_used = method == NormalMethod::kPaper ? a2.paper_deg : a2.tip_deg;
  rows.push_back({"A2 normal error, 12 targets [deg]", "12.19 ± 5.81", ms(a2_used, 2), "mean <= 2",
                  a2_used.status == Status::kOk && a2_used.mean <= 2.0});
  rows.push_back({"A3 Chamfer distance [mm]", "7.5", app::fmt(a3.chamfer.distance * 1e3, 3), "<= 1",
                  a3.chamfer.status == Status::kOk && a3.chamfer.distance * 1e3 <= 1.0});
  rows.push_back({"Force error, true [N]", "0.041 ± 0.215", ms(force.error_true_n, 3), "abs(mean) <= 0.05, std <= 0.15",
                  force.error_true_n.status == Status::kOk && std::fabs(force.error_true_n.mean) <= 0.05 &&
                      force.error_true_n.std <= 0.15});
  rows.push_back({"Force error, measured [N]", "0.041 ± 0.215", ms(force.error_measured_n, 3), "", true});
  rows.push_back({"Normal error during the scan [deg]", "-", ms(force.normal_error_deg, 2), "", true});
  std::printf("\n=== The paper's experiments, side by side (paper: real robot and phantoms; asee: this simulation)");
  app::print_table(rows);

  {
    std::vector<app::Row> md = rows;
    for (std::size_t i = 0; i < est.offsets_cm.size(); ++i)
      md.push_back({"Forearm " + app::fmt(est.offsets_cm[i], 2) + " cm off the ridge, paper / tip [deg]", "-",
                    app::fmt(est.paper_deg[i], 2) + " / " + app::fmt(est.tip_deg[i], 2), "", true});
    md.push_back({"Torso 12 targets, paper / tip [deg]", "-", ms(a2.paper_deg, 2) + " / " + ms(a2.tip_deg, 2), "", true});
    md.push_back({"Forearm, tip estimator, 0-1.5 cm [deg]", "-", ms(est.tip_all, 2), "mean <= 3",
                  est.tip_all.status == Status::kOk && est.tip_all.mean <= 3.0});
    app::write_markdown(md, out_dir + "/table.md",
                        "`asee_reference_app` at " + std::to_string(rs.width) + "x" + std::to_string(rs.height) +
                            ", seed " + std::to_string(rs.seed) + ", estimator '" + to_string(method) + "':");
  }
  std::printf("=== Estimators on narrow anatomy (beyond the paper): error [deg]\n");
  std::printf("%s%s%s\n", app::pad("case", 40).c_str(), app::pad("paper", 16).c_str(), "tip (default)");
  for (std::size_t i = 0; i < est.offsets_cm.size(); ++i)
    std::printf("%s%s%s\n", app::pad("forearm, " + app::fmt(est.offsets_cm[i], 2) + " cm off the ridge", 40).c_str(),
                app::pad(app::fmt(est.paper_deg[i], 2), 16).c_str(), app::fmt(est.tip_deg[i], 2).c_str());
  std::printf("%s%s%s\n", app::pad("torso, 12 targets (mean ± std)", 40).c_str(), app::pad(ms(a2.paper_deg, 2), 16).c_str(),
              ms(a2.tip_deg, 2).c_str());
  std::printf("goal: tip <= 3 deg mean on the forearm: %s (%s)\n\n", ms(est.tip_all, 2).c_str(),
              est.tip_all.status == Status::kOk && est.tip_all.mean <= 3.0 ? "met" : "NOT MET");
  std::printf("workflow: home -> landing -> scanning at %.2f s -> returning at %.2f s -> home at %.2f s%s\n",
              force.t_contact, force.t_finish, force.t_home, force.returned_home ? "" : " (NOT reached)");

  // ---- JSON ---------------------------------------------------------------------------------
  bool all_numbers = a1.ok && a2_used.status == Status::kOk && a3.chamfer.status == Status::kOk &&
                     force.error_true_n.status == Status::kOk;
  if (!json_path.empty()) {
    app::JsonWriter j;
    j.begin("a1");
    all_numbers &= j.number("residual_deg_mean", a1.residual_deg.mean);
    all_numbers &= j.number("residual_deg_std", a1.residual_deg.std);
    all_numbers &= j.number("response_s_mean", a1.response_s.mean);
    j.number("response_s_std", a1.response_s.std);
    j.end();
    j.begin("a2");
    all_numbers &= j.number("error_deg_mean", a2_used.mean);
    all_numbers &= j.number("error_deg_std", a2_used.std);
    j.end();
    j.begin("a3");
    all_numbers &= j.number("chamfer_mm", a3.chamfer.distance * 1e3);
    j.end();
    j.begin("force");
    all_numbers &= j.number("error_n_mean", force.error_true_n.mean);
    all_numbers &= j.number("error_n_std", force.error_true_n.std);
    j.number("measured_error_n_mean", force.error_measured_n.mean);
    j.number("measured_error_n_std", force.error_measured_n.std);
    j.end();
    j.begin("estimators");
    j.number("forearm_tip_deg_mean", est.tip_all.mean);
    j.number("forearm_paper_deg_at_1_5cm", est.paper_deg.back());
    j.number("torso_paper_deg_mean", a2.paper_deg.mean);
    j.number("torso_tip_deg_mean", a2.tip_deg.mean);
    j.end();
    if (!all_numbers) {
      std::fprintf(stderr, "asee_reference_app: an experiment produced no result; %s not written\n", json_path.c_str());
      return 1;
    }
    std::ofstream f(json_path);
    f << j.str() << '\n';
    if (!f) bad("cannot write '" + json_path + "'");
    std::printf("summary written to %s\n", json_path.c_str());
  }

  // ---- figures ------------------------------------------------------------------------------
  if (figures) {
    const std::string script = std::string(ASEE_PLOT_SCRIPT);
    // Debian's python3-matplotlib belongs to /usr/bin/python3 (another python3 may come first on PATH).
    const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string cmd = python + " \"" + script + "\" \"" + out_dir + "\"";
    if (std::system(cmd.c_str()) != 0)
      std::fprintf(stderr, "asee_reference_app: figures not written (python3 with matplotlib needed: %s)\n", cmd.c_str());
  }
  std::printf("CSV logs%s in %s/\n", figures ? " and figures" : "", out_dir.c_str());
  return all_numbers ? 0 : 1;
}
