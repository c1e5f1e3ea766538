#pragma once
// Training-side process setting: keep freed heap memory for reuse.
//
// libtorch allocates and frees tens of MB of activations every training step. With glibc's
// defaults those blocks are mmap'd and unmapped each time, so every step page-faults its
// activations in afresh (measured on the 2-core dev VM, Hang Mug policy, batch 64, 2 threads:
// 24 samples/s with the defaults, ~119 with this). Process-wide, so only the edges (the train
// command, the training benchmark) call it; the static runtime allocates nothing per step and
// is unaffected.
namespace gendp {

void keep_freed_memory_in_heap();

}  // namespace gendp
