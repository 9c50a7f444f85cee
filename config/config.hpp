// Configuration files (TOML, DESIGN.md §5) with typed access and errors that name the file, the
// line, the key, what was expected and what was found. Unknown keys are errors: every consumer
// asks for the keys it knows, and reject_unknown() reports whatever nobody asked for, with the
// nearest key that was asked for as a suggestion.
#pragma once

#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.hpp"
#include "core/parameters.hpp"

namespace shearband {

struct ConfigData;  // the parsed document and what has been read of it

class ConfigSection final : public ParameterSource {
 public:
  ConfigSection(std::shared_ptr<ConfigData> data, const void* table, std::string name);

  double number(std::string_view key, const Range& range) override;
  double number_or(std::string_view key, double fallback, const Range& range) override;
  long integer(std::string_view key, long low, long high) override;
  long integer_or(std::string_view key, long fallback, long low, long high) override;
  std::string text(std::string_view key) override;
  std::string text_or(std::string_view key, std::string_view fallback) override;
  std::string choice(std::string_view key, std::initializer_list<const char*> choices) override;
  std::string choice_or(std::string_view key, std::string_view fallback,
                        std::initializer_list<const char*> choices) override;
  bool boolean_or(std::string_view key, bool fallback) override;
  bool has(std::string_view key) override;
  [[noreturn]] void fail(std::string_view key, const std::string& message) override;
  std::string name() const override { return name_; }

  // A path given relative to the configuration file's folder, returned as usable from the
  // current directory.
  std::string file_path(std::string_view key);
  // file_path for a file the program reads: fails the key unless a regular file is there (a
  // FIFO or a device would block or never end, a folder is a mistake). `expected` says what
  // the file should hold, for the message.
  std::string input_file(std::string_view key, const std::string& expected);
  // A list of numbers, e.g. `confining_stresses = [50e3, 100e3]`.
  std::vector<double> numbers(std::string_view key, const Range& range);
  // A list of strings, e.g. `fields = ["stress", "velocity"]`.
  std::vector<std::string> texts(std::string_view key);

  // A list of rows of `width` numbers each, e.g. `polygon = [[0, 0], [10, 0], [10, 5]]`; the
  // error names the row (1-based) that is not `width` finite numbers.
  std::vector<std::vector<double>> number_rows(std::string_view key, std::size_t width);
  // A table inside this one: `[region.material]` under `[[region]]`, or an inline
  // `material = {model = "...", E = 1e7}`. Its keys are checked by Config::reject_unknown as
  // "region[1].material.E".
  ConfigSection table(std::string_view key);
  bool is_table(std::string_view key);
  // Location of a key for messages: "file.toml:12" (or "--set material.E").
  std::string where(std::string_view key) const;

 private:
  const void* node(std::string_view key);  // marks the key as known
  [[noreturn]] void wrong(std::string_view key, const std::string& expected);

  std::shared_ptr<ConfigData> data_;
  const void* table_;
  std::string name_;
};

class Config {
 public:
  // Missing file, unreadable file or syntax error: InputError naming file:line:column.
  static Config load(const std::string& path);
  static Config from_string(std::string_view text, const std::string& source_name);

  // `section.key=value`, value in TOML syntax (strings may be written without quotes).
  void apply_override(std::string_view assignment);

  bool has_section(std::string_view name) const;
  ConfigSection section(std::string_view name);  // InputError when absent
  // The section, or an empty one when the file has none (so defaults apply).
  ConfigSection section_or_empty(std::string_view name);
  // An array of tables such as [[stage]].
  std::vector<ConfigSection> section_array(std::string_view name);

  // InputError for the first key or section that no consumer asked for.
  void reject_unknown() const;

  const std::string& source_name() const;

  // The named top-level tables as TOML text, with every --set applied (a configuration another
  // command can read, e.g. the `step` replay of a failed `drive`); absent tables are left out.
  std::string tables_as_toml(std::initializer_list<std::string_view> names) const;

 private:
  explicit Config(std::shared_ptr<ConfigData> data);
  std::shared_ptr<ConfigData> data_;
};

// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace shearband
