#pragma once
// One real-time period of an agent host's followers on one loop thread (agent_host.h): each on
// its own schedule, none held back by another whose inputs are late. A template over the node
// and the bus so that the schedule is tested with fakes (dds/tests/serve_period_test.cc).

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

namespace ftc::bus {

/// Period k of the nodes `pending` (indices into `nodes`): whichever is due (its deadline
/// passed) and ready (every input there) or out of time (its window ended) is stepped, in
/// order of index; otherwise the thread sleeps until one becomes ready or the next deadline
/// or window end. So a node whose inputs are late holds back no other; each one's lateness is
/// counted from its deadline to when the loop first found it due, its wait from then to its
/// step. `ended(f, code)` when node f's loop ends (its step returned a code).
///
/// Node: RealtimeDeadline(k), RealtimeWindowEnd(k) (steady_clock time points),
/// RealtimeInputsFresh(k) (read under the bus mutex) and RealtimeStep(k, late_us, wait_us)
/// returning std::optional<int>. BusT: Lock() and WaitUntil(time_point, predicate), as Bus.
template <typename Node, typename BusT, typename Ended>
void ServePeriod(const std::vector<Node*>& nodes, std::vector<std::size_t> pending, long long k, BusT& bus,
                 Ended ended) {
  using Clock = std::chrono::steady_clock;
  std::vector<Clock::time_point> seen(nodes.size());  // when the loop first found f due
  while (!pending.empty()) {
    const Clock::time_point now = Clock::now();
    Clock::time_point next = Clock::time_point::max();
    bool stepped = false;
    for (auto it = pending.begin(); it != pending.end();) {
      Node& f = *nodes[*it];
      const Clock::time_point deadline = f.RealtimeDeadline(k);
      if (now < deadline) {
        next = std::min(next, deadline);
        ++it;
        continue;
      }
      if (seen[*it] == Clock::time_point{}) seen[*it] = now;
      bool ready = now >= f.RealtimeWindowEnd(k);
      if (!ready) {
        auto lock = bus.Lock();
        ready = f.RealtimeInputsFresh(k);
      }
      if (!ready) {
        next = std::min(next, f.RealtimeWindowEnd(k));
        ++it;
        continue;
      }
      const auto us = [](Clock::duration d) { return std::chrono::duration<double, std::micro>(d).count(); };
      if (auto code = f.RealtimeStep(k, us(seen[*it] - deadline), us(Clock::now() - seen[*it]))) ended(*it, *code);
      it = pending.erase(it);
      stepped = true;
    }
    if (stepped || pending.empty()) continue;
    if (next - now > std::chrono::nanoseconds(0)) {
      bus.WaitUntil(next, [&] {
        for (std::size_t f : pending) {
          if (seen[f] != Clock::time_point{} && nodes[f]->RealtimeInputsFresh(k)) return true;
        }
        return false;
      });
    }
  }
}

}  // namespace ftc::bus
