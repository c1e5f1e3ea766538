#pragma once
// Diffusion Policy's ConditionalUnet1D (spec §5) as an allocation-free runtime.
//
//   cond   = [diffusion_step_encoder(t), global_cond]; diffusion_step_encoder =
//            SinusoidalPosEmb(d) -> Linear(d, 4d) -> Mish -> Linear(4d, d)
//   ResBlock(x, cond): h = Mish(GN(conv_k(x))); FiLM: h = scale·h + bias with
//            [scale; bias] = Linear(Mish(cond)) (bias only without cond_predict_scale);
//            y = Mish(GN(conv_k(h))) + (x, or a 1×1 conv of x when channels change)
//   down level i: ResBlock(dim_in -> dim_out), ResBlock, keep the output as skip i, then
//            Conv1d(3, stride 2, pad 1) except on the last level; two mid ResBlocks;
//   up (levels L-1 .. 1): concat [x, skip i] on channels, ResBlock(2·dim_out -> dim_in),
//            ResBlock, ConvTranspose1d(4, 2, 1); final Conv1dBlock + 1×1 conv.
//   (skip 0 is kept but never read, exactly as in the authors' code.)
// Tensors are (channels × horizon), channel-major. Convs with short outputs (all of them at
// horizon 16) run kernels/conv1d_packed.h on weights repacked once here at load (the
// im2col + GEMM dot path of kernels/conv1d.h ran at a third of its speed); longer ones use
// conv1d. The large ones are split over output-channel panels on the Executor, one scratch
// per chunk, and the global half of the FiLM linears (prepare_global) runs in parallel over
// blocks; everything else runs on the caller.
// Results do not depend on the thread count: a split changes which thread computes an
// output, not the order of its sums.
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/arena.h"
#include "core/arena_plan.h"
#include "core/executor.h"
#include "core/policy_config.h"
#include "core/policy_weights.h"
#include "kernels/conv1d.h"
#include "kernels/conv_transpose1d.h"

namespace gendp {

class ConditionalUnet1D {
 public:
  struct Plan {
    BufferHandle cond, mish_cond, step_sin, step_hidden, film, film_global;
    std::vector<BufferHandle> work, skips, scratch;
  };
  struct Buffers {
    float *cond = nullptr, *mish_cond = nullptr, *step_sin = nullptr, *step_hidden = nullptr,
          *film = nullptr, *film_global = nullptr;
    std::vector<float*> work, skips;
    std::vector<std::span<float>> scratch;  // one per thread
  };

  // Binds every layer to `weights` (names under `prefix`); config validated by the caller.
  ConditionalUnet1D(const PolicyConfig& config, const PolicyWeights& weights,
                    const std::string& prefix = kUnetPrefix);

  Plan plan(ArenaPlan& plan, int threads, int first_op, int last_op) const;
  // Views into the arena (allocates the small pointer vectors: init only).
  Buffers bind(const Arena& arena, const Plan& plan) const;

  // eps = model(x, t, global_cond): x and eps (action_dim × horizon), global_cond
  // global_cond_dim floats. eps must not alias x. Allocation-free; executor.threads() must
  // not exceed the threads planned.
  void predict(const float* x, float timestep, const float* global_cond, const Buffers& b,
               float* eps, Executor& executor) const;
  // predict() in two parts for a sampling run, where global_cond is the same for all K steps:
  // each FiLM linear is affine in [Mish(step_emb), Mish(global_cond)], so its global half
  // (80 % of the FiLM work at the cpu preset) is computed once by prepare_global() into b and
  // predict_prepared() adds the step half. predict() == prepare_global + predict_prepared.
  void prepare_global(const float* global_cond, const Buffers& b, Executor& executor) const;
  void predict_prepared(const float* x, float timestep, const Buffers& b, float* eps,
                        Executor& executor) const;

  // FLOPs (2 per MAC) of one predict: convs, transposed convs and linears.
  double flops() const;

 private:
  struct Conv {
    const float* w = nullptr;
    const float* b = nullptr;
    kernels::Conv1dShape shape;
    bool packed = false;            // conv1d_packed on packed_weights_ + packed_offset
    std::size_t packed_offset = 0;  // an offset, not a pointer: the vector grows at init
  };
  struct ConvBlock {
    Conv conv;
    const float* gamma = nullptr;
    const float* beta = nullptr;
  };
  struct ResBlock {
    ConvBlock b0, b1;
    const float* cond_w = nullptr;
    const float* cond_b = nullptr;
    std::size_t film_offset = 0;
    bool has_residual = false;
    Conv residual;
    int cin = 0, cout = 0, length = 0;
  };
  struct Up {
    const float* w = nullptr;
    const float* b = nullptr;
    kernels::ConvTranspose1dShape shape;
  };

  ConvBlock conv_block(const PolicyWeights& w, const std::string& p, int cin, int cout, int k,
                       int length);
  ResBlock res_block(const PolicyWeights& w, const std::string& p, int cin, int cout, int length);
  void note_conv(const kernels::Conv1dShape& s);
  void pack(Conv& c);
  void run_conv(const Conv& c, const float* x, float* y, const Buffers& b, Executor& ex) const;
  void run_conv_block(const ConvBlock& c, const float* x, float* y, const Buffers& b,
                      Executor& ex) const;
  void run_res(const ResBlock& r, const float* x, float* y, float* h, float* tmp, const Buffers& b,
               Executor& ex) const;

  PolicyConfig config_;
  int levels_ = 0;
  const float *step_w1_ = nullptr, *step_b1_ = nullptr, *step_w3_ = nullptr, *step_b3_ = nullptr;
  std::vector<ResBlock> down_res_;  // 2 per level
  std::vector<Conv> downsample_;    // levels - 1
  ResBlock mid_[2];
  std::vector<ResBlock> up_res_;  // 2 per up level
  std::vector<Up> upsample_;
  ConvBlock final_block_;
  Conv final_conv_;
  std::vector<const ResBlock*> all_res_;  // every block, for the FiLM pass
  std::vector<float> packed_weights_;     // every packed conv's weights, filled at init
  std::size_t film_total_ = 0, max_act_ = 0, scratch_floats_ = 0;
  int planned_threads_ = 1;
};

}  // namespace gendp
