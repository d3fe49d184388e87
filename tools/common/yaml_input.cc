// YAML input helpers with file/key/reason errors (tools/common/yaml_input.hpp).
#include "tools/common/yaml_input.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "spot/error.hpp"

namespace spot::tools {

void YamlNode::fail(const std::string& why) const {
  throw InvalidArgument(file + ": " + (key.empty() ? std::string("(top level)") : key) + ": " +
                        why);
}

bool YamlNode::has(const std::string& name) const { return node.IsMap() && node[name]; }

YamlNode YamlNode::operator[](const std::string& name) const {
  if (!node.IsMap()) fail("expected a map with key '" + name + "'");
  const YAML::Node child = node[name];
  const std::string child_key = key.empty() ? name : key + "." + name;
  if (!child) YamlNode{child, file, child_key}.fail("required key missing");
  return {child, file, child_key};
}

YamlNode YamlNode::at(std::size_t index) const {
  if (!node.IsSequence() || index >= node.size())
    fail("expected a sequence element " + std::to_string(index));
  return {node[index], file, key + "[" + std::to_string(index) + "]"};
}

std::size_t YamlNode::size() const { return node.IsSequence() ? node.size() : 0; }

double YamlNode::number() const {
  if (!node.IsScalar()) fail("expected a number");
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail("expected a number, got '" + node.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail("must be finite (got '" + node.Scalar() + "')");
  return v;
}

double YamlNode::number(double lo, double hi) const {
  const double v = number();
  if (v < lo || v > hi) {
    fail("must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (got " +
         node.Scalar() + ")");
  }
  return v;
}

int YamlNode::integer(int lo, int hi) const {
  const double v = number(lo, hi);
  if (v != std::floor(v)) fail("must be an integer (got " + node.Scalar() + ")");
  return static_cast<int>(v);
}

bool YamlNode::boolean() const {
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    fail("expected true or false");
  }
}

std::string YamlNode::string() const {
  if (!node.IsScalar()) fail("expected a string");
  return node.Scalar();
}

std::vector<double> YamlNode::numbers(std::size_t count) const {
  if (!node.IsSequence() || node.size() != count)
    fail("expected " + std::to_string(count) + " numbers");
  std::vector<double> out;
  for (std::size_t k = 0; k < count; ++k) out.push_back(at(k).number());
  return out;
}

void YamlNode::only_keys(const std::vector<std::string>& allowed) const {
  if (!node.IsMap()) fail("expected a map");
  for (const auto& kv : node) {
    // A key that is itself a sequence or map (`{[a]: 1}`) has no name.
    if (!kv.first.IsScalar()) fail("a key is a sequence or map (keys must be names)");
    const std::string name = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      YamlNode{kv.second, file, key.empty() ? name : key + "." + name}.fail(
          "unknown key (allowed: " + list + ")");
    }
  }
}

YamlNode load_yaml(const std::string& path) {
  if (!std::filesystem::is_regular_file(path))
    throw InvalidArgument(path + ": cannot open (missing or not a file)");
  try {
    return {YAML::LoadFile(path), path, ""};
  } catch (const YAML::ParserException& e) {
    throw InvalidArgument(path + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) +
                          ": " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InvalidArgument(path + ": " + e.what());
  }
}

}  // namespace spot::tools
