#pragma once
/// \file Internal to the field module: the AVX2 form of the nodal gradient's per-node sum
/// (gradient.cpp), in its own translation unit (gradient_kernel_avx2.cpp, built with -mavx2 and
/// without FMA) and called only where the CPU has AVX2.
///
/// It computes bitwise what gradient.cpp's portable two-lane code computes: every corner term
/// with the same double operations in the same order (no FMA, no reassociation), the node's even
/// corners summed in one accumulator and its odd corners in another, added at the end. It holds
/// a corner's three edges as 4-double vectors (x, y, z, unused) instead of two corners per SSE2
/// register, which takes half the instructions: no per-value conversion and lane packing, and
/// the cross products and the 3x3 product are whole-vector operations.

#include <array>
#include <cstddef>
#include <cstdint>

namespace vrf::field::gradient_kernel {

/// What every node's sum reads: 3 floats per node, 8 node ids (mesh::NodeId) per cell, and
/// gradient.cpp's tables (edge neighbours of each corner, the sign of each corner's determinant).
/// Plain pointers: the AVX2 unit includes no header with inline floating-point code, which the
/// linker could otherwise take from it for callers on CPUs without AVX2.
struct GradientInputs {
  const float* points = nullptr;
  const float* velocity = nullptr;
  const std::uint32_t* cellNodes = nullptr;
  const std::array<std::array<int, 3>, 8>* edgeNeighbour = nullptr;
  const std::array<double, 8>* cornerParity = nullptr;
};

/// Defined only where VRF_GRADIENT_KERNEL_AVX2 is (x86-64 builds), and called only where the CPU
/// has AVX2. J of nodes [begin, end) of a slab that starts at node `slabFirst`, whose node i has the
/// corners (cell * 8 + k, ascending) corners[ends[i - 1] .. ends[i]) (from 0 for i = 0), into
/// gradient + 9 n as floats; a node without a valid corner (det > 0) is left as it is. Returns
/// the number of such nodes.
std::uint64_t nodeGradientsAvx2(const GradientInputs& inputs, const std::uint32_t* ends, const std::uint32_t* corners,
                                std::size_t slabFirst, std::size_t begin, std::size_t end, float* gradient);
std::uint64_t nodeGradientsAvx2(const GradientInputs& inputs, const std::uint64_t* ends, const std::uint64_t* corners,
                                std::size_t slabFirst, std::size_t begin, std::size_t end, float* gradient);

}  // namespace vrf::field::gradient_kernel
