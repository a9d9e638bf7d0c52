#include "carenav/estimation/people/gm_phd_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace carenav::estimation::people {
namespace {

PhdConfig validated(const PhdConfig& c) {
  Validator v;
  c.validate(v);
  throw_if_invalid(v, "people.phd");
  return c;
}

bool probability(double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; }

}  // namespace

void PhdConfig::validate(Validator& v) const {
  v.check(std::isfinite(process_noise) && process_noise > 0.0, "process_noise", process_noise, "must be > 0");
  v.check(probability(p_survival) && p_survival > 0.0, "p_survival", p_survival, "must be in (0, 1]");
  v.check(probability(p_detect), "p_detect", p_detect, "must be in [0, 1]");
  v.check(std::isfinite(clutter_intensity) && clutter_intensity > 0.0, "clutter_intensity", clutter_intensity,
          "must be > 0");
  v.check(std::isfinite(birth_weight) && birth_weight > 0.0 && birth_weight <= 1.0, "birth_weight", birth_weight,
          "must be in (0, 1]");
  v.check(std::isfinite(birth_velocity_sigma) && birth_velocity_sigma > 0.0, "birth_velocity_sigma",
          birth_velocity_sigma, "must be > 0");
  v.check(std::isfinite(birth_gate) && birth_gate > 0.0, "birth_gate", birth_gate, "must be > 0");
  v.check(std::isfinite(update_gate) && update_gate > 0.0, "update_gate", update_gate, "must be > 0");
  v.check(std::isfinite(gate_distance) && gate_distance > 0.0, "gate_distance", gate_distance, "must be > 0");
  v.check(std::isfinite(prune_threshold) && prune_threshold > 0.0 && prune_threshold < birth_weight,
          "prune_threshold", prune_threshold, "must be > 0 and < birth_weight");
  v.check(std::isfinite(merge_threshold) && merge_threshold >= 0.0, "merge_threshold", merge_threshold,
          "must be >= 0");
  v.check(std::isfinite(extract_threshold) && extract_threshold > 0.0, "extract_threshold", extract_threshold,
          "must be > 0");
  v.check(std::isfinite(keep_threshold) && keep_threshold > 0.0 && keep_threshold <= extract_threshold,
          "keep_threshold", keep_threshold, "must be in (0, extract_threshold]");
  v.check(std::isfinite(velocity_decay_time) && velocity_decay_time >= 0.0, "velocity_decay_time",
          velocity_decay_time, "must be >= 0 (0: no decay)");
  v.check(std::isfinite(stop_rate) && stop_rate >= 0.0, "stop_rate", stop_rate, "must be >= 0 (0: walking only)");
  if (stop_rate > 0.0) {
    v.check(std::isfinite(start_rate) && start_rate > 0.0, "start_rate", start_rate,
            "must be > 0 with the standing mode (stop_rate > 0)");
    v.check(std::isfinite(standing_process_noise) && standing_process_noise > 0.0, "standing_process_noise",
            standing_process_noise, "must be > 0");
    v.check(std::isfinite(standing_decay_time) && standing_decay_time > 0.0, "standing_decay_time",
            standing_decay_time, "must be > 0");
  }
  v.check(std::isfinite(min_variance) && min_variance > 0.0, "min_variance", min_variance, "must be > 0");
  v.check(max_components >= 1 && max_components <= 16384, "max_components", max_components, "must be in [1, 16384]");
  v.check(max_measurements >= 1 && max_measurements <= 16384, "max_measurements", max_measurements,
          "must be in [1, 16384]");
  v.check(max_births >= 0 && max_births <= 16384, "max_births", max_births, "must be in [0, 16384]");
  v.check(max_pairs_per_component >= 1 && max_pairs_per_component <= 64, "max_pairs_per_component",
          max_pairs_per_component, "must be in [1, 64]");
}

GmPhdFilter::GmPhdFilter(const PhdConfig& config) : config_(validated(config)) {
  modes_ = modes(config_);
  const auto J = static_cast<std::size_t>(config_.max_components);
  const auto B = static_cast<std::size_t>(config_.max_births);
  const auto work = J * modes_ * (1 + static_cast<std::size_t>(config_.max_pairs_per_component)) + B;
  comps_.resize(predicted_capacity(config_));
  work_.resize(work);
  work_meas_.resize(work);
  meas_sum_.resize(static_cast<std::size_t>(config_.max_measurements));
  births_.resize(B);
  order_.resize(work);
  used_.resize(work);
  by_x_.resize(work);
  members_.resize(work);
  tracks_.resize(J);
  prev_labels_.resize(J);
  const double sv = config_.birth_velocity_sigma * config_.birth_velocity_sigma;
  birth_P_template_.diagonal() << 0.04, 0.04, sv, sv;
}

void GmPhdFilter::reset() {
  count_ = 0;
  track_count_ = 0;
  prev_count_ = 0;
  next_label_ = 1;
  stats_ = {};
}

bool GmPhdFilter::add_component(double w, const Vector4& m, const Matrix4& P, std::uint32_t label,
                                std::uint8_t mode) {
  if (!std::isfinite(w) || w <= 0.0 || !m.allFinite()) {
    ++stats_.non_finite_dropped;
    return false;
  }
  if (count_ >= static_cast<std::size_t>(config_.max_components)) {
    ++stats_.capped;
    return false;
  }
  PhdComponent& c = comps_[count_++];
  c.w = w;
  c.m = m;
  c.P = P;
  c.mode = mode < modes_ ? mode : 0;
  c.label = label != 0 ? label : next_label_++;
  if (label >= next_label_) next_label_ = label + 1;
  sanitise(c);
  return true;
}

bool GmPhdFilter::sanitise(PhdComponent& c) {
  if (repair_covariance(c.P, config_.min_variance, birth_P_template_)) return true;
  ++stats_.covariance_repairs;
  return false;
}

void GmPhdFilter::predict(double dt) {
  const double ps = config_.p_survival;
  last_dt_ = std::isfinite(dt) && dt > 0.0 ? dt : 0.0;
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    for (std::size_t i = 0; i < count_; ++i) comps_[i].w *= ps;
    return;
  }
  const Matrix4 Q = cv_process_noise(dt, config_.process_noise);
  if (modes_ == 1) {
    for (std::size_t i = 0; i < count_; ++i) {
      PhdComponent& c = comps_[i];
      c.w *= ps;
      cv_predict(c.m, c.P, dt, Q);
    }
    return;
  }
  // Jump-Markov prediction: each component stays in its mode (comps_[i]) and
  // switches (comps_[n + i]), each then moves under its new mode's dynamics. A
  // second prediction without an update between finds no room for the copies
  // (the mixture already holds both modes): it only moves the components.
  const Matrix4 Qs = cv_process_noise(dt, config_.standing_process_noise);
  const double a = std::exp(-dt / config_.standing_decay_time);
  Matrix4 Fs = Matrix4::Identity();  // v' = a v, p' = p + τ(1 − a) v: the integral of the decaying velocity
  Fs(0, 2) = Fs(1, 3) = config_.standing_decay_time * (1.0 - a);
  Fs(2, 2) = Fs(3, 3) = a;
  const double p_stop = -std::expm1(-config_.stop_rate * dt);
  const double p_start = -std::expm1(-config_.start_rate * dt);
  auto move = [&](PhdComponent& c) {
    if (c.mode == 0) {
      cv_predict(c.m, c.P, dt, Q);
    } else {
      c.m = Fs * c.m;
      c.P = Fs * c.P * Fs.transpose() + Qs;
    }
  };
  const std::size_t n = count_;
  if (2 * n > comps_.size()) {
    for (std::size_t i = 0; i < n; ++i) {
      comps_[i].w *= ps;
      move(comps_[i]);
    }
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    PhdComponent& stay = comps_[i];
    PhdComponent& change = comps_[n + i];
    const double p_switch = stay.mode == 0 ? p_stop : p_start;
    change = stay;
    change.mode = static_cast<std::uint8_t>(1 - stay.mode);
    change.w *= ps * p_switch;
    stay.w *= ps * (1.0 - p_switch);
    move(stay);
    move(change);
  }
  count_ = 2 * n;
}

void GmPhdFilter::update(std::span<const Measurement> measurements, std::span<const Measurement> birth_candidates,
                         std::span<const double> p_detect, std::span<const double> birth_weights) {
  ++stats_.steps;
  const std::size_t J = count_;
  const double gd2 = config_.gate_distance * config_.gate_distance;

  // Measurement-driven births: candidates no predicted component (nor an earlier birth) explains.
  std::size_t nb = 0;
  for (std::size_t bi = 0; bi < birth_candidates.size(); ++bi) {
    const Measurement& d = birth_candidates[bi];
    if (!d.z.allFinite() || !d.R.allFinite()) continue;
    bool explained = false;
    auto explains = [&](const PhdComponent& c) {
      const Eigen::Vector2d dz = d.z - c.m.head<2>();
      if (dz.squaredNorm() > gd2) return false;
      const Eigen::Matrix2d S = c.P.topLeftCorner<2, 2>() + d.R;
      const double det = S.determinant();
      if (!(det > 0.0)) return false;
      return dz.dot(S.inverse() * dz) <= config_.birth_gate;
    };
    for (std::size_t i = 0; i < J && !explained; ++i) explained = explains(comps_[i]);
    for (std::size_t i = 0; i < nb && !explained; ++i) explained = explains(births_[i]);
    if (explained) continue;
    if (nb >= births_.size()) {
      ++stats_.births_dropped;
      continue;
    }
    PhdComponent& b = births_[nb++];
    const double bw = bi < birth_weights.size() ? birth_weights[bi] : config_.birth_weight;
    b.w = std::isfinite(bw) && bw > 0.0 ? std::min(bw, 1.0) : config_.birth_weight;
    b.m << d.z.x(), d.z.y(), 0.0, 0.0;
    b.P = birth_P_template_;
    b.P.topLeftCorner<2, 2>() = d.R;
    b.mode = 0;  // walking, with the birth velocity's spread; the next prediction adds the standing copy
    b.label = next_label_++;
    if (next_label_ == 0) next_label_ = 1;
    ++stats_.births;
  }

  // Missed-detection copies.
  std::size_t nz = measurements.size();
  if (nz > meas_sum_.size()) {
    stats_.measurements_dropped += nz - meas_sum_.size();
    nz = meas_sum_.size();
  }
  auto pd_of = [&](std::size_t i) {
    if (i >= p_detect.size()) return config_.p_detect;
    const double p = p_detect[i];
    return std::isfinite(p) ? std::clamp(p, 0.0, 1.0) : config_.p_detect;
  };
  const double decay =
      config_.velocity_decay_time > 0.0 ? std::exp(-last_dt_ / config_.velocity_decay_time) : 1.0;
  std::size_t k = 0;
  for (std::size_t i = 0; i < J; ++i) {
    PhdComponent& u = work_[k];
    u = comps_[i];
    u.w *= 1.0 - pd_of(i);
    if (decay < 1.0) {  // v' = a·v: P' = A P Aᵀ with A = diag(1, 1, a, a)
      u.m.tail<2>() *= decay;
      u.P.bottomRows<2>() *= decay;
      u.P.rightCols<2>() *= decay;
    }
    work_meas_[k] = -1;
    ++k;
  }
  std::fill(meas_sum_.begin(), meas_sum_.begin() + static_cast<std::ptrdiff_t>(nz), 0.0);

  // Detected copies, one per gated (component, measurement) pair.
  const double norm = 1.0 / (2.0 * std::numbers::pi);
  const auto max_pairs = static_cast<std::size_t>(config_.max_pairs_per_component);
  for (std::size_t i = 0; i < J; ++i) {
    const double pd = pd_of(i);
    if (pd <= 0.0) continue;
    const PhdComponent& c = comps_[i];
    const Eigen::Vector2d Hm = c.m.head<2>();
    const Eigen::Matrix2d Ppos = c.P.topLeftCorner<2, 2>();
    std::size_t pairs = 0;
    for (std::size_t j = 0; j < nz; ++j) {
      const Measurement& z = measurements[j];
      const Eigen::Vector2d dz = z.z - Hm;
      if (!(dz.squaredNorm() <= gd2)) continue;  // also rejects NaN
      const Eigen::Matrix2d S = Ppos + z.R;
      const double det = S.determinant();
      if (!(det > 0.0) || !std::isfinite(det)) continue;
      const Eigen::Matrix2d Sinv = S.inverse();
      const double d2 = dz.dot(Sinv * dz);
      if (!(d2 <= config_.update_gate)) continue;
      if (pairs >= max_pairs) {
        ++stats_.pairs_dropped;
        continue;
      }
      ++pairs;
      const Matrix42 K = c.P.leftCols<2>() * Sinv;
      Matrix4 IKH = Matrix4::Identity();
      IKH.leftCols<2>() -= K;
      PhdComponent& u = work_[k];
      u.m = c.m + K * dz;
      u.P = IKH * c.P * IKH.transpose() + K * z.R * K.transpose();  // Joseph form: stays PD
      u.w = pd * c.w * norm / std::sqrt(det) * std::exp(-0.5 * d2);
      u.label = c.label;
      u.mode = c.mode;
      work_meas_[k] = static_cast<int>(j);
      meas_sum_[j] += u.w;
      ++k;
    }
  }
  for (std::size_t q = J; q < k; ++q) {
    const auto j = static_cast<std::size_t>(work_meas_[q]);
    const double s = measurements[j].clutter_scale;
    const double kappa = config_.clutter_intensity * (std::isfinite(s) && s > 0.0 ? s : 1.0);
    work_[q].w /= kappa + meas_sum_[j];
  }
  for (std::size_t b = 0; b < nb; ++b) {
    work_[k] = births_[b];
    work_meas_[k] = -1;
    ++k;
  }
  prune_merge_cap(k);
}

void GmPhdFilter::prune_merge_cap(std::size_t n) {
  std::size_t m = 0;
  for (std::size_t q = 0; q < n; ++q) {
    const PhdComponent& c = work_[q];
    if (!std::isfinite(c.w) || !c.m.allFinite()) {
      ++stats_.non_finite_dropped;
      continue;
    }
    if (c.w < config_.prune_threshold) {
      ++stats_.pruned;
      continue;
    }
    order_[m++] = static_cast<std::uint32_t>(q);
    used_[q] = 0;
  }
  std::sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(m), [&](std::uint32_t a, std::uint32_t b) {
    if (work_[a].w != work_[b].w) return work_[a].w > work_[b].w;
    return a < b;
  });
  const double gd2 = config_.gate_distance * config_.gate_distance;
  // Candidates by x: a reference looks only at those whose x can pass its gates
  // (below), and takes its members in weight order, as a scan over all would.
  for (std::size_t r = 0; r < m; ++r) by_x_[r] = {work_[order_[r]].m.x(), static_cast<std::uint32_t>(r)};
  std::sort(by_x_.begin(), by_x_.begin() + static_cast<std::ptrdiff_t>(m));
  const auto by_x_end = by_x_.begin() + static_cast<std::ptrdiff_t>(m);
  std::size_t out = 0;
  bool capped = false;
  double total = 0.0;
  for (std::size_t a = 0; a < m; ++a) {
    const std::uint32_t i = order_[a];
    if (used_[i]) continue;
    used_[i] = 1;
    if (out >= static_cast<std::size_t>(config_.max_components)) {
      ++stats_.capped;
      capped = true;
      continue;
    }
    PhdComponent ref = work_[i];
    if (!repair_covariance(ref.P, config_.min_variance, birth_P_template_)) ++stats_.covariance_repairs;
    const Matrix4 Pinv = ref.P.llt().solve(Matrix4::Identity());
    // Members (their ranks, lighter than the reference), then the merged mean in rank order.
    // dᵀP⁻¹d ≥ dx²/Pxx for any d (Cauchy–Schwarz), so a member has |dx| ≤ √(U·Pxx), and
    // |dx| ≤ gate_distance; widened by 0.1 % against rounding in P⁻¹.
    const double window =
        std::min(config_.gate_distance, std::sqrt(config_.merge_threshold * ref.P(0, 0))) * 1.001 + 1e-9;
    std::size_t members = 0;
    const auto lo = std::lower_bound(by_x_.begin(), by_x_end, std::pair{ref.m.x() - window, std::uint32_t{0}});
    for (auto it = lo; it != by_x_end && it->first <= ref.m.x() + window; ++it) {
      if (it->second <= a) continue;
      const std::uint32_t j = order_[it->second];
      if (used_[j]) continue;
      if (work_[j].mode != ref.mode) continue;  // the modes stay apart: each is one hypothesis of the motion
      const Vector4 d = work_[j].m - ref.m;
      if (d.head<2>().squaredNorm() > gd2) continue;
      if (d.dot(Pinv * d) > config_.merge_threshold) continue;
      used_[j] = 1;
      members_[members++] = it->second;
    }
    std::sort(members_.begin(), members_.begin() + static_cast<std::ptrdiff_t>(members));
    double W = ref.w;
    Vector4 wm = ref.w * ref.m;
    for (std::size_t k = 0; k < members; ++k) {
      const PhdComponent& c = work_[order_[members_[k]]];
      W += c.w;
      wm += c.w * c.m;
    }
    PhdComponent& o = comps_[out++];
    o.label = ref.label;
    o.mode = ref.mode;
    o.w = W;
    if (members == 0) {
      o.m = ref.m;
      o.P = ref.P;
    } else {
      o.m = wm / W;
      const Vector4 dr = o.m - ref.m;
      Matrix4 P = ref.w * (ref.P + dr * dr.transpose());
      for (std::size_t k = 0; k < members; ++k) {
        const PhdComponent& c = work_[order_[members_[k]]];
        const Vector4 d = o.m - c.m;
        P += c.w * (c.P + d * d.transpose());
      }
      o.P = P / W;
      stats_.merged += members;
      sanitise(o);
    }
    total += o.w;
  }
  count_ = out;
  stats_.cap_active = capped;
  stats_.total_weight = total;
}

std::span<const PersonTrack> GmPhdFilter::extract() {
  prev_count_ = track_count_;
  for (std::size_t i = 0; i < track_count_; ++i) prev_labels_[i] = tracks_[i].label;  // ascending
  track_count_ = 0;
  const std::size_t n = count_;
  for (std::size_t i = 0; i < n; ++i) order_[i] = static_cast<std::uint32_t>(i);
  std::sort(order_.begin(), order_.begin() + static_cast<std::ptrdiff_t>(n), [&](std::uint32_t a, std::uint32_t b) {
    if (comps_[a].label != comps_[b].label) return comps_[a].label < comps_[b].label;
    if (comps_[a].w != comps_[b].w) return comps_[a].w > comps_[b].w;
    return a < b;
  });
  std::size_t g = 0;
  while (g < n) {
    const PhdComponent& head = comps_[order_[g]];  // heaviest of its label
    double mass = 0.0;
    std::size_t e = g;
    while (e < n && comps_[order_[e]].label == head.label) mass += comps_[order_[e++]].w;
    const bool was_track = std::binary_search(prev_labels_.begin(),
                                              prev_labels_.begin() + static_cast<std::ptrdiff_t>(prev_count_), head.label);
    const double threshold = was_track ? config_.keep_threshold : config_.extract_threshold;
    if (mass > threshold && head.m.allFinite() && head.P.allFinite() &&
        track_count_ < tracks_.size()) {
      PersonTrack& t = tracks_[track_count_++];
      t.label = head.label;
      t.weight = std::min(1.0, mass);
      const PhdComponent* other = nullptr;  // the heaviest of the other mode, if any
      for (std::size_t q = g + 1; q < e && modes_ == 2; ++q) {
        if (comps_[order_[q]].mode != head.mode) {
          other = &comps_[order_[q]];
          break;
        }
      }
      if (other == nullptr || !other->m.allFinite() || !other->P.allFinite()) {
        t.p = head.m.head<2>();
        t.v = head.m.tail<2>();
        t.cov = head.P;
        t.p_standing = head.mode == 1 ? 1.0 : 0.0;
      } else {  // moment-matched: the mean and spread of the two motion hypotheses
        const double W = head.w + other->w;
        const Vector4 m = (head.w * head.m + other->w * other->m) / W;
        const Vector4 dh = head.m - m, d_o = other->m - m;
        t.p = m.head<2>();
        t.v = m.tail<2>();
        t.cov = (head.w * (head.P + dh * dh.transpose()) + other->w * (other->P + d_o * d_o.transpose())) / W;
        t.p_standing = (head.mode == 1 ? head.w : other->w) / W;
      }
    }
    g = e;
  }
  return tracks();
}

}  // namespace carenav::estimation::people
