// The FPGA a design is placed on: the resources the on-chip buffer allocator (and
// later the DSP and LUT estimates) are checked against. A plain struct: build
// another device by hand, or derive one with scaled() / one_slr().
#pragma once

#include <sstream>
#include <string>
#include <utility>

namespace clothsoc::hls {

struct Device {
  std::string name;
  int bram18k = 0; // BRAM_18K blocks (18 Kb each; a RAMB36 counts as two)
  int uram = 0;    // URAM288 blocks (288 Kb each)
  int dsp = 0;     // DSP48E2 slices
  long lut = 0;
  long ff = 0;
  int slrs = 1; // super logic regions (dies); every resource above is the device's total
};

// Virtex UltraScale+ VU9P, the die of the Alveo U200: the "available" row of the
// paper's utilisation table (docs: /work/shared/spec/hls-timing.md). Per SLR:
// 1440 BRAM_18K, 320 URAM, 2280 DSP, 394,080 LUT.
inline Device vu9p() {
  return Device{"VU9P", 4320, 960, 6840, 1182240, 2364480, 3};
}

// Every resource times `factor` (rounded down), e.g. 0.8 for the share a design
// may take before routing gets hard. SLRs are kept. Name: `name`, or
// "<name> x<factor>".
inline Device scaled(const Device& d, double factor, std::string name = {}) {
  Device s = d;
  if (name.empty()) {
    std::ostringstream os;
    os << d.name << " x" << factor;
    name = os.str();
  }
  s.name = std::move(name);
  s.bram18k = static_cast<int>(d.bram18k * factor);
  s.uram = static_cast<int>(d.uram * factor);
  s.dsp = static_cast<int>(d.dsp * factor);
  s.lut = static_cast<long>(static_cast<double>(d.lut) * factor);
  s.ff = static_cast<long>(static_cast<double>(d.ff) * factor);
  return s;
}

// One SLR of `d` (resources divided evenly by d.slrs): for a design that must
// not cross dies. Name: "<name>/SLR".
inline Device one_slr(const Device& d) {
  const int n = d.slrs > 0 ? d.slrs : 1;
  Device s = d;
  s.name = d.name + "/SLR";
  s.bram18k = d.bram18k / n;
  s.uram = d.uram / n;
  s.dsp = d.dsp / n;
  s.lut = d.lut / n;
  s.ff = d.ff / n;
  s.slrs = 1;
  return s;
}

} // namespace clothsoc::hls
