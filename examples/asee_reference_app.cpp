// SPDX-License-Identifier: MIT
// asee_reference_app: the whole A-SEE 2.0 workflow on the simulated rig (two D405s, a Panda, a
// tissue contact model), reproducing the paper's experiments and printing each next to the
// paper's figure: A1 flat-plane tracking, A2 torso normal estimation, A3 surface reconstruction,
// force control during a teleoperated forearm scan, the estimator comparison on narrow anatomy
// and both estimators against the indentation depth. Writes CSV logs, PNG figures
// (python3-matplotlib) and an optional JSON summary.
#include "app/experiment_a1.hpp"
#include "app/experiment_force.hpp"
#include "app/experiment_indentation.hpp"
#include "app/experiment_static.hpp"
#include "app/goals.hpp"
#include "app/report.hpp"
#include "app/soak.hpp"
#include "tool_cli.hpp"
#include "tool_json.hpp"

#include <asee/version.hpp>


#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace {

constexpr const char* kTool = "asee_reference_app";

[[noreturn]] void bad(const std::string& what) { asee::tool::fail(kTool, what); }

/// Sets obj[key] = v when v is finite; false (nothing written) otherwise.
bool put(asee::tool::Json& obj, const char* key, double v) {
  if (!std::isfinite(v)) return false;
  obj[key] = v;
  return true;
}

/// Writes `j` and a newline to `path`; a failure to write is bad().
void write_json(const asee::tool::Json& j, const std::string& path) {
  std::ofstream f(path);
  f << j.dump() << '\n';
  if (!f) bad("cannot write '" + path + "'");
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
    asee::tool::Json soak;
    soak["commands"] = c.commands;
    soak["faults"] = r.faults;
    soak["limit_violations"] = c.limit_violations();
    soak["nan_outputs"] = c.nan_outputs;
    put(soak, "max_force_n", c.max_true_force);
    soak["force_cap_violations"] = c.force_cap_violations;
    soak["orientation_violations"] = c.orientation_violations;
    soak["frames"] = c.frames;
    put(soak, "sim_s", r.sim_s);
    put(soak, "wall_s", r.wall_s);
    write_json({{"soak", soak}}, json_path);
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
  bool figures = true, width_given = false;  // --width sets width_given
  double soak_s = 0.0;
  app::Progress progress;
  namespace cli = asee::tool;
  CLI::App cl{"asee_reference_app: the A-SEE 2.0 workflow on the simulated rig, next to the paper's experiments",
              kTool};
  cli::configure(cl);
  cl.add_option("--out", out_dir, "where CSV logs and PNG figures go")->type_name("DIR")->capture_default_str();
  cl.add_option("--json", json_path, "also write the summary as JSON to FILE")->type_name("FILE");
  cl.add_option_function<int>(
        "--width",
        [&](int w) {
          rs.width = w;
          rs.height = w * 480 / 848;
          width_given = true;
        },
        "depth image width [px]; height follows 848x480")
      ->check(cli::number_in(64, 1920, true))
      ->default_str(std::to_string(rs.width))
      ->type_name("PX");
  cl.add_option("--repeats", a1s.repeats, "A1: repetitions of the 4 tilt phases (4 = 16 planes)")
      ->check(cli::number_in(1, 20, true))
      ->capture_default_str();
  cl.add_option("--phase", a1s.phase_s, "A1: duration of one phase [s]")->check(cli::number_in(2, 30))->capture_default_str();
  cl.add_option("--scan", fs.scan_s, "force experiment: duration of the teleoperated scan [s]")
      ->check(cli::number_in(5, 600))
      ->capture_default_str();
  cl.add_option_function<std::string>(
        "--estimator", [&](const std::string& s) { parse_normal_method(s.c_str(), method); },
        "normal estimator in the closed loop: tip or paper")
      ->check(cli::one_of(&parse_normal_method, "'tip' or 'paper'"))
      ->default_str(to_string(method))
      ->type_name("tip|paper");
  cl.add_option("--seed", rs.seed, "noise seed")->check(cli::number_in(0, 1e9, true))->capture_default_str();
  // The experiments' poses are the Franka's (its ready pose and joint layout).
  cl.add_option_function<std::string>(
        "--robot", [&](const std::string& s) { cli::parse_franka_model(s.c_str(), rs.robot); },
        "the simulated arm and its limits: panda or fr3")
      ->check(cli::one_of(&cli::parse_franka_model, "'panda' or 'fr3'"))
      ->default_str(rs.robot.name)
      ->type_name("panda|fr3");
  cl.add_option_function<std::string>(
        "--path", [&](const std::string& s) { parse_command_path(s.c_str(), rs.path); },
        "the robot interface the 1 kHz stream feeds: cartesian or joint")
      ->check(cli::one_of(&parse_command_path, "'cartesian' or 'joint'"))
      ->default_str(rs.path == CommandPath::kJointVelocity ? "joint" : "cartesian")
      ->type_name("cartesian|joint");
  cl.add_option("--soak", soak_s, "instead of the experiments: a fault soak of S simulated seconds (see below)")
      ->check(cli::number_in(1, 1e6))
      ->type_name("S");
  cl.footer(
      "--soak S: a teleoperated forearm scan for S simulated seconds with seeded random faults, every\n"
      "  1 ms command checked; 64x36 images and a light perception profile unless --width is given;\n"
      "  writes {\"soak\": {...}} to --json; exit 0 only if no violation and force <= cap.");
  bool no_figures = false, ideal = false;
  cl.add_flag("--ideal", ideal,
              "the ideal world: white k_z = 0.002 depth noise, rigid skin, exact calibration (default: the D405's "
              "stereo noise, skin that dimples, calibration error)");
  cl.add_flag("--no-figures", no_figures, "do not run the plotting script");
  cl.add_flag("--quiet", progress.quiet, "no progress lines");
  cli::parse(cl, argc, argv);
  figures = !no_figures;
  if (ideal) rs.make_ideal();
  if (soak_s > 0.0) return run_soak_cli(soak_s, rs, width_given, json_path, progress);
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) bad("cannot create '" + out_dir + "': " + ec.message());
  const app::PipelineSetup setup = [method](Pipeline<>& p) { p.perception.estimator.settings.method = method; };
  const double depth_noise_k = rs.noise.k(sim::d405_intrinsics(rs.width, rs.height).fx);  // sigma_z / z^2 [1/m]
  std::printf("asee %s reference app: simulated A-SEE 2.0 (two D405 at %dx%d, 30 Hz frames one frame old; %s at "
              "1 kHz, %s; skin %.1f N/mm; force noise %.2f N), estimator '%s'\n",
              ASEE_VERSION_STRING, rs.width, rs.height, rs.robot.name, to_string(rs.path),
              rs.tissue_stiffness * 1e-3, rs.force_noise, to_string(method));
  std::printf("sim: %s; depth noise %.4f z^2 [1/m]%s; skin %s; calibration error %s\n", ideal ? "--ideal" : "D405-faithful",
              depth_noise_k, rs.noise.stereo ? " (Intel stereo RMS, correlated)" : " (white)",
              rs.skin_deforms ? ("dimples over " + app::fmt(rs.indentation_radius * 1e3, 0) + " mm").c_str() : "rigid",
              rs.calibration.enabled ? (app::fmt(rs.calibration.translation * 1e3, 2) + " mm, " +
                                        app::fmt(rs.calibration.rotation_deg, 2) + " deg")
                                           .c_str()
                                     : "none");
  // The part of A1's residual no estimator can see (sim/calibration_error.hpp).
  const sim::CalibratedRig calibrated = sim::calibrated_rig(rs.cam1_T_cam2, rs.cam1_T_probe, rs.flange_T_probe, rs.calibration);
  const double probe_axis_error_deg = sim::z_axis_angle_deg(rs.cam1_T_probe, calibrated.cam1_T_probe);
  if (rs.calibration.enabled)
    std::printf("sim: the believed probe axis is %.2f deg off the true one (cam1_T_probe's error): a floor under A1's "
                "residual that nothing the cameras see reveals\n",
                probe_axis_error_deg);

  const app::A1Result a1 = app::run_a1(rs, a1s, setup, progress, out_dir + "/a1_normal_error.csv");
  const app::A2Result a2 = app::run_a2(rs, setup, progress, out_dir + "/a2_targets.csv");
  const app::A3Result a3 = app::run_a3(rs, setup, progress);
  const app::ForearmComparison est = app::run_forearm_estimators(rs, setup, progress, out_dir + "/estimators_forearm.csv");
  const app::IndentationResult ind = app::run_indentation(rs, setup, progress, out_dir + "/normal_vs_indentation.csv");
  const app::ForceResult force = app::run_force(rs, fs, setup, progress, out_dir + "/force_profile.csv");

  // ---- the table --------------------------------------------------------------------------
  auto ms = [](const MeanStd& m, int d) { return m.status == Status::kOk ? format_mean_std(m, d) : std::string("n/a"); };
  const app::GoalLimits& g = app::kGoals;
  app::Verdicts v;
  const auto mean_of = [](const MeanStd& m) { return m.status == Status::kOk ? m.mean : NAN; };
  const auto lim = [](const char* what, double limit, int digits) { return std::string(what) + app::fmt(limit, digits); };
  std::vector<app::Row> rows;
  rows.push_back({"A1 residual error [deg]", "2.47 ± 1.25", ms(a1.residual_deg, 2), lim("mean <= ", g.a1_residual_deg, 1),
                  v.at_most("a1_residual_deg", a1.ok ? a1.residual_deg.mean : NAN, g.a1_residual_deg)});
  rows.push_back({"A1 response time [s]", "3.34 ± 0.56", ms(a1.response_s, 2), lim("mean <= ", g.a1_response_s, 1),
                  v.at_most("a1_response_s", a1.ok ? a1.response_s.mean : NAN, g.a1_response_s)});
  const MeanStd& a2_used = method == NormalMethod::kPaper ? a2.paper_deg : a2.tip_deg;
  rows.push_back({"A2 normal error, 12 targets [deg]", "12.19 ± 5.81", ms(a2_used, 2), lim("mean <= ", g.a2_error_deg, 0),
                  v.at_most("a2_error_deg", mean_of(a2_used), g.a2_error_deg)});
  rows.push_back({"A3 Chamfer distance [mm]", "7.5", app::fmt(a3.chamfer.distance * 1e3, 3), lim("<= ", g.a3_chamfer_mm, 0),
                  v.at_most("a3_chamfer_mm", a3.chamfer.status == Status::kOk ? a3.chamfer.distance * 1e3 : NAN,
                            g.a3_chamfer_mm)});
  {
    const bool m1 = v.at_most("force_error_mean_abs_n", std::fabs(mean_of(force.error_true_n)), g.force_mean_n);
    const bool m2 = v.at_most("force_error_std_n", force.error_true_n.status == Status::kOk ? force.error_true_n.std : NAN,
                              g.force_std_n);
    rows.push_back({"Force error, true [N]", "0.041 ± 0.215", ms(force.error_true_n, 3),
                    lim("abs(mean) <= ", g.force_mean_n, 2) + lim(", std <= ", g.force_std_n, 2), m1 && m2});
  }
  rows.push_back({"Force error, measured [N]", "0.041 ± 0.215", ms(force.error_measured_n, 3), "", true});
  rows.push_back({"Normal error during the scan [deg]", "-", ms(force.normal_error_deg, 2), "", true});
  for (const char* anatomy : {"forearm", "torso"}) {
    const bool forearm = std::string(anatomy) == "forearm";
    const app::DepthRange d = app::tip_error_over(ind, anatomy, 2.0, 5.0);
    const double lm = forearm ? g.forearm_indented_mean_deg : g.torso_indented_mean_deg;
    const double lx = forearm ? g.forearm_indented_max_deg : g.torso_indented_max_deg;
    const bool m1 = v.at_most(std::string(anatomy) + "_indented_mean_deg", d.mean_deg, lm);
    const bool m2 = v.at_most(std::string(anatomy) + "_indented_max_deg", d.max_deg, lx);
    rows.push_back({std::string(forearm ? "Forearm 0-1.5 cm" : "Torso 12 targets") +
                        ", skin dimpled 2-5 mm, tip, mean / max [deg]",
                    "-", app::fmt(d.mean_deg, 2) + " / " + app::fmt(d.max_deg, 2),
                    lim("mean <= ", lm, 1) + lim(", max <= ", lx, 1), m1 && m2});
  }
  std::printf("\n=== The paper's experiments, side by side (paper: real robot and phantoms; asee: this simulation)");
  app::print_table(rows);

  {
    std::vector<app::Row> md = rows;
    for (std::size_t i = 0; i < est.offsets_cm.size(); ++i)
      md.push_back({"Forearm " + app::fmt(est.offsets_cm[i], 2) + " cm off the ridge, paper / tip [deg]", "-",
                    app::fmt(est.paper_deg[i], 2) + " / " + app::fmt(est.tip_deg[i], 2), "", true});
    md.push_back({"Torso 12 targets, paper / tip [deg]", "-", ms(a2.paper_deg, 2) + " / " + ms(a2.tip_deg, 2), "", true});
    md.push_back({"Forearm, tip estimator, 0-1.5 cm [deg]", "-", ms(est.tip_all, 2), lim("mean <= ", g.forearm_tip_deg, 0),
                  v.at_most("forearm_tip_deg", mean_of(est.tip_all), g.forearm_tip_deg)});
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
  std::printf("goal: tip <= %s deg mean on the forearm: %s (%s)\n\n", app::fmt(g.forearm_tip_deg, 0).c_str(),
              ms(est.tip_all, 2).c_str(), mean_of(est.tip_all) <= g.forearm_tip_deg ? "met" : "NOT MET");
  std::printf("=== Normal error against the indentation depth (beyond the paper): mean / max [deg]\n");
  std::printf("%s%s%s%s%s\n", app::pad("depth", 10).c_str(), app::pad("forearm tip", 16).c_str(),
              app::pad("forearm paper", 16).c_str(), app::pad("torso tip", 16).c_str(), "torso paper");
  for (double mm : {0.0, 2.0, 3.5, 6.0}) {
    std::string line = app::pad(app::fmt(mm, 1) + " mm", 10);
    for (const char* a : {"forearm", "torso"})
      for (const char* e : {"tip", "paper"}) {
        const app::IndentationPoint* p = ind.at(a, e, mm);
        line += app::pad(p ? app::fmt(p->mean_deg, 2) + " / " + app::fmt(p->max_deg, 2) : "n/a", 16);
      }
    std::printf("%s\n", line.substr(0, line.find_last_not_of(' ') + 1).c_str());
  }
  std::printf("\n");
  std::printf("workflow: home -> landing -> scanning at %.2f s -> returning at %.2f s -> home at %.2f s%s\n",
              force.t_contact, force.t_finish, force.t_home, force.returned_home ? "" : " (NOT reached)");

  // ---- JSON ---------------------------------------------------------------------------------
  bool all_numbers = a1.ok && a2_used.status == Status::kOk && a3.chamfer.status == Status::kOk &&
                     force.error_true_n.status == Status::kOk;
  if (!json_path.empty()) {
    // Every value a number: a metric the goals need that could not be measured fails the run.
    asee::tool::Json j, o;
    all_numbers &= put(o, "residual_deg_mean", a1.residual_deg.mean);
    all_numbers &= put(o, "residual_deg_std", a1.residual_deg.std);
    all_numbers &= put(o, "response_s_mean", a1.response_s.mean);
    put(o, "response_s_std", a1.response_s.std);
    j["a1"] = std::move(o);
    o = {};
    all_numbers &= put(o, "error_deg_mean", a2_used.mean);
    all_numbers &= put(o, "error_deg_std", a2_used.std);
    j["a2"] = std::move(o);
    o = {};
    all_numbers &= put(o, "chamfer_mm", a3.chamfer.distance * 1e3);
    j["a3"] = std::move(o);
    o = {};
    all_numbers &= put(o, "error_n_mean", force.error_true_n.mean);
    all_numbers &= put(o, "error_n_std", force.error_true_n.std);
    put(o, "measured_error_n_mean", force.error_measured_n.mean);
    put(o, "measured_error_n_std", force.error_measured_n.std);
    j["force"] = std::move(o);
    o = {};
    put(o, "forearm_tip_deg_mean", est.tip_all.mean);
    put(o, "forearm_paper_deg_at_1_5cm", est.paper_deg.back());
    put(o, "torso_paper_deg_mean", a2.paper_deg.mean);
    put(o, "torso_tip_deg_mean", a2.tip_deg.mean);
    j["estimators"] = std::move(o);
    o = {};
    for (const char* a : {"forearm", "torso"})
      for (const char* e : {"tip", "paper"})
        if (const app::IndentationPoint* p = ind.at(a, e, 3.5); p && p->n > 0)
          put(o, (std::string(a) + "_" + e + "_deg_at_3_5mm").c_str(), p->mean_deg);
    j["indentation"] = std::move(o);
    o = {};
    put(o, "depth_noise_k", depth_noise_k);  // sigma_z / z^2 at the stream's f_x [1/m]
    put(o, "indentation_radius_m", rs.skin_deforms ? rs.indentation_radius : 0.0);
    put(o, "calibration_error_m", rs.calibration.enabled ? rs.calibration.translation : 0.0);
    put(o, "calibration_error_deg", rs.calibration.enabled ? rs.calibration.rotation_deg : 0.0);
    put(o, "probe_axis_error_deg", probe_axis_error_deg);  // believed vs true probe axis
    o["ideal"] = ideal;
    j["sim"] = std::move(o);
    o = {};
    for (const app::Verdict& vd : v.all()) {
      asee::tool::Json e;
      put(e, "value", vd.value);
      put(e, "limit", vd.limit);
      e["met"] = vd.met;
      o[vd.key] = std::move(e);
    }
    j["goals"] = std::move(o);
    j["goals_met"] = v.all_met();
    if (!all_numbers) {
      std::fprintf(stderr, "asee_reference_app: an experiment produced no result; %s not written\n", json_path.c_str());
      return 1;
    }
    write_json(j, json_path);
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
