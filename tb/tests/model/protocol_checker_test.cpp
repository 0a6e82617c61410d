// The protocol checker (model/bus/protocol_checker.hpp): legal LT and AT
// traffic passes without a word, and each rule fires on the fault it names.
#include "model/bus/axi.hpp"
#include "model/bus/protocol_checker.hpp"
#include "tb/testing/payload.hpp"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>
#include <systemc>
#include <tlm>

#include <functional>
#include <string>
#include <vector>

namespace {

using clothsoc::model::ProtocolChecker;
using sc_core::SC_NS;
using sc_core::sc_time;

// A target whose behaviour each test sets: how it answers b_transport,
// nb_transport_fw and DMI requests.
struct Target : sc_core::sc_module, tlm::tlm_fw_transport_if<> {
  tlm::tlm_target_socket<> socket{"socket"};
  std::function<void(tlm::tlm_generic_payload&)> on_b = [](tlm::tlm_generic_payload& p) {
    p.set_response_status(tlm::TLM_OK_RESPONSE);
  };
  tlm::tlm_sync_enum fw_answer = tlm::TLM_ACCEPTED;
  std::function<bool(tlm::tlm_generic_payload&, tlm::tlm_dmi&)> on_dmi = [](tlm::tlm_generic_payload&, tlm::tlm_dmi&) {
    return false;
  };
  explicit Target(const sc_core::sc_module_name& n) : sc_core::sc_module(n) { socket.bind(*this); }
  void b_transport(tlm::tlm_generic_payload& p, sc_time&) override { on_b(p); }
  tlm::tlm_sync_enum nb_transport_fw(tlm::tlm_generic_payload&, tlm::tlm_phase&, sc_time&) override {
    return fw_answer;
  }
  bool get_direct_mem_ptr(tlm::tlm_generic_payload& p, tlm::tlm_dmi& d) override { return on_dmi(p, d); }
  unsigned transport_dbg(tlm::tlm_generic_payload&) override { return 0; }
};

// An initiator whose backward path accepts everything.
struct Initiator : sc_core::sc_module, tlm::tlm_bw_transport_if<> {
  tlm::tlm_initiator_socket<> socket{"socket"};
  explicit Initiator(const sc_core::sc_module_name& n) : sc_core::sc_module(n) { socket.bind(*this); }
  tlm::tlm_sync_enum nb_transport_bw(tlm::tlm_generic_payload&, tlm::tlm_phase&, sc_time&) override {
    return tlm::TLM_ACCEPTED;
  }
  void invalidate_direct_mem_ptr(sc_dt::uint64, sc_dt::uint64) override {}
};

// Runs `body` in a thread with initiator -> checker -> target wired; returns
// the rules the checker recorded, in order.
struct Bench : sc_core::sc_module {
  Initiator init{"init"};
  ProtocolChecker check{"check", true, ProtocolChecker::Mode::Record};
  Target tgt{"tgt"};
  std::function<void(Bench&)> body;
  explicit Bench(std::function<void(Bench&)> b) : sc_core::sc_module("bench"), body(std::move(b)) {
    init.socket.bind(check.target);
    check.initiator.bind(tgt.socket);
    SC_THREAD(run);
  }
  void run() { body(*this); }
  std::vector<std::string> rules() const {
    std::vector<std::string> r;
    for (const auto& v : check.violations()) {
      r.push_back(v.rule);
    }
    return r;
  }
};

// A legal INCR burst (of 64 bytes: two 32-byte beats) at `address`, with its data.
struct Burst {
  unsigned char data[256] = {};
  clothsoc::testing::Payload payload;
  tlm::tlm_generic_payload& p;
  explicit Burst(std::uint64_t address = 0x1000, unsigned length = 64, tlm::tlm_command cmd = tlm::TLM_READ_COMMAND)
      : payload(cmd, address, length, data), p(payload.p) {}
};

std::vector<std::string> run(std::function<void(Bench&)> body) {
  Bench b(std::move(body));
  sc_core::sc_start();
  return b.rules();
}

using Rules = std::vector<std::string>;

TEST(ModelProtocolChecker, LegalLooselyAndApproximatelyTimedTrafficPasses) {
  std::uint64_t seen = 0;
  const Rules r = run([&](Bench& b) {
    sc_time t;
    Burst lt;
    b.init.socket->b_transport(lt.p, t);
    Burst at;
    tlm::tlm_phase ph = tlm::BEGIN_REQ;
    b.init.socket->nb_transport_fw(at.p, ph, t); // accepted
    ph = tlm::END_REQ;
    b.tgt.socket->nb_transport_bw(at.p, ph, t);
    at.p.set_response_status(tlm::TLM_OK_RESPONSE);
    ph = tlm::BEGIN_RESP;
    b.tgt.socket->nb_transport_bw(at.p, ph, t);
    ph = tlm::END_RESP;
    b.init.socket->nb_transport_fw(at.p, ph, t);
    Burst again; // the next request after the first one ended
    ph = tlm::BEGIN_REQ;
    b.init.socket->nb_transport_fw(again.p, ph, t);
    seen = b.check.transactions();
  });
  EXPECT_EQ(r, Rules{});
  EXPECT_EQ(seen, 3u);
}

TEST(ModelProtocolChecker, StatusOnEntry) {
  EXPECT_EQ(run([](Bench& b) {
              Burst x;
              x.p.set_response_status(tlm::TLM_OK_RESPONSE);
              sc_time t;
              b.init.socket->b_transport(x.p, t);
            }),
            Rules{"gp.status-on-entry"});
}

TEST(ModelProtocolChecker, StatusOnReturn) {
  EXPECT_EQ(run([](Bench& b) {
              b.tgt.on_b = [](tlm::tlm_generic_payload&) {}; // leaves it incomplete
              Burst x;
              sc_time t;
              b.init.socket->b_transport(x.p, t);
            }),
            Rules{"gp.status-on-return"});
}

TEST(ModelProtocolChecker, DataPointerLengthStreamingWidthAndByteEnables) {
  EXPECT_EQ(run([](Bench& b) {
              sc_time t;
              Burst null_data;
              null_data.p.set_data_ptr(nullptr);
              b.init.socket->b_transport(null_data.p, t);
              Burst empty(0x1000, 32);
              empty.p.set_data_length(0);
              empty.p.set_streaming_width(32);
              b.init.socket->b_transport(empty.p, t);
              Burst zero_width;
              zero_width.p.set_streaming_width(0);
              b.init.socket->b_transport(zero_width.p, t);
              Burst be;
              unsigned char mask[4] = {0xff, 0xff, 0xff, 0xff};
              be.p.set_byte_enable_ptr(mask);
              be.p.set_byte_enable_length(0);
              b.init.socket->b_transport(be.p, t);
            }),
            (Rules{"gp.data-pointer", "gp.data-length", "gp.streaming-width", "axi.burst", "gp.byte-enable-length",
                   "axi.burst"}));
}

TEST(ModelProtocolChecker, AttributeModified) {
  EXPECT_EQ(run([](Bench& b) {
              b.tgt.on_b = [](tlm::tlm_generic_payload& p) {
                p.set_data_length(32);
                p.set_response_status(tlm::TLM_OK_RESPONSE);
              };
              Burst x;
              sc_time t;
              b.init.socket->b_transport(x.p, t);
            }),
            Rules{"gp.attribute-modified"});
}

TEST(ModelProtocolChecker, DmiRangeAndAccess) {
  EXPECT_EQ(run([](Bench& b) {
              static unsigned char memory[64];
              b.tgt.on_dmi = [](tlm::tlm_generic_payload& p, tlm::tlm_dmi& d) {
                d.set_dmi_ptr(memory);
                d.set_start_address(p.get_address() == 0x1000 ? 0x2000 : 0); // misses 0x1000
                d.set_end_address(0x2fff);
                d.allow_read();
                return true;
              };
              tlm::tlm_dmi d;
              Burst miss;
              b.init.socket->get_direct_mem_ptr(miss.p, d);
              Burst write(0x2000, 64, tlm::TLM_WRITE_COMMAND); // granted read only
              b.init.socket->get_direct_mem_ptr(write.p, d);
            }),
            (Rules{"dmi.range", "dmi.access"}));
}

TEST(ModelProtocolChecker, PhaseSequence) {
  EXPECT_EQ(run([](Bench& b) {
              Burst x;
              sc_time t;
              tlm::tlm_phase ph = tlm::END_RESP; // nothing began
              b.init.socket->nb_transport_fw(x.p, ph, t);
              Burst y;
              ph = tlm::BEGIN_REQ;
              b.init.socket->nb_transport_fw(y.p, ph, t);
              ph = tlm::END_REQ; // on the forward path
              b.init.socket->nb_transport_fw(y.p, ph, t);
            }),
            (Rules{"bp.phase-sequence", "bp.phase-sequence"}));
}

TEST(ModelProtocolChecker, RequestExclusion) {
  EXPECT_EQ(run([](Bench& b) {
              Burst x, y;
              sc_time t;
              tlm::tlm_phase ph = tlm::BEGIN_REQ;
              b.init.socket->nb_transport_fw(x.p, ph, t); // accepted, not ended
              ph = tlm::BEGIN_REQ;
              b.init.socket->nb_transport_fw(y.p, ph, t);
            }),
            Rules{"bp.request-exclusion"});
}

TEST(ModelProtocolChecker, ResponseExclusion) {
  EXPECT_EQ(run([](Bench& b) {
              Burst x, y;
              sc_time t;
              for (Burst* z : {&x, &y}) {
                tlm::tlm_phase ph = tlm::BEGIN_REQ;
                b.init.socket->nb_transport_fw(z->p, ph, t);
                ph = tlm::END_REQ;
                b.tgt.socket->nb_transport_bw(z->p, ph, t);
              }
              for (Burst* z : {&x, &y}) { // two responses, the first not ended
                z->p.set_response_status(tlm::TLM_OK_RESPONSE);
                tlm::tlm_phase ph = tlm::BEGIN_RESP;
                b.tgt.socket->nb_transport_bw(z->p, ph, t);
              }
            }),
            Rules{"bp.response-exclusion"});
}

TEST(ModelProtocolChecker, MixedInterfaces) {
  EXPECT_EQ(run([](Bench& b) {
              Burst x;
              sc_time t;
              tlm::tlm_phase ph = tlm::BEGIN_REQ;
              b.init.socket->nb_transport_fw(x.p, ph, t);
              ph = tlm::END_REQ;
              b.tgt.socket->nb_transport_bw(x.p, ph, t);
              x.p.set_response_status(tlm::TLM_INCOMPLETE_RESPONSE);
              b.init.socket->b_transport(x.p, t);
            }),
            Rules{"bp.mixed-interfaces"});
}

TEST(ModelProtocolChecker, AxiBurstAcross4k) {
  EXPECT_EQ(run([](Bench& b) {
              Burst x(0x1fe0, 64); // 0x1fe0 + 64 crosses 0x2000
              sc_time t;
              b.init.socket->b_transport(x.p, t);
            }),
            Rules{"axi.burst"});
}

// Mode::Report (the default) reports each violation as an SC_REPORT_ERROR
// naming the checker and the rule.
void report_a_violation() {
  struct Reporting : sc_core::sc_module {
    Initiator init{"init"};
    ProtocolChecker check{"check"};
    Target tgt{"tgt"};
    Reporting() : sc_core::sc_module("reporting") {
      init.socket.bind(check.target);
      check.initiator.bind(tgt.socket);
      SC_THREAD(run);
    }
    void run() {
      Burst x;
      x.p.set_response_status(tlm::TLM_OK_RESPONSE);
      sc_time t;
      init.socket->b_transport(x.p, t);
    }
  };
  Reporting r;
  try {
    sc_core::sc_start();
  } catch (const sc_core::sc_report&) {
  }
}

TEST(ModelProtocolChecker, ReportModeIsAnError) {
  EXPECT_NONFATAL_FAILURE(report_a_violation(), "reporting.check: gp.status-on-entry");
}

} // namespace
