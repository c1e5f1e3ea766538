#pragma once
// What a control step reports. Steps never throw and never allocate: a bad frame is a
// status with a static message, and the caller decides (skip, hold, count).
namespace gendp {

enum class StepCode {
  kOk = 0,
  kNonFiniteInput,  // NaN/inf in an observation (joint state, field, pose)
  kMissingView,     // a configured view has no image this step
  kBadInput,        // sizes or values outside what the config promised
  kNoValidPoints,   // nothing survived the crop/filters
};

struct StepStatus {
  StepCode code = StepCode::kOk;
  const char* detail = "";  // static string naming the field or view; never owned

  bool ok() const { return code == StepCode::kOk; }
  static StepStatus success() { return {}; }
};

inline const char* step_code_name(StepCode c) {
  switch (c) {
    case StepCode::kOk:
      return "ok";
    case StepCode::kNonFiniteInput:
      return "non-finite input";
    case StepCode::kMissingView:
      return "missing view";
    case StepCode::kBadInput:
      return "bad input";
    case StepCode::kNoValidPoints:
      return "no valid points";
  }
  return "unknown";
}

}  // namespace gendp
