#pragma once
// One assertion for bad-input tests: the call throws a kart::InputError at the expected
// place, with the expected words in its message.

#include <gtest/gtest.h>

#include <string>

#include "common/input_error.h"

namespace kart::test {

/// Where an InputError is expected and what it must say.
struct ExpectedError {
  std::string source;  ///< file path or source name
  int line = 0;        ///< 1-based line, 0 for "no line"
  std::string field;   ///< column, key or option ("" for none)
  std::string words;   ///< a part of the message
};

/// Runs `call` and checks that it throws an InputError matching `expected`.
template <typename Call>
void expectInputError(const Call& call, const ExpectedError& expected) {
  try {
    call();
    ADD_FAILURE() << "no InputError; expected one containing '" << expected.words << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), expected.source) << e.what();
    EXPECT_EQ(e.line(), expected.line) << e.what();
    EXPECT_EQ(e.field(), expected.field) << e.what();
    EXPECT_NE(std::string(e.what()).find(expected.words), std::string::npos) << e.what();
  }
}

}  // namespace kart::test
