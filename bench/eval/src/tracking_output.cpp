// tracking.json, tracking.md and the PNG plots of `carenav-eval tracking`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "carenav/eval/tracking_eval.hpp"
#include "plot_canvas.hpp"

namespace carenav::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

/// The paper's anchors for the recording they were measured on (Leigh et al.,
/// ICRA 2015, Table III, "Moving").
struct Anchor {
  const char* name;
  double mota, motp;
  int id_switches;
  const char* rate;
};
constexpr const char* kAnchorDataset = "general_tracking_moving_1";
constexpr Anchor kAnchors[] = {{"ROS leg_detector (Leigh et al. 2015)", -0.225, 0.27, 15, ""},
                               {"joint-leg tracker (Leigh et al. 2015)", 0.102, 0.15, 2, "24 (i7)"}};

ordered_json num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }

std::string fmt(int decimals, double v, const char* unit = "") {
  if (!std::isfinite(v)) return "–";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f%s", decimals, v, unit);
  return b;
}

std::string g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string range_label(const std::vector<double>& e, std::size_t k) {
  auto s = [](double v) { return g(v); };
  if (k == 0) return "0–" + s(e.front()) + " m";
  if (k == e.size()) return "> " + s(e.back()) + " m";
  return s(e[k - 1]) + "–" + s(e[k]) + " m";
}

ordered_json ospa_json(const OspaMean& m) {
  return {{"frames", m.frames}, {"ospa", num(m.ospa)}, {"localisation", num(m.localisation)},
          {"cardinality", num(m.cardinality)}};
}

std::string c_key(double c) { return "c_" + g(c) + "m"; }

const cv::Scalar kColours[] = {{200, 60, 20}, {20, 120, 230}, {40, 160, 40}, {160, 50, 160}, {20, 20, 160}};


bool ospa_png(const DatasetRun& r, const TrackingEvalOptions& o, const fs::path& file, std::string& error) {
  const int w = 1000, h = 420, left = 60, right = 20, top = 40, bottom = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (const auto& tr : r.trackers)
    for (const auto& f : tr.frames) {
      t0 = std::min(t0, f.t);
      t1 = std::max(t1, f.t);
    }
  if (!std::isfinite(t0)) t0 = 0.0, t1 = 1.0;
  if (t1 <= t0) t1 = t0 + 1.0;
  const double c = o.ospa_c[0];
  auto px = [&](double t, double v) {
    return cv::Point(left + static_cast<int>((t - t0) / (t1 - t0) * (w - left - right)),
                     top + static_cast<int>((1.0 - v / c) * (h - top - bottom)));
  };
  for (int k = 0; k <= 4; ++k) {
    const double v = c * k / 4.0;
    cv::line(img, px(t0, v), px(t1, v), cv::Scalar(225, 225, 225), 1);
    cv::putText(img, fmt(2, v), {6, px(t0, v).y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  cv::putText(img, fmt(0, t0, " s"), {left, h - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(img, fmt(0, t1, " s"), {w - right - 40, h - bottom + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (std::size_t k = 0; k < r.trackers.size(); ++k) {
    const auto& tr = r.trackers[k];
    const cv::Scalar col = kColours[k % std::size(kColours)];
    for (std::size_t i = 1; i < tr.frames.size(); ++i)
      cv::line(img, px(tr.frames[i - 1].t, tr.frames[i - 1].ospa[0].ospa), px(tr.frames[i].t, tr.frames[i].ospa[0].ospa),
               col, 1, cv::LINE_AA);
    cv::putText(img, estimation::people::to_string(tr.mode) + std::string(" mean ") + fmt(3, tr.ospa[0].ospa, " m"),
                {left + 10 + 300 * static_cast<int>(k), h - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, col, 1, cv::LINE_AA);
  }
  cv::putText(img, r.name + ": OSPA (c = " + g(c) + " m, p = 1) per annotated scan, time since the first scan",
              {left, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return write_png(img, file, error);
}

bool tracks_png(const DatasetRun& r, const TrackerRun& tr, const fs::path& file, std::string& error) {
  float x0 = std::numeric_limits<float>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  auto grow = [&](float x, float y) {
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  };
  // The scene is the scan points; tracks that coast away beyond it are clipped.
  for (const auto& p : r.cloud) grow(p.x(), p.y());
  if (r.cloud.empty())
    for (const auto& p : tr.track_points) grow(static_cast<float>(p.x), static_cast<float>(p.y));
  if (!std::isfinite(x0)) x0 = y0 = 0.0f, x1 = y1 = 1.0f;
  const double span = std::max({static_cast<double>(x1 - x0), static_cast<double>(y1 - y0), 1.0});
  const double scale = 1400.0 / span;  // px per m
  const int w = static_cast<int>(static_cast<double>(x1 - x0) * scale) + 40;
  const int h = static_cast<int>(static_cast<double>(y1 - y0) * scale) + 70;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](double x, double y) {
    return cv::Point(20 + static_cast<int>((x - static_cast<double>(x0)) * scale),
                     h - 20 - static_cast<int>((y - static_cast<double>(y0)) * scale));
  };
  for (const auto& p : r.cloud) {
    const cv::Point q = px(p.x(), p.y());
    if (q.x >= 0 && q.y >= 0 && q.x < w && q.y < h) img.at<cv::Vec3b>(q) = cv::Vec3b(150, 150, 150);
  }
  std::map<std::uint32_t, std::vector<cv::Point>> paths;
  for (const auto& p : tr.track_points) paths[p.label].push_back(px(p.x, p.y));
  for (const auto& [label, pts] : paths) {
    if (pts.size() < 2) continue;
    const cv::Scalar col((label * 67) % 200, (label * 131) % 200, (label * 29 + 80) % 220);
    cv::polylines(img, pts, false, col, 1, cv::LINE_AA);
  }
  for (const auto& p : r.truth_points) cv::circle(img, px(p.x, p.y), 3, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img,
              r.name + ", " + estimation::people::to_string(tr.mode) + ": tracks (colour per label), annotations (black"
              " circles), scan points (grey) in the " + r.frame + " frame; " + fmt(1, span, " m") + " across",
              {10, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  return write_png(img, file, error);
}

bool write_text(const fs::path& file, const std::string& text) {
  std::ofstream os(file, std::ios::binary);
  os << text;
  return static_cast<bool>(os.flush());
}

}  // namespace

std::string tracking_json(const std::vector<DatasetRun>& runs, const TrackingEvalOptions& o) {
  ordered_json j;
  j["protocol"] = {{"clear_mot_gate_m", o.gate},
                   {"matching", "leg_tracker_benchmarks clear_mot.py: previous matches kept under the gate, "
                                "the rest by minimum total distance, ID switches against the previous match"},
                   {"ospa_c_m", {o.ospa_c[0], o.ospa_c[1]}},
                   {"ospa_p", o.ospa_p},
                   {"range_edges_m", o.range_edges},
                   {"moving_fp_speed_m_s", o.moving_speed},
                   {"every_scan", o.every_scan},
                   {"scored_scans", o.score_last == static_cast<std::size_t>(-1) && o.score_first == 0
                                        ? ordered_json("all")
                                        : ordered_json({o.score_first, o.score_last})}};
  ordered_json ds = ordered_json::array();
  for (const auto& r : runs) {
    ordered_json d;
    d["name"] = r.name;
    d["dir"] = r.dir.string();
    d["tracking_frame"] = r.frame;
    d["config"] = r.config.string();
    d["scans"] = r.scans;
    d["scans_without_odometry"] = r.scans_without_odom;
    d["annotated_scans"] = r.annotated_scans;
    d["annotations"] = r.annotations;
    d["person_ids"] = r.person_ids;
    d["scored_sector_deg"] = r.sector_deg ? ordered_json({(*r.sector_deg)[0], (*r.sector_deg)[1]}) : ordered_json("all");
    d["annotations_outside_sector"] = r.annotations_outside_sector;
    d["notes"] = r.notes;
    ordered_json ts = ordered_json::array();
    for (const auto& t : r.trackers) {
      ordered_json x;
      x["tracker"] = estimation::people::to_string(t.mode);
      const auto& m = t.totals;
      x["clear_mot"] = {{"mota", num(m.mota())},
                        {"motp_m", num(m.motp())},
                        {"objects", m.objects},
                        {"matches", m.matches},
                        {"id_switches", m.id_switches},
                        {"misses", m.misses},
                        {"false_positives", m.false_positives},
                        {"false_positives_moving", t.fp_moving},
                        {"mota_without_false_positives",
                         num(m.objects == 0 ? std::numeric_limits<double>::quiet_NaN()
                                            : 1.0 - static_cast<double>(m.misses + m.id_switches) /
                                                        static_cast<double>(m.objects))}};
      ordered_json os;
      for (std::size_t c = 0; c < 2; ++c) {
        ordered_json oc;
        oc["all"] = ospa_json(t.ospa[c]);
        ordered_json bp = ordered_json::object();
        for (std::size_t n = 0; n < t.ospa_by_people.size(); ++n)
          if (t.ospa_by_people[n][c].frames > 0) bp[std::to_string(n)] = ospa_json(t.ospa_by_people[n][c]);
        oc["by_people"] = bp;
        ordered_json br = ordered_json::object();
        for (std::size_t k = 0; k < t.ospa_by_range.size(); ++k)
          br[range_label(o.range_edges, k)] = ospa_json(t.ospa_by_range[k][c]);
        oc["by_range"] = br;
        os[c_key(o.ospa_c[c])] = oc;
      }
      x["ospa"] = os;
      ordered_json ppl = ordered_json::array();
      for (const auto& p : t.people)
        ppl.push_back({{"id", p.id}, {"annotated", p.annotated}, {"matched", p.matched}, {"recall", num(p.recall())},
                       {"motp_m", num(p.motp())}});
      x["per_person"] = ppl;
      if (t.people.size() == 1)
        x["one_person"] = {{"id", t.people[0].id}, {"recall", num(t.people[0].recall())},
                           {"motp_m", num(t.people[0].motp())}};
      x["scans"] = {{"processed", t.scans}, {"rejected", t.scans_rejected}};
      x["labels_reported"] = t.tracks_started;
      ordered_json fr = ordered_json::array();
      for (const auto& f : t.frames) {
        fr.push_back({{"scan", f.scan},
                      {"t_s", f.t},
                      {"truths", f.truths},
                      {"tracks", f.tracks},
                      {"matches", f.mot.matches},
                      {"misses", f.mot.misses},
                      {"false_positives", f.mot.false_positives},
                      {"false_positives_moving", f.fp_moving},
                      {"id_switches", f.mot.id_switches},
                      {"distance_sum_m", f.mot.distance_sum},
                      {"ospa_c1", {f.ospa[0].ospa, f.ospa[0].localisation, f.ospa[0].cardinality}},
                      {"ospa_c2", {f.ospa[1].ospa, f.ospa[1].localisation, f.ospa[1].cardinality}}});
      }
      x["frames"] = fr;
      ts.push_back(x);
    }
    d["trackers"] = ts;
    if (r.name == kAnchorDataset) {
      ordered_json a = ordered_json::array();
      for (const auto& k : kAnchors)
        a.push_back({{"tracker", k.name}, {"mota", k.mota}, {"motp_m", k.motp}, {"id_switches", k.id_switches}});
      d["anchors"] = a;
    }
    ds.push_back(d);
  }
  j["datasets"] = ds;
  return j.dump(1) + "\n";
}

std::string tracking_run_json(const std::vector<DatasetRun>& runs) {
  ordered_json ds = ordered_json::array();
  for (const auto& r : runs) {
    ordered_json ts = ordered_json::array();
    for (const auto& t : r.trackers)
      ts.push_back({{"tracker", estimation::people::to_string(t.mode)},
                    {"scans", t.scans},
                    {"cpu_s", t.cpu_total_s},
                    {"scans_per_s", t.scans_per_s()},
                    {"cpu_p50_us", t.cpu_p50_us},
                    {"cpu_p99_us", t.cpu_p99_us},
                    {"cpu_max_us", t.cpu_max_us}});
    ds.push_back({{"name", r.name}, {"processing", ts}});
  }
  return ordered_json{{"datasets", ds}}.dump(1) + "\n";
}

std::string tracking_markdown(const std::vector<DatasetRun>& runs, const TrackingEvalOptions& o) {
  std::string s = "# People tracking evaluation\n\n";
  s += "CLEAR-MOT with a " + g(o.gate) + " m gate in the leg_tracker_benchmarks protocol, " +
       (o.every_scan ? "every scan (unannotated scans: tracks are false positives); " : "per annotated scan; ") +
       "OSPA (p = 1) mean over the scored scans, localisation / cardinality parts in brackets. "
       "FP (moving) = false positives whose track moves faster than " + g(o.moving_speed) +
       " m/s (likely unannotated people). CPU = thread CPU time of one tracker update.\n\n";
  s += "| data set | tracker | MOTA | MOTP | ID sw. | misses | FP (moving) | truths | OSPA c=" + g(o.ospa_c[0]) +
       " m | OSPA c=" + g(o.ospa_c[1]) + " m | scans/s | CPU p50 / p99 |\n";
  s += "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : runs) {
    for (const auto& t : r.trackers) {
      const auto& m = t.totals;
      auto ospa = [](const OspaMean& x) {
        return fmt(3, x.ospa) + " (" + fmt(3, x.localisation) + " / " + fmt(3, x.cardinality) + ")";
      };
      s += "| " + r.name + " | " + estimation::people::to_string(t.mode) + " | " + fmt(1, 100.0 * m.mota(), " %") +
           " | " + fmt(3, m.motp(), " m") + " | " + std::to_string(m.id_switches) + " | " + std::to_string(m.misses) +
           " | " + std::to_string(m.false_positives) + " (" + std::to_string(t.fp_moving) + ") | " +
           std::to_string(m.objects) + " | " + ospa(t.ospa[0]) + " | " + ospa(t.ospa[1]) + " | " +
           fmt(0, t.scans_per_s()) + " | " + fmt(0, t.cpu_p50_us) + " / " + fmt(0, t.cpu_p99_us, " µs") +
           " |\n";
    }
    if (r.name == kAnchorDataset)
      for (const auto& a : kAnchors)
        s += "| " + r.name + " | " + a.name + " | " + fmt(1, 100.0 * a.mota, " %") + " | " + fmt(2, a.motp, " m") +
             " | " + std::to_string(a.id_switches) + " | | | | | | " + a.rate + " | |\n";
  }
  for (const auto& r : runs) {
    s += "\n## " + r.name + "\n\n";
    s += std::to_string(r.scans) + " scans, " + std::to_string(r.annotated_scans) + " annotated, " +
         std::to_string(r.annotations) + " annotations of " + std::to_string(r.person_ids) + " people; tracking in " +
         r.frame + "; config " + (r.config.empty() ? std::string("defaults") : r.config.string()) + ".\n";
    if (r.sector_deg)
      s += "- scored bearings " + g((*r.sector_deg)[0]) + "° to " + g((*r.sector_deg)[1]) +
           "° in the laser frame (annotations and tracks outside are not scored; " +
           std::to_string(r.annotations_outside_sector) + " annotations outside)\n";
    if (o.score_first != 0 || o.score_last != static_cast<std::size_t>(-1))
      s += "- scored: annotated scans " + std::to_string(o.score_first) + " to " + std::to_string(o.score_last) +
           " only\n";
    for (const auto& n : r.notes) s += "- " + n + "\n";
    bool any_one = false;
    for (const auto& t : r.trackers) any_one = any_one || t.people.size() == 1;
    if (any_one) {
      s += "\nOne annotated person:\n\n| tracker | recall | MOTP |\n|---|---:|---:|\n";
      for (const auto& t : r.trackers)
        if (t.people.size() == 1)
          s += "| " + std::string(estimation::people::to_string(t.mode)) + " | " +
               fmt(1, 100.0 * t.people[0].recall(), " %") + " | " + fmt(3, t.people[0].motp(), " m") + " |\n";
    }
    s += "\nOSPA (c = " + g(o.ospa_c[0]) + " m) by annotated people in the scan (frames):\n\n| tracker |";
    std::size_t maxn = 0;
    for (const auto& t : r.trackers) maxn = std::max(maxn, t.ospa_by_people.size());
    for (std::size_t n = 0; n < maxn; ++n) s += " " + std::to_string(n) + " |";
    s += "\n|---|";
    for (std::size_t n = 0; n < maxn; ++n) s += "---:|";
    s += "\n";
    for (const auto& t : r.trackers) {
      s += "| " + std::string(estimation::people::to_string(t.mode)) + " |";
      for (std::size_t n = 0; n < maxn; ++n) {
        if (n < t.ospa_by_people.size() && t.ospa_by_people[n][0].frames > 0)
          s += " " + fmt(3, t.ospa_by_people[n][0].ospa) + " (" + std::to_string(t.ospa_by_people[n][0].frames) +
               ") |";
        else s += " – |";
      }
      s += "\n";
    }
    s += "\nOSPA (c = " + g(o.ospa_c[0]) +
         " m) by range from the laser (truths and tracks in the ring; frames with either):\n\n| tracker |";
    for (std::size_t k = 0; k <= o.range_edges.size(); ++k) s += " " + range_label(o.range_edges, k) + " |";
    s += "\n|---|";
    for (std::size_t k = 0; k <= o.range_edges.size(); ++k) s += "---:|";
    s += "\n";
    for (const auto& t : r.trackers) {
      s += "| " + std::string(estimation::people::to_string(t.mode)) + " |";
      for (const auto& b : t.ospa_by_range)
        s += " " + fmt(3, b[0].ospa) + " (" + std::to_string(b[0].frames) + ") |";
      s += "\n";
    }
  }
  return s;
}

bool write_tracking_outputs(const std::vector<DatasetRun>& runs, const TrackingEvalOptions& o, const fs::path& out,
                            std::string& error) {
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    error = "cannot create " + out.string() + ": " + ec.message();
    return false;
  }
  if (!write_text(out / "tracking.json", tracking_json(runs, o)) ||
      !write_text(out / "tracking_run.json", tracking_run_json(runs)) ||
      !write_text(out / "tracking.md", tracking_markdown(runs, o))) {
    error = "cannot write tracking.json / tracking_run.json / tracking.md in " + out.string();
    return false;
  }
  for (const auto& r : runs) {
    if (!ospa_png(r, o, out / ("ospa_" + r.name + ".png"), error)) return false;
    for (const auto& t : r.trackers)
      if (!tracks_png(r, t, out / ("tracks_" + r.name + "_" + estimation::people::to_string(t.mode) + ".png"), error))
        return false;
  }
  return true;
}

}  // namespace carenav::eval
