// The independent checker on a build's result, for the tests that compare
// against it (link tecm::check).
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "tiled_ecm/io/ecm_h5.h"
#include "tiled_ecm/src/check/checker.h"
#include "tiled_ecm/src/pipeline/ecm_file.h"

namespace tecm::test {

/// check_ecm's report on the sites and ECM of a build, against the scene as written.
inline CheckReport check_result(const Scene& scene, const BuildResult& r) {
  const EcmFile file = ecm_file(r);
  CheckReport report;
  const Status s = check_ecm(scene, file, {}, report);
  EXPECT_TRUE(s.ok()) << s.to_string();
  return report;
}

inline std::string first_failure(const CheckReport& r) { return r.failures.empty() ? "" : r.failures[0]; }

/// Expects the build to pass every check; `what` names it in the failure.
inline void expect_passes_check(const Scene& scene, const BuildResult& r, const std::string& what) {
  const CheckReport report = check_result(scene, r);
  EXPECT_TRUE(report.ok()) << what << ": " << report.failure_count << " failure(s); first: " << first_failure(report);
}

}  // namespace tecm::test
