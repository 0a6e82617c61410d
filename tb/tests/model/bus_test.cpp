// The bus layer: AXI burst splitting and checking, the AxiMaster's port timing,
// the interconnect's decoding, translation, errors and DMI, and the DDR's
// bandwidth, data and DMI; loosely and approximately timed traffic ending at the
// same simulated time.
#include "model/bus/axi.hpp"
#include "model/bus/axi_master.hpp"
#include "model/bus/interconnect.hpp"
#include "model/mem/ddr.hpp"
#include "tb/testing/payload.hpp"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>
#include <systemc>
#include <tlm>
#include <tlm_utils/simple_initiator_socket.h>
#include <tlm_utils/simple_target_socket.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace {

using clothsoc::model::Activity;
using clothsoc::model::AddressRange;
using clothsoc::model::AxiBurst;
using clothsoc::model::AxiBurstType;
using clothsoc::model::AxiExtension;
using clothsoc::model::AxiMaster;
using clothsoc::model::AxiPortConfig;
using clothsoc::model::AxiTransferResult;
using clothsoc::model::Ddr;
using clothsoc::model::DdrConfig;
using clothsoc::model::Interconnect;
using clothsoc::model::TimingStyle;
using sc_core::SC_NS;
using sc_core::sc_time;

sc_time cycle() {
  return sc_time(10, SC_NS);
}
sc_time cycles(std::uint64_t n) {
  return sc_time::from_value(cycle().value() * n);
}

AxiPortConfig port(unsigned bits, unsigned outstanding = 16, unsigned beats = 16) {
  AxiPortConfig c;
  c.data_bits = bits;
  c.max_burst_beats = beats;
  c.max_outstanding = outstanding;
  return c;
}

std::vector<std::uint8_t> pattern(std::size_t n, unsigned seed) {
  std::vector<std::uint8_t> v(n);
  std::uint32_t x = 2463534242u + seed;
  for (auto& b : v) {
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    b = static_cast<std::uint8_t>(x);
  }
  return v;
}

// Runs a test body in an SC_THREAD.
struct Script : sc_core::sc_module {
  std::function<void()> body;
  Script(const sc_core::sc_module_name& n, std::function<void()> b) : sc_core::sc_module(n), body(std::move(b)) {
    SC_THREAD(run);
  }
  void run() { body(); }
};

// Sends hand-made payloads and records DMI invalidations.
struct Probe : sc_core::sc_module {
  tlm_utils::simple_initiator_socket<Probe> socket{"socket"};
  std::vector<std::pair<sc_dt::uint64, sc_dt::uint64>> invalidated;
  explicit Probe(const sc_core::sc_module_name& n) : sc_core::sc_module(n) {
    socket.register_invalidate_direct_mem_ptr(this, &Probe::invalidate);
  }
  void invalidate(sc_dt::uint64 start, sc_dt::uint64 end) { invalidated.emplace_back(start, end); }
};

using clothsoc::testing::Payload;

// ---------------------------------------------------------------------------
// split_bursts, validate, check_burst

TEST(ModelBus, ValidatePortConfig) {
  EXPECT_EQ(clothsoc::model::validate(port(256)), "");
  EXPECT_EQ(clothsoc::model::validate(port(32, 1, 256)), "");
  EXPECT_NE(clothsoc::model::validate(port(16)), "");
  EXPECT_NE(clothsoc::model::validate(port(96)), "");
  EXPECT_NE(clothsoc::model::validate(port(2048)), "");
  EXPECT_NE(clothsoc::model::validate(port(64, 16, 0)), "");
  EXPECT_NE(clothsoc::model::validate(port(64, 16, 257)), "");
  EXPECT_NE(clothsoc::model::validate(port(64, 0)), "");
}

TEST(ModelBus, SplitBurstsCrossing4kSplitsInTwo) {
  const std::vector<AxiBurst> b = clothsoc::model::split_bursts(4096 - 256, 512, port(256));
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].address, 4096u - 256);
  EXPECT_EQ(b[0].bytes, 256u);
  EXPECT_EQ(b[0].beats, 8u);
  EXPECT_EQ(b[1].address, 4096u);
  EXPECT_EQ(b[1].bytes, 256u);
  EXPECT_EQ(b[1].beats, 8u);
}

TEST(ModelBus, SplitBurstsAtMost16BeatsOf256Bits) {
  const std::vector<AxiBurst> b = clothsoc::model::split_bursts(0x10000, 4096, port(256));
  ASSERT_EQ(b.size(), 8u); // 16 beats x 32 B = 512 B each
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(b[i].address, 0x10000u + 512 * i);
    EXPECT_EQ(b[i].bytes, 512u);
    EXPECT_EQ(b[i].beats, 16u);
  }
}

TEST(ModelBus, SplitBurstsPartialLastBeat) {
  const std::vector<AxiBurst> b = clothsoc::model::split_bursts(0x40, 100, port(256));
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0].bytes, 100u);
  EXPECT_EQ(b[0].beats, 4u); // 3 full beats of 32 B and one of 4
}

TEST(ModelBus, SplitBursts32BitPort) {
  // 16 beats x 4 B = 64 B per burst: 64 + 64 + 64 + 8 (2 beats).
  const std::vector<AxiBurst> b = clothsoc::model::split_bursts(0x1000, 200, port(32));
  ASSERT_EQ(b.size(), 4u);
  EXPECT_EQ(b[0].beats, 16u);
  EXPECT_EQ(b[2].address, 0x1000u + 128);
  EXPECT_EQ(b[3].bytes, 8u);
  EXPECT_EQ(b[3].beats, 2u);
  // Unaligned and crossing a 4 KB boundary: the first burst ends on it.
  const std::vector<AxiBurst> c = clothsoc::model::split_bursts(0x1FF0, 40, port(32));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].bytes, 16u);
  EXPECT_EQ(c[0].beats, 4u);
  EXPECT_EQ(c[1].address, 0x2000u);
  EXPECT_EQ(c[1].bytes, 24u);
  EXPECT_EQ(c[1].beats, 6u);
  EXPECT_TRUE(clothsoc::model::split_bursts(0x1000, 0, port(32)).empty());
}

TEST(ModelBus, SplitBurstsCoverTheBlockWithLegalBursts) {
  for (unsigned bits : {32u, 64u, 256u, 512u, 1024u}) {
    for (unsigned beats : {1u, 16u, 256u}) {
      const AxiPortConfig c = port(bits, 16, beats);
      const std::uint64_t start = 4096 * 3 - 77;
      const std::uint64_t bytes = 70000;
      std::uint64_t at = start;
      for (const AxiBurst& b : clothsoc::model::split_bursts(start, bytes, c)) {
        EXPECT_EQ(b.address, at);
        EXPECT_LE(b.beats, beats);
        EXPECT_GT(b.bytes, (b.beats - 1) * c.beat_bytes());
        EXPECT_LE(b.bytes, b.beats * c.beat_bytes());
        EXPECT_EQ(b.address / 4096, (b.address + b.bytes - 1) / 4096);
        at += b.bytes;
      }
      EXPECT_EQ(at, start + bytes);
    }
  }
}

tlm::tlm_response_status check(const Payload& b, std::string* why = nullptr) {
  return clothsoc::model::check_burst(b.p, why);
}

TEST(ModelBus, CheckBurstAcceptsLegalBursts) {
  std::string why = "stale";
  EXPECT_EQ(check(Payload(tlm::TLM_READ_COMMAND, 0x1000, 512), &why), tlm::TLM_OK_RESPONSE);
  EXPECT_EQ(why, "");
  EXPECT_EQ(check(Payload(tlm::TLM_WRITE_COMMAND, 0x1F00, 100)), tlm::TLM_OK_RESPONSE);
  Payload ignore(tlm::TLM_IGNORE_COMMAND, 0x1000, 64);
  ignore.ext->write = true;
  EXPECT_EQ(check(ignore), tlm::TLM_OK_RESPONSE);
  Payload longest(tlm::TLM_READ_COMMAND, 0x0, 4096);
  longest.ext->beat_bytes = 16;
  longest.ext->beats = 256;
  EXPECT_EQ(check(longest), tlm::TLM_OK_RESPONSE);
  // No extension: a single beat.
  EXPECT_EQ(check(Payload(tlm::TLM_READ_COMMAND, 0x10, 4, nullptr, false)), tlm::TLM_OK_RESPONSE);
  EXPECT_EQ(check(Payload(tlm::TLM_READ_COMMAND, 0x10, 256, nullptr, false)), tlm::TLM_BURST_ERROR_RESPONSE);
}

TEST(ModelBus, CheckBurstRejectsIllegalBursts) {
  std::string why;
  Payload none(tlm::TLM_READ_COMMAND, 0x1000, 32);
  none.ext->beats = 0;
  none.p.set_data_length(0);
  none.p.set_streaming_width(0);
  EXPECT_EQ(check(none, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("0 beats"), std::string::npos) << why;

  Payload too_long(tlm::TLM_READ_COMMAND, 0x0, 4096);
  too_long.ext->beat_bytes = 4;
  too_long.ext->beats = 257;
  too_long.p.set_data_length(257 * 4 - 4 + 1);
  too_long.p.set_streaming_width(257 * 4 - 4 + 1);
  EXPECT_EQ(check(too_long, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("257 beats"), std::string::npos) << why;

  Payload wrap(tlm::TLM_READ_COMMAND, 0x1000, 64);
  wrap.ext->burst = AxiBurstType::Wrap;
  EXPECT_EQ(check(wrap, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("WRAP"), std::string::npos) << why;

  Payload odd_beat(tlm::TLM_READ_COMMAND, 0x1000, 48);
  odd_beat.ext->beat_bytes = 24;
  odd_beat.ext->beats = 2;
  EXPECT_EQ(check(odd_beat, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("24 bytes"), std::string::npos) << why;

  EXPECT_EQ(check(Payload(tlm::TLM_READ_COMMAND, 0x1FF0, 32), &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("4 KB"), std::string::npos) << why;

  Payload enables(tlm::TLM_WRITE_COMMAND, 0x1000, 32);
  unsigned char be[4] = {0xff, 0, 0xff, 0};
  enables.p.set_byte_enable_ptr(be);
  enables.p.set_byte_enable_length(4);
  EXPECT_EQ(check(enables, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("byte enables"), std::string::npos) << why;

  Payload short_data(tlm::TLM_READ_COMMAND, 0x1000, 64);
  short_data.ext->beats = 3; // 64 B fill only 2 beats of 32
  EXPECT_EQ(check(short_data), tlm::TLM_BURST_ERROR_RESPONSE);

  Payload streaming(tlm::TLM_READ_COMMAND, 0x1000, 64);
  streaming.p.set_streaming_width(32);
  EXPECT_EQ(check(streaming), tlm::TLM_BURST_ERROR_RESPONSE);

  Payload direction(tlm::TLM_READ_COMMAND, 0x1000, 64);
  direction.ext->write = true;
  EXPECT_EQ(check(direction), tlm::TLM_BURST_ERROR_RESPONSE);
}

// ---------------------------------------------------------------------------
// Through the interconnect

constexpr std::uint64_t kDdrBase = 0x80000000ull;

// An interconnect with a DDR at kDdrBase and masters of the given ports.
struct Bus : sc_core::sc_module {
  Interconnect ic{"ic"};
  Ddr ddr;
  std::vector<std::unique_ptr<AxiMaster>> masters;
  Probe probe{"probe"};
  // trains: the masters send burst trains and the DDR's range takes them (the
  // DDR replays epochs if cfg.replay); off: every burst a payload of its own.
  Bus(const sc_core::sc_module_name& n, TimingStyle style, const std::vector<AxiPortConfig>& ports,
      const DdrConfig& cfg = {}, std::uint64_t mapped = 0, bool trains = false)
      : sc_core::sc_module(n), ddr("ddr", cfg) {
    ic.initiator.bind(ddr.socket);
    ic.map(0, AddressRange{"ddr", kDdrBase, mapped != 0 ? mapped : cfg.capacity_bytes, trains});
    for (std::size_t i = 0; i < ports.size(); ++i) {
      std::string name = "m";
      name += std::to_string(i);
      masters.push_back(std::make_unique<AxiMaster>(name.c_str(), ports[i], cycle(), style));
      masters.back()->use_trains(trains);
      masters.back()->socket.bind(ic.target);
    }
    probe.socket.bind(ic.target);
  }
  AxiMaster& m(std::size_t i = 0) { return *masters.at(i); }
};

DdrConfig small_ddr() {
  DdrConfig c;
  c.capacity_bytes = 64ull << 20;
  return c;
}

TEST(ModelBus, BurstAcross4kReachesTheDdrAsTwoTransactions) {
  Bus bus("bus", TimingStyle::LooselyTimed, {port(256)}, small_ddr());
  const std::vector<std::uint8_t> src = pattern(512, 1);
  std::vector<std::uint8_t> back(512);
  AxiTransferResult w, r;
  Script s("s", [&] {
    sc_time local;
    w = bus.m().write(kDdrBase + 0x2000 - 256, src.data(), src.size(), local);
    r = bus.m().read(kDdrBase + 0x2000 - 256, back.data(), back.size(), local);
  });
  sc_core::sc_start();
  EXPECT_TRUE(w.ok());
  EXPECT_EQ(w.bursts, 2u);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(bus.ddr.transactions(), 4u);
  EXPECT_EQ(bus.ddr.bytes_written(), 512u);
  EXPECT_EQ(bus.ddr.bytes_read(), 512u);
  EXPECT_EQ(back, src);
  EXPECT_EQ(std::memcmp(bus.ddr.data() + 0x2000 - 256, src.data(), src.size()), 0);
  EXPECT_EQ(bus.m().bursts_issued(), 4u);
  EXPECT_EQ(bus.m().bytes_moved(), 1024u);
}

TEST(ModelBus, DecodeMissAnswersAddressError) {
  Bus bus("bus", TimingStyle::LooselyTimed, {port(256)}, small_ddr());
  AxiTransferResult below, straddle;
  tlm::tlm_response_status raw = tlm::TLM_INCOMPLETE_RESPONSE;
  std::vector<std::uint8_t> buf(256);
  Script s("s", [&] {
    sc_time local;
    below = bus.m().read(0x1000, buf.data(), 64, local);
    // The last 128 B of the range and 128 B past it: the second burst misses.
    straddle = bus.m().read(kDdrBase + (64ull << 20) - 128, buf.data(), 256, local);
    std::uint32_t word = 0;
    Payload p(tlm::TLM_READ_COMMAND, 0x7FFFFFFCull, 4, reinterpret_cast<std::uint8_t*>(&word), false);
    bus.probe.socket->b_transport(p.p, local);
    raw = p.p.get_response_status();
  });
  sc_core::sc_start();
  EXPECT_EQ(below.status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
  EXPECT_EQ(below.failed_address, 0x1000u);
  EXPECT_EQ(straddle.status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
  EXPECT_EQ(straddle.failed_address, kDdrBase + (64ull << 20));
  EXPECT_EQ(straddle.bursts, 2u);
  EXPECT_EQ(raw, tlm::TLM_ADDRESS_ERROR_RESPONSE);
  EXPECT_EQ(bus.ic.decode_errors(), 3u);
  EXPECT_EQ(bus.ddr.transactions(), 1u); // only the first half of the straddling read
}

TEST(ModelBus, BadBurstAnswersBurstErrorWithoutReachingTheTarget) {
  Bus bus("bus", TimingStyle::LooselyTimed, {}, small_ddr());
  std::vector<std::uint8_t> buf(64);
  tlm::tlm_response_status wrap = tlm::TLM_INCOMPLETE_RESPONSE, crossing = wrap, single = wrap, good = wrap;
  Script s("s", [&] {
    sc_time local;
    Payload w(tlm::TLM_READ_COMMAND, kDdrBase + 0x100, 64, buf.data());
    w.ext->burst = AxiBurstType::Wrap;
    bus.probe.socket->b_transport(w.p, local);
    wrap = w.p.get_response_status();
    Payload c(tlm::TLM_READ_COMMAND, kDdrBase + 0xFE0, 64, buf.data());
    bus.probe.socket->b_transport(c.p, local);
    crossing = c.p.get_response_status();
    Payload one(tlm::TLM_WRITE_COMMAND, kDdrBase + 0x100, 64, buf.data(), false);
    bus.probe.socket->b_transport(one.p, local); // 64 B without an extension: one beat, legal
    single = one.p.get_response_status();
    Payload ok(tlm::TLM_READ_COMMAND, kDdrBase + 0x100, 64, buf.data());
    bus.probe.socket->b_transport(ok.p, local);
    good = ok.p.get_response_status();
    EXPECT_EQ(ok.p.get_address(), kDdrBase + 0x100); // restored on the way back
  });
  sc_core::sc_start();
  EXPECT_EQ(wrap, tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_EQ(crossing, tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_EQ(single, tlm::TLM_OK_RESPONSE);
  EXPECT_EQ(good, tlm::TLM_OK_RESPONSE);
  EXPECT_EQ(bus.ic.burst_errors(), 2u);
  EXPECT_EQ(bus.ddr.transactions(), 2u);
}

TEST(ModelBus, ApproximatelyTimedErrorsComeBackAtOnce) {
  Bus bus("bus", TimingStyle::ApproximatelyTimed, {port(512)}, small_ddr());
  AxiTransferResult miss, ok;
  sc_time miss_at;
  std::vector<std::uint8_t> buf(8192);
  Script s("s", [&] {
    sc_time local;
    miss = bus.m().read(0x40, buf.data(), buf.size(), local);
    miss_at = sc_core::sc_time_stamp();
    ok = bus.m().read(kDdrBase, buf.data(), buf.size(), local);
  });
  sc_core::sc_start();
  EXPECT_EQ(miss.status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
  EXPECT_EQ(miss.bursts, 1u);
  EXPECT_EQ(miss_at, sc_core::SC_ZERO_TIME);
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ok.bursts, 8u);
  EXPECT_EQ(bus.ic.decode_errors(), 1u);
}

TEST(ModelBus, OverlappingRangesAreAnError) {
  Interconnect ic("ic");
  ic.map(0, AddressRange{"a", 0x1000, 0x1000});
  ic.map(1, AddressRange{"b", 0x2000, 0x1000}); // adjacent: fine
  EXPECT_NONFATAL_FAILURE(
      {
        try {
          ic.map(2, AddressRange{"c", 0x1800, 0x100});
        } catch (const sc_core::sc_report&) {
        }
      },
      "overlaps 'a'");
  EXPECT_EQ(ic.ranges().size(), 2u);
}

TEST(ModelBus, DebugTransportIsTranslated) {
  Bus bus("bus", TimingStyle::LooselyTimed, {}, small_ddr());
  unsigned wrote = 0, read = 0, cut = 0, missed = 1;
  std::uint8_t word[8] = {1, 2, 3, 4, 5, 6, 7, 8};
  std::uint8_t back[8] = {};
  Script s("s", [&] {
    Payload w(tlm::TLM_WRITE_COMMAND, kDdrBase + 0x123, 8, word, false);
    wrote = bus.probe.socket->transport_dbg(w.p);
    Payload r(tlm::TLM_READ_COMMAND, kDdrBase + 0x123, 8, back, false);
    read = bus.probe.socket->transport_dbg(r.p);
    Payload end(tlm::TLM_READ_COMMAND, kDdrBase + (64ull << 20) - 3, 8, back, false);
    cut = bus.probe.socket->transport_dbg(end.p);
    Payload miss(tlm::TLM_READ_COMMAND, 0x10, 8, back, false);
    missed = bus.probe.socket->transport_dbg(miss.p);
  });
  sc_core::sc_start();
  EXPECT_EQ(wrote, 8u);
  EXPECT_EQ(read, 8u);
  EXPECT_EQ(cut, 3u);
  EXPECT_EQ(missed, 0u);
  EXPECT_EQ(std::memcmp(bus.ddr.data() + 0x123, word, 8), 0);
  EXPECT_EQ(bus.ddr.transactions(), 0u); // debug is not traffic
  EXPECT_EQ(sc_core::sc_time_stamp(), sc_core::SC_ZERO_TIME);
}

// ---------------------------------------------------------------------------
// DDR bandwidth and data

// 8 MiB through a 512-bit port at 100 MHz: the port moves 64 B per cycle (6.4
// GB/s), a DDR channel 19.25 GB/s, and a 1 KB burst (16 beats) holds its
// channel 53 ns against 160 ns on the port: the port binds, 131072 cycles.
TEST(ModelBus, DdrTransferTakesThePortTime) {
  Bus bus("bus", TimingStyle::LooselyTimed, {port(512)});
  constexpr std::uint64_t kBytes = 8ull << 20;
  std::vector<std::uint8_t> buf(kBytes);
  sc_time took;
  AxiTransferResult r;
  Script s("s", [&] {
    sc_time local;
    r = bus.m().read(kDdrBase, buf.data(), kBytes, local);
    took = local;
  });
  sc_core::sc_start();
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r.bursts, 8192u);
  const sc_time expected = cycles(kBytes / 64); // 1310.72 us
  std::printf("8 MiB, 512-bit port, 4 x 19.25 GB/s DDR: %s (port limit %s)\n", took.to_string().c_str(),
              expected.to_string().c_str());
  EXPECT_GE(took, expected);
  EXPECT_NEAR(took.to_seconds(), expected.to_seconds(), expected.to_seconds() * 0.01);
  EXPECT_EQ(took.value() % cycle().value(), 0u);
  EXPECT_EQ(bus.ddr.bytes_read(), kBytes);
}

// The same 8 MiB from a DDR of one channel at 3.2 GB/s: a 1 KB burst holds the
// channel 320 ns against 160 ns on the port, so the channel binds: 2621.44 us.
TEST(ModelBus, DdrTransferTakesTheChannelTimeWhenSlower) {
  DdrConfig slow;
  slow.capacity_bytes = 64ull << 20;
  slow.channels = 1;
  slow.channel_gbytes_per_s = 3.2;
  Bus bus("bus", TimingStyle::LooselyTimed, {port(512)}, slow);
  constexpr std::uint64_t kBytes = 8ull << 20;
  std::vector<std::uint8_t> buf(kBytes, 0x5a);
  sc_time took;
  AxiTransferResult w;
  Script s("s", [&] {
    sc_time local;
    w = bus.m().write(kDdrBase, buf.data(), kBytes, local);
    took = local;
  });
  sc_core::sc_start();
  ASSERT_TRUE(w.ok());
  const sc_time expected(static_cast<double>(kBytes) / 3.2e9, sc_core::SC_SEC);
  std::printf("8 MiB, 512-bit port, 1 x 3.2 GB/s DDR: %s (channel limit %s)\n", took.to_string().c_str(),
              expected.to_string().c_str());
  EXPECT_GE(took, expected);
  EXPECT_NEAR(took.to_seconds(), expected.to_seconds(), expected.to_seconds() * 0.01);
  EXPECT_EQ(bus.ddr.bytes_written(), kBytes);
  EXPECT_EQ(bus.ddr.data()[kBytes - 1], 0x5a);
}

TEST(ModelBus, WrittenDataReadsBackEqual) {
  Bus bus("bus", TimingStyle::LooselyTimed, {port(256), port(32, 1)}, small_ddr());
  const std::vector<std::uint8_t> src = pattern(100003, 7);
  std::vector<std::uint8_t> wide(src.size()), narrow(src.size());
  bool ok = false;
  Script s("s", [&] {
    sc_time local;
    ok = bus.m(0).write(kDdrBase + 0x10001, src.data(), src.size(), local).ok();
    ok = bus.m(0).read(kDdrBase + 0x10001, wide.data(), wide.size(), local).ok() && ok;
    wait(local);
    local = sc_core::SC_ZERO_TIME;
    ok = bus.m(1).read(kDdrBase + 0x10001, narrow.data(), narrow.size(), local).ok() && ok;
  });
  sc_core::sc_start();
  EXPECT_TRUE(ok);
  EXPECT_EQ(wide, src);
  EXPECT_EQ(narrow, src);
  EXPECT_EQ(std::memcmp(bus.ddr.data() + 0x10001, src.data(), src.size()), 0);
  EXPECT_EQ(bus.ddr.bytes_written(), src.size());
  EXPECT_EQ(bus.ddr.bytes_read(), 2 * src.size());
}

TEST(ModelBus, DdrOutsideCapacityIsAnAddressError) {
  // The interconnect maps more than the DDR has: the DDR itself refuses.
  Bus bus("bus", TimingStyle::ApproximatelyTimed, {port(64)}, small_ddr(), 128ull << 20);
  AxiTransferResult r;
  std::vector<std::uint8_t> buf(64);
  Script s("s", [&] {
    sc_time local;
    r = bus.m().read(kDdrBase + (64ull << 20), buf.data(), buf.size(), local);
  });
  sc_core::sc_start();
  EXPECT_EQ(r.status, tlm::TLM_ADDRESS_ERROR_RESPONSE);
  EXPECT_EQ(bus.ic.decode_errors(), 0u);
  EXPECT_EQ(bus.ddr.transactions(), 0u);
}

// ---------------------------------------------------------------------------
// DMI

TEST(ModelBus, DmiThroughTheInterconnect) {
  DdrConfig cfg = small_ddr();
  // Only the first 32 MiB of the 64 MiB DDR are mapped: the grant is clamped.
  Bus bus("bus", TimingStyle::LooselyTimed, {port(512)}, cfg, 32ull << 20);
  tlm::tlm_dmi dmi, hole;
  bool granted = false, hole_granted = true;
  const std::vector<std::uint8_t> src = pattern(65536, 3);
  std::vector<std::uint8_t> back(src.size());
  sc_time real_read, ignore_read, ignore_write, real_write;
  Script s("s", [&] {
    Payload req(tlm::TLM_READ_COMMAND, kDdrBase + 0x12345, 4, nullptr, false);
    granted = bus.probe.socket->get_direct_mem_ptr(req.p, dmi);
    EXPECT_EQ(req.p.get_address(), kDdrBase + 0x12345);
    Payload miss(tlm::TLM_READ_COMMAND, 0x1000, 4, nullptr, false);
    hole_granted = bus.probe.socket->get_direct_mem_ptr(miss.p, hole);

    sc_time local;
    ASSERT_TRUE(bus.m().write(kDdrBase + 0x20000, src.data(), src.size(), local).ok());
    wait(local);
    sc_time t0 = sc_core::sc_time_stamp();
    local = sc_core::SC_ZERO_TIME;
    ASSERT_TRUE(bus.m().read(kDdrBase + 0x20000, back.data(), back.size(), local).ok());
    real_read = local;
    wait(local);
    // A DMI user copies the data itself and issues timing-only bursts.
    local = sc_core::SC_ZERO_TIME;
    std::memcpy(back.data(), dmi.get_dmi_ptr() + (kDdrBase + 0x20000 - dmi.get_start_address()), back.size());
    ASSERT_TRUE(bus.m().read(kDdrBase + 0x20000, nullptr, back.size(), local).ok());
    ignore_read = local;
    wait(local);
    local = sc_core::SC_ZERO_TIME;
    ASSERT_TRUE(bus.m().write(kDdrBase + 0x40000, nullptr, src.size(), local).ok());
    ignore_write = local;
    wait(local);
    local = sc_core::SC_ZERO_TIME;
    ASSERT_TRUE(bus.m().write(kDdrBase + 0x40000, src.data(), src.size(), local).ok());
    real_write = local;
    (void)t0;
  });
  sc_core::sc_start();
  ASSERT_TRUE(granted);
  EXPECT_EQ(dmi.get_dmi_ptr(), bus.ddr.data());
  EXPECT_EQ(dmi.get_start_address(), kDdrBase);
  EXPECT_EQ(dmi.get_end_address(), kDdrBase + (32ull << 20) - 1);
  EXPECT_TRUE(dmi.is_read_write_allowed());
  EXPECT_EQ(dmi.get_read_latency(), cfg.latency);
  EXPECT_EQ(dmi.get_write_latency(), cfg.latency);
  EXPECT_FALSE(hole_granted);
  EXPECT_EQ(hole.get_start_address(), 0u);
  EXPECT_EQ(hole.get_end_address(), kDdrBase - 1);
  EXPECT_EQ(back, src);
  EXPECT_GT(real_read, sc_core::SC_ZERO_TIME);
  EXPECT_EQ(ignore_read, real_read);
  EXPECT_EQ(ignore_write, real_write);
  std::printf("64 KiB read: %s real, %s timing-only; write: %s real, %s timing-only\n", real_read.to_string().c_str(),
              ignore_read.to_string().c_str(), real_write.to_string().c_str(), ignore_write.to_string().c_str());
  EXPECT_EQ(bus.ddr.bytes_read(), 2 * src.size()); // the IGNORE bursts count as the traffic they stand for
}

// A target that reads every byte of every payload's data, as a protocol checker
// or a monitor may, and records what it saw.
struct DataReader : sc_core::sc_module {
  tlm_utils::simple_target_socket<DataReader> socket{"socket"};
  unsigned ignored = 0, null_data = 0;
  std::uint64_t sum = 0;
  explicit DataReader(const sc_core::sc_module_name& n) : sc_core::sc_module(n) {
    socket.register_b_transport(this, &DataReader::b_transport);
  }
  void b_transport(tlm::tlm_generic_payload& p, sc_time&) {
    ignored += p.get_command() == tlm::TLM_IGNORE_COMMAND ? 1 : 0;
    if (p.get_data_ptr() == nullptr) {
      ++null_data;
    } else {
      for (unsigned i = 0; i < p.get_data_length(); ++i) {
        sum += p.get_data_ptr()[i];
      }
    }
    p.set_response_status(tlm::TLM_OK_RESPONSE);
  }
};

// Timing-only bursts (a DMI user's, a streaming pass's) are TLM_IGNORE_COMMAND
// with a valid data pointer as long as the burst, on every port width.
TEST(ModelBus, TimingOnlyBurstsCarryAValidDataPointer) {
  const std::vector<unsigned> widths = {32, 256, 1024};
  std::vector<std::unique_ptr<AxiMaster>> masters;
  std::vector<std::unique_ptr<DataReader>> readers;
  std::vector<std::unique_ptr<Script>> scripts;
  for (const unsigned bits : widths) {
    const std::string n = std::to_string(bits);
    masters.push_back(std::make_unique<AxiMaster>(("m" + n).c_str(), port(bits, 16, 256), cycle()));
    readers.push_back(std::make_unique<DataReader>(("r" + n).c_str()));
    masters.back()->socket.bind(readers.back()->socket);
    AxiMaster* m = masters.back().get();
    scripts.push_back(std::make_unique<Script>(("s" + n).c_str(), [m] {
      sc_time local;
      EXPECT_TRUE(m->read(0x1003, nullptr, 70000, local).ok());
      EXPECT_TRUE(m->write(0x20000, nullptr, 9000, local).ok());
    }));
  }
  sc_core::sc_start();
  for (std::size_t k = 0; k < widths.size(); ++k) {
    EXPECT_GT(readers[k]->ignored, 2u) << widths[k];
    EXPECT_EQ(readers[k]->null_data, 0u) << widths[k];
    EXPECT_EQ(readers[k]->sum, 0u) << widths[k]; // the zeroed buffer
  }
}

// A target that invalidates DMI for a local range when told to.
struct Invalidator : sc_core::sc_module {
  tlm_utils::simple_target_socket<Invalidator> socket{"socket"};
  explicit Invalidator(const sc_core::sc_module_name& n) : sc_core::sc_module(n) {
    socket.register_b_transport(this, &Invalidator::b_transport);
  }
  void b_transport(tlm::tlm_generic_payload& p, sc_time&) {
    socket->invalidate_direct_mem_ptr(0x100, ~sc_dt::uint64{0});
    p.set_response_status(tlm::TLM_OK_RESPONSE);
  }
};

TEST(ModelBus, DmiInvalidationReachesEveryInitiatorTranslated) {
  Interconnect ic("ic");
  Ddr ddr("ddr", small_ddr());
  Invalidator inv("inv");
  Probe a("a"), b("b");
  ic.initiator.bind(ddr.socket);
  ic.initiator.bind(inv.socket);
  ic.map(0, AddressRange{"ddr", kDdrBase, 64ull << 20});
  ic.map(1, AddressRange{"inv", 0x40000000, 0x1000});
  a.socket.bind(ic.target);
  b.socket.bind(ic.target);
  Script s("s", [&] {
    std::uint32_t word = 0;
    sc_time local;
    Payload p(tlm::TLM_WRITE_COMMAND, 0x40000010, 4, reinterpret_cast<std::uint8_t*>(&word), false);
    a.socket->b_transport(p.p, local);
  });
  sc_core::sc_start();
  for (const Probe* probe : {&a, &b}) {
    ASSERT_EQ(probe->invalidated.size(), 1u);
    EXPECT_EQ(probe->invalidated[0].first, 0x40000100u);
    EXPECT_EQ(probe->invalidated[0].second, 0x40000FFFu); // clamped to the range
  }
}

// ---------------------------------------------------------------------------
// Loosely versus approximately timed

// Several reads and writes of different sizes and alignments, on 32-bit and
// 512-bit ports with 1 and 16 bursts outstanding, through an interconnect to a
// DDR; returns the completion time of each.
struct Traffic : sc_core::sc_module {
  Bus bus;
  std::vector<sc_time> completions;
  std::vector<std::vector<std::uint8_t>> reads;
  bool all_ok = true;
  TimingStyle style;
  Traffic(const sc_core::sc_module_name& n, TimingStyle s)
      : sc_core::sc_module(n), bus("bus", s, {port(32, 1), port(32, 16), port(512, 1), port(512, 16)}, small_ddr()),
        style(s) {
    SC_THREAD(run);
  }
  void run() {
    struct Op {
      std::size_t master;
      bool write;
      std::uint64_t offset, bytes;
      bool timing_only;
    };
    const std::vector<Op> ops = {
        {3, true, 0x10000, 300000, false}, {0, false, 0x10003, 1000, false},   {1, true, 0x1FFF9C, 5000, false},
        {2, false, 0x10000, 65536, false}, {3, false, 0x10000, 300000, false}, {1, false, 0x5000, 8192, true},
        {2, true, 0x300001, 4097, false},  {0, true, 0x400000, 4, false},      {1, false, 0x1FFF9C, 5000, false},
        {2, false, 0x300000, 4099, false}, {3, true, 0x600000, 1 << 20, true}, {0, false, 0x400000, 4, false},
    };
    sc_time local;
    for (std::size_t i = 0; i < ops.size(); ++i) {
      const Op& op = ops[i];
      std::vector<std::uint8_t> data =
          op.write ? pattern(op.bytes, static_cast<unsigned>(i)) : std::vector<std::uint8_t>(op.bytes);
      std::uint8_t* ptr = op.timing_only ? nullptr : data.data();
      AxiMaster& m = bus.m(op.master);
      const AxiTransferResult r = op.write ? m.write(kDdrBase + op.offset, ptr, op.bytes, local)
                                           : m.read(kDdrBase + op.offset, ptr, op.bytes, local);
      all_ok = all_ok && r.ok();
      completions.push_back(sc_core::sc_time_stamp() + local);
      if (!op.write) {
        reads.push_back(std::move(data));
      }
      if (i == 5 && style == TimingStyle::LooselyTimed) {
        wait(local); // synchronise once on the way: it must not change any time
        local = sc_core::SC_ZERO_TIME;
      }
    }
  }
};

TEST(ModelBus, LooselyAndApproximatelyTimedEndAtTheSameTime) {
  Traffic lt("lt", TimingStyle::LooselyTimed);
  Traffic at("at", TimingStyle::ApproximatelyTimed);
  sc_core::sc_start();
  EXPECT_TRUE(lt.all_ok);
  EXPECT_TRUE(at.all_ok);
  ASSERT_EQ(lt.completions.size(), at.completions.size());
  for (std::size_t i = 0; i < lt.completions.size(); ++i) {
    EXPECT_EQ(lt.completions[i], at.completions[i]) << "operation " << i;
  }
  EXPECT_EQ(lt.reads, at.reads);
  EXPECT_EQ(lt.bus.ddr.transactions(), at.bus.ddr.transactions());
  EXPECT_EQ(lt.bus.ddr.bytes_read(), at.bus.ddr.bytes_read());
  EXPECT_EQ(lt.bus.ddr.bytes_written(), at.bus.ddr.bytes_written());
  const std::vector<std::uint8_t> first = pattern(300000, 0);
  EXPECT_EQ(lt.reads[0], std::vector<std::uint8_t>(first.begin() + 3, first.begin() + 1003));
  std::printf("LT completion %s, AT completion %s (AT simulated until %s)\n", lt.completions.back().to_string().c_str(),
              at.completions.back().to_string().c_str(), sc_core::sc_time_stamp().to_string().c_str());
  for (std::size_t i = 0; i < lt.completions.size(); ++i) {
    EXPECT_EQ(lt.completions[i].value() % cycle().value(), 0u) << "operation " << i;
  }
}

// The activity the master and the DDR report for tracing: the same bursts, at
// the same times, loosely and approximately timed; the DDR's pieces add up to
// its byte counters.
TEST(ModelBus, ObservedActivityIsTheSameLooselyAndApproximatelyTimed) {
  struct Seen {
    std::vector<std::tuple<std::size_t, bool, std::uint64_t, std::uint64_t, unsigned, sc_time, sc_time>> bursts;
    std::uint64_t ddr_read = 0, ddr_written = 0;
    bool ordered = true;
  };
  Traffic lt("lt", TimingStyle::LooselyTimed);
  Traffic at("at", TimingStyle::ApproximatelyTimed);
  Seen seen_lt, seen_at;
  for (auto [t, seen] : {std::pair{&lt, &seen_lt}, std::pair{&at, &seen_at}}) {
    for (std::size_t m = 0; m < t->bus.masters.size(); ++m) {
      t->bus.m(m).observe([seen, m](const Activity& a) {
        if (a.kind == Activity::Kind::AxiBurst || a.kind == Activity::Kind::AxiDone) {
          seen->bursts.emplace_back(m, a.write, a.address, a.bytes, a.beats, a.start, a.end);
          seen->ordered = seen->ordered && a.end > a.start;
        }
      });
    }
    t->bus.ddr.observe([seen](const Activity& a) {
      EXPECT_EQ(a.kind, Activity::Kind::DdrAccess);
      EXPECT_LT(a.channel, 4u);
      EXPECT_GE(a.end, a.start);
      (a.write ? seen->ddr_written : seen->ddr_read) += a.bytes;
    });
  }
  sc_core::sc_start();
  ASSERT_FALSE(seen_lt.bursts.empty());
  EXPECT_TRUE(seen_lt.ordered);
  EXPECT_TRUE(seen_at.ordered);
  std::sort(seen_lt.bursts.begin(), seen_lt.bursts.end());
  std::sort(seen_at.bursts.begin(), seen_at.bursts.end());
  EXPECT_EQ(seen_lt.bursts, seen_at.bursts);
  std::uint64_t bursts = 0;
  for (const auto& m : lt.bus.masters) {
    bursts += m->bursts_issued();
  }
  EXPECT_EQ(seen_lt.bursts.size(), bursts);
  for (auto [t, seen] : {std::pair{&lt, &seen_lt}, std::pair{&at, &seen_at}}) {
    EXPECT_EQ(seen->ddr_read, t->bus.ddr.bytes_read());
    EXPECT_EQ(seen->ddr_written, t->bus.ddr.bytes_written());
  }
}

// ---------------------------------------------------------------------------
// AT protocol corners: targets that answer on the return path, and one that
// never answers.

// Answers every BEGIN_REQ 50 ns later, either on the return path with
// TLM_COMPLETED or with TLM_UPDATED / BEGIN_RESP (then expects END_RESP).
struct EagerTarget : sc_core::sc_module {
  tlm_utils::simple_target_socket<EagerTarget> socket{"socket"};
  bool complete;
  unsigned end_resps = 0;
  EagerTarget(const sc_core::sc_module_name& n, bool c) : sc_core::sc_module(n), complete(c) {
    socket.register_nb_transport_fw(this, &EagerTarget::fw);
  }
  tlm::tlm_sync_enum fw(tlm::tlm_generic_payload& p, tlm::tlm_phase& phase, sc_time& delay) {
    if (phase == tlm::END_RESP) {
      ++end_resps;
      return tlm::TLM_COMPLETED;
    }
    p.set_response_status(tlm::TLM_OK_RESPONSE);
    delay += sc_time(50, SC_NS);
    if (complete) {
      return tlm::TLM_COMPLETED;
    }
    phase = tlm::BEGIN_RESP;
    return tlm::TLM_UPDATED;
  }
};

void eager_run(bool complete) {
  EagerTarget target("target", complete);
  AxiMaster m("m", port(32), cycle(), TimingStyle::ApproximatelyTimed);
  m.socket.bind(target.socket);
  AxiTransferResult r;
  Script s("s", [&] {
    sc_time local;
    r = m.read(0, nullptr, 256, local); // 4 bursts of 16 beats
  });
  sc_core::sc_start();
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.bursts, 4u);
  // Issues at 0, 10, 20, 30 ns, answers 50 ns later; the beats bind: 4 x 160 ns.
  EXPECT_EQ(sc_core::sc_time_stamp(), cycles(64));
  EXPECT_EQ(target.end_resps, complete ? 0u : 4u);
}

TEST(ModelBus, AtTargetCompletingOnTheReturnPath) {
  eager_run(true);
}
TEST(ModelBus, AtTargetRespondingOnTheReturnPath) {
  eager_run(false);
}

// Accepts every request and never responds.
struct BlackHole : sc_core::sc_module {
  tlm_utils::simple_target_socket<BlackHole> socket{"socket"};
  explicit BlackHole(const sc_core::sc_module_name& n) : sc_core::sc_module(n) {
    socket.register_nb_transport_fw(this, &BlackHole::fw);
  }
  tlm::tlm_sync_enum fw(tlm::tlm_generic_payload&, tlm::tlm_phase& phase, sc_time&) {
    phase = tlm::END_REQ;
    return tlm::TLM_UPDATED;
  }
};

TEST(ModelBus, AtMasterWatchdogReportsAMissingResponse) {
  BlackHole hole("hole");
  AxiMaster m("m", port(256), cycle(), TimingStyle::ApproximatelyTimed);
  m.socket.bind(hole.socket);
  Script s("s", [&] {
    sc_time local;
    std::uint8_t buf[64];
    (void)m.read(0x1000, buf, sizeof buf, local);
  });
  EXPECT_NONFATAL_FAILURE(
      {
        try {
          sc_core::sc_start();
        } catch (const sc_core::sc_report&) {
        }
      },
      "got no response");
  EXPECT_EQ(sc_core::sc_time_stamp(), sc_time(1, sc_core::SC_SEC));
}

} // namespace

// ---------------------------------------------------------------------------
// Burst trains and replayed epochs: the same answers as burst by burst

TEST(ModelBus, CountBurstsIsTheSplitsSize) {
  for (unsigned bits : {32u, 256u, 1024u}) {
    for (unsigned beats : {1u, 3u, 16u, 256u}) {
      for (std::uint64_t start : {0ull, 77ull, 4096ull * 5 - 1, 4096ull * 3 - 77}) {
        for (std::uint64_t bytes : {0ull, 1ull, 4095ull, 4096ull, 4097ull, 70000ull, 1ull << 20}) {
          const AxiPortConfig c = port(bits, 16, beats);
          EXPECT_EQ(clothsoc::model::count_bursts(start, bytes, c),
                    clothsoc::model::split_bursts(start, bytes, c).size())
              << bits << " bits, " << beats << " beats, " << bytes << " bytes at " << start;
        }
      }
    }
  }
}

TEST(ModelBus, CheckBurstTrainRules) {
  using clothsoc::model::AxiTrainExtension;
  const auto train = [](Payload& b, std::size_t count, unsigned max_beats) {
    auto* t = new AxiTrainExtension;
    t->count = count;
    t->max_burst_beats = max_beats;
    b.p.set_extension(t);
  };
  std::string why;
  Payload ok(tlm::TLM_READ_COMMAND, 0x1F00, 70000);
  ok.ext->beats = 8;
  train(ok, clothsoc::model::count_bursts(0x1F00, 70000, port(256)), 16);
  EXPECT_EQ(check(ok, &why), tlm::TLM_OK_RESPONSE) << why;

  Payload miscounted(tlm::TLM_READ_COMMAND, 0x1F00, 70000);
  train(miscounted, 3, 16);
  EXPECT_EQ(check(miscounted, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("3 bursts"), std::string::npos) << why;

  Payload long_bursts(tlm::TLM_READ_COMMAND, 0x0, 8192);
  train(long_bursts, 2, 257);
  EXPECT_EQ(check(long_bursts, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("257 beats"), std::string::npos) << why;

  Payload odd_beat(tlm::TLM_READ_COMMAND, 0x0, 8192);
  odd_beat.ext->beat_bytes = 24;
  train(odd_beat, 2, 16);
  EXPECT_EQ(check(odd_beat, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("24 bytes"), std::string::npos) << why;

  Payload direction(tlm::TLM_WRITE_COMMAND, 0x0, 8192);
  direction.ext->write = false;
  train(direction, clothsoc::model::count_bursts(0, 8192, port(256)), 16);
  EXPECT_EQ(check(direction, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("direction"), std::string::npos) << why;

  Payload bare(tlm::TLM_READ_COMMAND, 0x0, 8192, nullptr, false);
  train(bare, 16, 16);
  EXPECT_EQ(check(bare, &why), tlm::TLM_BURST_ERROR_RESPONSE);
  EXPECT_NE(why.find("without its AxiExtension"), std::string::npos) << why;
}

// Epochs of concurrent DMA: each epoch's transfers start together (each master
// its own stream, decoupled in LT), then everything is waited out and the bus
// left idle. Epochs repeat (replayed), diverge after their first train or in
// between (a single burst, another length, another start), run into the end of
// the DDR, and follow one another without a pause. Returns each transfer's
// result and completion, what it read, and the counters.
struct EpochTraffic : sc_core::sc_module {
  struct Op {
    std::size_t master;
    bool write;
    std::uint64_t offset, bytes;
    bool timing_only;
    std::uint64_t delay_cycles = 0; // the master's local offset before it
  };
  Bus bus;
  std::vector<std::tuple<int, unsigned, std::uint64_t, sc_time>> results;
  std::vector<std::vector<std::uint8_t>> reads;
  EpochTraffic(const sc_core::sc_module_name& n, bool trains, bool replay)
      : sc_core::sc_module(n),
        bus("bus", TimingStyle::LooselyTimed, {port(256), port(256), port(32, 4), port(512, 8, 4)}, ddr_config(replay),
            0, trains) {
    SC_THREAD(run);
  }
  static DdrConfig ddr_config(bool replay) {
    DdrConfig c = small_ddr();
    c.replay = replay;
    return c;
  }
  void epoch(const std::vector<Op>& ops, bool pause = true) {
    std::vector<sc_time> local(bus.masters.size());
    for (std::size_t i = 0; i < ops.size(); ++i) {
      const Op& op = ops[i];
      local[op.master] += cycles(op.delay_cycles);
      std::vector<std::uint8_t> data =
          op.write ? pattern(op.bytes, static_cast<unsigned>(results.size())) : std::vector<std::uint8_t>(op.bytes);
      std::uint8_t* ptr = op.timing_only ? nullptr : data.data();
      AxiMaster& m = bus.m(op.master);
      const AxiTransferResult r = op.write ? m.write(kDdrBase + op.offset, ptr, op.bytes, local[op.master])
                                           : m.read(kDdrBase + op.offset, ptr, op.bytes, local[op.master]);
      results.emplace_back(static_cast<int>(r.status), r.bursts, r.failed_address,
                           sc_core::sc_time_stamp() + local[op.master]);
      if (!op.write && !op.timing_only) {
        reads.push_back(std::move(data));
      }
    }
    sc_time longest;
    for (const sc_time& t : local) {
      longest = std::max(longest, t);
    }
    wait(longest);
    if (pause) {
      wait(sc_time(3, sc_core::SC_US)); // every booking over: a clean point
    }
  }
  void run() {
    const std::uint64_t end = small_ddr().capacity_bytes;
    const std::vector<Op> stream = {{0, false, 0x100000, 200000, true}, {1, true, 0x400000, 200000, true}};
    const std::vector<Op> data = {{0, false, 0x100000, 200000, false}, {1, true, 0x400000, 200000, false}};
    for (int k = 0; k < 4; ++k) {
      epoch(stream); // recorded once, then replayed
    }
    epoch(data); // the same timing with data
    epoch({{0, false, 0x100000, 200000, true}, {2, false, 0x9000, 4, false}, {1, true, 0x400000, 200000, true}});
    epoch(stream);
    epoch({{0, false, 0x100000, 200000, true}, {1, true, 0x400000, 100000, true}}); // another second train
    epoch(stream);
    epoch({{0, false, 0x100000, 200000, true, 5}, {1, true, 0x400000, 200000, true}}); // another first issue
    epoch(stream, false);
    epoch(stream, false); // no pause: not at a clean point
    epoch(stream);
    epoch({{3, true, end - 5000, 10000, false}, {0, false, 0x100000, 200000, true}}); // into the end of the DDR
    epoch({{3, true, end - 5000, 10000, false}, {0, false, 0x100000, 200000, true}});
    epoch({{2, true, 0x700001, 30001, false}, {3, false, 0x700001, 30001, false}, {0, true, 0x8000, 64, false}});
    epoch({{2, true, 0x700001, 30001, false}, {3, false, 0x700001, 30001, false}, {0, true, 0x8000, 64, false}});
    for (int k = 0; k < 3; ++k) {
      epoch(data);
    }
  }
};

void expect_same(EpochTraffic& a, EpochTraffic& b) {
  ASSERT_EQ(a.results.size(), b.results.size());
  for (std::size_t i = 0; i < a.results.size(); ++i) {
    EXPECT_EQ(a.results[i], b.results[i]) << "transfer " << i;
  }
  EXPECT_EQ(a.reads, b.reads);
  EXPECT_EQ(a.bus.ddr.transactions(), b.bus.ddr.transactions());
  EXPECT_EQ(a.bus.ddr.bytes_read(), b.bus.ddr.bytes_read());
  EXPECT_EQ(a.bus.ddr.bytes_written(), b.bus.ddr.bytes_written());
  for (std::size_t m = 0; m < a.bus.masters.size(); ++m) {
    EXPECT_EQ(a.bus.masters[m]->bursts_issued(), b.bus.masters[m]->bursts_issued()) << "master " << m;
    EXPECT_EQ(a.bus.masters[m]->bytes_moved(), b.bus.masters[m]->bytes_moved()) << "master " << m;
  }
  EXPECT_EQ(std::memcmp(a.bus.ddr.data(), b.bus.ddr.data(), small_ddr().capacity_bytes), 0);
}

TEST(ModelBus, TrainsAndReplayedEpochsAnswerAsBurstByBurst) {
  EpochTraffic bursts("bursts", false, false);
  EpochTraffic trains("trains", true, false);
  EpochTraffic replayed("replayed", true, true);
  sc_core::sc_start();
  expect_same(bursts, trains);
  expect_same(bursts, replayed);
  EXPECT_EQ(bursts.bus.ddr.trains_served(), 0u);
  EXPECT_GT(trains.bus.ddr.trains_served(), 0u);
  EXPECT_EQ(trains.bus.ddr.trains_replayed(), 0u);
  EXPECT_GT(replayed.bus.ddr.trains_replayed(), 6u) << "the repeated epochs were not replayed";
  // The error epochs: the refused burst and what followed it, as without trains.
  bool refused = false;
  for (const auto& r : replayed.results) {
    refused = refused || std::get<0>(r) == static_cast<int>(tlm::TLM_ADDRESS_ERROR_RESPONSE);
  }
  EXPECT_TRUE(refused);
}

// With the bus traced, every burst and every channel piece is reported, the
// same as burst by burst (a traced DDR records nothing to replay).
TEST(ModelBus, TracedTrainsReportEveryBurst) {
  using Record = std::tuple<int, std::size_t, bool, std::uint64_t, std::uint64_t, unsigned, sc_time, sc_time>;
  EpochTraffic bursts("bursts", false, false);
  EpochTraffic replayed("replayed", true, true);
  std::vector<Record> seen_bursts, seen_replayed;
  for (auto [t, seen] : {std::pair{&bursts, &seen_bursts}, std::pair{&replayed, &seen_replayed}}) {
    for (std::size_t m = 0; m < t->bus.masters.size(); ++m) {
      t->bus.m(m).observe([seen, m](const Activity& a) {
        seen->emplace_back(static_cast<int>(a.kind), m, a.write, a.address, a.bytes, a.beats, a.start, a.end);
      });
    }
    t->bus.ddr.observe([seen](const Activity& a) {
      seen->emplace_back(static_cast<int>(a.kind), a.channel, a.write, a.address, a.bytes, 0u, a.start, a.end);
    });
  }
  sc_core::sc_start();
  expect_same(bursts, replayed);
  EXPECT_EQ(replayed.bus.ddr.trains_replayed(), 0u);
  EXPECT_EQ(seen_bursts, seen_replayed);
}

// A range whose target does not take trains: the interconnect declines them
// and the masters send every burst on its own, with the same answers.
TEST(ModelBus, DeclinedTrainsGoBurstByBurst) {
  struct Declined : EpochTraffic {
    Declined(const sc_core::sc_module_name& n) : EpochTraffic(n, false, true) {
      for (auto& m : bus.masters) {
        m->use_trains(true); // the masters try; the map says no
      }
    }
  };
  EpochTraffic bursts("bursts", false, false);
  Declined declined("declined");
  sc_core::sc_start();
  expect_same(bursts, declined);
  EXPECT_EQ(declined.bus.ddr.trains_served(), 0u);
  EXPECT_EQ(declined.bus.ic.burst_errors(), bursts.bus.ic.burst_errors());
  EXPECT_EQ(declined.bus.ic.decode_errors(), bursts.bus.ic.decode_errors());
}
