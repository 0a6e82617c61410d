// BusyIntervals (a DDR channel's busy time) against the plain statement of its
// rule, written here with a std::map: a request takes the first gap at or
// after its arrival long enough for it; touching intervals merge; what ended
// before now is forgotten. The same ends, the same intervals, for bookings in
// order, in monotone runs (one stream filling another's gaps, as loosely timed
// DMA does) and at random.
#include "model/mem/busy_intervals.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <iterator>
#include <map>
#include <random>
#include <vector>

namespace {

using clothsoc::model::BusyIntervals;

class Reference {
public:
  std::uint64_t book(std::uint64_t now, std::uint64_t arrival, std::uint64_t length) {
    while (!m_.empty() && m_.begin()->second <= now) {
      m_.erase(m_.begin());
    }
    std::uint64_t t = arrival;
    auto it = m_.upper_bound(t);
    if (it != m_.begin()) {
      t = std::max(t, std::prev(it)->second);
    }
    while (it != m_.end() && it->first < t + length) {
      t = std::max(t, it->second);
      ++it;
    }
    std::uint64_t start = t, stop = t + length;
    auto prev = m_.lower_bound(t);
    if (prev != m_.begin() && std::prev(prev)->second == t) {
      start = std::prev(prev)->first;
      m_.erase(std::prev(prev));
    }
    if (auto next = m_.find(t + length); next != m_.end()) {
      stop = next->second;
      m_.erase(next);
    }
    m_[start] = stop;
    return t + length;
  }
  std::vector<BusyIntervals::Interval> intervals(std::uint64_t now) const {
    std::vector<BusyIntervals::Interval> out;
    for (const auto& [s, e] : m_) {
      if (e > now) {
        out.push_back({s, e});
      }
    }
    return out;
  }

private:
  std::map<std::uint64_t, std::uint64_t> m_;
};

bool operator==(const BusyIntervals::Interval& a, const BusyIntervals::Interval& b) {
  return a.start == b.start && a.end == b.end;
}

// Drives both with the same requests and compares every answer.
struct Pair {
  BusyIntervals fast;
  Reference slow;
  std::uint64_t now = 0;
  void book(std::uint64_t arrival, std::uint64_t length) {
    ASSERT_EQ(fast.book(now, arrival, length), slow.book(now, arrival, length))
        << "now " << now << " arrival " << arrival << " length " << length;
  }
  void same_intervals() {
    std::vector<BusyIntervals::Interval> f = fast.intervals();
    f.erase(std::remove_if(f.begin(), f.end(), [&](const BusyIntervals::Interval& i) { return i.end <= now; }),
            f.end());
    const std::vector<BusyIntervals::Interval> s = slow.intervals(now);
    ASSERT_EQ(f.size(), s.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      EXPECT_TRUE(f[i] == s[i]) << "interval " << i;
    }
  }
};

TEST(ModelBusyIntervals, InOrderBookingsAppendAndMerge) {
  Pair p;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    p.book(k * 100, k % 3 == 0 ? 100 : 27); // some touch the next, some leave gaps
  }
  p.same_intervals();
  EXPECT_LT(p.fast.size(), 1000u); // touching ones merged
}

TEST(ModelBusyIntervals, ASecondStreamFillsTheFirstsGaps) {
  for (std::uint64_t spacing : {30u, 160u, 1000u}) {
    Pair p;
    for (int pass = 0; pass < 4; ++pass) {
      const std::uint64_t t0 = p.now;
      for (std::uint64_t k = 0; k < 3000; ++k) {
        p.book(t0 + k * spacing, 27); // the first stream, booked ahead
      }
      for (std::uint64_t k = 0; k < 3000; ++k) {
        p.book(t0 + 5 + k * spacing, 27); // the second, over the same time
      }
      p.same_intervals();
      p.now = t0 + 3000 * spacing * 2; // the pass is over: all of it forgotten
      p.book(p.now, 1);
      p.same_intervals();
    }
  }
}

TEST(ModelBusyIntervals, RandomRequestsGetTheSameAnswers) {
  std::mt19937_64 rng(12345);
  for (int round = 0; round < 20; ++round) {
    Pair p;
    for (int i = 0; i < 4000; ++i) {
      const unsigned kind = static_cast<unsigned>(rng() % 10);
      if (kind == 0) {
        p.now += rng() % 500; // time passes
      }
      const std::uint64_t arrival = p.now + rng() % (kind < 5 ? 200 : 5000);
      const std::uint64_t length = 1 + rng() % (kind % 2 == 0 ? 10 : 300);
      p.book(arrival, length);
      if (i % 500 == 0) {
        p.same_intervals();
      }
    }
    p.same_intervals();
  }
}

TEST(ModelBusyIntervals, IdleAfterNowOnlyWhenEverythingEnded) {
  BusyIntervals b;
  EXPECT_TRUE(b.idle_after(0));
  EXPECT_EQ(b.book(0, 10, 5), 15u);
  EXPECT_FALSE(b.idle_after(14));
  EXPECT_TRUE(b.idle_after(15));
  EXPECT_EQ(b.size(), 0u);
}

} // namespace
