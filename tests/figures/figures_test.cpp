// Figures and report: data-level checks of every plotted series against the
// CSV, valid non-blank image files, and the report's numbers against
// summary.json and an independent recomputation from trajectory.csv.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "figures/figure_data.hpp"
#include "figures/figures_job.hpp"
#include "figures/plot_layout.hpp"
#include "figures/report.hpp"
#include "image/png_io.hpp"
#include "run/run_data.hpp"
#include "sim/closed_loop.hpp"
#include "sim/run_output.hpp"
#include "sim/scene_file.hpp"
#include "../test_files.hpp"

namespace uavform::figures {
namespace {

using ::uavform::test::Slurp;
using ::uavform::test::TempDir;

// A copy of run with summary.json's text replaced (read as the reader reads it).
run::RunData WithSummary(const run::RunData& run, const std::string& summary_text) {
  run::RunData r = run;
  std::vector<run::UavRole> roles;
  for (const run::UavTrack& t : run.uavs) roles.push_back({t.id, t.leader, t.slot});
  r.summary = run::ParseSummary(summary_text, "summary.json", roles);
  return r;
}

namespace fs = std::filesystem;

// Plain CSV reading, independent of render/run_data.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& n) const {
    for (size_t i = 0; i < header.size(); ++i) if (header[i] == n) return static_cast<int>(i);
    return -1;
  }
};
Csv ReadCsv(const fs::path& p) {
  Csv c;
  std::ifstream in(p);
  std::string line;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string f;
    while (std::getline(ss, f, ',')) out.push_back(f);
    return out;
  };
  std::getline(in, line);
  c.header = split(line);
  while (std::getline(in, line)) c.rows.push_back(split(line));
  return c;
}

class PaperFigures : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = std::make_unique<TempDir>("figures_paper");
    dir_ = new fs::path(*tmp_ / "run");
    Scenario s = LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_hexagon.toml");
    s.t_end_s = 42.0;
    SimulateToFolder(*dir_, s);
    run_ = new run::RunData(run::LoadRunFolder(*dir_));
    figs_ = new std::vector<Figure>(BuildFigures(*run_));
  }
  static void TearDownTestSuite() {
    delete figs_;
    delete run_;
    delete dir_;
    tmp_.reset();
  }
  static const Figure& Fig(const std::string& name) {
    for (const auto& f : *figs_) if (f.name == name) return f;
    throw std::runtime_error("no figure " + name);
  }
  static std::unique_ptr<TempDir> tmp_;  // holds the run folder dir_
  static fs::path* dir_;
  static run::RunData* run_;
  static std::vector<Figure>* figs_;
};
std::unique_ptr<TempDir> PaperFigures::tmp_;
fs::path* PaperFigures::dir_ = nullptr;
run::RunData* PaperFigures::run_ = nullptr;
std::vector<Figure>* PaperFigures::figs_ = nullptr;

TEST_F(PaperFigures, EveryPromisedFigureIsBuiltWithItsPanelsAndSeries) {
  // name, panels, series in the first panel (0: not fixed): the paper's
  // seven UAVs are one leader and six followers; w has its three axes in one
  // panel (Fig. 3), positions and the leader's inputs a panel per axis or
  // input (Figs. 6-8).
  const struct {
    const char* name;
    size_t panels, series;
  } kFigures[] = {{"fig03_w", 1, 3},           {"fig06_leader_position", 3, 1}, {"fig07_followers_position", 3, 6},
                  {"fig08_leader_inputs", 3, 1}, {"fig09_followers_thrust", 1, 6}, {"fig10_followers_alpha", 1, 6},
                  {"fig11_followers_bank", 1, 6}, {"separation", 1, 1},           {"top_view", 1, 0}};
  const size_t samples = run_->uavs.front().samples.size();
  for (const auto& want : kFigures) {
    const Figure* f = nullptr;
    ASSERT_NO_THROW(f = &Fig(want.name)) << want.name;
    EXPECT_FALSE(f->title.empty()) << want.name;
    ASSERT_EQ(f->panels.size(), want.panels) << want.name;
    if (want.series > 0) {
      EXPECT_EQ(f->panels.front().series.size(), want.series) << want.name;
    }
    for (const Panel& p : f->panels) {
      EXPECT_FALSE(p.y_label.empty()) << want.name;
      for (const Series& s : p.series) {
        EXPECT_EQ(s.x.size(), s.y.size()) << want.name << " " << s.label;
        EXPECT_GT(s.x.size(), 0u) << want.name << " " << s.label;
      }
    }
  }
  // Trajectory figures have one point per sample; w has one per w.csv row.
  EXPECT_EQ(Fig("fig06_leader_position").panels[0].series[0].x.size(), samples);
  EXPECT_EQ(Fig("fig03_w").panels[0].series[0].x.size(), run_->w_t_s.size());
  EXPECT_GE(Fig("top_view").panels[0].series.size(), run_->uavs.size());  // a track per UAV, and the slots
  for (const char* n : {"pi_iterations", "velocity_tracking"}) EXPECT_NO_THROW(Fig(n)) << n;
}

TEST_F(PaperFigures, WSeriesAreTheColumnsOfWCsv) {
  const Csv w = ReadCsv(*dir_ / "w.csv");
  const Figure& f = Fig("fig03_w");
  ASSERT_EQ(f.panels[0].series.size(), 3u);
  const char* cols[3] = {"wx_m2", "wy_m2", "wz_m2"};
  for (int a = 0; a < 3; ++a) {
    const Series& s = f.panels[0].series[a];
    ASSERT_EQ(s.y.size(), w.rows.size());
    for (size_t k = 0; k < w.rows.size(); k += 37) {
      EXPECT_DOUBLE_EQ(s.y[k], std::stod(w.rows[k][w.Col(cols[a])]));
      EXPECT_DOUBLE_EQ(s.x[k], std::stod(w.rows[k][w.Col("t_s")]));
    }
  }
  EXPECT_TRUE(f.panels[0].log_y);
  EXPECT_DOUBLE_EQ(f.panels[0].refs[0].value, 1.0);  // varsigma_2
}

TEST_F(PaperFigures, InputSeriesAreTrajectoryColumnsInDegreesAndNewtons) {
  const Csv t = ReadCsv(*dir_ / "trajectory.csv");
  std::map<std::string, std::vector<const std::vector<std::string>*>> by_uav;
  for (const auto& r : t.rows) by_uav[r[t.Col("uav")]].push_back(&r);
  const Figure& bank = Fig("fig11_followers_bank");
  const Figure& thrust = Fig("fig09_followers_thrust");
  for (size_t i = 0; i < bank.panels[0].series.size(); ++i) {
    const Series& s = bank.panels[0].series[i];
    const std::string id = s.label.substr(0, s.label.find(' '));
    const auto& rows = by_uav.at(id);
    ASSERT_EQ(rows.size(), s.y.size());
    for (size_t k = 0; k < rows.size(); k += 53) {
      EXPECT_NEAR(s.y[k], std::stod((*rows[k])[t.Col("sigma_rad")]) * 180.0 / M_PI, 1e-9);
      EXPECT_DOUBLE_EQ(thrust.panels[0].series[i].y[k], std::stod((*rows[k])[t.Col("thrust_N")]));
    }
  }
  // The leader's alpha (Fig. 8, second panel) and the limits from summary.json.
  const Series& la = Fig("fig08_leader_inputs").panels[1].series[0];
  const auto& lrows = by_uav.at("s4");
  EXPECT_NEAR(la.y[100], std::stod((*lrows[100])[t.Col("alpha_rad")]) * 180.0 / M_PI, 1e-9);
  bool has_limit = false;
  for (const auto& r : Fig("fig08_leader_inputs").panels[1].refs) has_limit |= (r.label == "limit" && std::abs(r.value - 15.0) < 1e-9);
  EXPECT_TRUE(has_limit);
}

TEST_F(PaperFigures, RelativeCoordinatesSubtractTheMovingOrigin) {
  // Fig. 6: x_rel = x - (500 + 30.45 t), from the raw CSV.
  const Csv t = ReadCsv(*dir_ / "trajectory.csv");
  const Series& x = Fig("fig06_leader_position").panels[0].series[0];
  size_t k = 0;
  for (const auto& r : t.rows) {
    if (r[t.Col("uav")] != "s4") continue;
    if (k % 101 == 0) {
      const double ts = std::stod(r[t.Col("t_s")]);
      EXPECT_NEAR(x.y[k], std::stod(r[t.Col("x_m")]) - (500.0 + 30.45 * ts), 1e-9);
    }
    ++k;
  }
}

// The top view marks where each UAV ended (a dot) and, for each follower,
// its slot about the leader's last position (a square), recomputed from the
// raw CSV's last rows and summary.json's slots and relative frame
// (x_rel = x - (500 + 30.45 t), y_rel = y).
TEST_F(PaperFigures, TopViewMarksEachEndAndItsSlotAtTheEnd) {
  const Csv t = ReadCsv(*dir_ / "trajectory.csv");
  std::map<std::string, std::pair<double, double>> end;  // the last row of each UAV, relative
  std::map<std::string, int> slot;
  std::string leader;
  for (const auto& r : t.rows) {
    const double ts = std::stod(r[t.Col("t_s")]);
    end[r[t.Col("uav")]] = {std::stod(r[t.Col("x_m")]) - (500.0 + 30.45 * ts), std::stod(r[t.Col("y_m")])};
    slot[r[t.Col("uav")]] = std::stoi(r[t.Col("slot")]);
    if (r[t.Col("role")] == "leader") leader = r[t.Col("uav")];
  }
  const std::ifstream summary(*dir_ / "summary.json");
  std::stringstream text;
  text << summary.rdbuf();
  const nlohmann::json slots = nlohmann::json::parse(text.str())["slots_m"];
  auto marked = [&](const char* symbol, double x, double y) {
    for (const Series& s : Fig("top_view").panels[0].series) {
      if (s.markers_only && s.symbol == symbol && s.x.size() == 1 && std::abs(s.x[0] - x) < 1e-6 &&
          std::abs(s.y[0] - y) < 1e-6) {
        return true;
      }
    }
    return false;
  };
  ASSERT_EQ(end.size(), 7u);
  for (const auto& [id, at] : end) {
    EXPECT_TRUE(marked("\u25CF", at.first, at.second)) << id << "'s end";
    if (id == leader) continue;
    const auto& d = slots.at(slot[id] - 1);
    EXPECT_TRUE(marked("\u25A1", end[leader].first + d[0].get<double>(), end[leader].second + d[1].get<double>()))
        << id << "'s slot " << slot[id] << " at the end";
  }
}

TEST_F(PaperFigures, SeparationMatchesABruteForceRecomputation) {
  const Csv t = ReadCsv(*dir_ / "trajectory.csv");
  std::map<std::string, std::vector<std::array<double, 3>>> pos;
  for (const auto& r : t.rows) {
    pos[r[t.Col("uav")]].push_back({std::stod(r[t.Col("x_m")]), std::stod(r[t.Col("y_m")]), std::stod(r[t.Col("z_m")])});
  }
  const Series& s = Fig("separation").panels[0].series[0];
  double overall = 1e300;
  for (size_t k = 0; k < s.y.size(); ++k) {
    double best = 1e300;
    for (auto a = pos.begin(); a != pos.end(); ++a) {
      for (auto b = std::next(a); b != pos.end(); ++b) {
        const auto& p = a->second[k];
        const auto& q = b->second[k];
        best = std::min(best, std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2])));
      }
    }
    ASSERT_NEAR(s.y[k], best, 1e-9);
    overall = std::min(overall, best);
  }
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(*dir_ / "summary.json"));
  EXPECT_NEAR(overall, j["min_separation_m"].get<double>(), 1e-6);
}

TEST_F(PaperFigures, ReportNumbersMatchSummaryAndARecomputation) {
  const std::vector<ReportRow> rows = CompareWithPaper(*run_);
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(*dir_ / "summary.json"));
  std::map<std::string, ReportRow> by;
  for (const auto& r : rows) by[r.quantity] = r;
  EXPECT_EQ(by.at("leader").run, "s4");
  char buf[128];
  // w(0) recomputed from the first samples and the slots (eq. (13)), not from summary.json.
  const Csv t = ReadCsv(*dir_ / "trajectory.csv");
  std::map<std::string, std::array<double, 3>> p0;
  std::map<std::string, int> slot;
  for (size_t k = 0; k < 7; ++k) {
    const auto& r = t.rows[k];
    p0[r[t.Col("uav")]] = {std::stod(r[t.Col("x_m")]), std::stod(r[t.Col("y_m")]), std::stod(r[t.Col("z_m")])};
    slot[r[t.Col("uav")]] = std::stoi(r[t.Col("slot")]);
  }
  double w0[3] = {0, 0, 0};
  for (const auto& [id, s] : slot) {
    if (s == 0) continue;
    for (int a = 0; a < 3; ++a) {
      const double e = p0["s4"][a] - p0[id][a] + j["slots_m"][s - 1][a].get<double>();
      w0[a] += 0.5 * e * e;
    }
  }
  std::snprintf(buf, sizeof buf, "[%.2f, %.2f, %.2f]", w0[0], w0[1], w0[2]);
  EXPECT_EQ(by.at("w(0) (m²)").run, buf);
  std::snprintf(buf, sizeof buf, "%.2f", j["t_converged_s"].get<double>());
  EXPECT_EQ(by.at("time to max w ≤ 1 m² (s)").run, buf);
  std::snprintf(buf, sizeof buf, "%.2f at t = %.2f s", j["min_separation_m"].get<double>(), j["min_separation_t_s"].get<double>());
  EXPECT_EQ(by.at("minimum separation (m)").run, buf);
  EXPECT_EQ(by.at("assignment").run, by.at("assignment").paper);  // pinned
}

// Every summary.json key is optional for the reader (an input of
// tests/fuzz/regressions/run_folder/ drops some): the report says which
// rows it cannot fill instead of reading an absent key.
TEST_F(PaperFigures, ReportOfASummaryWithoutSomeKeysSaysSo) {
  const std::map<std::string, std::string> row_of_key = {
      {"leader", "leader"},
      {"assignment", "assignment"},
      {"assignment_cost_m", "assignment cost (m)"},
      {"optimal_assignment_cost_m", "assignment cost (m)"},
      {"w0_m2", "w(0) (m²)"},
      {"min_separation_m", "minimum separation (m)"},
      {"min_separation_t_s", "minimum separation (m)"},
      {"trim", "trim α (deg), T (N)"},
  };
  const fs::path out = *dir_ / "report_without_keys";
  for (const auto& [key, row] : row_of_key) {
    nlohmann::json j = nlohmann::json::parse(run::SummaryJson(*run_->summary));
    ASSERT_TRUE(j.contains(key)) << key;
    j.erase(key);
    const run::RunData r = WithSummary(*run_, j.dump(2));
    std::vector<ReportRow> rows;
    ASSERT_NO_THROW(rows = CompareWithPaper(r)) << key;
    bool found = false;
    for (const ReportRow& x : rows) {
      if (x.quantity != row) continue;
      found = true;
      if (key == "optimal_assignment_cost_m") {
        EXPECT_EQ(x.run.find("optimum"), std::string::npos) << key << ": " << x.run;  // the cost alone
      } else if (key == "min_separation_t_s") {
        EXPECT_EQ(x.run.find(" at "), std::string::npos) << key << ": " << x.run;  // the distance alone
      } else {
        EXPECT_NE(x.run.find("not recorded"), std::string::npos) << key << ": " << x.run;
      }
    }
    EXPECT_TRUE(found) << row;
    fs::remove_all(out);
    fs::create_directories(out);
    ASSERT_NO_THROW(WriteReport(r, out, {}, {})) << key;
    // The report has the row, and says what it lacks where a value is missing.
    const std::string md = Slurp(out / "report.md");
    EXPECT_NE(md.find(row), std::string::npos) << key;
    if (key != "optimal_assignment_cost_m" && key != "min_separation_t_s") {
      EXPECT_NE(md.find("not recorded"), std::string::npos) << key;
    }
  }
  // The settings the report compares with the paper's, absent one at a time.
  for (const char* key : {"q_leader", "weight_scale", "tolerance", "limiter", "dv_max_mps", "kp", "actuator_tau_s"}) {
    nlohmann::json j = nlohmann::json::parse(run::SummaryJson(*run_->summary));
    ASSERT_TRUE(j["settings"].contains(key)) << key;
    j["settings"].erase(key);
    const run::RunData r = WithSummary(*run_, j.dump(2));
    fs::remove_all(out);
    fs::create_directories(out);
    ASSERT_NO_THROW(WriteReport(r, out, {}, {})) << "settings." << key;
    // Against the complete summary the one difference is that key, unset here.
    const std::vector<SettingDifference> d = DifferingSettings(r, *run_);
    ASSERT_EQ(d.size(), 1u) << "settings." << key;
    EXPECT_NE(d[0].key.find(key), std::string::npos) << d[0].key;
    EXPECT_EQ(d[0].a, "(not set)") << key;
    EXPECT_NE(d[0].b, "(not set)") << key;
  }
  fs::remove_all(out);  // a subfolder of the suite's run folder
}

TEST_F(PaperFigures, FilesAreValidNonBlankImagesOfTheRequestedSize) {
  FiguresJob job;
  job.run_dir = *dir_;
  job.out_dir = *dir_;
  job.formats = {Format::kPng, Format::kSvg, Format::kPdf};
  job.plot.png_width = 900;
  job.plot.png_height = 600;
  const FiguresReport rep = RunFiguresJob(job);
  int png = 0, svg = 0, pdf = 0;
  for (const auto& f : rep.files) {
    if (f.extension() == ".png") {
      const image::RgbImage img = image::ReadPng(f);
      EXPECT_EQ(img.width, 900) << f;
      EXPECT_EQ(img.height, 600) << f;
      size_t dark = 0;
      for (size_t i = 0; i < img.rgb.size(); i += 3) dark += img.rgb[i] < 128;
      EXPECT_GT(dark, 2000u) << f << " looks blank";
      // Nothing runs off the page: the outermost 1 % on every side (the y
      // label, the legend, the title and the x label come closest) is
      // background.
      size_t edge_dark = 0;
      const int mx = img.width / 100, my = img.height / 100;
      for (int y = 0; y < img.height; ++y) {
        for (int x = 0; x < img.width; ++x) {
          const bool edge = x < mx || x >= img.width - mx || y < my || y >= img.height - my;
          if (edge) edge_dark += img.rgb[(static_cast<size_t>(y) * img.width + x) * 3] < 128;
        }
      }
      EXPECT_EQ(edge_dark, 0u) << f << " has ink at its edge";
      ++png;
    } else if (f.extension() == ".svg") {
      std::ifstream in(f);
      std::stringstream ss;
      ss << in.rdbuf();
      EXPECT_NE(ss.str().find("<svg"), std::string::npos) << f;
      EXPECT_NE(ss.str().find("width=\"540"), std::string::npos) << f;
      EXPECT_GT(ss.str().size(), 5000u) << f;
      ++svg;
    } else if (f.extension() == ".pdf") {
      std::ifstream in(f);
      char head[5] = {0};
      in.read(head, 4);
      EXPECT_EQ(std::string(head), "%PDF") << f;
      ++pdf;
    }
  }
  EXPECT_EQ(png, 11);
  EXPECT_EQ(svg, 11);
  EXPECT_EQ(pdf, 11);
  EXPECT_TRUE(fs::exists(*dir_ / "report.md"));
  std::ifstream html(*dir_ / "report.html");
  std::stringstream hs;
  hs << html.rdbuf();
  EXPECT_NE(hs.str().find("<img src=\"figures/fig03_w.png\""), std::string::npos);
  EXPECT_EQ(hs.str().find("http"), std::string::npos) << "the report must be self-contained";
}

TEST_F(PaperFigures, CompareOverlaysTheSecondRunDashed) {
  // Run B: the literal settings for 10 s.
  const fs::path b = *dir_ / "run_b";
  Scenario s = LoadSceneFile(std::string(UAVFORM_SOURCE_DIR) + "/scenes/paper_literal.toml");
  s.t_end_s = 10.0;
  SimulateToFolder(b, s);
  const run::RunData rb = run::LoadRunFolder(b);
  const std::vector<Figure> over = OverlayFigures(*figs_, BuildFigures(rb));
  ASSERT_EQ(over.size(), figs_->size());
  const Figure& w = over[0];
  EXPECT_EQ(w.name, "fig03_w_compare");
  ASSERT_EQ(w.panels[0].series.size(), 6u);
  EXPECT_EQ(w.panels[0].series[0].label.substr(w.panels[0].series[0].label.size() - 3), "(A)");
  EXPECT_EQ(w.panels[0].series[3].style, LineStyle::kDashed);
  EXPECT_DOUBLE_EQ(w.panels[0].series[3].y.back(), rb.w_m2.back().x());
  FiguresJob job;
  job.run_dir = *dir_;
  job.out_dir = *dir_ / "cmp";
  job.formats = {Format::kPng};
  job.compare_dir = b;
  const FiguresReport rep = RunFiguresJob(job);
  EXPECT_TRUE(fs::exists(*dir_ / "cmp/figures/fig03_w_compare.png"));
  EXPECT_EQ(rep.files.size(), over.size() + 2);  // the figures, compare.md and compare.html
  EXPECT_FALSE(fs::exists(*dir_ / "cmp/report.md"));

  // The comparison report: both runs' numbers, read here from each run's own
  // summary.json, and the settings that differ (the literal scene has no
  // limiter and the printed gains).
  std::ifstream in(*dir_ / "cmp/compare.md");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string md = ss.str();
  auto summary = [](const fs::path& d) {
    std::ifstream f(d / "summary.json");
    return nlohmann::json::parse(f);
  };
  const nlohmann::json ja = summary(*dir_), jb = summary(b);
  char row[200];
  const std::string tc_a = ja["t_converged_s"].is_null() ? "never" : [&] {
    char t[32];
    std::snprintf(t, sizeof t, "%.2f", ja["t_converged_s"].get<double>());
    return std::string(t);
  }();
  ASSERT_TRUE(jb["t_converged_s"].is_null());  // 10 s of the literal settings do not converge
  std::snprintf(row, sizeof row, "| time to max w ≤ 1 m² (s) | 33.54 | %s | never |", tc_a.c_str());
  EXPECT_NE(md.find(row), std::string::npos) << md;
  EXPECT_NE(md.find("| limiter | tanh | none |"), std::string::npos) << md;
  EXPECT_NE(md.find("| kp | [3000, 1, 10] | [100, 1, 10] |"), std::string::npos) << md;
  EXPECT_EQ(md.find("| c |"), std::string::npos) << "c is the same in both scenes";
  EXPECT_NE(md.find("![figures/fig03_w_compare.png](figures/fig03_w_compare.png)"), std::string::npos);
  std::ifstream html(*dir_ / "cmp/compare.html");
  std::stringstream hs;
  hs << html.rdbuf();
  EXPECT_NE(hs.str().find("<img src=\"figures/fig03_w_compare.png\""), std::string::npos);
}

TEST(Figures, LegendListsEverySeriesOrSaysHowManyItLeavesOut) {
  auto figure = [](int n) {
    Figure f;
    f.legend = true;
    f.panels.resize(2);
    for (int k = 0; k < n; ++k) {
      Series s;
      s.label = "u" + std::to_string(k);
      f.panels[0].series.push_back(s);
      s.label = "other panel";
      f.panels[1].series.push_back(s);
    }
    f.panels[0].series.push_back(Series{});  // an unlabelled reference series
    return f;
  };
  const auto all = LegendLines(figure(kMaxLegendLines));
  ASSERT_EQ(all.size(), static_cast<size_t>(kMaxLegendLines));
  EXPECT_EQ(all.back(), "u" + std::to_string(kMaxLegendLines - 1));
  const auto capped = LegendLines(figure(63));
  ASSERT_EQ(capped.size(), static_cast<size_t>(kMaxLegendLines));
  EXPECT_EQ(capped[kMaxLegendLines - 2], "u" + std::to_string(kMaxLegendLines - 2));
  EXPECT_EQ(capped.back(), "... 63 series in all");
  Figure none = figure(3);
  none.legend = false;
  EXPECT_TRUE(LegendLines(none).empty());
}

// Differences as (key, a, b) rows, for comparing whole lists.
using DiffRows = std::vector<std::array<std::string, 3>>;
DiffRows Rows(const std::vector<SettingDifference>& d) {
  DiffRows rows;
  for (const SettingDifference& x : d) rows.push_back({x.key, x.a, x.b});
  return rows;
}

TEST(Figures, DifferingSettingsListsExactlyTheChangedKeys) {
  const run::RunData a = WithSummary({}, R"({"settings": {"c": [0.2, 0.2, 0.2], "limiter": "tanh", "kp": [1, 2, 3]}})");
  const run::RunData b = WithSummary({}, R"({"settings": {"c": [0.2, 0.2, 0.2], "limiter": "none", "weight_scale": 1}})");
  EXPECT_EQ(Rows(DifferingSettings(a, b)),
            (DiffRows{{"kp", "[1, 2, 3]", "(not set)"}, {"limiter", "tanh", "none"}, {"weight_scale", "(not set)", "1"}}));
  // A run without summary.json has no settings: every key of the other differs.
  run::RunData empty;
  const auto e = DifferingSettings(a, empty);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_EQ(e[0].b, "(not set)");
}

TEST(Figures, DifferingSettingsListsTheControllerTheAirAndTheFilter) {
  const run::RunData a = WithSummary({}, R"({"controller": {"kind": "pd_slot", "gain_per_s": 0.5},
      "atmosphere": {"wind_steady_mps": [0, 10, 0], "turbulence_model": "none", "gust_start_s": []},
      "safety": {"enabled": false}})");
  const run::RunData b = WithSummary({}, R"({"controller": {"kind": "sng", "gain_per_s": 0.2},
      "atmosphere": {"wind_steady_mps": [0, 0, 0], "turbulence_model": "none", "gust_start_s": []},
      "safety": {"enabled": true, "min_distance_m": 7}})");
  EXPECT_EQ(Rows(DifferingSettings(a, b)), (DiffRows{{"controller", "pd_slot, k = 0.5 1/s", "the game (sng)"},
                                                    {"wind", "[0, 10, 0] m/s", "calm"},
                                                    {"safety filter", "none", "on: D = 7 m"}}));
  // A run folder that records none of them (written before they could be set).
  const auto e = DifferingSettings(a, WithSummary({}, "{}"));
  ASSERT_EQ(e.size(), 5u);
  for (const auto& x : e) EXPECT_EQ(x.b, "(not set)") << x.key;
  EXPECT_EQ(e[2].key, "turbulence");
  EXPECT_EQ(e[2].a, "none");
  EXPECT_EQ(e[3].key, "gusts");
  EXPECT_EQ(e[3].a, "none");
}

TEST(Figures, Algorithm1IsCalledOnlyByTheGame) {
  EXPECT_TRUE(CallsAlgorithm1(run::RunData{}));  // no summary.json: taken to have
  EXPECT_TRUE(CallsAlgorithm1(WithSummary({}, "{}")));
  EXPECT_TRUE(CallsAlgorithm1(WithSummary({}, R"({"sng_calls": 3001, "controller": {"kind": "sng"}})")));
  EXPECT_FALSE(CallsAlgorithm1(WithSummary({}, R"({"sng_calls": 0})")));
  EXPECT_FALSE(CallsAlgorithm1(WithSummary({}, R"({"controller": {"kind": "consensus"}})")));
}

// A figure of three stacked panels whose data are constants: 0, 10 and a
// value that rounding alone moves (-495.8 + 1e-11), as a baseline's leader
// or a steady wind draws them; y labels as given.
Figure ConstantPanels(const std::string& y_label) {
  Figure f;
  f.name = y_label.empty() ? "unlabelled" : "labelled";
  f.title = "t";
  f.x_label = "t (s)";
  f.legend = false;
  for (double v : {0.0, 10.0, -495.8}) {
    Panel p;
    p.y_label = y_label;
    Series s;
    s.x = {0, 30, 60};
    s.y = {v, v, v == -495.8 ? v + 1e-11 : v};
    p.series.push_back(s);
    f.panels.push_back(p);
  }
  return f;
}

// Pixels darker than 128 in red in [x0, x1) x [y0, y1).
size_t InkIn(const image::RgbImage& img, int x0, int x1, int y0, int y1) {
  size_t n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) n += img.rgb[(static_cast<size_t>(y) * img.width + x) * 3] < 128;
  }
  return n;
}

TEST(Figures, ConstantPanelsKeepTheirYLabelsOnThePageAndNoScaleMultiplier) {
  const TempDir dir("fig_constant");
  PlotFigure(ConstantPanels("W#dx#u (m/s)"), dir, {Format::kPng});
  PlotFigure(ConstantPanels(""), dir, {Format::kPng});
  const image::RgbImage with = image::ReadPng(dir / "labelled.png"), without = image::ReadPng(dir / "unlabelled.png");
  ASSERT_EQ(with.width, 1500);
  const int w = with.width, h = with.height, left = static_cast<int>(kPlotLeft * w);
  // Nothing in the outermost 1 % on the left (a label cut by the page's edge).
  EXPECT_EQ(InkIn(with, 0, w / 100, 0, h), 0u);
  // The labels are drawn on the page: left of the plots, the two images differ.
  size_t differ = 0;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < left; ++x) {
      const size_t i = (static_cast<size_t>(y) * w + x) * 3;
      differ += with.rgb[i] != without.rgb[i];
    }
  }
  EXPECT_GT(differ, 500u) << "the y labels are off the page";
  // No "(x10^k)" over the top panel's axis (PLplot put it at 4 to 9 % of the
  // height): left of the plots and above the top tick label, which reaches
  // up to the plots' top at 9 %, there is only background.
  EXPECT_EQ(InkIn(with, 0, left, 0, h * 8 / 100), 0u);
}

TEST(Figures, BadRunFolderNamesTheFileAndWritesNothing) {
  const TempDir dir("figures_bad");
  std::ofstream(dir / "trajectory.csv") << "t_s,uav,role,slot,x_m\n0,a,leader,0,1\n";
  FiguresJob job;
  job.run_dir = dir;
  job.out_dir = dir;
  try {
    RunFiguresJob(job);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory.csv:1: y_m: missing column"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "figures"));
  EXPECT_FALSE(fs::exists(dir / "report.md"));
}

}  // namespace
}  // namespace uavform::figures

namespace uavform::figures {
namespace {

// Data no run folder can hold any more (its reader bounds every value), at
// the edges of what a double holds: PLplot refuses to draw it.
Figure FigurePlplotRefuses() {
  Figure f;
  f.name = "refused";
  f.title = "refused";
  f.x_label = "t (s)";
  Panel p;
  p.y_label = "y";
  p.equal_aspect = true;
  Series s;
  s.label = "s";
  s.x = {0, 1, 2};
  s.y = {0, 1e308, 2};
  p.series.push_back(s);
  f.panels.push_back(p);
  return f;
}

TEST(Figures, PlplotFailureIsOneLineAndPlplotPrintsNothing) {
  const TempDir dir("fig_plplot");
  ::testing::internal::CaptureStderr();
  std::string message;
  try {
    PlotFigure(FigurePlplotRefuses(), dir, {Format::kPng, Format::kSvg});
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(printed, "") << "PLplot's own messages reached stderr";
  EXPECT_EQ(message, "PlotFigure(refused): PLplot could not draw " + (dir / "refused.png").string() + ": plsvpa: Invalid limits");
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_TRUE(fs::is_empty(dir)) << "a figure PLplot refused was written";
}

}  // namespace
}  // namespace uavform::figures

namespace uavform::figures {
namespace {

// Two UAVs on crossing straight lines: a at (t - 5) * 2 m/s along x, b fixed
// 1 m off the line: |a - b| = sqrt(4 (t - 5)^2 + 1), below D = 3 m for
// |t - 5| < sqrt(2), closest 1 m at t = 5. A third UAV far away.
TEST(Figures, ConflictEventsAreTheSpansBelowD) {
  run::RunData r;
  r.conflict_distance_m = 3.0;
  r.uavs = {{"a", true, 0, {}}, {"b", false, 1, {}}, {"c", false, 2, {}}};
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.1 * k;
    run::TrackSample s;
    s.t_s = t;
    s.position_m = {2 * (t - 5), 0, 500};
    r.uavs[0].samples.push_back(s);
    s.position_m = {0, 1, 500};
    r.uavs[1].samples.push_back(s);
    s.position_m = {0, 1000, 500};
    r.uavs[2].samples.push_back(s);
  }
  const std::vector<ConflictEvent> e = ConflictEvents(r);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].a, "a");
  EXPECT_EQ(e[0].b, "b");
  // The samples with |t - 5| < sqrt(2) = 1.414: t = 3.6 .. 6.4.
  EXPECT_NEAR(e[0].start_s, 3.6, 1e-9);
  EXPECT_NEAR(e[0].end_s, 6.4, 1e-9);
  EXPECT_NEAR(e[0].closest_m, 1.0, 1e-12);
  EXPECT_NEAR(e[0].closest_t_s, 5.0, 1e-9);
  r.conflict_distance_m = 0.5;
  EXPECT_TRUE(ConflictEvents(r).empty());
}

// The report's closest distance of a conflict is rounded down to the
// centimetre: a pass at 2.9995 m with D = 3 m reads 2.99, not 3.00.
TEST(Figures, AConflictsClosestDistanceIsNeverShownAsD) {
  run::RunData r;
  r.conflict_distance_m = 3.0;
  r.uavs = {{"a", true, 0, {}}, {"b", false, 1, {}}};
  for (int k = 0; k <= 100; ++k) {
    run::TrackSample s;
    s.t_s = 0.1 * k;
    s.position_m = {2 * (s.t_s - 5), 0, 500};
    r.uavs[0].samples.push_back(s);
    s.position_m = {0, 2.9995, 500};
    r.uavs[1].samples.push_back(s);
  }
  r.t_end_s = 10;
  const test::TempDir dir("conflict_rounding");
  WriteReport(r, dir, {}, {});
  const std::string md = Slurp(dir / "report.md");
  EXPECT_NE(md.find("| a, b | 5.00 | 5.00 | 2.99 at t = 5.00 s |"), std::string::npos) << md;
}

}  // namespace
}  // namespace uavform::figures
