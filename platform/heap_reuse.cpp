#include "platform/heap_reuse.h"

#include <malloc.h>

namespace gendp {

void keep_freed_memory_in_heap() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);  // every block from the heap (M_MMAP_THRESHOLD caps at 32 MB)
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 256 << 20);
#endif
}

}  // namespace gendp
