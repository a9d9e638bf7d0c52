#include "carenav/hal/sim/trajectory_csv.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <system_error>

#include "carenav/core/validation.hpp"

namespace carenav::hal::sim {
namespace {

constexpr std::string_view kHeader = "t_s,id,x_m,y_m";
constexpr std::array<std::string_view, 4> kColumns = {"t_s", "id", "x_m", "y_m"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

std::vector<Trajectory> load_trajectory_csv(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file);
  if (!in) throw ConfigError(name + ": trajectory file not found or not readable");

  std::map<int, Trajectory> tracks;
  std::string line;
  std::size_t line_no = 0;
  bool header_seen = false;
  auto fail = [&](const std::string& what) -> void {
    throw ConfigError(name + ":" + std::to_string(line_no) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view text = trim(line);
    if (text.empty() || text.front() == '#') continue;
    if (!header_seen) {
      if (text != kHeader) {
        fail("header = '" + std::string(text) + "': the first non-comment line must be the header '" +
             std::string(kHeader) + "'");
      }
      header_seen = true;
      continue;
    }
    std::array<double, 4> v{};
    std::size_t col = 0;
    std::string_view rest = text;
    for (;;) {
      const std::size_t comma = rest.find(',');
      const std::string_view field = trim(rest.substr(0, comma));
      if (col >= v.size()) {
        fail("row '" + std::string(text) + "' has more than 4 columns: expected t_s,id,x_m,y_m");
      }
      double x = 0.0;
      const auto r = std::from_chars(field.data(), field.data() + field.size(), x);
      if (field.empty() || r.ec != std::errc() || r.ptr != field.data() + field.size()) {
        fail(std::string(kColumns[col]) + " = '" + std::string(field) + "': must be a number");
      }
      if (!std::isfinite(x)) fail(std::string(kColumns[col]) + " = '" + std::string(field) + "': must be finite");
      v[col++] = x;
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    if (col != v.size()) {
      fail("row '" + std::string(text) + "' has " + std::to_string(col) + " columns: expected 4 (t_s,id,x_m,y_m)");
    }
    const double id_value = v[1];
    if (id_value != std::floor(id_value) || std::abs(id_value) > std::numeric_limits<int>::max()) {
      fail("id = '" + std::to_string(id_value) + "': must be an integer");
    }
    const int id = static_cast<int>(id_value);
    Trajectory& tr = tracks[id];
    tr.id = id;
    if (!tr.t.empty() && !(v[0] > tr.t.back())) {
      fail("t_s = " + std::to_string(v[0]) + " for id " + std::to_string(id) +
           ": time must increase strictly per id (previous " + std::to_string(tr.t.back()) + ")");
    }
    tr.t.push_back(v[0]);
    tr.p.emplace_back(v[2], v[3]);
  }
  if (!header_seen) {
    line_no = std::max<std::size_t>(line_no, 1);
    fail("missing header '" + std::string(kHeader) + "' (file has no data lines)");
  }
  std::vector<Trajectory> out;
  out.reserve(tracks.size());
  for (auto& [id, tr] : tracks) out.push_back(std::move(tr));
  return out;
}

}  // namespace carenav::hal::sim
