#include "carenav/eval/motion_cli.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <ostream>

#include "carenav/eval/cli.hpp"
#include "carenav/eval/cli_parse.hpp"
#include "carenav/eval/motion_output.hpp"

namespace carenav::eval {
namespace {

std::string fmt_default_q() {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", MotionEvalConfig{}.default_q);
  return buf;
}

bool write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream os(file, std::ios::binary);
  os << text;
  return static_cast<bool>(os.flush());
}

}  // namespace

std::string motion_usage() {
  return "usage: carenav-eval motion --data FILE... [options]\n"
         "Scores the people motion model (DESIGN 4.3) on pedestrian trajectories in the t_s,id,x_m,y_m\n"
         "format: each track is filtered by a constant-velocity Kalman filter; from every sample with at\n"
         "least --min-obs observations the models cv, beta-0.61, beta-1.59, marginal (Gamma(1,1), K\n"
         "samples), marginal-history (its beta posterior given the velocity --history s before) and\n"
         "stationary predict every later sample up to --horizon s ahead. Reports ADE, FDE,\n"
         "NLL and 1-sigma / 2-sigma coverage per horizon at the fitted q and at the planner's q, and\n"
         "the K study of the marginal. Writes motion.json, motion.md and PNG plots.\n"
         "  --data FILE...     trajectory CSV files (e.g. ../shared/data/pedestrians/*.csv)\n"
         "  --out DIR          output folder (default out/motion)\n"
         "  --sigma M          annotation position noise of the filter, m (default 0.08)\n"
         "  --filter-q Q|fit   filter acceleration noise density, m^2/s^3; fit (default): per file, by the\n"
         "                     filter's innovation likelihood; 1.0 is the trackers' default\n"
         "  --min-obs N        observed samples before the first prediction (default 3)\n"
         "  --horizon S        longest prediction, s (default 4.8)\n"
         "  --default-q Q      the planner's q to report beside the fit (default: the planner's, " +
         fmt_default_q() + ")\n"
         "  --samples K        beta samples of the marginal model (default 20)\n"
         "  --prior-shape K    shape of the marginal's Gamma prior on beta (default 1)\n"
         "  --prior-scale S    its scale, 1/s (default 1; the prior mean of beta is K x S)\n"
         "  --history S        s, marginal-history: condition on the velocity this long before (default 1)\n"
         "  --speed-bins A,B.. m/s, increasing: the pooled q is also fitted per bin of the filtered\n"
         "                     speed at the origin (default 0.1,0.3,0.6,1,1.5)\n"
         "  --quiet            no table on stdout\n"
         "  --help             this text\n"
         "Exit status: 0 done, 2 usage error or bad data (file:line named), 1 output failure.\n";
}

std::optional<MotionCommand> parse_motion_args(const std::vector<std::string>& args, std::string& error) {
  MotionCommand c;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) {
        error = a + ": needs a value";
        return false;
      }
      out = args[++i];
      return true;
    };
    auto positive = [&](double& out) {
      std::string v;
      if (!value(v)) return false;
      if (!parse_number(v, out) || out <= 0.0) {
        error = a + " " + v + ": must be a positive number";
        return false;
      }
      return true;
    };
    auto integer = [&](int& out, int lo, int hi) {
      std::string v;
      if (!value(v)) return false;
      const auto r = std::from_chars(v.data(), v.data() + v.size(), out);
      if (r.ec != std::errc() || r.ptr != v.data() + v.size() || out < lo || out > hi) {
        error = a + " " + v + ": must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        return false;
      }
      return true;
    };
    std::string v;
    if (a == "--help" || a == "-h") {
      c.help = true;
    } else if (a == "--quiet") {
      c.quiet = true;
    } else if (a == "--data") {
      if (!value(v)) return std::nullopt;
      c.data.emplace_back(v);
      while (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0) c.data.emplace_back(args[++i]);
    } else if (a == "--out") {
      if (!value(v)) return std::nullopt;
      c.out = v;
    } else if (a == "--sigma") {
      if (!positive(c.config.obs_sigma)) return std::nullopt;
    } else if (a == "--filter-q") {
      if (i + 1 < args.size() && args[i + 1] == "fit") {
        ++i;
        c.config.fit_filter_q = true;
      } else {
        if (!positive(c.config.filter_q)) return std::nullopt;
        c.config.fit_filter_q = false;
      }
    } else if (a == "--horizon") {
      if (!positive(c.config.max_horizon_s)) return std::nullopt;
    } else if (a == "--default-q") {
      if (!positive(c.config.default_q)) return std::nullopt;
    } else if (a == "--min-obs") {
      if (!integer(c.config.min_observed, 2, 1000)) return std::nullopt;
    } else if (a == "--speed-bins") {
      if (!value(v)) return std::nullopt;
      c.config.speed_bins.clear();
      for (const std::string& item : split_commas(v)) {
        double edge = 0.0;
        if (!parse_number(item, edge) || edge <= 0.0 ||
            (!c.config.speed_bins.empty() && edge <= c.config.speed_bins.back())) {
          error = a + " " + v + ": must be positive speeds in increasing order, comma-separated (m/s)";
          return std::nullopt;
        }
        c.config.speed_bins.push_back(edge);
      }
    } else if (a == "--prior-shape") {
      if (!positive(c.config.prior.shape)) return std::nullopt;
    } else if (a == "--prior-scale") {
      if (!positive(c.config.prior.scale)) return std::nullopt;
    } else if (a == "--history") {
      if (!positive(c.config.history_s)) return std::nullopt;
    } else if (a == "--samples") {
      if (!integer(c.config.prior.samples, 1, 1000)) return std::nullopt;
    } else {
      error = a + ": unknown option";
      return std::nullopt;
    }
  }
  if (!c.help && c.data.empty()) {
    error = "--data: at least one trajectory file is needed";
    return std::nullopt;
  }
  return c;
}

int run_motion_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string error;
  const auto cmd = parse_motion_args(args, error);
  if (!cmd) {
    err << "carenav-eval motion: " << error << "\n\n" << motion_usage();
    return kExitUsage;
  }
  if (cmd->help) {
    out << motion_usage();
    return kExitOk;
  }
  const auto t0 = std::chrono::steady_clock::now();
  MotionResult r;
  try {
    r = evaluate_motion(cmd->data, cmd->config);
  } catch (const ConfigError& e) {
    err << "carenav-eval motion: bad input\n" << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "carenav-eval motion: failure: " << e.what() << "\n";
    return kExitFailure;
  }
  const auto ks = kstudy({5, 10, 20, 50, 100});
  std::error_code ec;
  std::filesystem::create_directories(cmd->out, ec);
  if (ec) {
    err << "carenav-eval motion: cannot create " << cmd->out.string() << ": " << ec.message() << "\n";
    return kExitFailure;
  }
  const std::string md = motion_markdown(r, ks);
  if (!write_text(cmd->out / "motion.json", motion_json(r, ks)) || !write_text(cmd->out / "motion.md", md)) {
    err << "carenav-eval motion: cannot write the results in " << cmd->out.string() << "\n";
    return kExitFailure;
  }
  if (!write_motion_plots(r, cmd->out, error)) {
    err << "carenav-eval motion: " << error << "\n";
    return kExitFailure;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!cmd->quiet) {
    out << md;
    out << "carenav-eval motion: " << r.files.size() << " files in " << std::round(wall * 10.0) / 10.0
        << " s; results in " << cmd->out.string() << "\n";
  }
  return kExitOk;
}

}  // namespace carenav::eval
