#pragma once
// Real-time loop statistics of one process: period jitter (wake time - deadline), deadline
// overruns, compute time per period, message age and transit per input, samples missing or stale.
// Written by each agent to records/<name>.loop.json and gathered into summary.json.

#include <algorithm>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace ftc {

/// p50 / p99 / max of a sample set (nearest-rank percentiles).
struct Percentiles {
  double p50 = 0.0;
  double p99 = 0.0;
  double max = 0.0;
  std::size_t count = 0;
};
Percentiles ComputePercentiles(std::vector<double> values);

class LoopStats {
 public:
  /// Makes room for `periods` periods up front, so that no period of the loop grows a vector.
  /// Growth doubles a vector at periods 256, 512, 1024, ...: with mlockall every new page is
  /// faulted in there, and an agent host's 10 followers each grew about 7 vectors in the same
  /// period, 0.5 to 1.2 ms late (a 1 kHz run's overruns clustered at those periods).
  void Reserve(std::size_t periods) {
    periods_ = periods;
    jitter_us_.reserve(periods);
    wait_us_.reserve(periods);
    compute_us_.reserve(periods);
    late_periods_.reserve(periods);
    isolated_.reserve(kEpisodeRoom);
    late_indices_.reserve(inputs_.size() * (periods + 1));
    for (auto& [name, c] : inputs_) ReserveChannel(c);
  }
  /// One period: wake lateness, time spent waiting for this period's inputs (the input
  /// window), compute time after them, and whether the work ended after the next deadline.
  void Period(double jitter_us, double wait_us, double compute_us, bool overrun) {
    jitter_us_.push_back(jitter_us);
    wait_us_.push_back(wait_us);
    compute_us_.push_back(compute_us);
    overruns_ += overrun ? 1 : 0;
    if (late_indices_.size() > period_late_from_)  // this period's late inputs: from period_late_from_ on
      late_periods_.emplace_back(static_cast<long long>(jitter_us_.size()) - 1, period_late_from_);
    period_late_from_ = late_indices_.size();
  }
  /// How one input served a period: its own period's sample (on time), an earlier period's
  /// sample carried to t_k (late, counted as "stale"), or nothing usable (missing: never
  /// received, or older than --stale-after, so not used at all).
  enum class InputStatus { kOnTime, kLate, kMissing };
  /// One input this period: the age of the sample used (ignored when missing), its status,
  /// and the number of samples of this input rejected so far (failed their check).
  void Input(const std::string& name, double age_us, InputStatus status, long long rejected = 0) {
    Channel& c = ChannelOf(name);
    if (status != InputStatus::kMissing) c.age_us.push_back(age_us);
    c.stale += status == InputStatus::kLate ? 1 : 0;
    c.missing += status == InputStatus::kMissing ? 1 : 0;
    c.rejected = std::max(c.rejected, rejected);
    if (status != InputStatus::kOnTime) late_indices_.push_back(c.index);
    // Outages: runs of periods in which the input was missing, i.e. the link was absent (a
    // sample older than --stale-after is not used: the period runs without that link).
    const auto k = static_cast<long long>(jitter_us_.size());  // the period being accounted
    const bool out = status == InputStatus::kMissing;
    if (out && (c.outages.empty() || c.outages.back().second >= 0)) c.outages.emplace_back(k, -1);
    if (!out && !c.outages.empty() && c.outages.back().second < 0) c.outages.back().second = k;
  }
  /// The transit of a sample of input `name` held for the first time: its arrival minus its
  /// send stamp [us], both wall clocks (negative or skewed where two machines' clocks differ).
  /// At most one per period and input, so Reserve's room suffices.
  void Transit(const std::string& name, double transit_us) { ChannelOf(name).transit_us.push_back(transit_us); }
  /// The plant's controls: how late a sample arrived [us] after the instant it was due (negative:
  /// early), on this machine's clock alone. A sample per period and input, and a few more (a
  /// lead's first periods, a resent or stray one): Reserve leaves room for kExtraSamples more.
  void Lateness(const std::string& name, double late_us) {
    Channel& c = ChannelOf(name);
    if (c.lateness_us.capacity() == 0) c.lateness_us.reserve(periods_ + kExtraSamples);  // the first only
    c.lateness_us.push_back(late_us);
  }
  /// What a period changed about the follower's reach of the leader (Isolated), to say once.
  enum class Reach { kUnchanged, kCutOff, kBack };
  /// This period the follower had no usable leader sample and no usable neighbour estimate
  /// (`isolated`): it is cut off and only predicts its estimate (observer.h). kCutOff when the
  /// period starts such a run; kBack at the first period after one, which closes it.
  Reach Isolated(bool isolated) {
    const auto k = static_cast<long long>(jitter_us_.size());
    const bool open = !isolated_.empty() && isolated_.back().second < 0;
    if (isolated && !open) {
      isolated_.emplace_back(k, -1);
      return Reach::kCutOff;
    }
    if (!isolated && open) {
      isolated_.back().second = k;
      return Reach::kBack;
    }
    return Reach::kUnchanged;
  }
  /// The scheduling policy granted ("fifo", "refused", "normal") and a note saying it in words.
  void SetScheduling(const std::string& policy, const std::string& note) {
    scheduling_ = policy;
    note_ = note;
  }
  [[nodiscard]] nlohmann::json ToJson(double rate_hz) const;
  /// The per-period timeline as CSV: k, wake lateness, input wait and compute time [us], and
  /// the inputs that were late or missing in that period (space-separated, empty if none).
  [[nodiscard]] std::string TimelineCsv() const;

 private:
  /// Lateness samples beyond one per period that Reserve makes room for.
  static constexpr std::size_t kExtraSamples = 64;
  /// Outage and isolation episodes per input that Reserve makes room for; beyond them a run of
  /// a link that flaps this often grows its list (an allocation in that period).
  static constexpr std::size_t kEpisodeRoom = 256;
  struct Channel {
    std::uint32_t index = 0;  ///< in names_: the order the inputs first came
    std::vector<double> age_us;
    std::vector<double> transit_us;
    std::vector<double> lateness_us;
    long long stale = 0;
    long long missing = 0;
    long long rejected = 0;
    std::vector<std::pair<long long, long long>> outages;  ///< [first missing period, first back) (-1: not back)
  };
  /// The input's channel; a new one (the first period only) gets its room: its samples, its
  /// episodes, and a late mark in every period.
  Channel& ChannelOf(const std::string& name) {
    auto [it, fresh] = inputs_.try_emplace(name);
    if (fresh) {
      it->second.index = static_cast<std::uint32_t>(names_.size());
      names_.push_back(name);
      ReserveChannel(it->second);
      late_indices_.reserve(late_indices_.capacity() + periods_ + 1);
    }
    return it->second;
  }
  void ReserveChannel(Channel& c) const {
    c.age_us.reserve(periods_);
    c.transit_us.reserve(periods_);
    c.outages.reserve(kEpisodeRoom);
  }
  std::vector<std::pair<long long, long long>> isolated_;  ///< runs of isolated periods, as outages
  std::vector<double> jitter_us_;
  std::vector<double> wait_us_;
  std::vector<double> compute_us_;
  long long overruns_ = 0;
  std::map<std::string, Channel> inputs_;
  std::size_t periods_ = 0;         ///< Reserve's: each input's ages get room for as many
  std::vector<std::string> names_;  ///< each input's name, by Channel::index
  /// The late or missing inputs of every period, as channel indices, period after period; a
  /// period with any is in late_periods_ as (period index, its first entry here). Numbers, not
  /// names: a period that accounts a late input allocates nothing (Reserve's room).
  std::vector<std::uint32_t> late_indices_;
  std::size_t period_late_from_ = 0;  ///< where the period being accounted starts in late_indices_
  std::vector<std::pair<long long, std::size_t>> late_periods_;
  std::string scheduling_;
  std::string note_;
};

}  // namespace ftc
