#include "train/blas_threads.h"

#include <dlfcn.h>

namespace gendp::train {
namespace {

template <typename Fn>
Fn lookup(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, name));
}

}  // namespace

bool set_blas_threads(int threads) {
  auto set = lookup<void (*)(int)>("openblas_set_num_threads");
  if (set == nullptr) return false;
  set(threads);
  return true;
}

std::optional<int> blas_threads() {
  auto get = lookup<int (*)()>("openblas_get_num_threads");
  if (get == nullptr) return std::nullopt;
  return get();
}

}  // namespace gendp::train
