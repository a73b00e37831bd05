#pragma once
// Names of enum values, for the configs and command lines that choose them: a choice is an
// enum in the code and a word in a file. An enum takes part by specialising EnumNames:
//
//   enum class Fruit { kApple, kPear };
//   template <>
//   struct EnumNames<Fruit> {
//     static constexpr std::pair<Fruit, std::string_view> kValues[] = {
//         {Fruit::kApple, "apple"}, {Fruit::kPear, "pear"}};
//   };
//
// Configs (common/config.h) then read and write the field as its word, refusing any other
// with the list of those it knows.

#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace kart {

/// Specialised per enum with `kValues`, an array of (value, word) pairs.
template <typename E>
struct EnumNames;

/// An enum with names.
template <typename E>
concept NamedEnum = std::is_enum_v<E> && requires {
  EnumNames<E>::kValues;
};

/// The word of `value` ("?" for a value without one, which is a bug).
template <NamedEnum E>
constexpr std::string_view enumName(E value) {
  for (const auto& [v, name] : EnumNames<E>::kValues) {
    if (v == value) return name;
  }
  return "?";
}

/// The value named `name`, if any.
template <NamedEnum E>
constexpr std::optional<E> parseEnum(std::string_view name) {
  for (const auto& [v, word] : EnumNames<E>::kValues) {
    if (word == name) return v;
  }
  return std::nullopt;
}

/// The words, "a, b or c", for messages.
template <NamedEnum E>
std::string enumNameList() {
  std::string out;
  constexpr std::size_t kCount = std::size(EnumNames<E>::kValues);
  for (std::size_t i = 0; i < kCount; ++i) {
    if (i > 0) out += i + 1 == kCount ? " or " : ", ";
    out += EnumNames<E>::kValues[i].second;
  }
  return out;
}

}  // namespace kart
