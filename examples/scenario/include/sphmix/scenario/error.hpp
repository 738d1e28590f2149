#pragma once
/// \file
/// ScenarioError, what every scenario reader and set-up throws for input it cannot use.

#include <stdexcept>
#include <string>
#include <utility>

namespace sphmix {

/// A scenario that cannot be read or is invalid. key() is the offending `table.key` (may be
/// empty, e.g. for a syntax error or an unreadable file).
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(const std::string& message, std::string key = {})
      : std::runtime_error(message), key_(std::move(key)) {}
  [[nodiscard]] const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

}  // namespace sphmix
