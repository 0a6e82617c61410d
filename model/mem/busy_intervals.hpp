// The busy time of one DDR channel: disjoint intervals [start, end) in units of
// the simulator's time resolution, sorted and merged where they touch.
//
// book() gives a request the first gap at or after its arrival long enough for
// it. A loosely timed initiator books a whole transfer ahead of simulated time,
// and a second stream then fills the first's gaps, so bookings are mostly
// monotone runs: each run appends, or inserts at a point that only moves
// forward. The intervals live in a gap buffer (one vector with a movable hole
// at the last insertion point), so such a run costs O(1) a booking with no
// allocation once the vector has grown, where a tree allocates a node per
// booking and a plain vector moves its tail on every insertion in the middle.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace clothsoc::model {

class BusyIntervals {
public:
  struct Interval {
    std::uint64_t start, end;
  };

  // Books `length` units at the first time >= arrival at which the channel is
  // free for that long, and returns the end of the booking. Intervals that end
  // at or before `now` are forgotten first (nothing can arrive before now).
  std::uint64_t book(std::uint64_t now, std::uint64_t arrival, std::uint64_t length);

  // Nothing booked ends after `now` (what ended before it is forgotten).
  bool idle_after(std::uint64_t now) {
    forget_before(now);
    return size() == 0;
  }

  // The intervals still remembered, in order (for tests).
  std::vector<Interval> intervals() const;
  std::size_t size() const { return live() - head_; }

private:
  std::size_t live() const { return v_.size() - (gap_end_ - gap_begin_); }
  Interval& at(std::size_t i) { return v_[i < gap_begin_ ? i : i + (gap_end_ - gap_begin_)]; }
  const Interval& at(std::size_t i) const { return v_[i < gap_begin_ ? i : i + (gap_end_ - gap_begin_)]; }
  void move_gap_to(std::size_t i);
  void insert(std::size_t i, const Interval& x);
  void erase(std::size_t i);
  void forget_before(std::uint64_t now);

  std::vector<Interval> v_;
  std::size_t gap_begin_ = 0, gap_end_ = 0; // the hole, physical indices into v_
  std::size_t head_ = 0;                    // logical intervals before it are forgotten
};

} // namespace clothsoc::model
