// Internal: glibc's malloc thresholds raised once per process, as glibc itself raises them
// after the first large free, so that a library caller's first run keeps its freed buffers
// mapped as later runs do (docs/performance.md, "The library and the CLI").
#pragma once

namespace medial::detail {

// Allocates and frees one block just under glibc's largest dynamic mmap threshold (32 MB on
// 64-bit), once per process: glibc then sets its mmap threshold to that block's size and its
// trim threshold to twice that (mallopt(3), "dynamic mmap threshold"), which the pipeline's
// buffers of a few MB to tens of MB would otherwise reach only after their first frees,
// page-faulting in again on every reuse until then. Nothing is touched, so the block costs
// an mmap and a munmap. A host that set M_MMAP_THRESHOLD itself (the CLI does) has dynamic
// thresholds off and is left as it is; without glibc this does nothing.
void raise_malloc_thresholds_once();

}  // namespace medial::detail
