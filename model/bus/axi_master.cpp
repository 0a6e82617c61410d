#include "model/bus/axi_master.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace clothsoc::model {

namespace {

constexpr const char* kMsgType = "/clothsoc/model/axi_master";

// How long a burst may wait for END_REQ or its response before the transfer is
// declared hung (built on demand: an sc_time made at static initialisation
// would freeze the time resolution).
sc_core::sc_time watchdog() {
  return sc_core::sc_time(1, sc_core::SC_SEC);
}

sc_core::sc_time later(const sc_core::sc_time& a, const sc_core::sc_time& b) {
  return a > b ? a : b;
}

} // namespace

tlm::tlm_generic_payload* AxiMaster::PayloadPool::allocate() {
  if (free_.empty()) {
    all_.push_back(std::make_unique<tlm::tlm_generic_payload>(this));
    all_.back()->set_extension(new AxiExtension);
    free_.push_back(all_.back().get());
  }
  tlm::tlm_generic_payload* p = free_.back();
  free_.pop_back();
  return p;
}

AxiMaster::AxiMaster(sc_core::sc_module_name name, const AxiPortConfig& port, sc_core::sc_time clock_period,
                     TimingStyle style)
    : sc_core::sc_module(name), socket("socket"), port_(port), cycle_(clock_period), style_(style) {
  if (const std::string why = validate(port_); !why.empty()) {
    std::ostringstream os;
    os << this->name() << ": invalid AXI port: " << why;
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
  }
  // A burst stays within one 4 KB page (split_bursts), so never longer than that.
  ignore_data_.assign(std::min<std::size_t>(4096, std::size_t{port_.max_burst_beats} * port_.beat_bytes()), 0);
  if (cycle_ == sc_core::SC_ZERO_TIME) {
    SC_REPORT_ERROR(kMsgType, "AXI master clock period must be greater than zero");
    cycle_ = sc_core::sc_get_time_resolution();
  }
  socket.register_nb_transport_bw(this, &AxiMaster::nb_transport_bw);
  // What decides the issue times besides the bursts: the clock and the port.
  for (const std::uint64_t v : {std::uint64_t{cycle_.value()}, std::uint64_t{port_.data_bits},
                                std::uint64_t{port_.max_burst_beats}, std::uint64_t{port_.max_outstanding}}) {
    shape_ = (shape_ ^ v) * 0x100000001b3ull; // FNV-1a over the words
  }
}

void AxiMaster::report(Activity::Kind kind, bool write, const AxiBurst& b, const sc_core::sc_time& issue,
                       const sc_core::sc_time& done) const {
  Activity a;
  a.kind = kind;
  a.write = write;
  a.address = b.address;
  a.bytes = b.bytes;
  a.beats = b.beats;
  a.start = issue;
  a.end = done;
  observer_(a);
}

AxiTransferResult AxiMaster::read(std::uint64_t address, std::uint8_t* data, std::uint64_t bytes,
                                  sc_core::sc_time& local) {
  return transfer(false, address, data, bytes, local);
}

AxiTransferResult AxiMaster::write(std::uint64_t address, const std::uint8_t* data, std::uint64_t bytes,
                                   sc_core::sc_time& local) {
  // The payload's data pointer is not const; a write target only reads through it.
  return transfer(true, address, const_cast<std::uint8_t*>(data), bytes, local);
}

AxiTransferResult AxiMaster::transfer(bool write, std::uint64_t address, std::uint8_t* data, std::uint64_t bytes,
                                      sc_core::sc_time& local) {
  if (style_ == TimingStyle::LooselyTimed) {
    // Nothing in an LT transfer waits, so one transfer is over before another
    // starts: the burst list can keep its storage (a long DMA's is megabytes).
    const std::vector<AxiBurst>& bursts = lt_bursts(address, bytes);
    return bursts.empty() ? AxiTransferResult{} : transfer_lt(write, address, data, bursts, local);
  }
  const std::vector<AxiBurst> bursts = split_bursts(address, bytes, port_);
  if (local != sc_core::SC_ZERO_TIME) {
    wait(local);
    local = sc_core::SC_ZERO_TIME;
  }
  return bursts.empty() ? AxiTransferResult{} : transfer_at(write, address, data, bursts);
}

// A DMA engine moves the same blocks again and again (a streaming design reads
// and writes the same two buffers every pass): their burst lists are kept.
const std::vector<AxiBurst>& AxiMaster::lt_bursts(std::uint64_t address, std::uint64_t bytes) {
  for (const SplitCache& c : lt_split_) {
    if (c.address == address && c.bytes == bytes) {
      return c.bursts;
    }
  }
  if (lt_split_.size() >= kSplitCache) {
    lt_split_.erase(lt_split_.begin());
  }
  lt_split_.push_back({address, bytes, split_bursts(address, bytes, port_)});
  return lt_split_.back().bursts;
}

sc_core::sc_time AxiMaster::next_edge(const sc_core::sc_time& t) const {
  const sc_dt::uint64 c = cycle_.value();
  return sc_core::sc_time::from_value((t.value() + c - 1) / c * c);
}

sc_core::sc_time AxiMaster::beats_time(unsigned beats) const {
  return sc_core::sc_time::from_value(cycle_.value() * beats);
}

void AxiMaster::prepare(tlm::tlm_generic_payload& p, bool write, std::uint8_t* data, std::uint64_t offset,
                        const AxiBurst& b) const {
  p.set_command(data == nullptr ? tlm::TLM_IGNORE_COMMAND : (write ? tlm::TLM_WRITE_COMMAND : tlm::TLM_READ_COMMAND));
  p.set_address(b.address);
  if (data == nullptr && ignore_data_.size() < b.bytes) {
    ignore_data_.resize(b.bytes, 0); // not reached: split_bursts keeps a burst within 4 KB
  }
  p.set_data_ptr(data == nullptr ? ignore_data_.data() : data + offset);
  p.set_data_length(b.bytes);
  p.set_streaming_width(b.bytes);
  p.set_byte_enable_ptr(nullptr);
  p.set_byte_enable_length(0);
  p.set_dmi_allowed(false);
  p.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
  AxiExtension* ext = p.get_extension<AxiExtension>();
  ext->burst = AxiBurstType::Incr;
  ext->beats = b.beats;
  ext->beat_bytes = port_.beat_bytes();
  ext->id = 0;
  ext->write = write;
}

// LT: the port's issue and completion recurrence, fed by the responses the
// target annotates. One object serves both forms of a transfer: the bursts one
// payload each, and a train (the target calls issue() and respond() per burst).
class AxiMaster::LtSchedule : public AxiTrainTiming {
public:
  // Times are kept as raw values (units of the time resolution): this runs for
  // every burst, and sc_time's conversions are calls into the library.
  LtSchedule(AxiMaster& m, bool write, const std::vector<AxiBurst>& bursts, const sc_core::sc_time& start,
             AxiTransferResult& res)
      : m_(m), write_(write), bursts_(bursts), done_(m.lt_done_), cycle_(m.cycle_.value()),
        window_(m.port_.max_outstanding), now_(sc_core::sc_time_stamp().value()), issue_(start.value()),
        end_(start.value()), res_(res) {
    done_.resize(bursts.size());
  }

  sc_core::sc_time issue(std::size_t k) override {
    if (k + 1 == issued_) {
      return sc_core::sc_time::from_value(std::max(issue_, now_)); // asked again (a burst a train refused)
    }
    issued_ = k + 1;
    if (k > 0) {
      issue_ += cycle_;
      if (k >= window_) {
        issue_ = std::max(issue_, done_[k - window_]);
      }
    }
    return sc_core::sc_time::from_value(std::max(issue_, now_)); // a request cannot arrive before now
  }

  void respond(std::size_t k, const sc_core::sc_time& at) override {
    const AxiBurst& b = bursts_[k];
    ++m_.bursts_;
    ++res_.bursts;
    m_.bytes_ += b.bytes;
    done_[k] = std::max(edge(at.value()), (k == 0 ? issue_ : done_[k - 1]) + cycle_ * b.beats);
    end_ = done_[k];
    if (m_.observer_) {
      m_.report(Activity::Kind::AxiBurst, write_, b, sc_core::sc_time::from_value(issue_),
                sc_core::sc_time::from_value(done_[k]));
    }
  }

  // Burst k was refused with `status`, answered at `at`: the transfer ends there.
  void refuse(std::size_t k, tlm::tlm_response_status status, const sc_core::sc_time& at) {
    ++m_.bursts_;
    ++res_.bursts;
    res_.status = status;
    res_.failed_address = bursts_[k].address;
    end_ = std::max(end_, edge(at.value()));
  }

  bool replay(std::uint64_t token, const sc_core::sc_time& shift) override {
    if (m_.observer_ || shift.value() % cycle_ != 0) {
      return false; // a trace wants every burst; off the clock grid the edges fall elsewhere
    }
    for (const Replayed& r : m_.replayed_) {
      if (r.token == token && r.bursts == bursts_.size()) {
        m_.bursts_ += r.bursts;
        res_.bursts += static_cast<unsigned>(r.bursts);
        m_.bytes_ += r.bytes;
        end_ = r.end + shift.value();
        return true;
      }
    }
    return false;
  }

  sc_core::sc_time end() const { return sc_core::sc_time::from_value(end_); }
  sc_dt::uint64 end_value() const { return end_; }

private:
  sc_dt::uint64 edge(sc_dt::uint64 t) const { return (t + cycle_ - 1) / cycle_ * cycle_; } // as next_edge()

  AxiMaster& m_;
  bool write_;
  const std::vector<AxiBurst>& bursts_;
  std::vector<sc_dt::uint64>& done_;
  sc_dt::uint64 cycle_;
  std::size_t window_;
  sc_dt::uint64 now_, issue_, end_;
  std::size_t issued_ = 0; // issue() has been called for bursts below this
  AxiTransferResult& res_;
};

// LT: the whole schedule is computed from the annotated response times; nothing
// waits. A transfer of several bursts goes as one train when the path to its
// target takes trains; the bursts a train did not serve go one payload each.
AxiTransferResult AxiMaster::transfer_lt(bool write, std::uint64_t address, std::uint8_t* data,
                                         const std::vector<AxiBurst>& bursts, sc_core::sc_time& local) {
  AxiTransferResult res;
  LtSchedule schedule(*this, write, bursts, sc_core::sc_time_stamp() + local, res);
  std::size_t k = 0;
  if (trains_ && bursts.size() > 1) {
    k = send_train(write, address, data, bursts, schedule);
    if (k == bursts.size() && train_.token != 0 && !observer_) {
      // The target may answer the same train later with this one's answers
      // shifted: keep what it came to (a few, the most recent).
      const std::uint64_t moved = bursts.back().address + bursts.back().bytes - address;
      if (replayed_.size() >= kReplayed) {
        replayed_.erase(replayed_.begin());
      }
      replayed_.push_back({train_.token, bursts.size(), moved, schedule.end_value()});
    }
  }
  for (; k < bursts.size() && res.ok(); ++k) {
    const AxiBurst& b = bursts[k];
    const sc_core::sc_time issue = schedule.issue(k);
    tlm::tlm_generic_payload* p = pool_.allocate();
    p->acquire();
    prepare(*p, write, data, b.address - address, b);
    sc_core::sc_time delay = issue - sc_core::sc_time_stamp();
    socket->b_transport(*p, delay);
    const sc_core::sc_time at = sc_core::sc_time_stamp() + delay;
    const tlm::tlm_response_status status = p->get_response_status();
    p->release();
    if (status != tlm::TLM_OK_RESPONSE) {
      schedule.refuse(k, status, at);
      break;
    }
    schedule.respond(k, at);
  }
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  local = schedule.end() > now ? schedule.end() - now : sc_core::SC_ZERO_TIME;
  return res;
}

std::size_t AxiMaster::send_train(bool write, std::uint64_t address, std::uint8_t* data,
                                  const std::vector<AxiBurst>& bursts, AxiTrainTiming& timing) {
  train_.token = 0;
  const std::uint64_t total = bursts.back().address + bursts.back().bytes - address;
  if (total > std::numeric_limits<unsigned>::max()) {
    return 0; // longer than a payload's data length can say: one by one
  }
  tlm::tlm_generic_payload* p = pool_.allocate();
  p->acquire();
  prepare(*p, write, data, 0, bursts.front());
  p->set_data_length(static_cast<unsigned>(total));
  p->set_streaming_width(static_cast<unsigned>(total));
  if (data == nullptr) {
    p->set_data_ptr(ignore_train_data(total));
  }
  train_.max_burst_beats = port_.max_burst_beats;
  train_.count = bursts.size();
  train_.timing = &timing;
  train_.served = 0;
  train_.shape = shape_;
  p->set_extension(&train_);
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME; // the train's timing says when each burst issues
  socket->b_transport(*p, delay);
  p->clear_extension(&train_);
  p->release();
  return std::min(train_.served, bursts.size());
}

std::uint8_t* AxiMaster::ignore_train_data(std::uint64_t bytes) {
  // calloc: the zero pages of a long timing-only train are never touched.
  if (ignore_train_bytes_ < bytes) {
    ignore_train_.reset(static_cast<std::uint8_t*>(std::calloc(static_cast<std::size_t>(bytes), 1)));
    if (!ignore_train_) {
      SC_REPORT_FATAL(kMsgType, "cannot allocate the data buffer of a timing-only burst train");
    }
    ignore_train_bytes_ = bytes;
  }
  return ignore_train_.get();
}

void AxiMaster::answer(std::size_t k, const sc_core::sc_time& at) {
  Flight& f = flights_[k];
  f.response = next_edge(at);
  f.status = f.payload->get_response_status();
  f.answered = true;
  flight_of_.erase(f.payload);
  f.payload->release();
  f.payload = nullptr;
  if (request_open_ && request_flight_ == k) {
    request_open_ = false; // a response ends its request too
  }
}

bool AxiMaster::await(std::size_t k, bool request) {
  const sc_core::sc_time deadline = flights_[k].issue + watchdog();
  while (request ? request_open_ : !flights_[k].answered) {
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    if (now >= deadline) {
      std::ostringstream os;
      os << name() << ": burst at 0x" << std::hex << flights_[k].address << std::dec << " issued at "
         << flights_[k].issue << (request ? " was never accepted (no END_REQ)" : " got no response") << " within "
         << watchdog();
      SC_REPORT_ERROR(kMsgType, os.str().c_str());
      return false;
    }
    wait(deadline - now, answered_);
  }
  return true;
}

// AT: the same schedule as LT, but each burst really issues at its time and the
// responses arrive on the backward path.
AxiTransferResult AxiMaster::transfer_at(bool write, std::uint64_t address, std::uint8_t* data,
                                         const std::vector<AxiBurst>& bursts) {
  AxiTransferResult res;
  if (!flights_.empty()) {
    std::ostringstream os;
    os << name() << ": an approximately timed transfer started while another is in progress";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    res.status = tlm::TLM_GENERIC_ERROR_RESPONSE;
    res.failed_address = address;
    return res;
  }
  const std::size_t window = port_.max_outstanding;
  flights_.assign(bursts.size(), Flight{});
  flight_of_.clear();
  request_open_ = false;
  request_free_at_ = sc_core::SC_ZERO_TIME;
  std::size_t issued = 0;
  std::size_t chained = 0; // flights whose completion is known
  bool failed = false;
  bool hung = false;
  std::size_t hung_at = 0;

  // Completions are a chain in burst order: extend it over every answered flight.
  const auto extend_chain = [&] {
    while (chained < issued && flights_[chained].answered) {
      Flight& f = flights_[chained];
      const sc_core::sc_time prev = chained == 0 ? f.issue : flights_[chained - 1].done;
      if (f.status == tlm::TLM_OK_RESPONSE) {
        f.done = later(f.response, prev + beats_time(bursts[chained].beats));
        bytes_ += bursts[chained].bytes;
        if (observer_) {
          report(Activity::Kind::AxiDone, write, bursts[chained], f.issue, f.done);
        }
      } else {
        f.done = later(f.response, prev);
        if (!failed) {
          failed = true;
          res.status = f.status;
          res.failed_address = bursts[chained].address;
        }
      }
      ++chained;
    }
  };

  sc_core::sc_time issue = sc_core::sc_time_stamp();
  for (std::size_t k = 0; k < bursts.size() && !failed && !hung; ++k) {
    if (k > 0) {
      issue += cycle_;
    }
    if (k >= window) {
      while (chained <= k - window && !hung) {
        if (!await(chained, false)) {
          hung = true;
          hung_at = chained;
        }
        extend_chain();
      }
      if (hung || failed) {
        break;
      }
      issue = later(issue, flights_[k - window].done);
    }
    if (request_open_ && !await(k - 1, true)) {
      hung = true;
      hung_at = k - 1;
      break;
    }
    issue = later(issue, request_free_at_);
    const sc_core::sc_time now = sc_core::sc_time_stamp();
    if (issue > now) {
      wait(issue - now);
    }
    issue = sc_core::sc_time_stamp();

    Flight& f = flights_[k];
    f.issue = issue;
    f.address = bursts[k].address;
    f.payload = pool_.allocate();
    f.payload->acquire();
    prepare(*f.payload, write, data, bursts[k].address - address, bursts[k]);
    flight_of_[f.payload] = k;
    issued = k + 1;
    if (observer_) {
      report(Activity::Kind::AxiIssue, write, bursts[k], issue, issue);
    }
    ++bursts_;
    ++res.bursts;
    request_open_ = true;
    request_flight_ = k;
    tlm::tlm_phase phase = tlm::BEGIN_REQ;
    sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
    const tlm::tlm_sync_enum s = socket->nb_transport_fw(*f.payload, phase, delay);
    if (s == tlm::TLM_COMPLETED) {
      answer(k, issue + delay);
    } else if (s == tlm::TLM_UPDATED && phase == tlm::END_REQ) {
      request_open_ = false;
      request_free_at_ = issue + delay;
    } else if (s == tlm::TLM_UPDATED && phase == tlm::BEGIN_RESP) {
      tlm::tlm_generic_payload* p = f.payload;
      p->acquire(); // keep it for END_RESP after answer() lets go of the flight's reference
      answer(k, issue + delay);
      tlm::tlm_phase end_phase = tlm::END_RESP;
      sc_core::sc_time end_delay = delay;
      (void)socket->nb_transport_fw(*p, end_phase, end_delay);
      p->release();
    } else if (s == tlm::TLM_UPDATED) {
      std::ostringstream os;
      os << name() << ": target returned phase " << phase << " to BEGIN_REQ";
      SC_REPORT_ERROR(kMsgType, os.str().c_str());
    }
    extend_chain();
  }

  // Let every burst in flight come back, then wait for the last completion.
  while (!hung && chained < issued) {
    if (!await(chained, false)) {
      hung = true;
      hung_at = chained;
    }
    extend_chain();
  }
  if (hung) {
    // Give up on the bursts still out: their payloads return to the pool when
    // (if ever) the target lets go of them.
    for (std::size_t j = 0; j < issued; ++j) {
      if (flights_[j].payload != nullptr) {
        flight_of_.erase(flights_[j].payload);
        flights_[j].payload->release();
        flights_[j].payload = nullptr;
      }
    }
    flights_.clear();
    request_open_ = false;
    res.status = tlm::TLM_GENERIC_ERROR_RESPONSE;
    res.failed_address = bursts[hung_at].address;
    return res;
  }
  sc_core::sc_time end = issue;
  for (std::size_t j = 0; j < issued; ++j) {
    end = later(end, flights_[j].done);
  }
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  if (end > now) {
    wait(end - now);
  }
  flights_.clear();
  return res;
}

tlm::tlm_sync_enum AxiMaster::nb_transport_bw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase,
                                              sc_core::sc_time& delay) {
  const auto it = flight_of_.find(&p);
  if (it == flight_of_.end()) {
    std::ostringstream os;
    os << name() << ": phase " << phase << " for a burst that is not in flight (late response?)";
    SC_REPORT_WARNING(kMsgType, os.str().c_str());
    return tlm::TLM_COMPLETED;
  }
  const std::size_t k = it->second;
  const sc_core::sc_time at = sc_core::sc_time_stamp() + delay;
  if (phase == tlm::END_REQ) {
    if (request_open_ && request_flight_ == k) {
      request_open_ = false;
      request_free_at_ = at;
    }
    answered_.notify(delay);
    return tlm::TLM_ACCEPTED;
  }
  if (phase == tlm::BEGIN_RESP) {
    answer(k, at);
    answered_.notify(delay);
    phase = tlm::END_RESP;
    return tlm::TLM_UPDATED;
  }
  std::ostringstream os;
  os << name() << ": unexpected phase " << phase << " on the backward path";
  SC_REPORT_ERROR(kMsgType, os.str().c_str());
  return tlm::TLM_COMPLETED;
}

} // namespace clothsoc::model
