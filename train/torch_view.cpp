#include "train/torch_view.h"

#include <stdexcept>
#include <string>

namespace gendp::train {

torch::Tensor tensor_view(float* data, c10::IntArrayRef sizes) {
  return torch::from_blob(data, sizes, torch::TensorOptions().dtype(torch::kFloat32));
}

torch::Tensor tensor_view(const float* data, c10::IntArrayRef sizes) {
  // from_blob takes void*; the const contract is documented in the header.
  return tensor_view(const_cast<float*>(data), sizes);
}

void copy_to_buffer(const torch::Tensor& t, std::span<float> dst) {
  if (!t.device().is_cpu()) throw std::invalid_argument("copy_to_buffer: tensor is not on the CPU");
  if (static_cast<std::size_t>(t.numel()) != dst.size()) {
    throw std::invalid_argument("copy_to_buffer: tensor has " + std::to_string(t.numel()) +
                                " elements, buffer " + std::to_string(dst.size()));
  }
  if (dst.empty()) return;
  const torch::NoGradGuard no_grad;  // a plain copy, never part of an autograd graph
  // copy_ converts the dtype and walks any strides; the view writes into dst directly.
  tensor_view(dst.data(), {static_cast<std::int64_t>(dst.size())}).copy_(t.reshape({-1}));
}

}  // namespace gendp::train
