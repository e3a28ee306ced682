// Source locations as the IR keeps them: analyses and the runtime speak in source terms.
#pragma once

namespace mmca::ir {

/// A range in a source file: `file` indexes Program::files; lines and columns are 1-based,
/// the end is inclusive (the column of the last character). file < 0 means "no location".
struct SourceLoc {
  int file = -1;
  int line = 0;
  int column = 0;
  int end_line = 0;
  int end_column = 0;

  bool valid() const { return file >= 0 && line > 0; }
  friend bool operator==(const SourceLoc&, const SourceLoc&) = default;
};

}  // namespace mmca::ir
