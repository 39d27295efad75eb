// copy: dst[i] = src[i] over vec4 elements. The benchmark's bandwidth roof: every kernel's achieved GB/s is
// reported as a fraction of this kernel's on the same device in the same run.
// A dispatch covers `count` vec4 elements of buffers bound at the chunk's offset; each work group copies
// COPY_ITEMS_PER_THREAD * local_size consecutive elements (coalesced: item i of thread t is t + i * local).
#ifndef DEFECTMAP_IFACE_COPY_H
#define DEFECTMAP_IFACE_COPY_H
#include "common.h"

DM_IFACE_BEGIN
DM_CONST uint COPY_BIND_SRC = 0u;  // vec4[count], read
DM_CONST uint COPY_BIND_DST = 1u;  // vec4[count], written
DM_CONST uint COPY_BINDING_COUNT = 2u;
DM_CONST uint COPY_LOCAL_SIZE_DEFAULT = 256u;
DM_CONST uint COPY_ITEMS_PER_THREAD = 4u;

struct CopyParams {
  uint count;     // vec4 elements in this chunk
  uint groups_x;  // work groups per row of the dispatch grid
};
DM_IFACE_END

#ifdef __cplusplus
static_assert(sizeof(dm::iface::CopyParams) <= dm::iface::MAX_PUSH_BYTES);
#endif
#endif
