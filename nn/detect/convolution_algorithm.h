// How the detector runs its convolutions: the stride-1 3x3 ones (88 % of its arithmetic), the
// stride-2 3x3 ones and the full-resolution first layers (docs/detection.md, "Convolutions").
#pragma once

namespace monolss::detect {

enum class ConvolutionAlgorithm {
  // By a rule measured per instruction set: on AVX2 and AVX-512 CPUs the engine's own kernels
  // (Winograd on AVX2 faster than direct on every layer; on an AVX-512 Zen 5 the dense graph
  // took 136 ms with it, 159 ms with oneDNN's Winograd, 264 ms direct; its direct 7x7 first
  // layer 11.6 against oneDNN's 27.7 ms on AVX2, 5.2 against 6.2 ms on AVX-512; on AVX-512 its
  // direct kernel also on the 16-channel 3x3 after it, 5.5 against 6.6-8.5 ms for its
  // Winograd; its stride-2 Winograd on the stride-2 3x3 layers of 32 or more input channels,
  // 3-27 % faster than oneDNN's direct ones); on older CPUs oneDNN's direct ones.
  kAuto,
  // Per layer, the faster of the engine's own kernel and oneDNN's convolution (its Winograd
  // where the CPU has AVX-512, else direct), timed on the layer when the detector loads: a few
  // seconds more at load, and both candidates' weights in memory meanwhile.
  kFastest,
  kDirect,          // oneDNN's direct convolutions only
  kOwnWinograd,     // the engine's own kernels wherever they apply: Winograd on the stride-1 3x3
                    // layers of 16-multiple channels (F(6x6,3x3) on the layers where it keeps
                    // the parity tolerances, F(4x4,3x3) elsewhere), its direct kernel on the
                    // 7x7 (and on AVX-512 on the 16-channel 3x3 at full resolution), its
                    // stride-2 Winograd on the stride-2 3x3 layers of 32 or more input channels
  kOnednnWinograd,  // oneDNN's Winograd wherever it has one (AVX-512 only), else direct
};

// The algorithms by the names `monolss detect --convolutions` and the benchmarks take.
struct NamedConvolutionAlgorithm {
  const char* name;
  ConvolutionAlgorithm algorithm;
};
inline constexpr NamedConvolutionAlgorithm kConvolutionAlgorithmNames[] = {
    {"auto", ConvolutionAlgorithm::kAuto},
    {"fastest", ConvolutionAlgorithm::kFastest},
    {"winograd", ConvolutionAlgorithm::kOwnWinograd},
    {"onednn-winograd", ConvolutionAlgorithm::kOnednnWinograd},
    {"direct", ConvolutionAlgorithm::kDirect}};

// The instruction-set paths of the engine's own kernels, narrowest first. As an option:
// the widest one it may take; a lower one forces a narrower path (AVX2 on an AVX-512 machine).
enum class VectorIsa { kPortable, kAvx2, kAvx512 };

// The paths by the names `monolss detect --winograd-isa` and the benchmarks take.
struct NamedVectorIsa {
  const char* name;
  VectorIsa isa;
};
inline constexpr NamedVectorIsa kVectorIsaNames[] = {
    {"avx512", VectorIsa::kAvx512}, {"avx2", VectorIsa::kAvx2}, {"portable", VectorIsa::kPortable}};

}  // namespace monolss::detect
