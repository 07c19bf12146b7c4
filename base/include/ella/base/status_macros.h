#pragma once

// Forwarding errors in one line, as RocksDB and Abseil's later releases do (this Abseil has
// no macros of its own):
//
//   RETURN_IF_ERROR(storage->Write(batch));
//   ASSIGN_OR_RETURN(std::string value, ReadFile(path));
//
// Both return the failing absl::Status from the enclosing function, which may return
// absl::Status or any absl::StatusOr<T>. The expression is evaluated once.

#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

#define RETURN_IF_ERROR(...) \
  ELLA_RETURN_IF_ERROR_IMPL(ELLA_STATUS_CONCAT(ella_status_, __COUNTER__), __VA_ARGS__)

/// Declares (or assigns) `lhs` from the value of an absl::StatusOr expression, or returns its
/// status. `lhs` may not contain an unparenthesised comma: write `auto` then.
#define ASSIGN_OR_RETURN(lhs, ...) \
  ELLA_ASSIGN_OR_RETURN_IMPL(ELLA_STATUS_CONCAT(ella_statusor_, __COUNTER__), lhs, __VA_ARGS__)

// The helper variables are numbered (__COUNTER__), so that the macros nest (a lambda that uses
// one inside another's argument) without shadowing.
#define ELLA_RETURN_IF_ERROR_IMPL(status, ...)                 \
  do {                                                         \
    if (::absl::Status status = (__VA_ARGS__); !status.ok()) { \
      return status;                                           \
    }                                                          \
  } while (false)
#define ELLA_STATUS_CONCAT_INNER(a, b) a##b
#define ELLA_STATUS_CONCAT(a, b) ELLA_STATUS_CONCAT_INNER(a, b)
#define ELLA_ASSIGN_OR_RETURN_IMPL(statusor, lhs, ...)     \
  auto statusor = (__VA_ARGS__);                           \
  if (!statusor.ok()) return std::move(statusor).status(); \
  lhs = *std::move(statusor)
