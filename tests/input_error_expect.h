// The readers' error contract, checked the same way by every io test: an InputError that names the file,
// a byte offset and what was expected.
#pragma once

#include "io/input_error.h"

#include <gtest/gtest.h>

#include <string>
#include <typeinfo>

namespace ps::test {

/// Expects `fn` to throw InputError whose message names the file, a byte offset and `needle`, and whose
/// file() is `path`. Returns the error (a placeholder when none or another exception was thrown).
template <class Fn>
InputError expect_input_error(Fn&& fn, const std::string& path, const std::string& needle) {
  try {
    fn();
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("byte"), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << "expected '" << needle << "' in: " << what;
    EXPECT_EQ(e.file(), path);
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got " << typeid(e).name() << ": " << e.what();
    return InputError(path, 0, 0, "wrong exception");
  }
  ADD_FAILURE() << "expected InputError containing '" << needle << "', nothing was thrown";
  return InputError(path, 0, 0, "no exception");
}

}  // namespace ps::test
