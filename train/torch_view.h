#pragma once
// Zero-copy bridges between caller float buffers (arena views, std::vector storage) and
// libtorch tensors, for training, export and the kernels-vs-libtorch parity tests.
//
//   tensor_view(data, sizes)   a CPU float32 tensor over `data` (torch::from_blob, no copy,
//                              contiguous row-major strides). The tensor does not own the
//                              memory: the caller keeps it alive for the tensor's lifetime and
//                              must not let torch resize it (in-place ops on the view write
//                              straight into the buffer).
//   copy_to_buffer(t, dst)     copies any CPU tensor (any dtype convertible to float, any
//                              strides) into dst, element order row-major. Throws
//                              std::invalid_argument if t.numel() != dst.size() or t is not
//                              on the CPU.
//
// Only the train/ tools and tests/torch use this: the runtime never sees libtorch.
#include <torch/torch.h>

#include <span>

namespace gendp::train {

torch::Tensor tensor_view(float* data, c10::IntArrayRef sizes);
// Read-only by contract: the buffer must not be written through the returned tensor.
torch::Tensor tensor_view(const float* data, c10::IntArrayRef sizes);
inline torch::Tensor tensor_view(std::span<float> data, c10::IntArrayRef sizes) {
  return tensor_view(data.data(), sizes);
}

void copy_to_buffer(const torch::Tensor& t, std::span<float> dst);

}  // namespace gendp::train
