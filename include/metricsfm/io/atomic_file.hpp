// Writing files so that a failure never leaves a half-written result under the final name:
// write to "<name>.tmp-<pid>", flush, then rename over the target.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

namespace metricsfm {

// Calls write(out) on a temporary file beside `path` and renames it to `path` on success.
// On any exception the temporary file is removed and the exception propagates.
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(std::ofstream& out)>& write,
                         bool binary = true);

// Reads a whole file; throws kBadInput naming the file when it cannot be opened.
std::string ReadFileToString(const std::filesystem::path& path);

}  // namespace metricsfm
