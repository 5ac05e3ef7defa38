#pragma once
// Checks shared by the scenario and inventory readers (config/ only; yaml-cpp stays private).

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <vector>

namespace ftc::yaml {

/// " (line N)" for a node that has a position in its file, "" otherwise.
std::string LineOf(const YAML::Node& n);

/// Every key given twice in a mapping anywhere under `n` (yaml-cpp keeps both, and different
/// lookups would take different ones): "<source>: <path>: key 'k' given twice (lines a and b)".
void FindDuplicateKeys(const YAML::Node& n, const std::string& path, const std::string& source,
                       std::vector<std::string>* errors);

/// The keys of mapping `n` that are not in `allowed`: "<source>: <path.key>: unknown key
/// (allowed here: ...) (line N)". Returns false (with an error) when `n` is not a mapping.
bool CheckKeys(const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed,
               const std::string& source, std::vector<std::string>* errors);

}  // namespace ftc::yaml
