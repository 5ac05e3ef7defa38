#pragma once
// Scenario files (YAML) <-> ftc::Scenario. Parsed once into the validated value; every
// error names the key and its line. See docs/scenario.md for the format, units and ranges.

#include <stdexcept>
#include <string>
#include <vector>

#include "ftc/scenario.h"

namespace ftc {

class ScenarioError : public std::runtime_error {
 public:
  /// `label` says what was invalid ("invalid scenario", "invalid inventory", "conflicting
  /// options"); every one exits 2 (kExitInvalid).
  explicit ScenarioError(std::vector<std::string> errors, std::string label = "invalid scenario");
  [[nodiscard]] const std::vector<std::string>& errors() const { return errors_; }
  [[nodiscard]] const std::string& label() const { return label_; }

 private:
  std::vector<std::string> errors_;
  std::string label_;
};

/// Parses and validates. `source` names the file in messages. Throws ScenarioError.
Scenario ParseScenario(const std::string& yaml_text, const std::string& source);

/// Reads a file and parses it. Throws ScenarioError (also when the file cannot be read).
Scenario LoadScenarioFile(const std::string& path);

/// The paper's example, embedded from scenarios/paper-example.yaml at build time.
const std::string& DefaultScenarioText();
Scenario DefaultScenario();

/// Writes a scenario back as YAML with every number at 17 significant digits, so that
/// ParseScenario(ScenarioToYaml(s)) == s exactly (processes of a run all read this file).
std::string ScenarioToYaml(const Scenario& s);

}  // namespace ftc
