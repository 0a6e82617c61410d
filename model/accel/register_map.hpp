// The accelerator's register map as its driver sees it: the AXI4-Lite offsets,
// the CTRL/interrupt bits and the ERROR bits (Vitis HLS generates the same kind
// of header, x<kernel>_hw.h, for a kernel's s_axilite interface). No SystemC:
// the host includes this, never the register file (control_regs.hpp, where the
// map is described word by word).
#pragma once

#include <cstdint>

namespace clothsoc::model {

namespace reg {
inline constexpr std::uint32_t kCtrl = 0x00, kGie = 0x04, kIer = 0x08, kIsr = 0x0C;
inline constexpr std::uint32_t kVerticesInLo = 0x10, kVerticesInHi = 0x14;
inline constexpr std::uint32_t kVerticesOutLo = 0x1C, kVerticesOutHi = 0x20;
inline constexpr std::uint32_t kResolution = 0x28, kTimeStep = 0x30, kIterations = 0x38, kBias = 0x40;
inline constexpr std::uint32_t kConstraintTwo = 0x48, kConstraintDia = 0x50, kRange = 0x58;
inline constexpr std::uint32_t kError = 0x60, kCyclesLo = 0x64, kCyclesHi = 0x68;
inline constexpr std::uint32_t kFlags = 0x6C, kTolerance = 0x70, kSleepSpeed = 0x74, kSleepSteps = 0x78;
// The textbook datapath's arguments (0 everywhere is the paper's frame).
inline constexpr std::uint32_t kModel = 0x7C, kSubsteps = 0x80;
inline constexpr std::uint32_t kGravityX = 0x84, kGravityY = 0x88, kGravityZ = 0x8C, kDamping = 0x90;
inline constexpr std::uint32_t kComplianceStretch = 0x94, kComplianceShear = 0x98, kComplianceBend = 0x9C;
inline constexpr std::uint32_t kSphereX = 0xA0, kSphereY = 0xA4, kSphereZ = 0xA8, kSphereRadius = 0xAC;
inline constexpr std::uint32_t kPlaneX = 0xB0, kPlaneY = 0xB4, kPlaneZ = 0xB8, kPlaneOffset = 0xBC;
inline constexpr std::uint32_t kPinsLo = 0xC0, kPinsHi = 0xC4;
inline constexpr std::uint32_t kSize = 0xC8;
inline constexpr std::uint32_t kFlagNoCollider = 1u << 0, kFlagCull = 1u << 1;
// MODEL bits. ORDER and RSQRT are fields; RSQRT 0 is the paper's Quake unit.
inline constexpr std::uint32_t kModelTextbook = 1u << 0;
inline constexpr std::uint32_t kModelOrderShift = 1, kModelOrderMask = 3u << kModelOrderShift;
inline constexpr std::uint32_t kOrderJacobi = 0, kOrderGaussSeidel = 1, kOrderColoredGs = 2;
inline constexpr std::uint32_t kModelRsqrtShift = 3, kModelRsqrtMask = 3u << kModelRsqrtShift;
inline constexpr std::uint32_t kRsqrtQuake1 = 0, kRsqrtExact = 1, kRsqrtQuake0 = 2, kRsqrtQuake2 = 3;
inline constexpr std::uint32_t kModelSphere = 1u << 5;          // textbook: the sphere of SPHERE_*
inline constexpr std::uint32_t kModelPlane = 1u << 6;           // textbook: the plane of PLANE_*
inline constexpr std::uint32_t kModelPins = 1u << 7;            // textbook: the pin bitmap at PINS
inline constexpr std::uint32_t kModelNoGuard = 1u << 8;         // the zero-length guard off
inline constexpr std::uint32_t kModelDampingPerFrame = 1u << 9; // DAMPING is per frame, not per step
inline constexpr std::uint32_t kModelBits = (1u << 10) - 1;
// The pin bitmap of an N x N mesh: bit r*N + c (least significant first) of
// N*N bits in whole 32-bit words; the bits past N*N are 0.
inline constexpr std::uint64_t pin_bitmap_bytes(std::uint64_t n) {
  return (n * n + 31) / 32 * 4;
}

inline constexpr std::uint32_t kApStart = 1u << 0, kApDone = 1u << 1, kApIdle = 1u << 2, kApReady = 1u << 3;
inline constexpr std::uint32_t kAutoRestart = 1u << 7;
inline constexpr std::uint32_t kIrqDone = 1u << 0, kIrqReady = 1u << 1;
} // namespace reg

// ERROR register bits.
inline constexpr std::uint32_t kErrBadPointer = 1u << 0;     // a pointer outside memory or misaligned
inline constexpr std::uint32_t kErrTooLarge = 1u << 1;       // the mesh does not fit the on-chip buffers
inline constexpr std::uint32_t kErrStartWhileBusy = 1u << 2; // ap_start written while running
inline constexpr std::uint32_t kErrRegisterAccess = 1u << 3; // an illegal register access
inline constexpr std::uint32_t kErrBadArgument = 1u << 4;    // N < 2, range != N*N, non-finite float, ...
inline constexpr std::uint32_t kErrDma = 1u << 5;            // a DMA burst answered with an error

} // namespace clothsoc::model
