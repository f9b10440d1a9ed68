#include "metricsfm/error.hpp"

namespace metricsfm {

const char* ErrorKindName(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kInternal: return "internal error";
    case ErrorKind::kUsage: return "usage error";
    case ErrorKind::kBadInput: return "bad input";
    case ErrorKind::kReconstructionFailed: return "reconstruction failed";
    case ErrorKind::kScaleUndetermined: return "scale undetermined";
    case ErrorKind::kExternalTool: return "external tool failed";
    case ErrorKind::kBusy: return "workspace busy";
    case ErrorKind::kScenesFailed: return "scenes failed";
    case ErrorKind::kInterrupted: return "interrupted";
  }
  return "error";
}

void ThrowBadInput(const std::string& file, const std::string& where, const std::string& problem) {
  std::string msg = file;
  if (!where.empty()) msg.append(" (").append(where).append(")");
  msg.append(": ").append(problem);
  throw Error(ErrorKind::kBadInput, msg);
}

}  // namespace metricsfm
