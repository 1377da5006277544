#pragma once
/**
 * @file
 * The memory a job may use, for the programs' refusal of jobs that cannot
 * fit: the smallest of the kernel's MemAvailable, the cgroup's limit minus
 * its current use, and the process's limits (ulimit -v, ulimit -d) minus what
 * it has mapped already.
 */

#include <cstdint>
#include <string>

namespace cosserat
{
/// Bytes available to this process (and its ranks on this node); 0 if unknown.
std::uint64_t available_memory_bytes();

/// "2.2 TB", "1.23 GB", "456 MB", "12 kB".
std::string format_bytes(double bytes);
} // namespace cosserat
