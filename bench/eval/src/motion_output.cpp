// motion.json, motion.md and the PNG plots of `carenav-eval motion`.
#include "carenav/eval/motion_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace carenav::eval {
namespace {

using Json = nlohmann::ordered_json;

Json num(double v) { return std::isfinite(v) ? Json(v) : Json(); }

std::string fmt(int decimals, double v) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::string sig(double v) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

const char* kind_name(MotionKind k) {
  switch (k) {
    case MotionKind::FixedBeta: return "fixed-beta";
    case MotionKind::Marginal: return "marginal";
    case MotionKind::MarginalHistory: return "marginal-history";
    case MotionKind::Stationary: return "stationary";
  }
  return "?";
}

std::string q_unit(MotionKind k) { return k == MotionKind::Stationary ? "m²/s" : "m²/s³"; }

Json at_json(const HorizonMetrics& h, bool mixture) {
  Json j;
  j["nll"] = num(h.nll);
  if (mixture) j["nll_mixture"] = num(h.nll_mixture);
  j["cover1sigma"] = num(h.cover1);
  j["cover2sigma"] = num(h.cover2);
  return j;
}

// --- plots -------------------------------------------------------------------

const cv::Scalar kColours[] = {{200, 90, 30}, {40, 140, 40}, {30, 30, 200}, {160, 40, 160}, {60, 60, 60},
                               {0, 150, 200}};

struct Series {
  std::string name;
  std::vector<double> x, y;
  cv::Scalar colour;
  int marker = 0;  ///< 0 circle, 1 square
};

struct Reference {
  double y;
  std::string label;
};

bool write_png(const cv::Mat& img, const std::filesystem::path& file, std::string& error) {
  try {
    if (cv::imwrite(file.string(), img)) return true;
  } catch (const cv::Exception& e) {
    error = "cannot write " + file.string() + ": " + e.what();
    return false;
  }
  error = "cannot write " + file.string();
  return false;
}

bool line_plot(const std::string& title, const std::string& ylabel, const std::vector<Series>& series,
               const std::vector<Reference>& refs, double y_max, const std::filesystem::path& file,
               std::string& error) {
  const int left = 70, right = 190, top = 50, bottom = 50, w = 560, h = 360;
  cv::Mat img(top + h + bottom, left + w + right, CV_8UC3, cv::Scalar(255, 255, 255));
  double x_max = 0.0;
  for (const auto& s : series) {
    for (double x : s.x) x_max = std::max(x_max, x);
  }
  x_max = std::max(1.0, std::ceil(x_max));
  auto px = [&](double x, double y) {
    const double yy = std::clamp(y, 0.0, y_max);
    return cv::Point(left + static_cast<int>(std::lround(x / x_max * w)),
                     top + h - static_cast<int>(std::lround(yy / y_max * h)));
  };
  const cv::Scalar grey(215, 215, 215), black(0, 0, 0);
  for (int i = 0; i <= 5; ++i) {
    const double y = y_max * i / 5.0;
    cv::line(img, px(0, y), px(x_max, y), grey, 1);
    cv::putText(img, fmt(y_max < 2.0 ? 2 : 1, y), {8, px(0, y).y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.42, black, 1,
                cv::LINE_AA);
  }
  for (int x = 0; x <= static_cast<int>(x_max); ++x) {
    cv::line(img, px(x, 0), px(x, y_max), grey, 1);
    cv::putText(img, std::to_string(x), {px(x, 0).x - 4, top + h + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.42, black, 1,
                cv::LINE_AA);
  }
  for (const auto& r : refs) {
    // Dashed: the expected value of a calibrated Gaussian.
    for (double x = 0.0; x < x_max; x += x_max / 60.0) cv::line(img, px(x, r.y), px(x + x_max / 120.0, r.y), black, 1);
    cv::putText(img, r.label, {px(x_max, r.y).x + 6, px(x_max, r.y).y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, black, 1,
                cv::LINE_AA);
  }
  int ly = top + 10;
  for (const auto& s : series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const cv::Point p = px(s.x[i], s.y[i]);
      if (i > 0) cv::line(img, px(s.x[i - 1], s.y[i - 1]), p, s.colour, 2, cv::LINE_AA);
      if (s.marker == 0) cv::circle(img, p, 3, s.colour, cv::FILLED, cv::LINE_AA);
      else cv::rectangle(img, cv::Rect(p.x - 3, p.y - 3, 7, 7), s.colour, cv::FILLED);
    }
    cv::line(img, {left + w + 60, ly}, {left + w + 80, ly}, s.colour, 2);
    if (s.marker == 0) cv::circle(img, {left + w + 70, ly}, 3, s.colour, cv::FILLED, cv::LINE_AA);
    else cv::rectangle(img, cv::Rect(left + w + 67, ly - 3, 7, 7), s.colour, cv::FILLED);
    cv::putText(img, s.name, {left + w + 86, ly + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.42, s.colour, 1, cv::LINE_AA);
    ly += 20;
  }
  cv::putText(img, title, {left, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.55, black, 1, cv::LINE_AA);
  cv::putText(img, "horizon s", {left + w / 2 - 30, top + h + 40}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
              cv::LINE_AA);
  cv::putText(img, ylabel, {8, top - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  return write_png(img, file, error);
}

std::string file_key(const MotionResult& r, std::size_t f) {
  // Two files with the same stem get their index appended.
  std::size_t same = 0;
  for (std::size_t i = 0; i < r.files.size(); ++i) same += r.files[i].name == r.files[f].name ? 1u : 0u;
  return same > 1 ? r.files[f].name + "_" + std::to_string(f + 1) : r.files[f].name;
}

}  // namespace

std::vector<int> report_horizons(double dt, int k_max) {
  std::vector<int> ks;
  if (!(dt > 0.0)) return ks;
  for (double target : {0.4, 0.8, 1.6, 2.4, 3.2, 4.8}) {
    const int k = std::clamp(static_cast<int>(std::lround(target / dt)), 1, k_max);
    if (std::find(ks.begin(), ks.end(), k) == ks.end()) ks.push_back(k);
  }
  return ks;
}

std::string motion_json(const MotionResult& r, const std::vector<KStudyRow>& ks) {
  const MotionEvalConfig& c = r.config;
  Json j;
  j["config"] = {{"filter", {{"obs_sigma_m", c.obs_sigma},
                             {"q_fitted_per_file", c.fit_filter_q},
                             {"q_m2_s3", c.fit_filter_q ? Json() : Json(c.filter_q)},
                             {"birth_velocity_sigma_m_s", c.birth_velocity_sigma},
                             {"init", "p = first sample, v = 0"}}},
                 {"min_observed", c.min_observed},
                 {"max_horizon_s", c.max_horizon_s},
                 {"default_q", c.default_q},
                 {"q_fit_range", {c.q_min, c.q_max}},
                 {"prior", {{"shape", c.prior.shape}, {"scale", c.prior.scale}, {"samples", c.prior.samples}}},
                 {"expected_cover", {{"1sigma", ellipse_mass(1.0)}, {"2sigma", ellipse_mass(2.0)}}}};
  Json files = Json::array();
  for (const auto& f : r.files) {
    Json fj;
    fj["name"] = f.name;
    fj["path"] = f.path;
    fj["dt_s"] = f.dt;
    fj["filter_q"] = f.filter_q;
    fj["tracks"] = f.tracks;
    fj["samples"] = f.samples;
    fj["origins"] = f.origins;
    fj["pairs"] = f.pairs;
    fj["off_grid_pairs"] = f.off_grid;
    Json models;
    for (const auto& m : f.models) {
      Json mj;
      mj["kind"] = kind_name(m.spec.kind);
      if (m.spec.kind == MotionKind::FixedBeta) mj["beta"] = m.spec.beta;
      mj["q_unit"] = q_unit(m.spec.kind);
      mj["q_fit"] = num(m.q_fit);
      mj["nll_fit"] = num(m.nll_fit);
      mj["nll_default"] = num(m.nll_default);
      Json hs = Json::array();
      const bool mix = m.spec.kind == MotionKind::Marginal || m.spec.kind == MotionKind::MarginalHistory;
      for (std::size_t k = 0; k < m.at_fit.size(); ++k) {
        const HorizonMetrics& a = m.at_fit[k];
        Json hj;
        hj["k"] = a.k;
        hj["horizon_s"] = a.horizon_s;
        hj["n"] = a.n;
        hj["ade"] = num(a.ade);
        hj["fde"] = num(a.fde);
        hj["at_fit"] = at_json(a, mix);
        if (k < m.at_default.size()) hj["at_default"] = at_json(m.at_default[k], mix);
        hs.push_back(std::move(hj));
      }
      mj["horizons"] = std::move(hs);
      models[m.spec.name] = std::move(mj);
    }
    fj["models"] = std::move(models);
    files.push_back(std::move(fj));
  }
  j["files"] = std::move(files);
  Json pooled;
  for (const auto& p : r.pooled) {
    Json bins = Json::array();
    for (const auto& b : p.by_speed) {
      bins.push_back({{"speed_from_m_s", b.lo},
                      {"speed_below_m_s", std::isfinite(b.hi) ? Json(b.hi) : Json()},
                      {"pairs", b.pairs},
                      {"q_fit", num(b.q_fit)},
                      {"nll_fit", num(b.nll_fit)},
                      {"nll_default", num(b.nll_default)}});
    }
    pooled[p.model] = {{"q_fit", num(p.q_fit)}, {"nll_fit", num(p.nll_fit)}, {"nll_default", num(p.nll_default)},
                       {"pairs", p.pairs}, {"by_speed", std::move(bins)}};
  }
  j["pooled"] = std::move(pooled);
  Json kj = Json::array();
  for (const auto& k : ks) {
    kj.push_back({{"K", k.k},
                  {"max_err_mean_factor", k.mean_err},
                  {"bound_mean_factor", k.mean_bound},
                  {"max_err_mean_sq_factor", k.mean_sq_err},
                  {"max_err_var_factor", k.var_err},
                  {"max_err_noise_factor", k.noise_err}});
  }
  j["kstudy"] = {{"t_range_s", {0.0, 5.0}}, {"t_step_s", 0.01}, {"rows", std::move(kj)}};
  return j.dump(2) + "\n";
}

std::string motion_markdown(const MotionResult& r, const std::vector<KStudyRow>& ks) {
  const MotionEvalConfig& c = r.config;
  // A fit at the edge of the search range is a bound, not an estimate.
  const auto qfit = [&](double q) {
    if (q <= c.q_min * 1.001) return "≤ " + sig(c.q_min);
    if (q >= c.q_max * 0.999) return "≥ " + sig(c.q_max);
    return sig(q);
  };
  std::ostringstream os;
  os << "# Motion model against pedestrian trajectories\n\n"
     << "Filter: constant-velocity Kalman, position σ = " << fmt(2, c.obs_sigma) << " m, q "
     << (c.fit_filter_q ? std::string("fitted per file by the filter's innovation likelihood (row `filter`)")
                        : "= " + sig(c.filter_q) + " m²/s³")
     << ", first sample p = z, v = 0 (σ_v = " << sig(c.birth_velocity_sigma)
     << " m/s). Every sample with ≥ " << c.min_observed
     << " observations is a prediction origin; the truth is every later sample up to " << fmt(1, c.max_horizon_s)
     << " s ahead. Marginal: Gamma(" << sig(c.prior.shape) << ", " << sig(c.prior.scale) << "), K = "
     << c.prior.samples << " stratified β, moment-matched (mixture NLL given too). Marginal-history: the same β "
     << "weighted by the posterior given the filtered velocity " << sig(c.history_s)
     << " s before the origin (the likelihood at q = " << sig(c.default_q) << "). Stationary: mean p0, "
     << "covariance P_pp + q t I (q in m²/s). Coverage: share of truths inside the 1σ / 2σ ellipse; a calibrated "
     << "Gaussian gives " << fmt(1, 100.0 * ellipse_mass(1.0)) << " % / " << fmt(1, 100.0 * ellipse_mass(2.0))
     << " %. q fitted by maximum likelihood per file (in-sample) and pooled; planner default q = "
     << sig(c.default_q) << ".\n\n";

  os << "## Fitted q (maximum likelihood; mean NLL in nats per point at the fit / at q = " << sig(c.default_q)
     << ")\n\n| model | unit |";
  for (const auto& f : r.files) os << " " << f.name << " |";
  os << " pooled |\n|---|---|";
  for (std::size_t i = 0; i <= r.files.size(); ++i) os << "--:|";
  os << "\n| filter | m²/s³ |";
  for (const auto& f : r.files) os << " " << qfit(f.filter_q) << (f.filter_q_fitted ? "" : " (given)") << " |";
  os << " |\n";
  for (std::size_t mi = 0; mi < c.models.size(); ++mi) {
    os << "| " << c.models[mi].name << " | " << q_unit(c.models[mi].kind) << " |";
    for (const auto& f : r.files) {
      const ModelResult& m = f.models[mi];
      os << " " << qfit(m.q_fit) << " (" << fmt(2, m.nll_fit) << " / " << fmt(2, m.nll_default) << ") |";
    }
    if (mi < r.pooled.size()) {
      const PooledFit& p = r.pooled[mi];
      os << " " << qfit(p.q_fit) << " (" << fmt(2, p.nll_fit) << " / " << fmt(2, p.nll_default) << ") |";
    }
    os << "\n";
  }
  os << "\n";

  if (!r.pooled.empty() && !r.pooled[0].by_speed.empty()) {
    os << "## Pooled q by the filtered speed at the origin (mean NLL at the bin's fit / at q = " << sig(c.default_q)
       << ")\n\n| model |";
    for (const auto& b : r.pooled[0].by_speed) {
      os << " " << fmt(2, b.lo) << (std::isfinite(b.hi) ? "–" + fmt(2, b.hi) : "+") << " m/s |";
    }
    os << "\n|---|";
    for (std::size_t i = 0; i < r.pooled[0].by_speed.size(); ++i) os << "--:|";
    os << "\n";
    for (const auto& p : r.pooled) {
      os << "| " << p.model << " |";
      for (const auto& b : p.by_speed) {
        os << " " << (b.pairs == 0 ? std::string("–")
                                   : qfit(b.q_fit) + " (" + fmt(2, b.nll_fit) + " / " + fmt(2, b.nll_default) + ")")
           << " |";
      }
      os << "\n";
    }
    os << "| pairs |";
    for (const auto& b : r.pooled[0].by_speed) os << " " << b.pairs << " |";
    os << "\n\n";
  }

  for (const auto& f : r.files) {
    os << "## " << f.name << "\n\n"
       << f.tracks << " tracks, " << f.samples << " samples, sample interval " << fmt(3, f.dt) << " s, " << f.origins
       << " origins, " << f.pairs << " (origin, truth) pairs, filter q " << sig(f.filter_q) << " m²/s³";
    if (f.off_grid > 0) os << ", " << f.off_grid << " off the time grid skipped";
    os << ".\n\n";
    if (f.models.empty() || f.models[0].at_fit.empty()) {
      os << "No predictions (no track long enough).\n\n";
      continue;
    }
    const auto hk = report_horizons(f.dt, static_cast<int>(f.models[0].at_fit.size()));
    auto header = [&](const std::string& what) {
      os << "| " << what << " |";
      for (int k : hk) os << " " << fmt(2, k * f.dt) << " s |";
      os << "\n|---|";
      for (std::size_t i = 0; i < hk.size(); ++i) os << "--:|";
      os << "\n";
    };
    auto row = [&](const std::string& name, auto&& cell) {
      os << "| " << name << " |";
      for (int k : hk) os << " " << cell(static_cast<std::size_t>(k - 1)) << " |";
      os << "\n";
    };
    header("ADE / FDE, m");
    for (const auto& m : f.models) {
      row(m.spec.name, [&](std::size_t i) { return fmt(2, m.at_fit[i].ade) + " / " + fmt(2, m.at_fit[i].fde); });
    }
    row("n", [&](std::size_t i) { return std::to_string(f.models[0].at_fit[i].n); });
    os << "\n";
    header("NLL nats, fitted q / q = " + sig(c.default_q));
    for (const auto& m : f.models) {
      row(m.spec.name, [&](std::size_t i) { return fmt(2, m.at_fit[i].nll) + " / " + fmt(2, m.at_default[i].nll); });
      if (m.spec.kind == MotionKind::Marginal || m.spec.kind == MotionKind::MarginalHistory) {
        row(m.spec.name + " (mixture)",
            [&](std::size_t i) { return fmt(2, m.at_fit[i].nll_mixture) + " / " + fmt(2, m.at_default[i].nll_mixture); });
      }
    }
    os << "\n";
    for (int pass = 0; pass < 2; ++pass) {
      header(std::string("1σ / 2σ coverage %, ") + (pass == 0 ? "fitted q" : "q = " + sig(c.default_q)));
      for (const auto& m : f.models) {
        const auto& hm = pass == 0 ? m.at_fit : m.at_default;
        row(m.spec.name,
            [&](std::size_t i) { return fmt(1, 100.0 * hm[i].cover1) + " / " + fmt(1, 100.0 * hm[i].cover2); });
      }
      os << "\n";
    }
  }

  os << "## K study: stratified β samples against the exact Gamma(1, 1) moments\n\n"
     << "Max absolute error over t = 0…5 s (step 0.01 s) of the K-sample mean factor E[m] (exact ln(1 + t)), "
        "E[m²] and Var(m) (exact (1+2t) ln(1+2t) − 2(1+t) ln(1+t) and minus ln²(1+t)) and the noise factor E[s] "
        "(exact ∫₀ᵗ E[m²]); bound: the proven bound on the E[m] error at t = 5 s.\n\n"
     << "| K | E[m] err, s | bound, s | E[m²] err, s² | Var(m) err, s² | E[s] err, s³ |\n|--:|--:|--:|--:|--:|--:|\n";
  for (const auto& k : ks) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "| %d | %.2e | %.2e | %.2e | %.2e | %.2e |\n", k.k, k.mean_err, k.mean_bound,
                  k.mean_sq_err, k.var_err, k.noise_err);
    os << buf;
  }
  return os.str();
}

bool write_motion_plots(const MotionResult& r, const std::filesystem::path& out, std::string& error) {
  for (std::size_t fi = 0; fi < r.files.size(); ++fi) {
    const FileResult& f = r.files[fi];
    if (f.models.empty() || f.models[0].at_fit.empty()) continue;
    const std::string key = file_key(r, fi);
    std::vector<Series> ade, cal;
    double ade_max = 0.0;
    for (std::size_t mi = 0; mi < f.models.size(); ++mi) {
      const ModelResult& m = f.models[mi];
      const cv::Scalar colour = kColours[mi % std::size(kColours)];
      Series a{m.spec.name, {}, {}, colour, 0}, c1{m.spec.name + " 1sd", {}, {}, colour, 0},
          c2{m.spec.name + " 2sd", {}, {}, colour, 1};
      for (const auto& h : m.at_fit) {
        if (h.n == 0) continue;
        a.x.push_back(h.horizon_s);
        a.y.push_back(h.ade);
        ade_max = std::max(ade_max, h.ade);
        c1.x.push_back(h.horizon_s);
        c1.y.push_back(h.cover1);
        c2.x.push_back(h.horizon_s);
        c2.y.push_back(h.cover2);
      }
      ade.push_back(std::move(a));
      cal.push_back(std::move(c1));
      cal.push_back(std::move(c2));
    }
    const double y_max = std::max(0.5, std::ceil(ade_max * 2.0) / 2.0);
    if (!line_plot(f.name + ": ADE of the mean vs horizon", "ADE m", ade, {}, y_max,
                   out / ("motion_" + key + "_ade.png"), error)) {
      return false;
    }
    if (!line_plot(f.name + ": share inside the 1-sigma (dots) / 2-sigma (squares) ellipse, fitted q", "share", cal,
                   {{ellipse_mass(1.0), "39.3 %"}, {ellipse_mass(2.0), "86.5 %"}}, 1.0,
                   out / ("motion_" + key + "_calibration.png"), error)) {
      return false;
    }
  }
  return true;
}

}  // namespace carenav::eval
