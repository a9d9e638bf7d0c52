// summary.json, summary.md and the PNG plots of a suite run.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "carenav/eval/suite.hpp"
#include "carenav/hal/map/map_file.hpp"
#include "plot_canvas.hpp"

namespace carenav::eval {
namespace {

using Json = nlohmann::ordered_json;

Json num(double v) { return std::isfinite(v) ? Json(v) : Json(); }

constexpr EpisodeOutcome kOutcomes[] = {EpisodeOutcome::Success, EpisodeOutcome::CollisionPerson,
                                        EpisodeOutcome::CollisionWall, EpisodeOutcome::Timeout,
                                        EpisodeOutcome::Stuck, EpisodeOutcome::Error};

Json metrics_json(const EpisodeMetrics& m) {
  Json j;
  j["outcome"] = to_string(m.outcome);
  if (!m.detail.empty()) j["detail"] = m.detail;
  j["end_time_s"] = num(m.sim_time_s);
  j["time_to_goal_s"] = num(m.time_to_goal_s);
  j["path_length_m"] = num(m.path_length_m);
  j["shortest_path_m"] = num(m.shortest_path_m);
  j["path_ratio"] = num(m.path_ratio);
  j["min_person_distance_m"] = num(m.min_person_distance_m);
  j["share_within_0.45m"] = num(m.share_within_045);
  j["share_within_1.2m"] = num(m.share_within_12);
  j["jerk_mean"] = num(m.jerk_mean);
  j["jerk_max"] = num(m.jerk_max);
  j["stalled_s"] = num(m.stalled_s);
  j["contact_speed_mps"] = num(m.contact_speed_mps);
  return j;
}

Json aggregate_json(const Aggregate& a) {
  Json j;
  j["n"] = a.n;
  Json rates;
  for (const auto o : kOutcomes) {
    const auto i = static_cast<std::size_t>(o);
    rates[to_string(o)] = {{"count", a.counts[i]},
                           {"rate", a.rate(o)},
                           {"wilson95", {a.wilson[i].lo, a.wilson[i].hi}}};
  }
  j["outcomes"] = rates;
  j["person_collisions_robot_standing"] = a.person_contacts_standing;
  j["time_to_goal_s"] = {{"median", num(a.ttg_median)}, {"q1", num(a.ttg_q1)}, {"q3", num(a.ttg_q3)}};
  j["mean"] = {{"path_length_m", num(a.path_length_m)},
               {"path_ratio", num(a.path_ratio)},
               {"min_person_distance_m", num(a.min_person_distance_m)},
               {"share_within_0.45m", num(a.share_within_045)},
               {"share_within_1.2m", num(a.share_within_12)},
               {"jerk_mean", num(a.jerk_mean)},
               {"jerk_max", num(a.jerk_max)},
               {"stalled_s", num(a.stalled_s)}};
  return j;
}

/// v with `decimals` decimals; "–" when not defined.
std::string fmt(int decimals, double v) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string pct_of(double share) { return std::isfinite(share) ? fmt(1, 100.0 * share) + " %" : "–"; }

std::string pct(const Aggregate& a, EpisodeOutcome o) { return fmt(0, 100.0 * a.rate(o)); }

/// Share of all episodes that ended with a person touching a standing robot.
std::string standing_pct(const Aggregate& a) {
  return a.n == 0 ? "–" : fmt(0, 100.0 * static_cast<double>(a.person_contacts_standing) / static_cast<double>(a.n));
}

std::string table(const std::vector<std::string>& planners, const std::vector<Aggregate>& rows) {
  std::ostringstream os;
  os << "| planner | n | success % [95 % CI] | person coll. % (robot standing) | wall coll. % | timeout % | stuck % | error % "
        "| time to goal s, median [IQR] | path ratio | min dist. m | time < 0.45 m | time < 1.2 m | jerk m/s³ mean / max "
        "| stalled s |\n";
  os << "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  for (std::size_t p = 0; p < rows.size() && p < planners.size(); ++p) {
    const Aggregate& a = rows[p];
    const Interval w = a.wilson[static_cast<std::size_t>(EpisodeOutcome::Success)];
    os << "| " << planners[p] << " | " << a.n << " | " << pct(a, EpisodeOutcome::Success) << " ["
       << fmt(0, 100.0 * w.lo) << "–" << fmt(0, 100.0 * w.hi) << "] | "
       << pct(a, EpisodeOutcome::CollisionPerson) << " (" << standing_pct(a) << ") | "
       << pct(a, EpisodeOutcome::CollisionWall) << " | "
       << pct(a, EpisodeOutcome::Timeout) << " | " << pct(a, EpisodeOutcome::Stuck) << " | "
       << pct(a, EpisodeOutcome::Error) << " | "
       << (std::isfinite(a.ttg_median) ? fmt(1, a.ttg_median) + " [" + fmt(1, a.ttg_q1) + "–" + fmt(1, a.ttg_q3) + "]" : "–")
       << " | " << fmt(2, a.path_ratio) << " | "
       << fmt(2, a.min_person_distance_m) << " | " << pct_of(a.share_within_045) << " | "
       << pct_of(a.share_within_12) << " | " << fmt(2, a.jerk_mean) << " / "
       << fmt(1, a.jerk_max) << " | " << fmt(1, a.stalled_s) << " |\n";
  }
  return os.str();
}

// --- pictures ----------------------------------------------------------------

// One colour per planner (BGR), fixed so that pictures are comparable between runs.
const cv::Scalar kPlannerColours[] = {{200, 60, 20}, {20, 120, 230}, {40, 160, 40}, {160, 50, 160}, {20, 20, 160}};

bool trajectories_png(const SuiteResult& r, const ScenarioRun& run, const std::filesystem::path& file,
                      std::string& error) {
  OccupancyGrid map;
  try {
    map = hal::load_map_server(run.map);
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
  Canvas c = draw_map(map);
  const int thick = std::max(1, c.scale);
  // People faint (they do not react to the robot, so the first planner's episodes show them).
  if (!run.traces.empty()) {
    for (const auto& tr : run.traces.front()) {
      for (const auto& path : tr.people) {
        for (std::size_t k = 1; k < path.size(); ++k) {
          if (!path[k - 1].allFinite() || !path[k].allFinite()) continue;
          cv::line(c.img, c.px(path[k - 1].x(), path[k - 1].y()), c.px(path[k].x(), path[k].y()),
                   cv::Scalar(215, 200, 190), thick, cv::LINE_AA);
        }
      }
    }
  }
  for (std::size_t p = 0; p < run.traces.size(); ++p) {
    const cv::Scalar col = kPlannerColours[p % std::size(kPlannerColours)];
    for (const auto& tr : run.traces[p]) {
      for (std::size_t k = 1; k < tr.robot.size(); ++k) {
        cv::line(c.img, c.px(tr.robot[k - 1].x(), tr.robot[k - 1].y()), c.px(tr.robot[k].x(), tr.robot[k].y()), col,
                 thick, cv::LINE_AA);
      }
      if (!tr.robot.empty() && tr.outcome != EpisodeOutcome::Success) {
        cv::drawMarker(c.img, c.px(tr.robot.back().x(), tr.robot.back().y()), outcome_colour(tr.outcome),
                       cv::MARKER_TILTED_CROSS, 10 * thick, 2 * thick, cv::LINE_AA);
      }
      cv::circle(c.img, c.px(tr.start.x(), tr.start.y()), 5 * thick, cv::Scalar(0, 0, 0), thick, cv::LINE_AA);
      cv::drawMarker(c.img, c.px(tr.goal.x(), tr.goal.y()), cv::Scalar(30, 160, 30), cv::MARKER_STAR, 14 * thick, thick,
                     cv::LINE_AA);
    }
  }
  const double font = 0.5 * std::max(1.0, c.img.cols / 800.0);
  const int line = static_cast<int>(26 * font) + 4;
  cv::putText(c.img, run.scenario.name + ": first " + std::to_string(r.options.plot_episodes) +
                         " episodes (o start, * goal, x failure)",
              cv::Point(8, line), cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (std::size_t p = 0; p < r.options.planners.size(); ++p) {
    cv::putText(c.img, r.options.planners[p], cv::Point(8, line * static_cast<int>(p + 2)), cv::FONT_HERSHEY_SIMPLEX,
                font, kPlannerColours[p % std::size(kPlannerColours)], 2, cv::LINE_AA);
  }
  return write_png(c.img, file, error);
}

/// One 100 % stacked bar per scenario × planner: outcome shares.
bool outcomes_png(const SuiteResult& r, const std::filesystem::path& file, std::string& error) {
  std::vector<const ScenarioRun*> ran;
  for (const auto& s : r.scenarios) {
    if (s.skipped.empty()) ran.push_back(&s);
  }
  const int planners = static_cast<int>(r.options.planners.size());
  const int bar = 28, gap = 6, group_gap = 30, left = 60, top = 60, height = 300, bottom = 200;
  const int groups = std::max<int>(1, static_cast<int>(ran.size()));
  const int width = std::max(560, left + groups * (planners * (bar + gap) + group_gap) + 220);
  cv::Mat img(top + height + bottom, width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int k = 0; k <= 4; ++k) {
    const int y = top + height - k * height / 4;
    cv::line(img, {left - 5, y}, {width - 220, y}, cv::Scalar(220, 220, 220), 1);
    cv::putText(img, std::to_string(25 * k) + "%", {8, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  int x = left;
  for (const auto* s : ran) {
    const int x0 = x;
    for (int p = 0; p < planners; ++p) {
      const Aggregate& a = s->aggregates[static_cast<std::size_t>(p)];
      double acc = 0.0;
      for (const auto o : kOutcomes) {
        const double share = a.rate(o);
        const int y1 = top + height - static_cast<int>(std::lround(acc * height));
        acc += share;
        const int y0 = top + height - static_cast<int>(std::lround(acc * height));
        if (y1 > y0) cv::rectangle(img, cv::Rect(x, y0, bar, y1 - y0), outcome_colour(o), cv::FILLED);
      }
      cv::putText(img, std::to_string(p + 1), {x + bar / 2 - 5, top + height + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                  kPlannerColours[static_cast<std::size_t>(p) % std::size(kPlannerColours)], 1, cv::LINE_AA);
      x += bar + gap;
    }
    // Scenario name, written downwards under its group.
    cv::Mat label(20, bottom - 24, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, s->scenario.name, {2, 15}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::Mat rotated;
    cv::rotate(label, rotated, cv::ROTATE_90_CLOCKWISE);
    const int lx = std::min(x0 + (x - x0) / 2 - 10, img.cols - rotated.cols);
    rotated.copyTo(img(cv::Rect(lx, top + height + 22, rotated.cols, rotated.rows)));
    x += group_gap;
  }
  int ly = top;
  const int lx = width - 200;
  for (const auto o : kOutcomes) {
    cv::rectangle(img, cv::Rect(lx, ly, 14, 14), outcome_colour(o), cv::FILLED);
    cv::putText(img, to_string(o), {lx + 20, ly + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    ly += 22;
  }
  ly += 10;
  for (int p = 0; p < planners; ++p) {
    cv::putText(img, std::to_string(p + 1) + " = " + r.options.planners[static_cast<std::size_t>(p)], {lx, ly + 12},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, kPlannerColours[static_cast<std::size_t>(p) % std::size(kPlannerColours)],
                1, cv::LINE_AA);
    ly += 22;
  }
  cv::putText(img, "episode outcomes per scenario and planner", {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return write_png(img, file, error);
}

}  // namespace

std::string summary_json(const SuiteResult& r) {
  Json j;
  const SuiteOptions& o = r.options;
  j["suite"] = {{"seed", o.seed}, {"episodes", o.episodes}, {"planners", o.planners},
                {"perception", o.perception.empty() ? Json() : Json(o.perception)}};
  Json scenarios = Json::array();
  for (const auto& s : r.scenarios) {
    Json sj;
    sj["name"] = s.scenario.name;
    sj["title"] = s.scenario.title;
    sj["file"] = s.scenario.file.filename().string();
    if (!s.skipped.empty()) {
      sj["skipped"] = s.skipped;
      scenarios.push_back(std::move(sj));
      continue;
    }
    Json per_planner;
    for (std::size_t p = 0; p < o.planners.size(); ++p) {
      Json pj;
      pj["aggregate"] = aggregate_json(s.aggregates[p]);
      Json eps = Json::array();
      for (std::size_t e = 0; e < s.episodes[p].size(); ++e) {
        Json ej;
        ej["episode"] = e;
        ej["seed"] = s.seeds[e];
        ej.update(metrics_json(s.episodes[p][e]));
        eps.push_back(std::move(ej));
      }
      pj["episodes"] = std::move(eps);
      per_planner[o.planners[p]] = std::move(pj);
    }
    sj["planners"] = std::move(per_planner);
    scenarios.push_back(std::move(sj));
  }
  j["scenarios"] = std::move(scenarios);
  Json overall;
  for (std::size_t p = 0; p < o.planners.size() && p < r.overall.size(); ++p) {
    overall[o.planners[p]] = aggregate_json(r.overall[p]);
  }
  j["overall"] = std::move(overall);
  return j.dump(2) + "\n";
}

std::string summary_markdown(const SuiteResult& r) {
  std::ostringstream os;
  const SuiteOptions& o = r.options;
  os << "# Scenario suite\n\n";
  os << o.episodes << " episodes per scenario and planner, suite seed " << o.seed << ", perception "
     << (o.perception.empty() ? std::string("per planner (oracle where people are needed)") : o.perception)
     << ". Rates in % with Wilson 95 % score intervals; time to goal over successful episodes; "
        "path ratio = path length / geometric shortest path; distances robot edge to body edge; "
        "the other columns are means over episodes.\n\n";
  for (const auto& s : r.scenarios) {
    os << "## " << s.scenario.name << (s.scenario.title.empty() ? "" : " — " + s.scenario.title) << "\n\n";
    if (!s.skipped.empty()) {
      os << "Skipped: " << s.skipped << "\n\n";
      continue;
    }
    os << table(o.planners, s.aggregates) << "\n";
  }
  os << "## Overall (all scenarios that ran)\n\n" << table(o.planners, r.overall) << "\n";
  return os.str();
}

bool write_plots(const SuiteResult& r, const std::filesystem::path& out, std::string& error) {
  for (const auto& s : r.scenarios) {
    if (!s.skipped.empty()) continue;
    if (!trajectories_png(r, s, out / (s.scenario.name + "_trajectories.png"), error)) return false;
  }
  return outcomes_png(r, out / "outcomes.png", error);
}

}  // namespace carenav::eval
