#pragma once
/// @file run_error.hpp
/// The error of a run folder or results table that is not what it should be.

#include "io/bad_input.hpp"

namespace uavform::run {

/// A mistake in a run folder or a results table (bad input: the CLI exits
/// 2). what() is one line, "FILE:LINE: COLUMN: reason", or "FILE: reason"
/// when the file as a whole cannot be read.
class RunFolderError : public BadInput {
 public:
  using BadInput::BadInput;
};

}  // namespace uavform::run
