// Internal (not installed): a small RAII wrapper over SQLite's C API for the sweep database.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace uavrhc::app::internal {

/// One prepared statement; move-only. Bind 1-based parameters, step(), reset() for the next row.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql);
  ~Statement();
  Statement(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement& operator=(Statement&&) = delete;

  void bind(int i, std::int64_t value);
  void bind(int i, double value);
  void bind(int i, const std::string& value);
  void bind_null(int i);
  template <typename T>
  void bind(int i, const std::optional<T>& value) {
    if (value) {
      bind(i, *value);
    } else {
      bind_null(i);
    }
  }
  /// Runs one step: true when a row is available (SELECT), false when done.
  /// @throws Error with SQLite's message.
  bool step();
  void reset();
  int columns() const;
  bool is_null(int column) const;
  std::int64_t integer(int column) const;
  double real(int column) const;
  std::string text(int column) const;

 private:
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

/// An open database; move-only, closed on destruction.
class Database {
 public:
  /// Opens (or creates, when `create`) the file. @throws Error naming the file.
  Database(const std::filesystem::path& file, bool create);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  /// Runs one or more statements without results. @throws Error with SQLite's message.
  void exec(const std::string& sql);
  Statement prepare(const std::string& sql) { return Statement(db_, sql); }

 private:
  sqlite3* db_ = nullptr;
  std::string name_;
};

}  // namespace uavrhc::app::internal
