#include "carenav/tracking_metrics/clear_mot.hpp"

#include <cmath>
#include <limits>
#include <vector>

#include "carenav/estimation/people/hungarian.hpp"

namespace carenav::tracking_metrics {

ClearMotCounts& ClearMotCounts::operator+=(const ClearMotCounts& o) {
  objects += o.objects;
  matches += o.matches;
  correct += o.correct;
  id_switches += o.id_switches;
  misses += o.misses;
  false_positives += o.false_positives;
  distance_sum += o.distance_sum;
  return *this;
}

double ClearMotCounts::mota() const {
  if (objects == 0) return std::numeric_limits<double>::quiet_NaN();
  return 1.0 - static_cast<double>(misses + false_positives + id_switches) / static_cast<double>(objects);
}

double ClearMotCounts::motp() const {
  if (matches == 0) return std::numeric_limits<double>::quiet_NaN();
  return distance_sum / static_cast<double>(matches);
}

ClearMotCounts ClearMot::add_frame(std::span<const LabelledPoint> truth, std::span<const LabelledPoint> tracks) {
  const std::size_t nt = tracks.size(), ng = truth.size();
  std::vector<int> track_match(nt, -1);  // truth index per track
  std::vector<char> truth_taken(ng, 0);
  auto dist = [&](std::size_t i, std::size_t j) { return (tracks[i].p - truth[j].p).norm(); };

  // 1. Previous matches still valid.
  for (const auto& [track_id, truth_id] : previous_) {
    std::size_t i = nt, j = ng;
    for (std::size_t a = 0; a < nt; ++a)
      if (tracks[a].id == track_id) { i = a; break; }
    for (std::size_t b = 0; b < ng; ++b)
      if (truth[b].id == truth_id) { j = b; break; }
    if (i == nt || j == ng || track_match[i] >= 0 || truth_taken[j]) continue;
    if (dist(i, j) < threshold_) {
      track_match[i] = static_cast<int>(j);
      truth_taken[j] = 1;
    }
  }
  // 2. Minimum-cost matching of the rest (already matched ones cannot be chosen).
  if (nt > 0 && ng > 0) {
    constexpr double kBlocked = 99999.0;
    std::vector<double> cost(nt * ng);
    for (std::size_t i = 0; i < nt; ++i)
      for (std::size_t j = 0; j < ng; ++j)
        cost[i * ng + j] = (track_match[i] < 0 && !truth_taken[j]) ? dist(i, j) : kBlocked;
    estimation::people::HungarianSolver solver(nt, ng);
    std::vector<int> a(nt, -1);
    solver.solve(cost, nt, ng, a);
    for (std::size_t i = 0; i < nt; ++i) {
      if (a[i] < 0) continue;
      const auto j = static_cast<std::size_t>(a[i]);
      if (cost[i * ng + j] < threshold_) {
        track_match[i] = a[i];
        truth_taken[j] = 1;
      }
    }
  }
  // 3–4. Counts.
  ClearMotCounts f;
  f.objects = ng;
  last_.clear();
  for (std::size_t j = 0; j < ng; ++j)
    if (!truth_taken[j]) ++f.misses;
  for (std::size_t i = 0; i < nt; ++i) {
    if (track_match[i] < 0) {
      ++f.false_positives;
      continue;
    }
    const auto j = static_cast<std::size_t>(track_match[i]);
    ++f.matches;
    f.distance_sum += dist(i, j);
    bool id_switch = false;
    const auto it = previous_.find(tracks[i].id);
    if (it != previous_.end()) {
      id_switch = it->second != truth[j].id;
    } else {
      for (const auto& kv : previous_) id_switch = id_switch || kv.second == truth[j].id;
    }
    if (id_switch) ++f.id_switches; else ++f.correct;
    last_.push_back({tracks[i].id, truth[j].id, dist(i, j), id_switch});
  }
  // 5. Previous-match table.
  for (auto it = previous_.begin(); it != previous_.end();) {
    bool shared = false;
    for (std::size_t i = 0; i < nt && !shared; ++i) {
      if (track_match[i] < 0) continue;
      shared = it->first == tracks[i].id || it->second == truth[static_cast<std::size_t>(track_match[i])].id;
    }
    it = shared ? previous_.erase(it) : std::next(it);
  }
  for (std::size_t i = 0; i < nt; ++i)
    if (track_match[i] >= 0) previous_[tracks[i].id] = truth[static_cast<std::size_t>(track_match[i])].id;
  totals_ += f;
  return f;
}

}  // namespace carenav::tracking_metrics
