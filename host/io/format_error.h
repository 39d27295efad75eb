// The error every reader of user files throws: one line naming the file, where in it (line or byte offset),
// and what was expected. The CLI prints it as is.
#pragma once
#include <stdexcept>
#include <string>

namespace dm::io {

class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline FormatError formatError(const std::string& source, const std::string& where, const std::string& what) {
  return FormatError(source + (where.empty() ? "" : ": " + where) + ": " + what);
}

}  // namespace dm::io
