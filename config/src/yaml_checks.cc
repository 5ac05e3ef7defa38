#include "yaml_checks.h"

#include <map>

namespace ftc::yaml {

std::string LineOf(const YAML::Node& n) {
  return n.IsDefined() && n.Mark().line >= 0 ? " (line " + std::to_string(n.Mark().line + 1) + ")" : "";
}

namespace {
std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
}  // namespace

void FindDuplicateKeys(const YAML::Node& n, const std::string& path, const std::string& source,
                       std::vector<std::string>* errors) {
  if (n.IsMap()) {
    std::map<std::string, int> first_line;
    for (const auto& kv : n) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      const int line = kv.first.Mark().line + 1;
      if (auto [it, fresh] = first_line.emplace(key, line); !fresh) {
        errors->push_back(source + ": " + (path.empty() ? std::string("(top level)") : path) + ": key '" + key +
                          "' given twice (lines " + std::to_string(it->second) + " and " + std::to_string(line) + ")");
      }
      FindDuplicateKeys(kv.second, Join(path, key), source, errors);
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      FindDuplicateKeys(n[i], path + "[" + std::to_string(i + 1) + "]", source, errors);
  }
}

bool CheckKeys(const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed,
               const std::string& source, std::vector<std::string>* errors) {
  if (!n.IsMap()) {
    errors->push_back(source + ": " + path + ": expected a mapping" + LineOf(n));
    return false;
  }
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  for (const auto& kv : n) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    if (allowed.count(key) == 0)
      errors->push_back(source + ": " + Join(path, key) + ": unknown key (allowed here: " + list + ")" +
                        LineOf(kv.first));
  }
  return true;
}

}  // namespace ftc::yaml
