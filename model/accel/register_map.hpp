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
inline constexpr std::uint32_t kSize = 0x7C;
inline constexpr std::uint32_t kFlagNoCollider = 1u << 0, kFlagCull = 1u << 1;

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
