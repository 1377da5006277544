#pragma once
/**
 * @file
 * Version of the project and the git commit it was built from (read at build
 * time by cmake/write_version.cmake), for the programs' --version.
 */

#include <string>

namespace cosserat
{
/// The project version, e.g. "0.1.0".
const char* version();
/// The abbreviated commit of the build, "unknown" outside a git checkout.
const char* git_commit();
/// "@p program VERSION (commit COMMIT)".
std::string version_text(const std::string& program);
} // namespace cosserat
