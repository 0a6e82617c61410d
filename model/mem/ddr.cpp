#include "model/mem/ddr.hpp"

#include "model/bus/axi.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace clothsoc::model {

namespace {

constexpr const char* kMsgType = "/clothsoc/model/ddr";

void free_memory(void* q) {
  std::free(q);
}

std::uint8_t* allocate(std::uint64_t bytes) {
  void* q = std::calloc(static_cast<std::size_t>(std::max<std::uint64_t>(bytes, 1)), 1);
  if (q == nullptr) {
    std::ostringstream os;
    os << "cannot allocate " << bytes << " bytes of DDR";
    SC_REPORT_FATAL(kMsgType, os.str().c_str());
  }
  return static_cast<std::uint8_t*>(q);
}

bool enabled(const tlm::tlm_generic_payload& p, std::uint64_t i) {
  const unsigned char* be = p.get_byte_enable_ptr();
  return be == nullptr || be[i % p.get_byte_enable_length()] == TLM_BYTE_ENABLED;
}

} // namespace

Ddr::Ddr(sc_core::sc_module_name name, const DdrConfig& cfg)
    : sc_core::sc_module(name), socket("socket"), cfg_(cfg), mem_(allocate(cfg.capacity_bytes), &free_memory),
      channel_busy_(std::max(cfg.channels, 1u)), peq_(this, &Ddr::peq_cb) {
  if (cfg_.capacity_bytes == 0 || cfg_.channels == 0 || cfg_.interleave_bytes == 0 ||
      !(cfg_.channel_gbytes_per_s > 0.0)) {
    SC_REPORT_ERROR(kMsgType, "DDR configuration needs a capacity, channels, an interleave and a bandwidth > 0");
    cfg_.channels = std::max(cfg_.channels, 1u);
    cfg_.interleave_bytes = std::max<std::uint64_t>(cfg_.interleave_bytes, 1);
    if (!(cfg_.channel_gbytes_per_s > 0.0)) {
      cfg_.channel_gbytes_per_s = 1.0;
    }
  }
  socket.register_b_transport(this, &Ddr::b_transport);
  socket.register_nb_transport_fw(this, &Ddr::nb_transport_fw);
  socket.register_get_direct_mem_ptr(this, &Ddr::get_direct_mem_ptr);
  socket.register_transport_dbg(this, &Ddr::transport_dbg);
}

// A loosely timed initiator can arrive "earlier" than one already booked (two
// streams decoupled in time), so a burst takes the first gap at or after its
// arrival long enough for it (BusyIntervals); arrivals in time order (one
// stream, or approximately timed) reduce to begin = max(arrival, the channel's
// last end).
sc_core::sc_time Ddr::reserve(std::size_t channel, const sc_core::sc_time& arrival, const sc_core::sc_time& busy) {
  return sc_core::sc_time::from_value(
      channel_busy_[channel].book(sc_core::sc_time_stamp().value(), arrival.value(), busy.value()));
}

sc_core::sc_time Ddr::busy_time(std::uint64_t bytes) {
  // A channel sees a handful of piece sizes (a burst, the remainder at a page
  // boundary): remember the last one rather than convert a double each burst.
  if (bytes != busy_bytes_) {
    busy_bytes_ = bytes;
    busy_ = sc_core::sc_time(static_cast<double>(bytes) / (cfg_.channel_gbytes_per_s * 1e9), sc_core::SC_SEC);
  }
  return busy_;
}

template <class F> void Ddr::for_each_piece(std::uint64_t address, std::uint64_t length, F&& f) const {
  while (length > 0) {
    const std::uint64_t piece = std::min(length, cfg_.interleave_bytes - address % cfg_.interleave_bytes);
    f(static_cast<std::size_t>((address / cfg_.interleave_bytes) % cfg_.channels), address, piece);
    address += piece;
    length -= piece;
  }
}

sc_core::sc_time Ddr::serve(tlm::tlm_generic_payload& p, const sc_core::sc_time& arrival) {
  if (AxiTrainExtension* train = p.get_extension<AxiTrainExtension>(); train != nullptr && train->count > 0) {
    return serve_train(p, *train);
  }
  if (cfg_.replay) {
    // A single burst: the epoch's traffic is no longer a sequence of trains.
    if (at_clean_point(sc_core::sc_time_stamp().value())) {
      close_epoch();
    } else if (mode_ == EpochMode::Replaying) {
      materialize();
    }
    mode_ = EpochMode::Off;
    recording_ = Epoch{};
  }
  const AxiExtension* ext = p.get_extension<AxiExtension>();
  const tlm::tlm_response_status status = access(p, ext, false, p.get_address(), p.get_data_length(), p.get_data_ptr());
  p.set_response_status(status);
  if (status != tlm::TLM_OK_RESPONSE || (p.get_command() == tlm::TLM_IGNORE_COMMAND && ext == nullptr)) {
    return arrival; // refused, or a plain TLM ignore: nothing done, no cost
  }
  p.set_dmi_allowed(true);
  return occupy(p, ext, p.get_address(), p.get_data_length(), arrival);
}

// Burst by burst, exactly as if each came in a payload of its own: the train's
// timing says when each arrives and hears when it is answered. Or, when the
// epoch repeats one seen before (see ddr.hpp), the answers of then, shifted.
sc_core::sc_time Ddr::serve_train(tlm::tlm_generic_payload& p, AxiTrainExtension& train) {
  train.served = 0;
  train.token = 0;
  const AxiExtension* ext = p.get_extension<AxiExtension>();
  if (train.timing == nullptr || ext == nullptr || p.get_streaming_width() != p.get_data_length()) {
    p.set_response_status(tlm::TLM_GENERIC_ERROR_RESPONSE); // declined: the bursts come one by one
    return sc_core::sc_time_stamp();
  }
  const sc_dt::uint64 now = sc_core::sc_time_stamp().value();
  TrainRecord* record = nullptr;
  if (cfg_.replay) {
    if (at_clean_point(now)) {
      close_epoch();
    }
    if (mode_ == EpochMode::None) {
      origin_ = now; // this train starts an epoch
    }
    TrainKey key{train.shape, p.get_address(), p.get_data_length(), now - origin_, 0, ext->write};
    if (mode_ == EpochMode::None) {
      const auto hit = std::find_if(memos_.begin(), memos_.end(),
                                    [&](const Epoch& e) { return e.trains.front().key.same_but_start(key); });
      if (observer_) {
        mode_ = EpochMode::Off; // a trace wants every piece on its channel
      } else if (hit != memos_.end()) {
        mode_ = EpochMode::Replaying;
        replay_epoch_ = static_cast<std::size_t>(hit - memos_.begin());
        replay_next_ = 0;
        virtual_end_ = now;
      } else {
        mode_ = EpochMode::Recording;
        recording_ = Epoch{};
        recording_.origin = now;
      }
    }
    if (mode_ == EpochMode::Replaying) {
      const Epoch& e = memos_[replay_epoch_];
      const sc_core::sc_time first_issue = train.timing->issue(0);
      key.start_offset = first_issue.value() - now;
      if (replay_next_ < e.trains.size() && e.trains[replay_next_].key == key) {
        return replay_train(p, ext, train, e, e.trains[replay_next_++], first_issue);
      }
      materialize();
      mode_ = EpochMode::Off;
      return serve_train_bursts(p, ext, train, nullptr, &first_issue);
    }
    if (mode_ == EpochMode::Recording) {
      recording_.trains.push_back(TrainRecord{key, {}, {}, {}, AxiTrainExtension::next_token(), 0});
      record = &recording_.trains.back();
      record->arrival.reserve(train.count);
      record->response.reserve(train.count);
      train.token = record->token;
    }
  }
  return serve_train_bursts(p, ext, train, record, nullptr);
}

sc_core::sc_time Ddr::serve_train_bursts(tlm::tlm_generic_payload& p, const AxiExtension* ext, AxiTrainExtension& train,
                                         TrainRecord* record, const sc_core::sc_time* first_issue) {
  std::uint8_t* data = p.get_data_ptr();
  const AxiPortConfig port = train_port(ext->beat_bytes, train.max_burst_beats);
  split_bursts(p.get_address(), p.get_data_length(), port, bursts_);
  if (record != nullptr) {
    record->port = port;
  }
  sc_core::sc_time last = sc_core::sc_time_stamp();
  for (std::size_t k = 0; k < bursts_.size(); ++k) {
    const AxiBurst& b = bursts_[k];
    const std::uint64_t offset = b.address - p.get_address();
    // Refused before it issues: the initiator then sends burst k on its own and hears the same.
    const tlm::tlm_response_status status =
        access(p, ext, true, b.address, b.bytes, data == nullptr ? nullptr : data + offset);
    if (status != tlm::TLM_OK_RESPONSE) {
      p.set_response_status(status);
      if (record != nullptr) {
        drop_recording(); // an epoch with a refusal is not kept
        train.token = 0;
      }
      return last;
    }
    const sc_core::sc_time at = (k == 0 && first_issue != nullptr) ? *first_issue : train.timing->issue(k);
    last = occupy(p, ext, b.address, b.bytes, at);
    if (record != nullptr) {
      if (k == 0) {
        record->key.start_offset = at.value() - sc_core::sc_time_stamp().value();
      }
      record->arrival.push_back(at.value() - recording_.origin);
      record->response.push_back(last.value() - recording_.origin);
      record->busy_end = std::max(record->busy_end, last.value() - cfg_.latency.value() - recording_.origin);
    }
    train.served = k + 1;
    train.timing->respond(k, last);
  }
  ++trains_served_;
  p.set_dmi_allowed(true);
  p.set_response_status(tlm::TLM_OK_RESPONSE);
  return last;
}

// The train's answers are those of `r` in epoch `e`, shifted by the distance
// between the two epochs' origins: the same traffic from the same (idle)
// state. Its data move at once; its bookings stay virtual (virtual_end_)
// until a request outside the recorded sequence makes them real.
sc_core::sc_time Ddr::replay_train(tlm::tlm_generic_payload& p, const AxiExtension* ext, AxiTrainExtension& train,
                                   const Epoch& e, const TrainRecord& r, const sc_core::sc_time& first_issue) {
  const std::uint64_t length = p.get_data_length();
  if (access(p, ext, true, p.get_address(), length, p.get_data_ptr()) != tlm::TLM_OK_RESPONSE) {
    // Not reached (the recorded train was served whole at the same addresses); answered as fresh.
    materialize();
    mode_ = EpochMode::Off;
    return serve_train_bursts(p, ext, train, nullptr, &first_issue);
  }
  transactions_ += train.count - 1; // access() counted the train once; it stands for `count` bursts
  const sc_dt::uint64 shift = origin_ - e.origin;
  virtual_end_ = std::max(virtual_end_, origin_ + r.busy_end);
  if (!train.timing->replay(r.token, sc_core::sc_time::from_value(shift))) {
    for (std::size_t k = 0; k < train.count; ++k) {
      if (k > 0) {
        (void)train.timing->issue(k);
      }
      train.timing->respond(k, sc_core::sc_time::from_value(r.response[k] + origin_));
    }
  }
  replayed_.push_back(&r);
  ++trains_served_;
  ++trains_replayed_;
  train.served = train.count;
  p.set_dmi_allowed(true);
  p.set_response_status(tlm::TLM_OK_RESPONSE);
  return sc_core::sc_time::from_value(r.response.back() + origin_);
}

// Every channel idle from now on (nothing booked, really or virtually, ends
// after now): what follows does not depend on what came before.
bool Ddr::at_clean_point(sc_dt::uint64 now) {
  if (mode_ == EpochMode::Replaying && virtual_end_ > now) {
    return false;
  }
  for (BusyIntervals& c : channel_busy_) {
    if (!c.idle_after(now)) {
      return false;
    }
  }
  return true;
}

void Ddr::close_epoch() {
  if (mode_ == EpochMode::Recording && !recording_.trains.empty()) {
    // Kept by its first train: a later epoch that starts alike replays it.
    const auto same = std::find_if(memos_.begin(), memos_.end(), [&](const Epoch& e) {
      return e.trains.front().key.same_but_start(recording_.trains.front().key);
    });
    if (same != memos_.end()) {
      memos_.erase(same);
    } else if (memos_.size() >= kMemos) {
      memos_.erase(memos_.begin());
    }
    memos_.push_back(std::move(recording_));
  }
  recording_ = Epoch{};
  replayed_.clear();
  mode_ = EpochMode::None;
}

void Ddr::drop_recording() {
  recording_ = Epoch{};
  mode_ = EpochMode::Off;
}

// A request outside the recorded sequence: book what the replayed trains
// booked, in their order and at their times, as serving them would have.
void Ddr::materialize() {
  for (const TrainRecord* r : replayed_) {
    const sc_dt::uint64 now = origin_ + r->key.now_offset;
    split_bursts(r->key.address, r->key.length, r->port, bursts_);
    for (std::size_t k = 0; k < bursts_.size(); ++k) {
      const sc_dt::uint64 arrival = origin_ + r->arrival[k];
      for_each_piece(bursts_[k].address, bursts_[k].bytes,
                     [&](std::size_t channel, std::uint64_t, std::uint64_t piece) {
                       (void)channel_busy_[channel].book(now, arrival, busy_time(piece).value());
                     });
    }
  }
  replayed_.clear();
}

tlm::tlm_response_status Ddr::access(const tlm::tlm_generic_payload& p, const AxiExtension* ext, bool in_train,
                                     std::uint64_t address, std::uint64_t length, std::uint8_t* data) {
  if (length > cfg_.capacity_bytes || address > cfg_.capacity_bytes - length) {
    return tlm::TLM_ADDRESS_ERROR_RESPONSE;
  }
  if (!in_train && p.get_streaming_width() != length) {
    return tlm::TLM_BURST_ERROR_RESPONSE;
  }
  std::uint8_t* mem = mem_.get() + address;
  switch (p.get_command()) {
  case tlm::TLM_READ_COMMAND:
  case tlm::TLM_WRITE_COMMAND:
    if (data == nullptr && length > 0) {
      return tlm::TLM_GENERIC_ERROR_RESPONSE;
    }
    if (p.get_byte_enable_ptr() == nullptr || p.get_byte_enable_length() == 0) {
      if (p.is_read()) {
        std::memcpy(data, mem, length);
      } else {
        std::memcpy(mem, data, length);
      }
    } else {
      for (std::uint64_t i = 0; i < length; ++i) {
        if (!enabled(p, i)) {
          continue;
        }
        if (p.is_read()) {
          data[i] = mem[i];
        } else {
          mem[i] = data[i];
        }
      }
    }
    (p.is_read() ? bytes_read_ : bytes_written_) += length;
    break;
  case tlm::TLM_IGNORE_COMMAND:
    if (ext != nullptr) {
      (ext->write ? bytes_written_ : bytes_read_) += length;
      break;
    }
    return tlm::TLM_OK_RESPONSE; // a plain TLM ignore: nothing to do, no cost
  }
  ++transactions_;
  return tlm::TLM_OK_RESPONSE;
}

sc_core::sc_time Ddr::occupy(const tlm::tlm_generic_payload& p, const AxiExtension* ext, std::uint64_t address,
                             std::uint64_t length, const sc_core::sc_time& arrival) {
  // Each interleave-sized piece occupies its channel; the burst answers when the
  // last piece is through, plus the latency.
  sc_core::sc_time last = arrival;
  for_each_piece(address, length, [&](std::size_t channel, std::uint64_t a, std::uint64_t piece) {
    const sc_core::sc_time busy = busy_time(piece);
    const sc_core::sc_time free_again = reserve(channel, arrival, busy);
    last = std::max(last, free_again);
    if (observer_) {
      Activity act;
      act.kind = Activity::Kind::DdrAccess;
      act.write = p.is_write() || (p.get_command() == tlm::TLM_IGNORE_COMMAND && ext != nullptr && ext->write);
      act.address = a;
      act.bytes = piece;
      act.channel = static_cast<unsigned>(channel);
      act.start = free_again - busy;
      act.end = free_again;
      observer_(act);
    }
  });
  return last + cfg_.latency;
}

void Ddr::b_transport(tlm::tlm_generic_payload& p, sc_core::sc_time& delay) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  const sc_core::sc_time response = serve(p, now + delay);
  delay = response - now;
}

tlm::tlm_sync_enum Ddr::nb_transport_fw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase, sc_core::sc_time& delay) {
  const sc_core::sc_time now = sc_core::sc_time_stamp();
  if (phase == tlm::BEGIN_REQ) {
    const sc_core::sc_time response = serve(p, now + delay);
    if (!p.is_response_ok()) {
      delay = response - now;
      return tlm::TLM_COMPLETED;
    }
    if (p.has_mm()) {
      p.acquire();
    }
    peq_.notify(p, tlm::BEGIN_RESP, response - now);
    phase = tlm::END_REQ; // accepted on arrival: delay unchanged
    return tlm::TLM_UPDATED;
  }
  if (phase == tlm::END_RESP && &p == resp_current_) {
    finish_response();
    return tlm::TLM_COMPLETED;
  }
  std::ostringstream os;
  os << name() << ": unexpected phase " << phase << " on the forward path";
  SC_REPORT_ERROR(kMsgType, os.str().c_str());
  return tlm::TLM_COMPLETED;
}

void Ddr::peq_cb(tlm::tlm_generic_payload& p, const tlm::tlm_phase& phase) {
  if (phase != tlm::BEGIN_RESP) {
    return;
  }
  if (resp_current_ != nullptr) {
    resp_waiting_.push_back(&p);
    return;
  }
  send_response(p);
}

void Ddr::send_response(tlm::tlm_generic_payload& p) {
  resp_current_ = &p;
  tlm::tlm_phase phase = tlm::BEGIN_RESP;
  sc_core::sc_time delay = sc_core::SC_ZERO_TIME;
  const tlm::tlm_sync_enum s = socket->nb_transport_bw(p, phase, delay);
  if (s == tlm::TLM_COMPLETED || (s == tlm::TLM_UPDATED && phase == tlm::END_RESP)) {
    finish_response();
  } else if (s == tlm::TLM_UPDATED) {
    std::ostringstream os;
    os << name() << ": unexpected phase " << phase << " returned on the backward path";
    SC_REPORT_ERROR(kMsgType, os.str().c_str());
    finish_response();
  }
  // TLM_ACCEPTED: END_RESP comes later through nb_transport_fw.
}

void Ddr::finish_response() {
  tlm::tlm_generic_payload* p = resp_current_;
  resp_current_ = nullptr;
  if (p != nullptr && p->has_mm()) {
    p->release();
  }
  if (!resp_waiting_.empty()) {
    tlm::tlm_generic_payload* next = resp_waiting_.front();
    resp_waiting_.pop_front();
    peq_.notify(*next, tlm::BEGIN_RESP, sc_core::SC_ZERO_TIME); // never call the initiator back from its own call
  }
}

bool Ddr::get_direct_mem_ptr(tlm::tlm_generic_payload& p, tlm::tlm_dmi& dmi) {
  if (p.get_address() >= cfg_.capacity_bytes) {
    dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_NONE);
    dmi.set_start_address(cfg_.capacity_bytes);
    dmi.set_end_address(~sc_dt::uint64{0});
    return false;
  }
  dmi.set_dmi_ptr(mem_.get());
  dmi.set_start_address(0);
  dmi.set_end_address(cfg_.capacity_bytes - 1);
  dmi.set_granted_access(tlm::tlm_dmi::DMI_ACCESS_READ_WRITE);
  dmi.set_read_latency(cfg_.latency);
  dmi.set_write_latency(cfg_.latency);
  return true;
}

unsigned Ddr::transport_dbg(tlm::tlm_generic_payload& p) {
  const std::uint64_t address = p.get_address();
  if (address >= cfg_.capacity_bytes || p.get_data_ptr() == nullptr || p.get_command() == tlm::TLM_IGNORE_COMMAND) {
    return 0;
  }
  const auto n = static_cast<unsigned>(std::min<std::uint64_t>(p.get_data_length(), cfg_.capacity_bytes - address));
  if (p.is_read()) {
    std::memcpy(p.get_data_ptr(), mem_.get() + address, n);
  } else {
    std::memcpy(mem_.get() + address, p.get_data_ptr(), n);
  }
  return n;
}

} // namespace clothsoc::model
