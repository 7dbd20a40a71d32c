// Fuzz harness: study-file text through the study parser and its checks
// (every key, every distribution against its key, the base scene), then
// what a study does with a study it accepted before it simulates anything:
// the resolved JSON a study folder stores and reads back, and the first and
// last variants made from it and parsed as scenes.
//
// Promised:
//  - ParseStudy throws StudyError and nothing else;
//  - the resolved JSON of an accepted study reads back to the same study
//    (the same StudyHash);
//  - a variant is a function of the study and its index: made twice, the
//    same scene text and the same varied values;
//  - a variant's scene text either parses or throws SceneError (the study
//    records it as invalid and goes on).
// The study's folder is one that does not exist, so a base given as a path
// is refused (StudyError) instead of reading files.

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "fuzz_util.hpp"
#include "sim/scene_file.hpp"
#include "study/study_spec.hpp"
#include "study/variants.hpp"

namespace {

using namespace uavform;

void CheckVariant(const study::VariantMaker& maker, long index) {
  const study::Variant a = maker.Make(index);
  const study::Variant b = maker.Make(index);
  if (a.scene_toml != b.scene_toml || a.varied.size() != b.varied.size()) {
    fuzz::Finding("variant " + std::to_string(index) + " differs between two calls");
  }
  for (size_t i = 0; i < a.varied.size(); ++i) {
    // Bitwise: NaN == NaN here, which is what determinism means.
    if (std::memcmp(&a.varied[i], &b.varied[i], sizeof(double)) != 0) {
      fuzz::Finding("variant " + std::to_string(index) + ": value " + std::to_string(i) + " differs between two calls");
    }
  }
  if (a.varied.size() != maker.columns().size()) {
    fuzz::Finding("variant " + std::to_string(index) + " has " + std::to_string(a.varied.size()) + " values for " +
                  std::to_string(maker.columns().size()) + " columns");
  }
  try {
    (void)ParseScene(a.scene_toml, "variant.toml");
  } catch (const SceneError&) {
    // an invalid variant: recorded as such by the study
  } catch (...) {
    fuzz::Finding("a variant's scene threw something other than SceneError: " + fuzz::CurrentExceptionText());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  study::StudySpec spec;
  try {
    spec = study::ParseStudy(text, "fuzz.toml", "/nonexistent/uavform-fuzz");
  } catch (const study::StudyError&) {
    return 0;
  } catch (...) {
    fuzz::Finding("ParseStudy threw something other than StudyError: " + fuzz::CurrentExceptionText());
  }
  try {
    const study::StudySpec back = study::StudyFromResolvedJson(study::ResolvedStudyJson(spec), "study.json");
    if (study::StudyHash(back) != study::StudyHash(spec)) fuzz::Finding("the resolved JSON reads back to another study");
  } catch (...) {
    fuzz::Finding("an accepted study's resolved JSON does not read back: " + fuzz::CurrentExceptionText());
  }
  try {
    const study::VariantMaker maker(spec);
    CheckVariant(maker, 0);
    if (spec.variant_count() > 1) CheckVariant(maker, spec.variant_count() - 1);
  } catch (...) {
    fuzz::Finding("making the variants of an accepted study failed: " + fuzz::CurrentExceptionText());
  }
  return 0;
}
