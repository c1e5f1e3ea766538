#include "kernels/simd.h"

namespace gendp::kernels {

const char* simd_arch_name() {
  return xsimd::default_arch::name();
}

}  // namespace gendp::kernels
