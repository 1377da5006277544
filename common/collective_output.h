#pragma once
/**
 * @file
 * Output that every rank learns about: a write that fails on one rank (a
 * full disk, a file-size limit) must stop all of them at the same point, or
 * the others wait for it forever in the next collective call.
 */

#include <mpi.h>

#include <functional>
#include <string>

namespace cosserat
{
/// Run @p write on this rank (it may do nothing on some ranks). If it throws
/// on any rank, every rank throws an OutputError (common/output_file.h) with
/// the message of the lowest rank that failed. Collective.
void collective_output(MPI_Comm comm, const std::function<void()>& write);

/// The same for a failure known as text: "" on every rank that succeeded.
/// Throws OutputError(text of the lowest failing rank) on every rank. Collective.
void throw_if_any_failed(MPI_Comm comm, const std::string& failure);
} // namespace cosserat
