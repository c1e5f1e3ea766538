#pragma once
// libtorch on Debian calls OpenBLAS for its matrix products. OpenBLAS starts one worker per
// core when it loads and ignores torch::set_num_threads; between calls its workers spin in
// sched_yield. With `train.threads: 1` on 2 cores that spinning took the whole second core
// away from whatever else ran there (measured: 34 % of all samples in a perf profile of a
// 1-thread training). Each matrix product here is small, so the workers do not pay for
// themselves either: 2-thread training went from 143 to 165 samples/s with OpenBLAS at 1.
#include <optional>

namespace gendp::train {

// Sets the BLAS library's own thread count when the loaded BLAS is OpenBLAS (looked up at run
// time, so another BLAS builds and runs unchanged). Returns whether it was OpenBLAS.
bool set_blas_threads(int threads);

// The loaded OpenBLAS's thread count, or nothing when the BLAS is not OpenBLAS.
std::optional<int> blas_threads();

}  // namespace gendp::train
