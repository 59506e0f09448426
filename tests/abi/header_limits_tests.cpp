// SPDX-License-Identifier: MIT
// flinch.h states each limit the host must respect as "[Limit: a..b]" beside the field; the
// runtime enforces it from one constexpr FieldLimit next to its def. This reads the header and
// holds every such comment to the runtime's table, so a limit changed on one side only fails
// here, and a limit the ABI passes on to the runtime without documenting it fails too.
#include <doctest/doctest.h>

#include <fstream>
#include <limits>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "runtime/control/controller.h"
#include "runtime/control/scene.h"
#include "runtime/core/limits.h"
#include "runtime/physics/ball.h"

namespace flinch {
namespace {

std::string header_text() {
  std::ifstream in(std::string(FLINCH_SOURCE_DIR) + "/plugin/include/flinch/flinch.h");
  REQUIRE(in);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct DocumentedField {
  std::string name;
  std::string comment;
};

// The fields of `typedef struct <name> { ... } <name>;`, each with the /** */ comment above it.
std::vector<DocumentedField> struct_fields(const std::string& header, const std::string& name) {
  const size_t begin = header.find("typedef struct " + name + " {");
  const size_t end = header.find("} " + name + ";", begin);
  REQUIRE_MESSAGE(begin != std::string::npos, name);
  REQUIRE_MESSAGE(end != std::string::npos, name);
  const std::string body = header.substr(begin, end - begin);
  std::vector<DocumentedField> fields;
  static const std::regex field(R"(/\*\*((?:[^*]|\*(?!/))*)\*/\s*[\w ]+?\b(\w+)\s*(?:\[\d+\])?;)");
  for (std::sregex_iterator it(body.begin(), body.end(), field), done; it != done; ++it) {
    fields.push_back({(*it)[2].str(), (*it)[1].str()});
  }
  return fields;
}

// The "@param <name>" text of the doc comment above `function`'s declaration.
std::string parameter_doc(const std::string& header, const std::string& function,
                          const std::string& name) {
  const size_t declaration = header.find(" " + function + "(");
  REQUIRE_MESSAGE(declaration != std::string::npos, function);
  const size_t comment = header.rfind("/**", declaration);
  const std::string doc = header.substr(comment, declaration - comment);
  const size_t param = doc.find("@param " + name + " ");
  REQUIRE_MESSAGE(param != std::string::npos, function << " " << name);
  size_t next = doc.find("@param", param + 1);
  if (next == std::string::npos) next = doc.find("@return", param);
  return doc.substr(param, next - param);
}

struct StatedLimit {
  std::optional<float> lowest;  // Not stated by "at most b".
  float highest = 0.0f;
  bool lowest_excluded = false;
};

float bound_value(const std::string& text) {
  const size_t slash = text.find('/');
  if (slash == std::string::npos) return std::stof(text);
  return std::stof(text.substr(0, slash)) / std::stof(text.substr(slash + 1));
}

// The numeric range of the first "[Limit: ...]" in `doc`: "a..b", "a < x <= b" or "at most b".
std::optional<StatedLimit> stated_limit(const std::string& doc) {
  const size_t open = doc.find("[Limit:");
  if (open == std::string::npos) return std::nullopt;
  const std::string text = doc.substr(open, doc.find(']', open) - open);
  const std::string number = R"((\d+(?:\.\d+)?(?:/\d+(?:\.\d+)?)?))";
  std::smatch m;
  if (std::regex_search(text, m, std::regex(number + R"(\.\.)" + number))) {
    return StatedLimit{bound_value(m[1]), bound_value(m[2]), false};
  }
  if (std::regex_search(text, m, std::regex(number + R"(\s*<\s*\w+\s*<=\s*)" + number))) {
    return StatedLimit{bound_value(m[1]), bound_value(m[2]), true};
  }
  if (std::regex_search(text, m, std::regex("at most " + number))) {
    return StatedLimit{std::nullopt, bound_value(m[1]), false};
  }
  return std::nullopt;
}

void check_stated(const std::optional<StatedLimit>& stated, const FieldLimit& limit) {
  CAPTURE(limit.field);
  REQUIRE_MESSAGE(stated.has_value(), "flinch.h states no numeric [Limit: ...] for it");
  if (stated->lowest) CHECK(*stated->lowest == limit.lowest.value());
  CHECK(stated->highest == limit.highest.value());
  CHECK(stated->lowest_excluded == limit.lowest_excluded);
}

// A def field of the ABI whose limit is the runtime's, in the same unit (radius: metres, which
// the header states beside the host's units).
struct ExposedField {
  const char* abi_struct;
  const char* abi_field;
  const FieldLimit& limit;
};

const ExposedField kExposedFields[] = {
    {"flinch_world_def", "physics_step", SceneDef::kPhysicsStepLimit},
    {"flinch_world_def", "verify_budget_us", SceneDef::kVerifyBudgetLimit},
    {"flinch_character_def", "recognition_horizon", ControllerDef::kRecognitionHorizonLimit},
    {"flinch_character_def", "reaction_delay", ControllerDef::kReactionDelayLimit},
    {"flinch_character_def", "selection_noise", ControllerDef::kSelectionNoiseLimit},
    {"flinch_character_def", "failure_rate", ControllerDef::kFailureRateLimit},
    {"flinch_threat_def", "mass", ThreatDef::kMassLimit},
    {"flinch_threat_def", "radius", ThreatDef::kRadiusLimit},
    {"flinch_threat_def", "restitution", ThreatDef::kRestitutionLimit},
};

// Def fields whose numeric limit is the plugin's own, not a runtime def's.
const char* const kPluginOwnLimits[] = {"joint_count"};

}  // namespace

TEST_SUITE("abi_header_limits") {
  TEST_CASE("every limit the ABI passes to the runtime is stated in flinch.h as the runtime's") {
    const std::string header = header_text();
    for (const ExposedField& exposed : kExposedFields) {
      CAPTURE(exposed.abi_struct);
      CAPTURE(exposed.abi_field);
      std::optional<std::string> comment;
      for (const DocumentedField& f : struct_fields(header, exposed.abi_struct)) {
        if (f.name == exposed.abi_field) comment = f.comment;
      }
      REQUIRE_MESSAGE(comment.has_value(), "no documented field of that name in flinch.h");
      check_stated(stated_limit(*comment), exposed.limit);
    }
    check_stated(stated_limit(parameter_doc(header, "flinch_world_step", "dt")),
                 Scene::kStepDtLimit);
    check_stated(stated_limit(parameter_doc(header, "flinch_character_report_hit", "impulse")),
                 Scene::kReportedImpulseLimit);
  }

  TEST_CASE("every numeric limit on a def field of flinch.h is one the test knows the owner of") {
    const std::string header = header_text();
    for (const char* def : {"flinch_world_def", "flinch_character_def", "flinch_threat_def"}) {
      for (const DocumentedField& f : struct_fields(header, def)) {
        if (!stated_limit(f.comment)) continue;
        bool known = false;
        for (const ExposedField& exposed : kExposedFields) {
          known = known || (f.name == exposed.abi_field && std::string(def) == exposed.abi_struct);
        }
        for (const char* own : kPluginOwnLimits) known = known || f.name == own;
        CAPTURE(def);
        CAPTURE(f.name);
        CHECK_MESSAGE(known, "a [Limit: a..b] that no runtime table is checked against");
      }
    }
  }

  TEST_CASE("the parser reads each form of limit the header writes") {
    const std::optional<StatedLimit> range = stated_limit("x [Limit: 1/1000..1/30] [Default: 1]");
    REQUIRE(range);
    CHECK(*range->lowest == 1.0f / 1000.0f);
    CHECK(range->highest == 1.0f / 30.0f);
    const std::optional<StatedLimit> open = stated_limit("[Limit: 0 < dt <= 0.25]");
    REQUIRE(open);
    CHECK(open->lowest_excluded);
    CHECK(open->highest == 0.25f);
    const std::optional<StatedLimit> most = stated_limit("[Limit: finite, at most 1000 N s]");
    REQUIRE(most);
    CHECK_FALSE(most->lowest.has_value());
    CHECK(most->highest == 1000.0f);
    CHECK_FALSE(stated_limit("[Limit: finite]").has_value());
  }

  TEST_CASE("a def limit's message names the field, its range and its unit") {
    CHECK(*check(25.0f, ThreatDef::kMassLimit) == "mass must be within [0.01, 20] kg");
    CHECK(*check(0.0f, Scene::kStepDtLimit) == "dt must be within (0, 0.25] s");
    CHECK(*check(1.0f, SceneDef::kPhysicsStepLimit) ==
          "physics_step must be within [1/1000, 1/30] s");
    CHECK_FALSE(check(0.25f, Scene::kStepDtLimit).has_value());
    CHECK(check(std::numeric_limits<float>::quiet_NaN(), ThreatDef::kRestitutionLimit));
  }
}

}  // namespace flinch
