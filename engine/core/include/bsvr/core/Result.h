// engine/core: the result type of every operation that can fail on user data.
// A Result<T> holds either a value or an Error whose message names the file/field and what is wrong,
// e.g. "io::readGltf(): chair.glb: accessor 3 out of range".
#pragma once
#include <fmt/format.h>

#include <string>
#include <utility>
#include <variant>

#include "bsvr/core/Assert.h"

namespace bsvr::core {

struct Error {
  std::string message;
};

// fail("io::readPgm(): {}: width {} disagrees with header", path, w) builds an Error.
template <class... Args>
Error fail(fmt::format_string<Args...> format, Args&&... args) {
  return Error{fmt::format(format, std::forward<Args>(args)...)};
}

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : m_state(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Error error) : m_state(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return std::holds_alternative<T>(m_state); }
  explicit operator bool() const { return ok(); }

  T& value() & {
    BSVR_ASSERT(ok(), error().message);
    return std::get<T>(m_state);
  }
  const T& value() const& {
    BSVR_ASSERT(ok(), std::get<Error>(m_state).message);
    return std::get<T>(m_state);
  }
  T&& value() && {
    BSVR_ASSERT(ok(), std::get<Error>(m_state).message);
    return std::get<T>(std::move(m_state));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    BSVR_ASSERT(!ok(), "Result holds a value, not an error");
    return std::get<Error>(m_state);
  }
  const std::string& message() const { return error().message; }

 private:
  std::variant<T, Error> m_state;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : m_error(std::move(error)), m_failed(true) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return !m_failed; }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    BSVR_ASSERT(m_failed, "Result holds success, not an error");
    return m_error;
  }
  const std::string& message() const { return error().message; }

 private:
  Error m_error;
  bool m_failed = false;
};

using Status = Result<void>;

}  // namespace bsvr::core
