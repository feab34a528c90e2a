// The process's memory allocator, set for frame-by-frame work.
#pragma once

namespace forsense3d {

/// Every frame allocates and frees the same few multi-megabyte buffers (the cloud, its normals,
/// masks). glibc's malloc gives such blocks back to the system when freed and maps them afresh
/// at the next frame, a page fault per 4 KiB page: on a walk-by, a seventh of the time went to
/// the kernel. This keeps freed blocks of up to 32 MiB in the heap for reuse (M_MMAP_THRESHOLD)
/// and the heap's free top up to 512 MiB (M_TRIM_THRESHOLD). For a program's main (the CLI,
/// the benchmarks), not for a library call: it sets the whole process. False where the
/// allocator refused (or is not glibc's).
bool KeepFrameBuffersAllocated();

}  // namespace forsense3d
