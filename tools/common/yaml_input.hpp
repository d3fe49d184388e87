// Reading YAML inputs with errors that name the file, the key and the reason
// ("scenario.yaml: static[2].box.min: expected 3 numbers"), thrown as
// spot::InvalidArgument (the CLI turns it into exit status 2).
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <string>
#include <vector>

namespace spot::tools {

// A YAML node with the file it came from and its key path, for messages.
struct YamlNode {
  YAML::Node node;
  std::string file;
  std::string key;  // e.g. "static[2].box.min"; empty for the root

  [[noreturn]] void fail(const std::string& why) const;
  bool has(const std::string& name) const;
  YamlNode operator[](const std::string& name) const;  // required key
  YamlNode at(std::size_t index) const;                // sequence element
  std::size_t size() const;                            // sequence length (0 if not a sequence)
  bool is_sequence() const { return node.IsSequence(); }
  bool is_map() const { return node.IsMap(); }

  double number() const;  // finite
  double number(double lo, double hi) const;
  int integer(int lo, int hi) const;
  bool boolean() const;
  std::string string() const;
  std::vector<double> numbers(
      std::size_t count) const;  // a sequence of exactly `count` finite numbers
  // Fails on any key of this map not in `allowed`.
  void only_keys(const std::vector<std::string>& allowed) const;
};

// Loads a file; a missing file or a YAML syntax error names the file (and
// line). Throws spot::InvalidArgument.
YamlNode load_yaml(const std::string& path);

}  // namespace spot::tools
