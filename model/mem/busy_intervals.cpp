#include "model/mem/busy_intervals.hpp"

#include <algorithm>

namespace clothsoc::model {

void BusyIntervals::move_gap_to(std::size_t i) {
  if (i < gap_begin_) {
    const std::size_t n = gap_begin_ - i;
    std::copy_backward(v_.begin() + static_cast<std::ptrdiff_t>(i),
                       v_.begin() + static_cast<std::ptrdiff_t>(gap_begin_),
                       v_.begin() + static_cast<std::ptrdiff_t>(gap_end_));
    gap_begin_ -= n;
    gap_end_ -= n;
  } else if (i > gap_begin_) {
    const std::size_t n = i - gap_begin_;
    std::copy(v_.begin() + static_cast<std::ptrdiff_t>(gap_end_),
              v_.begin() + static_cast<std::ptrdiff_t>(gap_end_ + n),
              v_.begin() + static_cast<std::ptrdiff_t>(gap_begin_));
    gap_begin_ += n;
    gap_end_ += n;
  }
}

void BusyIntervals::insert(std::size_t i, const Interval& x) {
  if (gap_begin_ == gap_end_) {
    // Full: regrow with a hole as large as what is kept, at the insertion point.
    const std::size_t n = live();
    std::vector<Interval> grown(std::max<std::size_t>(16, 2 * n));
    std::copy(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(i), grown.begin());
    const std::size_t tail = n - i;
    std::copy(v_.begin() + static_cast<std::ptrdiff_t>(i), v_.end(), grown.end() - static_cast<std::ptrdiff_t>(tail));
    v_.swap(grown);
    gap_begin_ = i;
    gap_end_ = v_.size() - tail;
  } else {
    move_gap_to(i);
  }
  v_[gap_begin_++] = x;
}

void BusyIntervals::erase(std::size_t i) {
  move_gap_to(i);
  ++gap_end_;
}

void BusyIntervals::forget_before(std::uint64_t now) {
  const std::size_t n = live();
  while (head_ < n && at(head_).end <= now) {
    ++head_;
  }
  if (head_ > 0 && 2 * head_ >= n) {
    // Most of what is kept has ended: turn it into hole (one move, amortised
    // over the bookings that made it).
    move_gap_to(head_);
    gap_begin_ = 0;
    head_ = 0;
  }
}

std::uint64_t BusyIntervals::book(std::uint64_t now, std::uint64_t arrival, std::uint64_t length) {
  forget_before(now);
  const std::size_t n = live();
  std::uint64_t t = arrival;
  if (head_ == n || t >= at(n - 1).end) {
    // At or after the last booking: extend the last interval it touches, or append.
    if (head_ < n && at(n - 1).end == t) {
      at(n - 1).end = t + length;
    } else {
      insert(n, {t, t + length});
    }
    return t + length;
  }
  // The first interval starting after t; the one before it may still cover t.
  // A stream's bookings move forward, so it is most often just after the hole
  // (where the last one went): look there first, then search.
  std::size_t lo = head_, hi = n;
  if (const std::size_t g = gap_begin_; g > head_ && g < n) {
    if (at(g - 1).start <= t) {
      lo = g;
      for (int probe = 0; probe < 8 && lo < hi && at(lo).start <= t; ++probe) {
        ++lo;
      }
      if (lo < hi && at(lo).start > t) {
        hi = lo;
      }
    } else {
      hi = g;
    }
  }
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (at(mid).start > t) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  std::size_t i = lo;
  if (i > head_) {
    t = std::max(t, at(i - 1).end);
  }
  while (i < n && at(i).start < t + length) {
    t = std::max(t, at(i).end);
    ++i;
  }
  const std::uint64_t end = t + length;
  // [t, end) goes before interval i, merged with the neighbours it touches.
  const bool joins_prev = i > head_ && at(i - 1).end == t;
  const bool joins_next = i < n && at(i).start == end;
  if (joins_prev && joins_next) {
    at(i - 1).end = at(i).end;
    erase(i);
  } else if (joins_prev) {
    at(i - 1).end = end;
  } else if (joins_next) {
    at(i).start = t;
  } else {
    insert(i, {t, end});
  }
  return end;
}

std::vector<BusyIntervals::Interval> BusyIntervals::intervals() const {
  std::vector<Interval> out;
  for (std::size_t i = head_; i < live(); ++i) {
    out.push_back(at(i));
  }
  return out;
}

} // namespace clothsoc::model
